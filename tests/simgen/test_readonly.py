"""Cached values are shared by every caller: they come back read-only, so changing one in place fails loudly."""

import numpy as np
import pytest

from simgen.humanoid.looks.fabric import noise_bank, pattern_tile, print_art
from simgen.readonly import read_only, read_only_cache


def test_read_only_marks_nested_arrays_and_returns_the_value():
    a, b, c = np.zeros(3), np.ones(2), np.arange(4)
    value = {"a": a, "rest": [b, (c, "not an array")]}
    assert read_only(value) is value
    for x in (a, b, c):
        assert not x.flags.writeable
        with pytest.raises(ValueError, match="read-only"):
            x[0] = 5


def test_read_only_cache_computes_once_and_hands_out_the_same_read_only_value():
    calls = []

    @read_only_cache(maxsize=2)
    def make(n: int) -> dict[str, np.ndarray]:
        """Doc."""
        calls.append(n)
        return {"x": np.zeros(n)}

    first = make(3)
    assert make(3) is first and calls == [3]
    assert not first["x"].flags.writeable
    assert make.__doc__ == "Doc." and make.cache_info().currsize == 1


@pytest.mark.parametrize("make", [lambda: pattern_tile("floral", 3), lambda: print_art("logo", 3),
                                  lambda: noise_bank(32)["fine"]])
def test_cached_fabric_arrays_cannot_be_changed_in_place(make):
    first = make()
    before = first.copy()
    with pytest.raises(ValueError, match="read-only"):
        first *= 2.0
    again = make()
    assert again is first
    np.testing.assert_array_equal(again, before)
