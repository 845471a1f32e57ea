"""Every script in examples/ runs as ``python examples/NAME.py`` (no jupytext needed),
writes its figure into ``HGCHAN_EXAMPLES_OUT`` and prints the result it promises.

Each test checks the printed numbers, not only that the script exits: the decoded text, SER
within [0, 1], the full and reduced periods within the tolerance the code documents, and so
on. Examples that take more than 20 s on the 2-core test machine are marked slow (their
measured times are in examples/README.md).
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
from _tree import SRC

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"



def builtin_receivers():
    """The receivers hgchan itself registers (a test elsewhere in this process may have
    registered one of its own: the scripts run in fresh processes and see only these)."""
    from hgchan.receiver import registered_receivers

    return sorted(n for n, c in registered_receivers().items()
                  if c.__module__.startswith("hgchan."))

def run_example(name: str, out: Path, timeout: float = 900.0) -> str:
    """Run ``examples/<name>.py`` with its output folder ``out``; its stdout (exit 0
    asserted, stderr shown on failure)."""
    env = dict(os.environ, HGCHAN_EXAMPLES_OUT=str(out),
               PYTHONPATH=os.pathsep.join(p for p in (str(SRC),
                                                      os.environ.get("PYTHONPATH")) if p),
               MPLBACKEND="Agg")
    proc = subprocess.run([sys.executable, str(EXAMPLES / f"{name}.py")], cwd=ROOT,
                          env=env, capture_output=True, text=True, timeout=timeout)
    assert proc.returncode == 0, f"{name} exited {proc.returncode}\n{proc.stderr[-4000:]}"
    return proc.stdout


def assert_png(path: Path) -> None:
    assert path.is_file(), f"no figure at {path}"
    with open(path, "rb") as f:
        assert f.read(8) == b"\x89PNG\r\n\x1a\n", f"{path} is not a PNG"
    assert path.stat().st_size > 10_000, f"{path} is nearly empty"


def numbers(line: str) -> list[float]:
    return [float(x) for x in re.findall(r"[-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?", line)]


def test_every_example_is_a_percent_script_and_tested():
    scripts = sorted(p.stem for p in EXAMPLES.glob("[0-9][0-9]_*.py"))
    assert scripts, "no examples"
    source = Path(__file__).read_text()
    readme = (EXAMPLES / "README.md").read_text()
    for name in scripts:
        text = (EXAMPLES / f"{name}.py").read_text()
        assert "format_name: percent" in text and "# %% [markdown]" in text, name
        assert f'run_example("{name}"' in source, f"{name} has no test"
        assert f"{name}.py" in readme, f"{name} is not in examples/README.md"


def test_01_send_prr(tmp_path):  # 5-9 s measured
    out = run_example("01_send_prr", tmp_path)
    assert "sent 'PRR', decoded 'PRR': 0 symbol errors of 9, ok = True" in out
    rows = [ln.split() for ln in out.splitlines() if re.match(r"\s+\d+\s+\d+-", ln)]
    assert len(rows) == 9  # three letters of three ternary digits
    for row in rows:
        E, T, status, sent, got = float(row[2]), float(row[3]), row[5], row[6], row[7]
        assert status == "ok" and sent == got
        assert 25 < T < 65  # periods of the paper's send-signal scene (tau)
    # a larger strain shortens the period
    by_level = {float(r[2]): float(r[3]) for r in rows}
    assert by_level[0.0] > by_level[0.2] > by_level[0.4]
    assert_png(tmp_path / "01_send_prr.png")


def ser_table(out: str, first: str) -> tuple[list[str], dict[float, list[float]]]:
    """The pivot table an example prints: (column names, {index value: row values}); its
    header line starts with ``first``."""
    lines = out.splitlines()
    head = next(i for i, ln in enumerate(lines) if ln.split()[:1] == [first])
    columns = lines[head].split()[1:]
    rows: dict[float, list[float]] = {}
    for ln in lines[head + 2:]:
        values = numbers(ln)
        if len(values) != len(columns) + 1:
            break
        rows[values[0]] = values[1:]
    return columns, rows


@pytest.mark.slow  # 16-28 s measured (5 receivers x 4 cells, autocorrelation ~9 s)
def test_02_ser_vs_dtau(tmp_path):
    from hgchan.receiver import receiver_names

    out = run_example("02_ser_vs_dtau", tmp_path)
    columns, rows = ser_table(out, "receiver")
    assert columns == builtin_receivers()
    assert sorted(rows) == [40.0, 60.0, 80.0, 100.0]
    for values in rows.values():
        assert all(0.0 <= v <= 1.0 for v in values)
    for k, name in enumerate(columns):
        # a 40-tau window holds about one period (T = 32..57 tau), a 100-tau one two or
        # three: every receiver errs often at the first and rarely at the second
        assert rows[40.0][k] > 0.3 and rows[100.0][k] <= 0.1, name
    assert_png(tmp_path / "02_ser_vs_dtau.png")


@pytest.mark.slow
def test_03_q_dtau_map(tmp_path):  # 9-15 s measured
    out = run_example("03_q_dtau_map", tmp_path)
    columns, rows = ser_table(out, "dtau")
    assert [float(c) for c in columns] == [60.0, 100.0, 150.0]
    assert sorted(rows) == [0.001, 0.01, 0.03, 0.1, 1.0, 40.0]
    for values in rows.values():
        assert all(0.0 <= v <= 1.0 for v in values)
        assert values[0] > 0.3  # 60 tau: one or two periods a window
    # locked gels (Q >= 0.03) carry 150-tau symbols without error; at Q = 0.001 the
    # receiver gel keeps its own period and a good part of the symbols is lost
    assert all(rows[q][2] == 0.0 for q in (0.03, 0.1, 1.0, 40.0))
    assert rows[0.001][2] > 0.2
    assert re.search(r"^18 cells, \d+ symbols", out, re.M)
    assert_png(tmp_path / "03_q_dtau_map.png")


def test_04_full_vs_reduced(tmp_path):  # 6-12 s measured
    out = run_example("04_full_vs_reduced", tmp_path)
    rows = [numbers(ln) for ln in out.splitlines() if re.match(r"\s*0\.\d\s+\d", ln)]
    assert [r[0] for r in rows] == [0.0, 0.1, 0.2, 0.3, 0.4]
    for E, full, stored, ratio, plain, plain_ratio in rows:
        # docs/design.md §5.7: with the gap's storage lumped onto the gels the reduced
        # period is within 2 % of the full one (at Da = 1; closer at smaller Da)
        assert abs(stored / full - 1) < 0.02 and abs(ratio - stored / full) < 1e-3
        # without it the reduced model runs two to three times too fast
        assert 0.25 < plain / full < 0.5
    fulls = [r[1] for r in rows]
    assert fulls == sorted(fulls, reverse=True)  # strain shortens the period
    assert "within" in out and "documented: 2 % at Da = 1" in out
    assert_png(tmp_path / "04_full_vs_reduced.png")
    assert_png(tmp_path / "04_full_vs_reduced_traces.png")


def test_05_accuracy_cost(tmp_path):  # 5-13 s measured
    out = run_example("05_accuracy_cost", tmp_path)
    rows = [ln.split() for ln in out.splitlines() if re.match(r"\s+1e-0\d\s", ln)]
    rtol = [float(r[0]) for r in rows]
    error = [float(r[1]) for r in rows]
    time = [float(r[2]) for r in rows]
    steps = [int(r[3]) for r in rows]
    assert rtol == [1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8]
    assert all(r[4] == "PRR" for r in rows)  # every rung decodes
    # a tighter tolerance takes more steps and, from 1e-3 on, moves the periods less;
    # the error stays within a few rtol of the reference at every rung
    assert steps == sorted(steps) and len(set(steps)) == len(steps)
    assert error[1:] == sorted(error[1:], reverse=True)
    assert all(0 < e < 10 * r for e, r in zip(error, rtol))
    assert time[-1] > 5 * time[0]  # 50x the steps
    assert "hgchan's default rtol 1e-5: window periods within" in out
    assert_png(tmp_path / "05_accuracy_cost.png")


@pytest.mark.slow  # 17-60 s measured (paper --quick; 2.5 min after a kernel rebuild)
def test_06_paper(tmp_path):
    import json

    out = run_example("06_paper", tmp_path)
    summary = re.search(r"^(\d+) claims of the paper checked, each once: (\d+) reproduced, "
                        r"(\d+) differ, (\d+) cannot follow from the stated equations, "
                        r"(\d+) not reproduced yet", out, re.M)
    assert summary, out
    total, *counts = (int(x) for x in summary.groups())
    assert total == sum(counts) and counts[0] > total / 2
    report = json.loads((tmp_path / "06_paper" / "report.json").read_text())
    assert report["quick"] is True and report["paper_claims"] == total
    assert list(report["verdicts"].values()) == counts
    verdict_rows = [ln for ln in out.splitlines() if re.match(
        r"\s+(reproduced|differs|cannot follow|not reproduced yet)  ", ln)]
    assert len(verdict_rows) == total
    # the paper's send-signal figure: PRR through the channel and back
    assert any("fig. send_signal: PRR -> PRR, 0/9 symbol errors" in ln for ln in verdict_rows)
    images = [f["image"] for f in report["figures"] if f["image"]]
    assert len(images) >= 8
    for name in images:
        assert_png(tmp_path / "06_paper" / name)
    assert_png(tmp_path / "06_paper.png")


def test_07_own_receiver(tmp_path):  # 5-11 s measured
    out = run_example("07_own_receiver", tmp_path)
    registered = re.search(r"^registered receivers: (.*)$", out, re.M).group(1).split(", ")
    from hgchan.receiver import receiver_names

    assert "mid-level" not in receiver_names()  # defined by the script, in its process only
    assert sorted(registered) == sorted(builtin_receivers() + ["mid-level"])
    assert "mid-level: decoded 'PRR', 0 symbol errors" in out
    gap = float(re.search(r"differ by at most (\S+)$", out, re.M).group(1))
    assert gap < 1e-6  # the same jumps of the noise-free record, found both ways
    rows = [numbers(ln) for ln in out.splitlines() if re.match(r"\s*0\.\d\d\s+\d", ln)]
    assert [r[0] for r in rows] == [0.0, 0.05, 0.1, 0.15, 0.2]
    for noise, ser_mine, ser_builtin, n_mine, n_builtin in rows:
        assert 0.0 <= ser_mine <= 1.0 and 0.0 <= ser_builtin <= 1.0
        if noise == 0.0:
            assert ser_mine == ser_builtin == 0.0 and 3 <= n_mine == n_builtin <= 7
    # at 20 % noise the threshold without hysteresis counts many spurious crossings
    assert rows[-1][3] > 20 and rows[-1][3] > rows[-1][4]
    assert_png(tmp_path / "07_own_receiver.png")


def test_08_network_chain(tmp_path):  # 4-8 s measured
    out = run_example("08_network_chain", tmp_path)
    relay, passive = out.split("passive-row: ")
    assert "rx (receiver, 5 hops from the sender): decoded 'PRR', 0 of 9 symbol errors" in relay
    verdict = re.search(r"rx \(receiver, 5 hops from the sender\): decoded '(.*)', (\d+) of "
                        r"9 symbol errors", passive)
    assert verdict.group(1) != "PRR" and int(verdict.group(2)) > 0

    def span(text: str, gel: str) -> float:
        low, high = re.search(rf"\b{gel} (\d+\.\d)-(\d+\.\d)", text).groups()
        return float(high) - float(low)

    # the sender's pair swings over the three levels' periods (~32..57 tau) in both rows;
    # the receiver's pair follows with relays and stays near one period without them
    for text in (relay, passive):
        assert span(text, "tx") > 20
    assert span(relay, "rx") > 20 and span(passive, "rx") < 5
    assert_png(tmp_path / "08_network_relay-row.png")
    assert_png(tmp_path / "08_network_passive-row.png")
