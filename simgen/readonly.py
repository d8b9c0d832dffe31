"""Caches whose values come back read-only: a cached value is shared by every caller."""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import TypeVar

import numpy as np

T = TypeVar("T")


def read_only(value: T) -> T:
    """Mark every numpy array in ``value`` (an array, or a dict, list or tuple of them, nested) read-only and return
    ``value``."""
    if isinstance(value, np.ndarray):
        value.setflags(write=False)
    elif isinstance(value, dict):
        for v in value.values():
            read_only(v)
    elif isinstance(value, list | tuple):
        for v in value:
            read_only(v)
    return value


def read_only_cache(maxsize: int) -> Callable[[Callable[..., T]], Callable[..., T]]:
    """``functools.lru_cache(maxsize)`` whose results pass through ``read_only``: a caller that changes a cached
    array in place gets a ValueError instead of changing it for every later caller."""

    def decorate(fn: Callable[..., T]) -> Callable[..., T]:
        @functools.lru_cache(maxsize=maxsize)
        @functools.wraps(fn)
        def cached(*args, **kwargs):
            return read_only(fn(*args, **kwargs))

        return cached

    return decorate
