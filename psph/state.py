"""Particle arrays: a struct of numpy arrays with a real and a ghost section.

Layout of every field array (leading axis = particles):

    [0, n_real)          particles this rank owns (fluid and wall particles)
    [n_real, n)          ghosts: periodic images and MPI halo copies

Kernels never ask where a ghost came from; they take the arrays and the two
counts.  Fields are registered by name, with a dtype and a number of
components (``ncomp == 0`` means a scalar field of shape (n,), ``ncomp == -1``
means one component per spatial dimension).  Physics modules register only the
fields their scene needs ("model only what a scene needs").
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

FLUID = np.int8(0)
WALL = np.int8(1)

VECTOR = -1  # ncomp marker: one component per spatial dimension


@dataclass(frozen=True)
class FieldSpec:
    name: str
    dtype: np.dtype
    ncomp: int  # 0: scalar, >0: that many components, VECTOR: dim components
    unit: str = ""
    doc: str = ""


# Fields every scene has.
CORE_FIELDS = (
    FieldSpec("gid", np.dtype(np.int64), 0, "", "global particle id"),
    FieldSpec("x", np.dtype(np.float64), VECTOR, "m", "position"),
    FieldSpec("v", np.dtype(np.float64), VECTOR, "m/s", "velocity"),
    FieldSpec("m", np.dtype(np.float64), 0, "kg", "mass (per unit depth in 2D)"),
    FieldSpec("rho", np.dtype(np.float64), 0, "kg/m^3", "density"),
    FieldSpec("p", np.dtype(np.float64), 0, "Pa", "pressure"),
    FieldSpec("kind", np.dtype(np.int8), 0, "", "0 fluid, 1 wall"),
    FieldSpec("phase", np.dtype(np.int8), 0, "", "phase index into the scene's phase table"),
)


class Particles:
    """Struct-of-arrays particle container with a ghost section."""

    def __init__(self, dim: int, capacity: int = 1024, fields=CORE_FIELDS):
        if dim not in (1, 2, 3):
            raise ValueError(f"dim must be 1, 2 or 3, got {dim}")
        self.dim = dim
        self.n_real = 0
        self.n = 0  # real + ghost
        # Bumped whenever the real set or the ghost section is dropped or
        # reshaped (clear_ghosts, add_real, keep_real): an index-based structure
        # built for one generation (a neighbour list, a halo plan) is stale in
        # any other (psph/solver.py reuses its list across steps on this).
        self.generation = 0
        self._cap = max(int(capacity), 16)
        self.specs: dict[str, FieldSpec] = {}
        self.arrays: dict[str, np.ndarray] = {}
        for spec in fields:
            self.add_field(spec)

    # ------------------------------------------------------------------ fields
    def _shape(self, spec: FieldSpec, n: int) -> tuple:
        if spec.ncomp == 0:
            return (n,)
        return (n, self.dim if spec.ncomp == VECTOR else spec.ncomp)

    def add_field(self, spec: FieldSpec) -> None:
        if spec.name in self.specs:
            if self.specs[spec.name] != spec:
                raise ValueError(f"field {spec.name!r} registered twice with different specs")
            return
        self.specs[spec.name] = spec
        self.arrays[spec.name] = np.zeros(self._shape(spec, self._cap), dtype=spec.dtype)

    def remove_field(self, name: str) -> None:
        """Unregister a field (e.g. one added only for the time of a checkpoint write)."""
        del self.specs[name]
        del self.arrays[name]

    def has(self, name: str) -> bool:
        return name in self.arrays

    def __getattr__(self, name: str) -> np.ndarray:
        # Views over real + ghost particles; re-fetch after any resize.
        arrays = self.__dict__.get("arrays")
        if arrays is not None and name in arrays:
            return arrays[name][: self.n]
        raise AttributeError(name)

    def real(self, name: str) -> np.ndarray:
        return self.arrays[name][: self.n_real]

    def ghost(self, name: str) -> np.ndarray:
        return self.arrays[name][self.n_real : self.n]

    @property
    def n_ghost(self) -> int:
        return self.n - self.n_real

    @property
    def capacity(self) -> int:
        return self._cap

    # ------------------------------------------------------------------ sizing
    def reserve(self, n: int) -> None:
        """Make room for n particles (real + ghost), keeping the content."""
        if n <= self._cap:
            return
        cap = max(n, int(self._cap * 1.5) + 16)
        for name, arr in self.arrays.items():
            new = np.zeros(self._shape(self.specs[name], cap), dtype=arr.dtype)
            new[: self.n] = arr[: self.n]
            self.arrays[name] = new
        self._cap = cap

    def clear_ghosts(self) -> None:
        self.n = self.n_real
        self.generation += 1

    def append_ghosts(self, data: dict[str, np.ndarray], count: int) -> slice:
        """Append `count` ghosts; `data` maps field name -> values (others zero)."""
        start = self.n
        self.reserve(start + count)
        for name, arr in self.arrays.items():
            if name in data:
                arr[start : start + count] = data[name]
            else:
                arr[start : start + count] = 0
        self.n = start + count
        return slice(start, start + count)

    def add_real(self, data: dict[str, np.ndarray], count: int) -> slice:
        """Append `count` real particles. Drops ghosts (they are stale then)."""
        self.clear_ghosts()
        start = self.n_real
        self.reserve(start + count)
        for name, arr in self.arrays.items():
            if name in data:
                arr[start : start + count] = data[name]
            else:
                arr[start : start + count] = 0
        self.n_real = self.n = start + count
        return slice(start, start + count)

    def keep_real(self, index: np.ndarray) -> None:
        """Keep only the real particles selected by `index` (bool mask or ints),
        in that order. Drops ghosts."""
        self.clear_ghosts()
        idx = np.asarray(index)
        if idx.dtype == bool:
            idx = np.flatnonzero(idx[: self.n_real])
        k = idx.size
        for arr in self.arrays.values():
            arr[:k] = arr[idx]
        self.n_real = self.n = k

    def take_real(self, index: np.ndarray, names=None) -> dict[str, np.ndarray]:
        """Copies of the selected real particles' fields (for sending)."""
        names = self.arrays.keys() if names is None else names
        return {nm: self.arrays[nm][: self.n_real][index].copy() for nm in names}

    def field_names(self) -> list[str]:
        return list(self.arrays.keys())

    def nbytes_per_particle(self) -> int:
        return sum(a.itemsize * (a.shape[1] if a.ndim > 1 else 1) for a in self.arrays.values())
