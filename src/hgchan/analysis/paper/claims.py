"""Claims, figure results and the report files of ``hgchan paper``."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

VERDICTS = ("reproduced", "differs", "cannot follow", "not reproduced yet")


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
        claim: the paper's claim, quoted briefly.
        measured: hgchan's number(s), as text with units.
        verdict: one of :data:`VERDICTS`.
        detail: by how much it differs, or why it cannot follow.
        value: the headline number (for report.json and tests), or None.
        values: further measured numbers behind the row (JSON-ready: text, numbers and
            lists of them), e.g. the decoded message and the period of each window.
    """

    label: str
    claim: str
    measured: str
    verdict: str
    detail: str = ""
    value: float | None = None
    values: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.verdict not in VERDICTS:
            raise ValueError(f"verdict {self.verdict!r} is not one of {VERDICTS}")

    def to_dict(self) -> dict[str, Any]:
        v = self.value
        return {"label": self.label, "claim": self.claim, "measured": self.measured,
                "verdict": self.verdict, "detail": self.detail,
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
    image: str | None = None


@dataclass
class PaperReport:
    """Every figure of :func:`~hgchan.analysis.paper.run_paper`."""

    figures: list[FigureResult]
    quick: bool
    wall_time: float = math.nan

    def claims(self) -> list[Claim]:
        return [c for f in self.figures for c in f.claims]

    def counts(self) -> dict[str, int]:
        out = {v: 0 for v in VERDICTS}
        for c in self.claims():
            out[c.verdict] += 1
        return out

    def to_dict(self) -> dict[str, Any]:
        return {"quick": self.quick, "wall_time": self.wall_time, "verdicts": self.counts(),
                "figures": [{"name": f.name, "title": f.title, "image": f.image,
                             "wall_time": f.wall_time,
                             "claims": [c.to_dict() for c in f.claims]}
                            for f in self.figures]}

    def markdown(self) -> str:
        counts = ", ".join(f"{n} {v}" for v, n in self.counts().items())
        lines = ["# The paper, reproduced by hgchan", "",
                 "Webber & Montenegro-Johnson, \"Oscillating chemical reactions enable "
                 "communication between responsive hydrogels\", and its supplement. "
                 f"Claims: {counts}. Run: {'--quick (coarse grids, short runs)' if self.quick else 'full'}"
                 f", {self.wall_time:.0f} s.", ""]
        for f in self.figures:
            lines += [f"## {f.title}", ""]
            if f.image:
                lines += [f"![{f.name}]({f.image})", ""]
            lines += ["| label | the paper says | hgchan measures | verdict | detail |",
                      "|---|---|---|---|---|"]
            for c in f.claims:
                cells = [c.label, c.claim, c.measured, f"**{c.verdict}**", c.detail]
                lines.append("| " + " | ".join(x.replace("|", "\\|") for x in cells) + " |")
            lines.append("")
        return "\n".join(lines)


def relative_verdict(measured: float, expected: float, tol: float) -> tuple[str, str]:
    """``("reproduced", "")`` when ``|measured/expected - 1| <= tol``, else ``("differs",
    "by +x %")``.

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
