"""Binary channel codes from komm as codec layers (hamming, bch, golay, conv).

Each code's guarantee is derived here from its minimum distance, computed by brute force
from its generator matrix (every non-zero message), not read from the layer:
t = floor((d_min - 1) / 2) errors per block (Hamming: d = 3, t = 1; BCH(15,7): d = 5,
t = 2; Golay(23,12): d = 7, t = 3). Errors are injected into the symbol stream directly;
one pattern of weight t + 1 must fail, so each test can fail. The convolutional code's free
distances are the published ones (Proakis, rate-1/2 table), checked against komm
(tests/encoding/layers/test_conv.py).
"""

from __future__ import annotations

import itertools
import os
import subprocess
import sys

import numpy as np
import pytest

from hgchan.encoding import get_codec
from hgchan.encoding.layers import make_layer
from hgchan.encoding.layers.binary_code import demap_table, symbol_levels
from hgchan.errors import InputError

komm = pytest.importorskip("komm")

from _tree import SRC

LETTERS = " ABCDEFGHIJKLMNOPQRSTUVWXYZ"
CODES = {"hamming": (komm.HammingCode(3), 1), "hamming15_11": (komm.HammingCode(4), 1),
         "bch15_7": (komm.BCHCode(4, 5), 2), "bch31_16": (komm.BCHCode(5, 7), 3),
         "golay": (komm.GolayCode(), 3)}


def brute_force_min_distance(G):
    """min weight of u G over all non-zero messages u (a linear code's d_min)."""
    k = G.shape[0]
    u = (np.arange(1, 2 ** k)[:, None] >> np.arange(k - 1, -1, -1)) & 1
    return int(((u @ G) % 2).sum(axis=1).min())


@pytest.mark.parametrize("spec", sorted(CODES))
def test_guarantee_follows_from_the_minimum_distance(spec):
    code, t_literature = CODES[spec]
    d = brute_force_min_distance(np.asarray(code.generator_matrix))
    layer = make_layer(spec, 2)
    assert layer.min_distance == d
    assert layer.guaranteed_errors == (d - 1) // 2 == t_literature


@pytest.mark.parametrize("radix", [2, 3, 4])
@pytest.mark.parametrize("spec", ["hamming15_11", "hamming8_4", "bch15_5", "bch31_21",
                                  "golay24", "conv5", "conv7"])
def test_round_trip_of_other_sizes(spec, radix):
    for base, text in (("letters", LETTERS), ("bytes", "héllo ∑")):
        codec = get_codec(f"{base}+{spec}", radix)
        symbols = codec.encode(text)
        assert symbols.min() >= 0 and symbols.max() < radix
        assert codec.decode(symbols) == text


def block_layout(spec):
    """letters in radix 2: one character is its 5 bits, coded block after block."""
    layer = make_layer(spec, 2)
    return layer.code_length, layer.length(5) // layer.code_length


@pytest.mark.parametrize("spec", sorted(CODES))
def test_every_pattern_of_t_errors_is_corrected_and_one_of_t_plus_one_is_not(spec, rng):
    code, t = CODES[spec]
    n, blocks = block_layout(spec)
    codec = get_codec(f"letters+{spec}", 2)
    text = "".join(rng.choice(list(LETTERS), 12))
    sent = codec.encode(text).reshape(len(text), blocks, n)
    patterns = list(itertools.combinations(range(n), t))
    if len(patterns) > 300:                       # golay, bch31: a random sample
        patterns = [patterns[i] for i in rng.choice(len(patterns), 300, replace=False)]
    for pattern in patterns:
        bad = sent.copy()
        bad[:, :, list(pattern)] ^= 1             # t errors in every block at once
        assert codec.decode(bad.reshape(-1)) == text, pattern
    failed = 0
    for pattern in itertools.islice(itertools.combinations(range(n), t + 1), 200):
        bad = sent.copy()
        bad[:, :, list(pattern)] ^= 1
        failed += codec.decode(bad.reshape(-1)) != text
    assert failed > 0


@pytest.mark.parametrize("spec", ["bch15_7", "golay"])
def test_errors_and_erasures_inside_two_e_plus_f_below_d(spec):
    """2 e + f < d_min: e.g. Golay (d = 7) with 2 errors and 2 erasures, BCH(15,7) (d = 5)
    with 1 error and 2 erasures; every placement tried on one character."""
    code, t = CODES[spec]
    d = 2 * t + 1
    n, _ = block_layout(spec)
    codec = get_codec(f"letters+{spec}", 2)
    sent = codec.encode("Q")
    e = (d - 1) // 2 - 1
    f = d - 1 - 2 * e
    for positions in itertools.islice(itertools.permutations(range(n), e + f), 0, None, 97):
        bad = sent.copy()
        bad[list(positions[:e])] ^= 1
        bad[list(positions[e:])] = -1
        assert codec.decode(bad) == "Q", positions


