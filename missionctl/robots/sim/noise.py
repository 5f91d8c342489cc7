"""Pre-drawn Gaussian noise: one generator call per few thousand draws instead of one per reading.

A call into numpy's generator costs about as much as a whole small vector
operation, so the simulator's hot loop takes its normals from a block drawn
ahead. The sequence is the generator's own, so it depends on the seed alone.
"""

from __future__ import annotations

import numpy as np

BLOCK = 4096


class Normals:
    """Standard normal draws from one seeded generator, served as floats or as small vectors."""

    def __init__(self, rng: np.random.Generator, block: int = BLOCK):
        self._rng = rng
        self._block = block
        self._array = rng.standard_normal(block)
        self._list = self._array.tolist()
        self._i = 0

    def _refill(self) -> None:
        self._array = self._rng.standard_normal(self._block)
        self._list = self._array.tolist()
        self._i = 0

    def scalar(self) -> float:
        """One N(0, 1) draw."""
        if self._i >= self._block:
            self._refill()
        z = self._list[self._i]
        self._i += 1
        return z

    def vector(self, n: int) -> np.ndarray:
        """``n`` N(0, 1) draws as a read-only view (valid until the next call)."""
        if self._i + n > self._block:
            self._refill()
        z = self._array[self._i:self._i + n]
        self._i += n
        return z
