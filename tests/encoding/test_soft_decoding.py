"""Soft-decision decoding of the binary-code layers (spec suffix ``:soft``).

Expected outcomes are derived here by brute force, not read from the layer: the
maximum-likelihood codeword of a short code under the layer's stated L-values is the one of
all :math:`2^b` messages (b = 5 bits for a letter) whose codeword ``c`` maximises
:math:`\\sum_i L_i (-1)^{c_i}`; the hard decision is the codeword nearest in Hamming
distance to the signs. Codewords come from a shift-register encoder written here
(conv, generators 7 and 5 octal) or from komm's generator matrix (Hamming(7,4)).
Radix 2, so one bit per symbol and the L-value of a window at fractional level x is
1 - 2x (module docstring of :mod:`hgchan.encoding.layers.binary_code`).

Through the channel (HELLO WORLD, `binary` levels, formula decoder, measurement noise
5-10 % of the swing, dtau 100-150, seeds 1-8) soft decoding gave the same character errors
as hard, once one more: the wrong decisions there come from false crossings whose strain
estimate sits confidently on the wrong level (clamped at |L| = 1), so the estimates carry
no extra reliability. No end-to-end test claims a gain.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from hgchan.encoding import get_codec
from hgchan.encoding.layers import make_layer
from hgchan.encoding.layers.binary_code import bit_llrs
from hgchan.errors import InputError

komm = pytest.importorskip("komm")

B = 5                                      # bits of a letter in radix 2 (27 values < 32)
MESSAGES = (np.arange(2 ** B)[:, None] >> np.arange(B - 1, -1, -1)) & 1


def conv_encode(u: np.ndarray) -> np.ndarray:
    """Rate-1/2 feed-forward (7, 5) encoder, zero-terminated with two tail bits."""
    state = [0, 0]
    out = []
    for bit in list(u) + [0, 0]:
        out += [bit ^ state[0] ^ state[1], bit ^ state[1]]    # 111 and 101
        state = [bit, state[0]]
    return np.array(out)


def hamming_encode(u: np.ndarray) -> np.ndarray:
    """Two Hamming(7,4) blocks of komm's generator matrix, the 5 bits zero-padded to 8."""
    G = np.asarray(komm.HammingCode(3).generator_matrix)
    padded = np.r_[u, np.zeros(3, dtype=int)]
    return np.concatenate([padded[:4] @ G % 2, padded[4:] @ G % 2])


def one_unreliable_pattern(codewords, sent, flips):
    """Received fractional levels: the sent bits on their levels, except ``flips`` bits
    moved just past the threshold (x = 0.4 or 0.6); the first such pattern for which the
    hard decision picks another codeword uniquely. Returns (levels, hard codeword index)."""
    c = codewords[sent]
    for pos in itertools.combinations(range(c.size), flips):
        hard = c.copy()
        hard[list(pos)] ^= 1
        dist = np.sum(codewords != hard, axis=1)
        nearest = np.flatnonzero(dist == dist.min())
        if nearest.size == 1 and nearest[0] != sent:
            x = c.astype(float)
            x[list(pos)] = np.where(c[list(pos)] == 0, 0.6, 0.4)
            return x, int(nearest[0])
    raise AssertionError("no pattern defeats the hard decision")


def value_of(bits: np.ndarray) -> int:
    return int(bits @ (1 << np.arange(B - 1, -1, -1)))


@pytest.mark.parametrize("spec, encoder, flips", [
    ("conv", conv_encode, 3),          # d_free = 5: hard decoding guarantees 2 errors
    ("hamming", hamming_encode, 2),    # d = 3: hard decoding guarantees 1 per block
])
def test_soft_decoding_corrects_unreliable_errors_hard_decoding_cannot(spec, encoder, flips):
    codewords = np.array([encoder(u) for u in MESSAGES])
    codec = get_codec(f"letters+{spec}", 2)
    sent_text = "H"
    sent = int(codec.text_to_values(sent_text)[0])
    assert np.array_equal(codec.encode(sent_text), codewords[sent])  # the encoders agree
    x, hard_index = one_unreliable_pattern(codewords, sent, flips)
    # maximum likelihood under L = 1 - 2x, over all 32 messages
    L = 1.0 - 2.0 * x
    ml = int(np.argmax(((-1.0) ** codewords) @ L))
    assert ml == sent
    n = codec.inner_digits                 # 5 binary digits of the letter's value
    soft = make_layer(f"{spec}:soft", 2).decode_soft(x[None, :], n)[0]
    hard = make_layer(spec, 2).decode((x[None, :] > 0.5).astype(int), n)[0]
    assert value_of(soft) == sent
    assert codec.decode(codec.encode(sent_text), x) == sent_text
    if spec == "conv":   # Viterbi: the nearest codeword in Hamming distance
        assert np.all(hard >= 0) and value_of(hard) == hard_index != sent
    else:   # bounded-distance hard decoding: wrong or a detected failure, never right
        assert np.any(hard < 0) or value_of(hard) != sent


def test_soft_codec_decodes_through_the_codec_and_ignores_missing_levels():
    codec = get_codec("letters+conv:soft", 2)
    symbols = codec.encode("HI")
    levels = symbols.astype(float)
    levels[[1, 4, 9]] = 0.5 + 0.1 * (1 - 2 * symbols[[1, 4, 9]])  # three weak, right side
    levels[[2, 3]] = np.nan                                       # two erased windows
    assert codec.decode(symbols, levels) == "HI"
    assert codec.decode(symbols) == "HI"           # without levels: the hard decoder
    assert codec.name == "letters+conv:soft"


@pytest.mark.parametrize("radix", [2, 3, 4])
def test_l_values_are_the_max_log_ratio_of_gaussians(radix):
    """L = (d1^2 - d0^2) / (2 sigma^2), sigma^2 = spacing^2 / 2, written out per radix."""
    x = np.linspace(-0.2, radix - 1 + 0.2, 23)
    got = bit_llrs(np.clip(x, 0, radix - 1), radix)
    xc = np.clip(x, 0, radix - 1)
    if radix == 2:        # levels 0 (bit 0), 1 (bit 1)
        expected = [(xc - 1) ** 2 - xc ** 2]
    elif radix == 3:      # levels 0 (bit 0), 2 (bit 1), spacing 2
        expected = [((xc - 2) ** 2 - xc ** 2) / 4]
    else:                 # Gray 00, 01, 11, 10 on levels 0..3
        d = lambda *ls: np.min([(xc - v) ** 2 for v in ls], axis=0)  # noqa: E731
        expected = [d(2, 3) - d(0, 1), d(1, 2) - d(0, 3)]
    np.testing.assert_allclose(got, np.column_stack(expected), atol=1e-12)
    assert np.all(bit_llrs(np.array([np.nan]), radix) == 0)


@pytest.mark.parametrize("spec, words", [
    ("letters+gray:soft", ["gray", "no soft-decision decoder"]),
    ("letters+conv:soft+repeat3", ["conv:soft", "last layer"]),
    ("letters+bch31_21:soft", ["bch31_21:soft", "k = 21"]),
])
def test_bad_soft_specs_name_the_field_and_value(spec, words):
    with pytest.raises(InputError) as err:
        get_codec(spec, 2)
    assert err.value.field == "codec"
    assert all(w in str(err.value) for w in words)
