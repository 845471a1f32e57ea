"""Claims, figure results and the report files of ``hgchan paper``.

A :class:`Claim` is one row: either a claim of the paper (``source = "paper"``: its quoted
sentence, its label, the number this run measured, the tolerance with where it comes from,
and the verdict) or one of hgchan's own checks (``source = "hgchan"``), which the report
shows in a second table and never counts as a paper claim. Rows that test the same claim
of the paper share a ``key`` and are counted once (:meth:`PaperReport.paper_claims`).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

VERDICTS = ("reproduced", "differs", "cannot follow", "not reproduced yet")
SOURCES = ("paper", "hgchan")


@dataclass(frozen=True)
class Settings:
    """Run sizes: ``quick`` is coarse grids and short runs (a minute on 2 cores)."""

    quick: bool = False

    @property
    def cells(self) -> int:
        """Full-model cells per subdomain."""
        return 8 if self.quick else 24

    @property
    def fig2_duration(self) -> float:
        return 400.0 if self.quick else 1500.0

    def n(self, quick: int, full: int) -> int:
        return quick if self.quick else full


@dataclass(frozen=True)
class Claim:
    """One row of a figure's table.

    Attributes:
        label: the paper's figure or equation label (``fig. send_signal``, ``eq. (10)``).
        claim: the paper's sentence, quoted (for an hgchan check: what it checks).
        measured: the number(s) this run measured, as text with units.
        verdict: one of :data:`VERDICTS`.
        detail: by how much it differs, or why it cannot follow (from the run).
        value: the headline number (for report.json and tests), or None.
        values: further measured numbers behind the row (JSON-ready: text, numbers and
            lists of them), e.g. the decoded message and the period of each window.
        tolerance: the tolerance and where it comes from (the paper's wording, a figure's
            resolution, the size of the terms a derivation drops).
        source: ``"paper"`` (a claim of the paper) or ``"hgchan"`` (hgchan's own check).
        key: the identity of the paper's claim: rows with the same key are one claim
            (default: label and claim).
    """

    label: str
    claim: str
    measured: str
    verdict: str
    detail: str = ""
    value: float | None = None
    values: dict[str, Any] = field(default_factory=dict)
    tolerance: str = ""
    source: str = "paper"
    key: str | None = None

    def __post_init__(self) -> None:
        if self.verdict not in VERDICTS:
            raise ValueError(f"verdict {self.verdict!r} is not one of {VERDICTS}")
        if self.source not in SOURCES:
            raise ValueError(f"source {self.source!r} is not one of {SOURCES}")

    @property
    def identity(self) -> str:
        return self.key if self.key is not None else f"{self.label}|{self.claim}"

    def to_dict(self) -> dict[str, Any]:
        v = self.value
        return {"label": self.label, "claim": self.claim, "measured": self.measured,
                "verdict": self.verdict, "detail": self.detail,
                "tolerance": self.tolerance, "source": self.source,
                "key": self.identity,
                "value": v if v is not None and math.isfinite(v) else None,
                "values": dict(self.values)}


@dataclass
class FigureResult:
    """One figure: its arrays (for :mod:`hgchan.plotting.paper`) and its claims."""

    name: str
    title: str
    claims: list[Claim]
    data: dict[str, Any] = field(default_factory=dict)
    wall_time: float = math.nan
    cpu_time: float = math.nan
    image: str | None = None


@dataclass
class PaperReport:
    """Every figure of :func:`~hgchan.analysis.paper.run_paper`."""

    figures: list[FigureResult]
    quick: bool
    wall_time: float = math.nan
    cpu_time: float = math.nan
    files: tuple = ()
    """``(report.md, report.json)`` once written (:func:`hgchan.api.paper`)."""

    def claims(self) -> list[Claim]:
        """Every row, the paper's claims and hgchan's checks."""
        return [c for f in self.figures for c in f.claims]

    def paper_claims(self) -> list[Claim]:
        """The paper's claims, each once (the first row of each key)."""
        seen: dict[str, Claim] = {}
        for c in self.claims():
            if c.source == "paper" and c.identity not in seen:
                seen[c.identity] = c
        return list(seen.values())

    def checks(self) -> list[Claim]:
        """hgchan's own checks (never counted as claims of the paper)."""
        return [c for c in self.claims() if c.source == "hgchan"]

    def counts(self) -> dict[str, int]:
        """Verdicts of the paper's claims, each claim once."""
        out = {v: 0 for v in VERDICTS}
        for c in self.paper_claims():
            out[c.verdict] += 1
        return out

    def to_dict(self) -> dict[str, Any]:
        return {"quick": self.quick, "wall_time": self.wall_time, "cpu_time": self.cpu_time,
                "verdicts": self.counts(), "paper_claims": len(self.paper_claims()),
                "hgchan_checks": len(self.checks()), "summary": self.summary_lines(),
                "figures": [{"name": f.name, "title": f.title, "image": f.image,
                             "wall_time": f.wall_time, "cpu_time": f.cpu_time,
                             "claims": [c.to_dict() for c in f.claims]}
                            for f in self.figures]}

    def summary_lines(self) -> list[str]:
        """The summary that leads report.md: the tally, then each claim that differs or
        cannot follow, with its one-line reason (all from the rows)."""
        claims = self.paper_claims()
        n = self.counts()
        lines = [f"{len(claims)} claims of the paper checked, each once: "
                 f"{n['reproduced']} reproduced, {n['differs']} differ, "
                 f"{n['cannot follow']} cannot follow from the stated equations, "
                 f"{n['not reproduced yet']} not reproduced yet. hgchan's own checks "
                 f"({len(self.checks())}) are in a separate table and not counted."]
        for verdict, head in (("differs", "Differ"), ("cannot follow",
                                                      "Cannot follow from the stated equations"),
                              ("not reproduced yet", "Not reproduced yet")):
            rows = [c for c in claims if c.verdict == verdict]
            if rows:
                lines.append(f"{head}:")
                lines.extend(f"  - {c.label} (\"{_short(c.claim, 70)}\"): "
                             + (c.detail or f"measured {c.measured}") for c in rows)
        return lines

    def markdown(self) -> str:
        run = "--quick (coarse grids, short runs)" if self.quick else "full"
        lines = ["# The paper, reproduced by hgchan", "",
                 "Webber & Montenegro-Johnson, \"Oscillating chemical reactions enable "
                 "communication between responsive hydrogels\", and its supplement. "
                 f"Run: {run}, {self.wall_time:.0f} s wall, {self.cpu_time:.0f} s CPU.", "",
                 "## Summary", ""]
        for line in self.summary_lines():
            lines.append(line if line.startswith("  - ") else f"- {line}" if line.endswith(
                ".") else f"- **{line}**")
        lines.append("")
        number = {}
        paper = self.paper_claims()
        for i, c in enumerate(paper, 1):
            number[c.identity] = i
        lines += ["## The paper's claims", "",
                  "| # | label | the paper says | this run measured | tolerance (from) | "
                  "verdict | detail |", "|---|---|---|---|---|---|---|"]
        for c in paper:
            lines.append(_row([str(number[c.identity]), c.label, f"\"{c.claim}\"", c.measured,
                               c.tolerance, f"**{c.verdict}**", c.detail]))
        repeats = [c for c in self.claims() if c.source == "paper"
                   and not any(c is p for p in paper)]
        if repeats:
            lines += ["", "Rows that measure a claim above once more (not counted again): "
                      + "; ".join(f"{c.label} (= #{number[c.identity]}): {c.measured}"
                                  for c in repeats) + "."]
        lines += ["", "## hgchan's own checks (not claims of the paper, not counted)", "",
                  "| label | what hgchan checks | this run measured | tolerance (from) | "
                  "verdict | detail |", "|---|---|---|---|---|---|"]
        for c in self.checks():
            lines.append(_row([c.label, c.claim, c.measured, c.tolerance, f"**{c.verdict}**",
                               c.detail]))
        lines += ["", "## Figures", ""]
        for f in self.figures:
            rows = sorted({number[c.identity] for c in f.claims if c.source == "paper"})
            lines += [f"### {f.title}", ""]
            if f.image:
                lines += [f"![{f.name}]({f.image})", ""]
            where = (f"paper claims #{', #'.join(map(str, rows))}" if rows
                     else "no paper claim")
            nchk = sum(1 for c in f.claims if c.source == "hgchan")
            lines += [f"Rows: {where}" + (f"; {nchk} hgchan check(s)" if nchk else "")
                      + f". Runner time {f.wall_time:.1f} s wall, {f.cpu_time:.1f} s CPU.",
                      ""]
        return "\n".join(lines)


def _short(text: str, limit: int = 90) -> str:
    return text if len(text) <= limit else text[:limit - 3].rstrip() + "..."


def _row(cells: list[str]) -> str:
    return "| " + " | ".join(x.replace("|", "\\|").replace("\n", " ") for x in cells) + " |"


def relative_verdict(measured: float, expected: float, tol: float) -> tuple[str, str]:
    """``("reproduced", "within +x %")`` when ``|measured/expected - 1| <= tol``, else
    ``("differs", "by +x %")``.

    >>> relative_verdict(1.02, 1.0, 0.05)
    ('reproduced', 'within +2.0 %')
    >>> relative_verdict(2.0, 1.0, 0.05)
    ('differs', 'by +100.0 %')
    """
    if not (math.isfinite(measured) and math.isfinite(expected) and expected != 0):
        return "differs", "no finite measurement"
    rel = measured / expected - 1
    if abs(rel) <= tol:
        return "reproduced", f"within {100 * rel:+.1f} %"
    return "differs", f"by {100 * rel:+.1f} %"


def write_report(report: PaperReport, out: Path) -> tuple[Path, Path]:
    """``report.md`` and ``report.json`` in ``out``."""
    md, js = out / "report.md", out / "report.json"
    md.write_text(report.markdown() + "\n", encoding="utf-8")
    js.write_text(json.dumps(_ready(report.to_dict()), indent=1, allow_nan=False) + "\n",
                  encoding="utf-8")
    return md, js


def _ready(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {str(k): _ready(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_ready(v) for v in obj]
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj
