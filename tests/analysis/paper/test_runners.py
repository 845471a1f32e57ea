"""The rows of ``hgchan paper`` (hgchan.analysis.paper.runners) follow the run: verdicts
and details that change when the measurement they rest on changes (monkeypatched), and
the helpers the rows measure with, against signals whose answer is known by construction.
The tally and summary of the report are in test_claims.py."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from hgchan.analysis.paper import Settings
from hgchan.analysis.paper import runners


def _fake_steady(single_mean, send_mean):
    def steady_state(scene, strain, duration):
        mean = single_mean if scene.name == "uncoupled" else send_mean
        return SimpleNamespace(gel1=SimpleNamespace(mean=mean))
    return steady_state


@pytest.mark.parametrize("factor, at_a2, verdict", [(1.05, "printed", "reproduced"),
                                                     (1.05, "derived", "differs"),
                                                     (1.5, "printed", "differs"),
                                                     (0.5, "printed", "differs")])
def test_period_verdict_follows_the_measured_period(monkeypatch, factor, at_a2, verdict):
    # eq. (period) at the "uncoupled" scene (A = 1, B = 15): T0 = 16^2/4 = 64 by hand; the
    # tolerance is the dropped terms 2 sqrt(15) + ln(63/(sqrt(15) - 1)) = 10.834 over 64
    # = 17 %. At A = 2, B = 30 the printed (1+B)^2/4rA is 31^2/8 = 120.125 and the
    # supplement's (1+B)^2/(4rA^2) 60.0625; tolerance (sqrt 30 + ln(118.125/(sqrt 30 - 2)))
    # /60.0625 = 15 %. Each simulated period must show in the row and decide it: the
    # printed formula must hold at both A
    monkeypatch.setattr("hgchan.analysis.steady.steady_state",
                        _fake_steady(64.0 * factor, 60.0))
    at2 = {"printed": 120.125, "derived": 60.0625}[at_a2] * 1.05
    monkeypatch.setattr(runners, "brusselator_period", lambda A, B, duration: at2)
    row = runners.equations(Settings(quick=True)).claims[0]
    assert row.label == "eq. (period)" and row.verdict == verdict
    assert f"simulated single gel {64 * factor:.4g}" in row.measured
    assert f"simulated single gel {at2:.4g}" in row.measured
    assert "(1+B)^2/4rA = 120.1" in row.measured
    assert row.value == pytest.approx(factor)
    assert row.tolerance.startswith("17 % at A = 1, 15 % at A = 2")
    if at_a2 == "derived":  # the printed formula off by 60.0625 x 1.05/120.125 - 1
        assert "-47.5 %" in row.detail and "holds at every A" in row.detail
    elif verdict == "reproduced":
        assert f"{100 * (factor - 1):+.1f} %" in row.detail


@pytest.mark.parametrize("simulated, verdict", [(56.0, "reproduced"), (70.0, "differs")])
def test_coupled_period_verdict_follows_the_measured_period(monkeypatch, simulated, verdict):
    # eq. (coupled_period), paper-send-signal at E = 0 (A = 1, B = 15, Y* = 5,
    # Phi_inf = 1.5, stiff): 16^2/(2 x 2.5) + (2 x 5)(0.5)/(2 x 2.5) = 51.2 + 1 = 52.2 by
    # hand; tolerance (2 sqrt 15/1.25 + ln(63/(sqrt 15 - 1)))/52.2 = 17.8 %
    monkeypatch.setattr("hgchan.analysis.steady.steady_state", _fake_steady(64.0, simulated))
    monkeypatch.setattr(runners, "brusselator_period", lambda A, B, duration: 63.0)
    row = next(c for c in runners.equations(Settings(quick=True)).claims
               if c.label == "eq. (coupled_period)")
    assert f"formula 52.2, simulated {simulated:.4g}" in row.measured
    assert row.verdict == verdict and row.value == pytest.approx(52.2 / simulated)
    assert f"{100 * (52.2 / simulated - 1):+.1f} %" in row.detail
    assert row.tolerance.startswith("18 %")


def _fake_locking(qs, **kwargs):
    pred = SimpleNamespace(T2=10.0, n=1, warnings=[])
    pts = [SimpleNamespace(Q=q, T1=10.0, T2=10.0, ratio=1.0, oscillating=q < 0.1,
                           prediction=pred) for q in qs]
    return SimpleNamespace(points=pts, plateaus=[SimpleNamespace(n=1, Q_lo=qs[0],
                                                                 Q_hi=0.05)],
                           plateau_tol=0.01)


def test_section_iii_verdict_follows_the_symmetric_eigenvalues(monkeypatch):
    # the §III row rests on the eigenvalues of (A, B/A) and on the state the run rests in:
    # with the true Jacobian (trace 528 - 4Q > 0: unstable) it "differs" and names the
    # asymmetric point it was handed; with a Jacobian made stable (-1 on the diagonal) the
    # same row must say "reproduced"
    rest = np.array([10.77, 4.739, 0.0232, 96.9])  # near the stable asymmetric point
    monkeypatch.setattr(runners, "death_bracket", lambda *a, **k: (0.11, 0.115, rest))
    monkeypatch.setattr("hgchan.analysis.oscillators.locking_analysis", _fake_locking)
    row = next(c for c in runners.t1_t2_plot(Settings(quick=True)).claims
               if c.label == "supp. §III")
    assert row.verdict == "differs"
    assert "asymmetric" in row.detail and "10.77" in row.detail and "0.1125" in row.detail
    assert min(row.values["symmetric_max_re"]) > 0
    monkeypatch.setattr("hgchan.analysis.oscillators.coupled_jacobian",
                        lambda y, A, B, k, Q: -np.eye(4))
    row = next(c for c in runners.t1_t2_plot(Settings(quick=True)).claims
               if c.label == "supp. §III")
    assert row.verdict == "reproduced" and row.value == pytest.approx(-1.0)
    caption = next(c for c in runners.t1_t2_plot(Settings(quick=True)).claims
                   if c.label == "supp. fig. t1_t2_plot caption")
    # the death sqrt(0.11 x 0.115) = 0.11247 against the caption's 0.12: -6.3 %
    assert caption.value == pytest.approx(math.sqrt(0.11 * 0.115))
    assert "-6.3 %" in caption.detail and "0.11, resting from Q = 0.115" in caption.measured


def test_locking_row_lists_predicted_against_simulated(monkeypatch):
    # T1 = n T2: the row compares the prediction's n with the simulated ratio, point by
    # point; one disagreement makes it "differs" and is named
    def fake(qs, **kwargs):
        la = _fake_locking(qs)
        la.points[0].prediction = SimpleNamespace(T2=10.0, n=7, warnings=[])
        la.points[0].T1, la.points[0].ratio = 80.0, 8.0
        return la
    monkeypatch.setattr(runners, "death_bracket", lambda *a, **k: (0.11, 0.115,
                                                                   np.array([10.77, 4.739,
                                                                             0.0232, 96.9])))
    monkeypatch.setattr("hgchan.analysis.oscillators.locking_analysis", fake)
    row = next(c for c in runners.t1_t2_plot(Settings(quick=True)).claims
               if c.label.startswith("supp. eq. (inequality)"))
    assert row.verdict == "differs" and "7/8 at Q = 0.002" in row.measured
    assert "predicted n 7 where the simulation locks at 8" in row.detail
    assert row.values["n_predicted"][0] == 7 and row.values["n_simulated"][0] == 8


def test_peak_and_phase_helpers_on_known_signals():
    # Y peaks at 1.0 + 4j (a cosine of period 4 shifted by 1); a width that falls through
    # its middle at 1.6 + 4j lags the peaks by 0.6/4 = 0.15 periods
    t = np.linspace(0.0, 40.0, 40001)
    y = np.cos(2 * np.pi * (t - 1.0) / 4.0)
    peaks = runners.peak_times(t, y, 0.0)
    assert np.allclose(peaks, 1.0 + 4.0 * np.round((peaks - 1.0) / 4.0), atol=1e-6)
    w = 0.75 + 0.25 * np.cos(2 * np.pi * (t - 1.6 + 1.0) / 4.0)  # falls through 0.75 at 1.6+4j
    down = runners.downward_crossings(t, w, 0.75)
    assert np.allclose((down - 1.6) / 4.0, np.round((down - 1.6) / 4.0), atol=1e-6)
    assert runners.phase_of(down, peaks, 4.0) == pytest.approx(0.15, abs=1e-6)
    assert runners.phase_of(peaks, down, 4.0) == pytest.approx(-0.15, abs=1e-6)


def test_line_spectrum_tells_a_cycle_from_a_torus():
    # a periodic signal (period 10: fundamental and harmonics) has harmonic lines only; a
    # second incommensurate frequency (period 10/sqrt 2) shows as a line off the harmonics
    t = np.linspace(0.0, 2000.0, 2 ** 15)
    cycle = np.sin(2 * np.pi * t / 10) + 0.3 * np.sin(4 * np.pi * t / 10) ** 3
    got = runners.line_spectrum(t, cycle, 10.0)
    assert got["harmonic"] and not got["other"]
    torus = cycle + 0.5 * np.sin(2 * np.pi * math.sqrt(2) * t / 10)
    got = runners.line_spectrum(t, torus, 10.0)
    assert any(p == pytest.approx(10 / math.sqrt(2), rel=0.01) for p, _ in got["other"])


def test_dropped_terms_by_hand():
    # B = 15, A = 1: 2 sqrt(15) = 7.746 and ln((64 - 1)/(sqrt(15) - 1)) = 3.088
    assert runners.dropped_terms(1.0, 15.0) == pytest.approx(7.746 + 3.088, abs=2e-3)
    # the slow branch at rate 1.25, the fast at 1: 7.746/1.25 + 3.088
    assert runners.dropped_terms(1.0, 15.0, 1.25, 1.0) == pytest.approx(6.197 + 3.088,
                                                                        abs=2e-3)


def _lines(harmonic, other, resolution, conclusive=True):
    return {"harmonic": harmonic, "other": other, "resolution": resolution,
            "conclusive": conclusive}


def test_periodicity_verdict_follows_the_spectrum_and_the_spread():
    # full_plot's "quasiperiodicity in all cases": a line off the harmonics is
    # quasi-periodicity; only harmonics and periods repeating to 1e-3 is a limit cycle; a
    # spectrum too coarse to tell decides nothing unless the periods repeat
    harm = [(74.0, 1.0), (37.0, 0.1)]
    v, d = runners.periodicity_verdict(3e-5, _lines(harm, [], 1e-3), 74.0)
    assert v == "differs" and "limit cycle" in d and "3e-05" in d and "1/74" in d
    v, d = runners.periodicity_verdict(3e-5, _lines(harm, [(52.3, 0.02)], 1e-3), 74.0)
    assert v == "reproduced" and "52.3" in d
    v, d = runners.periodicity_verdict(0.02, _lines(harm, [], 1e-3), 74.0)
    assert v == "differs" and "0.02" in d and "limit cycle" not in d.split(":")[0]
    v, d = runners.periodicity_verdict(0.02, _lines(harm, [], 5e-3, False), 74.0)
    assert v == "not reproduced yet" and "too short" in d


def _tx(text, decoded, errors, symbols, periods, strain, dtau):
    t = np.linspace(0.0, dtau * len(symbols), 50)
    return SimpleNamespace(
        text=text, decoded_text=decoded, symbol_errors=errors,
        sent_symbols=np.asarray(symbols),
        decoded=SimpleNamespace(strain=np.asarray(strain, dtype=float),
                                periods=np.asarray(periods, dtype=float)),
        trace=SimpleNamespace(t=t, receiver_width=np.ones_like(t)),
        schedule=SimpleNamespace(switch_times=np.arange(len(symbols) + 1) * dtau,
                                 levels=np.zeros(len(symbols))),
        protocol=SimpleNamespace(dtau=dtau))


@pytest.mark.parametrize("full_period, verdict", [(900.0, "cannot follow"),
                                                   (200.0, "differs")])
def test_send_signal_full_detail_is_the_measured_period(monkeypatch, full_period, verdict):
    # the full-model row at dtau = 250 rests on the full model's period measured in the
    # E = 0 windows of the long run (once typed in as "~830 measured"): 900 tau cannot fit
    # in a 250-tau symbol; 200 tau would, so lost symbols then only "differ"
    symbols = [1, 2, 1, 2, 0, 0, 2, 0, 0]  # PRR; levels 0, 0.2, 0.4 (paper-ternary)
    levels = [0.0, 0.2, 0.4]
    strain = [levels[k] for k in symbols]
    calls = []

    def send(text, scene, protocol, model="reduced", **kwargs):
        calls.append(model)
        if model == "reduced":
            return _tx(text, text, 0, symbols, [50.0] * 9, strain, protocol.dtau)
        if protocol.dtau == 250:
            return _tx(text, "???", 9, symbols, [np.nan] * 9, [np.nan] * 9, 250)
        periods = [full_period if e == 0.0 else 700.0 for e in strain]
        return _tx(text, text, 0, symbols, periods, strain, protocol.dtau)

    monkeypatch.setattr("hgchan.link.send", send)
    rows = runners.send_signal(Settings(quick=True)).claims
    assert calls == ["reduced", "full", "full"]
    row = rows[1]
    assert row.verdict == verdict
    assert row.values["full_period_measured"] == pytest.approx(full_period)
    assert f"{full_period:.4g} tau" in row.detail
    assert "9/9 symbol errors" in row.measured


@pytest.mark.parametrize("gaps, verdict", [((0.4, 0.04), "reproduced"),
                                           ((0.4, 0.39), "differs")])
def test_single_oscillator_row_needs_the_gels_to_converge(gaps, verdict):
    # "at large Q ... X1 = X2 and Y1 = Y2": one shared period is not enough; the gap
    # between the gels must fall toward zero as Q grows. A gap 0.4 -> 0.04 from Q = 10 to
    # 100 falls as Q^-1 (the O(1/Q) of the synchronised manifold); 0.4 -> 0.39 does not
    rows = [(0.0, 5.0, 1.0, 0.0, 0.0), (10.0, 2.3, 2.3, 0.0, 0.0),
            (100.0, 2.35, 2.35, 0.0, 0.0)]
    row = runners.single_oscillator_row(rows, {10.0: gaps[0], 100.0: gaps[1]})
    assert row.verdict == verdict
    expected = -math.log10(gaps[1] / gaps[0])  # over one decade of Q
    assert row.values["exponent"] == pytest.approx(expected)
    assert f"{100 * gaps[1]:.2g} % at Q = 100" in row.measured