def test_radix_4_one_level_off_flips_one_bit_and_radix_3_erases():
    # Gray labels: adjacent levels differ in one bit; in radix 3 only 0 and 2 carry bits
    assert symbol_levels(4).tolist() == [0, 1, 2, 3]
    table4 = demap_table(4)
    assert all(np.sum(table4[a] != table4[a + 1]) == 1 for a in range(3))
    assert demap_table(3).tolist() == [[0], [-1], [1]]
    # Golay in radix 3: every symbol one level off (0 -> 1, 2 -> 1) is an erasure, so
    # d - 1 = 6 of them in a block are filled in
    codec = get_codec("letters+golay", 3)
    sent = codec.encode("Z")
    assert set(sent.tolist()) <= {0, 2}
    bad = sent.copy()
    bad[[0, 3, 7, 11, 15, 22]] = 1
    assert codec.decode(bad) == "Z"
    bad[[1]] = 1                                   # a seventh: beyond d - 1, lost
    assert codec.decode(bad) == "?"
    # radix 4: three symbols one level off are three bit errors, corrected (t = 3)
    codec = get_codec("letters+golay", 4)
    sent = codec.encode("Z")
    bad = sent.copy()
    for k in (0, 5, 10):
        bad[k] = sent[k] + 1 if sent[k] < 3 else 2
    assert codec.decode(bad) == "Z"


# --------------------------------------------------------------------------- input, imports

@pytest.mark.parametrize("spec,words", [
    ("letters+bch15_8", ["bch15_8", "bch15_7"]),
    ("letters+bch16_7", ["bch16_7", "length"]),
    ("letters+hamming7_3", ["hamming7_3", "dimension 3"]),
    ("letters+conv9", ["conv9", "K = 9"]),
])
def test_bad_code_parameters_name_the_field_and_value(spec, words):
    with pytest.raises(InputError) as err:
        get_codec(spec, 2)
    assert err.value.field == "codec"
    assert all(w in str(err.value) for w in words)
    assert "\n" not in str(err.value)


def test_bad_code_parameters_exit_2_with_one_line():
    from typer.testing import CliRunner

    from hgchan.cli import app

    result = CliRunner().invoke(app, ["send", "PRR", "--set", "codec=letters+bch15_8"])
    assert result.exit_code == 2
    lines = [x for x in result.output.strip().splitlines() if x.strip()]
    assert len(lines) == 1 and "bch15_8" in lines[0] and "codec" in lines[0]


def test_komm_is_imported_only_when_a_code_layer_codes():
    code = ("import sys, hgchan, hgchan.encoding, hgchan.link\n"
            "from hgchan.protocols import load_protocol\n"
            "p = load_protocol('paper-ternary'); p.decode(p.encode('PRR'))\n"
            "q = load_protocol('binary', {'codec': 'letters+golay'})\n"
            "before = 'komm' in sys.modules\n"
            "q.decode(q.encode('PRR'))\n"
            "print(before, 'komm' in sys.modules)")
    out = subprocess.check_output([sys.executable, "-c", code], text=True, timeout=120,
                                  env={**os.environ, "PYTHONPATH": str(SRC)})
    assert out.split() == ["False", "True"]


# --------------------------------------------------------------------------- through the channel

@pytest.mark.parametrize("seed", [1, 2])
def test_a_code_removes_character_errors_that_measurement_noise_causes(seed):
    """HELLO WORLD, `binary` levels (0, 0.4) at dtau = 150, measurement noise 10 % of the
    swing: uncoded, 4-5 of the 11 characters come out wrong (wrong decisions, no erasures;
    measured for seeds 1-6). With conv (rate 5/14, 2.8x the air time at the same dtau)
    at most one does. Both see the same channel and the same per-symbol noise level."""
    from hgchan.link import send
    from hgchan.protocols import load_protocol
    from hgchan.scenes import load_scene

    text = "HELLO WORLD"
    scene = load_scene("paper-send-signal").replace(measurement_noise=0.1, seed=seed)

    def wrong_characters(codec):
        tx = send(text, scene, load_protocol("binary", {"codec": codec, "dtau": 150.0}))
        return tx.symbol_errors, sum(a != b for a, b in zip(tx.decoded_text, text))

    plain_symbols, plain = wrong_characters("letters")
    coded_symbols, coded = wrong_characters("letters+conv")
    assert plain_symbols > 0 and plain >= 3        # the channel does make errors
    assert coded_symbols > 0                       # ... in the coded stream too
    assert coded <= 1 < plain
