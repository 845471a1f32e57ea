"""Re-record the channel traces of ``tests/decoder/test_recorded.py`` (run by hand).

    python tests/decoder/data/record.py

Each trace is a real transmission through the reduced channel (scene ``paper-send-signal``,
protocol ``paper-ternary``, dtau = 250): a known preamble and 30 known symbols, of which
the first 9 spell "PRR". Stored: the observed width of gel 1 (t, w), the symbol windows,
the preamble length and the symbols sent. The decoders are tested on these stored traces,
so a change of the channel does not move their expected answers.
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


if __name__ == "__main__":
    record("short_preamble", "calibrated", "zero-crossing")
    record("de_bruijn_preamble", "template", "crossing-times")

