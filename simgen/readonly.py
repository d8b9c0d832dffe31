"""Marking values read-only that a cache hands out to every caller."""

from __future__ import annotations

from typing import TypeVar

import numpy as np

T = TypeVar("T")


def read_only(value: T) -> T:
    """Mark every numpy array in ``value`` (an array, or a dict, list or tuple of them, nested) read-only and return
    ``value``: a cached result is shared, so a caller that changes it in place would change it for every later
    caller; with this it gets a ValueError instead."""
    if isinstance(value, np.ndarray):
        value.setflags(write=False)
    elif isinstance(value, dict):
        for v in value.values():
            read_only(v)
    elif isinstance(value, list | tuple):
        for v in value:
            read_only(v)
    return value
