"""The computational box: bounds and periodicity, shared by every module."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Domain:
    lo: tuple[float, ...]
    hi: tuple[float, ...]
    periodic: tuple[bool, ...]

    def __post_init__(self):
        if not (len(self.lo) == len(self.hi) == len(self.periodic)):
            raise ValueError("domain lo, hi and periodic must have the same length")
        for a, (l, h) in enumerate(zip(self.lo, self.hi)):
            if not h > l:
                raise ValueError(f"domain axis {a}: hi ({h}) must exceed lo ({l})")

    @property
    def dim(self) -> int:
        return len(self.lo)

    @property
    def length(self) -> np.ndarray:
        return np.asarray(self.hi, float) - np.asarray(self.lo, float)

    def wrap(self, x: np.ndarray) -> None:
        """Wrap positions (n, dim) into [lo, hi) along periodic axes, in place."""
        for a in range(self.dim):
            if self.periodic[a]:
                lo, L = self.lo[a], self.hi[a] - self.lo[a]
                xa = x[:, a]
                np.subtract(xa, lo, out=xa)
                np.mod(xa, L, out=xa)
                np.add(xa, lo, out=xa)
                # mod can return L for tiny negative inputs; fold it back.
                xa[xa >= self.hi[a]] = lo
