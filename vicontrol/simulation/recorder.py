"""The record of a run: preallocated arrays filled one controller step at a time."""

from __future__ import annotations

import math

import numpy as np


class Recorder:
    """Signals by name, each an array of ``n`` samples allocated at its first value.

    A signal's shape and type (bool or float) come from its first value; unset samples are NaN
    (False for flags). :meth:`signals` returns the samples recorded so far.

    Args:
        n: Number of samples to allocate.
    """

    def __init__(self, n: int):
        self.n = n
        self.count = 0
        self.arrays: dict[str, np.ndarray] = {}
        self._info_slots: dict[str, list] = {}

    def declare(self, name: str, shape: tuple[int, ...] = (), dtype=float) -> None:
        """Allocate a signal before its first value (so an empty record still has it)."""
        if dtype is bool:
            self.arrays[name] = np.zeros((self.n,) + tuple(shape), dtype=bool)
        else:
            self.arrays[name] = np.full((self.n,) + tuple(shape), np.nan)

    def _array(self, name: str, value) -> np.ndarray:
        arr = self.arrays.get(name)
        if arr is None:
            v = np.asarray(value)
            if v.dtype == bool:
                arr = np.zeros((self.n,) + v.shape, dtype=bool)
            else:
                arr = np.full((self.n,) + v.shape, np.nan)
            self.arrays[name] = arr
        return arr

    def columns(self, names) -> list[np.ndarray]:
        """The arrays of the declared signals ``names``, in that order (for :meth:`put_row`)."""
        return [self.arrays[name] for name in names]

    def put_row(self, k: int, columns: list[np.ndarray], values) -> None:
        """Record sample ``k``: ``values[i]`` into ``columns[i]`` (from :meth:`columns`): one
        row a step, without building and looking up a dict of names every step."""
        for column, value in zip(columns, values, strict=True):
            column[k] = value
        self.count = k + 1

    def put_info(self, k: int, prefix: str, info: dict) -> None:
        """Record the values of ``info`` as ``<prefix><key>``. The keys are fixed by the first
        call; a key missing later is recorded as NaN, a new one is ignored."""
        slots = self._info_slots.get(prefix)
        if slots is None:
            slots = [(self._array(prefix + key, value), key) for key, value in info.items()]
            self._info_slots[prefix] = slots
        for arr, key in slots:
            arr[k] = info.get(key, math.nan)

    def signals(self) -> dict[str, np.ndarray]:
        """Copies of the samples recorded so far."""
        return {k: v[: self.count].copy() for k, v in self.arrays.items()}
