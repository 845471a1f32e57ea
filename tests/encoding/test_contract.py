"""Contract every base codec and every stack of registered layers meets.

For each base codec, each stack of up to two layers (counted layers with count 3) and
each radix in 2..4 that the stack accepts (a refused radix must be an error on
``radix``):

- encode -> decode is the identity: the whole letters alphabet, and UTF-8 text for bytes;
- a text of ``n`` units gives ``n * digits_per_char`` symbols, all in ``[0, radix)``;
- one erased symbol (``-1``) costs at most its own character, which becomes ``?``; a stack
  with a layer that corrects erasures (repetition, Hamming, BCH, Golay, convolutional)
  recovers it when the erasures reaching that layer are within the run it always fills
  (:meth:`~hgchan.encoding.Layer.erasures_corrected`; a ``differential`` layer outside it
  turns one erased symbol into two erased digits).
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from hgchan.encoding import decode_groups, get_codec, registered_codecs, registered_layers
from hgchan.encoding.layers.binary_code import BinaryCodeLayer
from hgchan.errors import InputError

LETTERS = " ABCDEFGHIJKLMNOPQRSTUVWXYZ"
TEXTS = {"letters": LETTERS, "bytes": "héllo, wörld ∑ 1+1=2"}
BASES = sorted(TEXTS)
LAYERS = sorted(f"{n}3" if cls.counted else n for n, cls in registered_layers().items())
STACKS = [()] + [(a,) for a in LAYERS] + list(itertools.product(LAYERS, repeat=2))
KOMM = {n for n, cls in registered_layers().items() if issubclass(cls, BinaryCodeLayer)}
# two komm codes in a row (a concatenated code) take seconds per case: slow-marked
SPECS = [pytest.param("+".join((base, *stack)),
                      marks=[pytest.mark.slow] if len(KOMM.intersection(stack)) > 1 else [])
         for base in BASES for stack in STACKS]


def build(spec, radix):
    try:
        return get_codec(spec, radix)
    except InputError as err:
        assert err.field == "radix"  # a stack may refuse a radix, nothing else
        pytest.skip(f"{spec} does not work in radix {radix}: {err.message}")


def test_the_builtin_bases_and_layers_are_covered():
    assert set(BASES) <= set(registered_codecs())
    assert {"gray", "differential", "repeat3", "hamming74"} <= set(LAYERS)
    assert {"hamming", "bch", "golay", "conv"} <= set(LAYERS)   # komm codes, default sizes


@pytest.mark.parametrize("radix", [2, 3, 4])
@pytest.mark.parametrize("spec", SPECS)
def test_round_trip_and_symbol_count(spec, radix):
    codec = build(spec, radix)
    text = TEXTS[spec.split("+")[0]]
    units = len(text.encode("utf-8")) if spec.startswith("bytes") else len(text)
    symbols = codec.encode(text)
    assert symbols.size == units * codec.digits_per_char
    assert symbols.min() >= 0 and symbols.max() < radix
    assert codec.decode(symbols) == text


def recovers_one_erasure(layers):
    """Walk the stack from the channel inwards: one erased symbol, multiplied by each
    layer's ``erasure_spread``, up to the first layer that corrects erasures. True: that
    layer always fills a run that long; None: it may not (then the character is either
    recovered or ``?``, never another character); False: no layer corrects erasures."""
    run = 1
    for layer in reversed(layers):
        if layer.corrects_erasures:      # it fills the run, or fails the whole character
            return True if run <= layer.erasures_corrected() else None
        run *= layer.erasure_spread
    return False


@pytest.mark.parametrize("radix", [2, 3, 4])
@pytest.mark.parametrize("spec", SPECS)
def test_one_erased_symbol_costs_at_most_its_character(spec, radix):
    codec = build(spec, radix)
    text = "HELLO WORLD"
    corrects = recovers_one_erasure(getattr(codec, "layers", []))
    n = codec.digits_per_char
    for position in range(n):        # every symbol of the second character in turn
        symbols = codec.encode(text)
        symbols[n + position] = -1
        decoded = "".join(decode_groups(codec, symbols))
        lost = text[0] + "?" + text[2:]
        if corrects is None:
            assert decoded in (text, lost), position
        else:
            assert decoded == (text if corrects else lost), position


def test_layer_order_matters_and_is_kept_in_the_name():
    a, b = get_codec("letters+gray+differential", 4), get_codec("letters+differential+gray", 4)
    assert a.name == "letters+gray+differential" and a != b
    assert not np.array_equal(a.encode("QUIZ"), b.encode("QUIZ"))
