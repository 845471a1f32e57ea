"""Re-record the channel traces of ``tests/decoder/test_recorded.py`` (run by hand).

    python tests/decoder/data/record.py

Each trace is a real transmission through the reduced channel (scene ``paper-send-signal``,
protocol ``paper-ternary``, dtau = 250): a known preamble and 30 known symbols, of which
the first 9 spell "PRR". Stored: the observed width of gel 1 (t, w), the symbol windows,
the preamble length and the symbols sent. The decoders are tested on these stored traces,
so a change of the channel does not move their expected answers.

``noisy_crossings.npz`` (``record_crossings``) holds the crossing-times receiver's upward
crossings of a noisy transmission instead (10 % camera noise, dtau = 250, the template
preamble and 2000 random symbols of seed 10, scene seed 0), in integer steps of 1e-3 tau:
``tests/decoder/test_confidence.py`` tests the flags of template and viterbi on them.
"""

from pathlib import Path

import numpy as np

from hgchan.link import send_symbols
from hgchan.protocols import load_protocol
from hgchan.scenes import load_scene

HERE = Path(__file__).resolve().parent
MESSAGE = [1, 2, 1, 2, 0, 0, 2, 0, 0]  # "PRR" in the letters codec of paper-ternary


def record(name: str, decoder: str, receiver: str) -> None:
    scene = load_scene("paper-send-signal")
    protocol = load_protocol("paper-ternary")
    rest = np.random.default_rng(2026).integers(0, 3, 21)
    symbols = np.array(MESSAGE + rest.tolist())
    tx = send_symbols(symbols, scene, protocol, decoder=decoder, receiver=receiver)
    t, w = tx.observed
    # the width is piecewise constant (instant swelling) with a pair of samples at each
    # jump: keeping the samples next to a change loses nothing under linear interpolation
    change = np.flatnonzero(np.diff(w) != 0.0)
    keep = np.unique(np.concatenate([[0, w.size - 1], change, change + 1]))
    t, w = t[keep], w[keep]
    np.savez_compressed(HERE / f"{name}.npz", t=t, w=w, windows=tx.schedule.windows(),
                        preamble=tx.schedule.preamble, symbols=symbols)


def record_crossings(name: str = "noisy_crossings") -> None:
    """The crossings of 2000 random symbols (seed 10) at 10 % camera noise, dtau 250."""
    scene = load_scene("paper-send-signal", {"measurement_noise": 0.1, "seed": 0})
    protocol = load_protocol("paper-ternary", {"dtau": 250})
    symbols = np.random.default_rng(10).integers(0, 3, 2000)
    tx = send_symbols(symbols, scene, protocol, decoder="template", receiver="crossing-times")
    steps = np.round(np.asarray(tx.window_periods.crossings) * 1000).astype(np.int64)
    np.savez_compressed(HERE / f"{name}.npz", first=steps[0],
                        steps=np.diff(steps).astype(np.int32),
                        mean_window=tx.window_periods.mean_window,
                        symbols=symbols.astype(np.int8))


if __name__ == "__main__":
    record("short_preamble", "calibrated", "zero-crossing")
    record("de_bruijn_preamble", "template", "crossing-times")
    record_crossings()

