"""Slab decomposition along one axis.

Rank r owns the half-open slab [bounds[r], bounds[r+1]) of the decomposed
axis and the whole domain extent on the other axes.  A slab decomposition is
deliberately the only thing this module knows; the halo and migration code ask
it just three questions (who owns a coordinate, what is my box, who are my
neighbours), so a Cartesian block decomposition can later answer the same
questions without rewriting them.

Balancing draws the slab faces at the k/P quantiles of a global histogram of
particle positions (or of a per-particle cost), so that every rank gets about
the same work.  The histogram is fine (256 bins per rank by default) and the
quantile is interpolated linearly inside its bin: the error of each face is at
most the content of one bin.
"""
from __future__ import annotations

import numpy as np

from psph.domain import Domain


class DecompositionError(ValueError):
    """A decomposition that the halo exchange cannot serve (slab too thin,
    too many ranks for the domain, bounds not increasing)."""


class SlabDecomposition:
    """Slabs along `axis` with faces `bounds` (P+1 increasing floats)."""

    def __init__(self, axis: int, bounds):
        bounds = np.array(bounds, dtype=np.float64).reshape(-1)
        if bounds.size < 2:
            raise DecompositionError(f"slab bounds need at least 2 entries (P+1), got {bounds.size}")
        if not np.all(np.isfinite(bounds)):
            raise DecompositionError(f"slab bounds must be finite, got {bounds.tolist()}")
        if np.any(np.diff(bounds) <= 0.0):
            raise DecompositionError(
                f"slab bounds along axis {axis} must be strictly increasing, got {bounds.tolist()}"
            )
        self.axis = int(axis)
        self.bounds = bounds
        self.bounds.setflags(write=False)

    # ----------------------------------------------------------- constructors
    @classmethod
    def uniform(cls, domain: Domain, P: int, axis: int | None = None) -> "SlabDecomposition":
        """P slabs of equal width; axis defaults to the domain's longest axis
        (the fewest particles per face, hence the smallest halo)."""
        P = int(P)
        if P < 1:
            raise DecompositionError(f"need at least one rank, got P={P}")
        axis = longest_axis(domain) if axis is None else _check_axis(domain, axis)
        lo, hi = domain.lo[axis], domain.hi[axis]
        bounds = lo + (hi - lo) * np.arange(P + 1) / P
        bounds[0], bounds[-1] = lo, hi  # exact ends, no round-off
        return cls(axis, bounds)

    @classmethod
    def balanced(
        cls,
        comm,
        domain: Domain,
        positions_along_axis,
        weights=None,
        axis: int | None = None,
        nbins: int | None = None,
        min_width: float = 0.0,
        nparts: int | None = None,
    ) -> "SlabDecomposition":
        """Faces at the k/P quantiles of the global particle (or cost) distribution.

        Collective over `comm` (one Allreduce of the histogram).  Every rank
        passes the coordinates of ITS real particles along `axis` (an empty
        array is fine) and optionally their cost.  `min_width` (pass the halo
        radius) widens slabs that would be too thin for the halo, taking the
        room from their neighbours; `nparts` defaults to comm.size (a different
        value is for tests and for planning).  Without any particle the result
        is the uniform decomposition.
        """
        P = comm.size if nparts is None else int(nparts)
        axis = longest_axis(domain) if axis is None else _check_axis(domain, axis)
        lo, hi = float(domain.lo[axis]), float(domain.hi[axis])
        nbins = 256 * P if nbins is None else int(nbins)
        hist = _local_histogram(positions_along_axis, weights, lo, hi, nbins)
        hist = comm.sum_array(hist)
        total = float(hist.sum())
        if total <= 0.0:
            bounds = cls.uniform(domain, P, axis).bounds.copy()
        else:
            bounds = _quantile_faces(hist, lo, hi, P)
        bounds = _enforce_min_width(bounds, float(min_width), axis)
        # A floating-point Allreduce need not round identically on every rank
        # (weights are arbitrary floats); ranks that disagree on a face by one
        # ulp would disagree on owners, so rank 0's faces are the faces.
        bounds = np.ascontiguousarray(bounds, dtype=np.float64)
        comm.mpi.Bcast(bounds, root=0)
        return cls(axis, bounds)

    # ---------------------------------------------------------------- queries
    @property
    def nparts(self) -> int:
        return self.bounds.size - 1

    def owner(self, x_axis) -> np.ndarray:
        """Owning rank of each coordinate along the decomposed axis.

        Coordinates below the domain go to rank 0 and those at or above its
        upper end to the last rank (wall particles may sit outside the box on
        a non-periodic axis); periodic coordinates must be wrapped first.
        """
        x = np.asarray(x_axis, dtype=np.float64)
        return np.searchsorted(self.bounds[1:-1], x, side="right").astype(np.int64)

    def slab(self, rank: int) -> tuple[float, float]:
        return float(self.bounds[rank]), float(self.bounds[rank + 1])

    def widths(self) -> np.ndarray:
        return np.diff(self.bounds)

    def check(self, radius: float, periodic: bool = True) -> None:
        """Raise DecompositionError if the halo would need more than the
        immediate neighbours, i.e. if a slab is narrower than `radius`.

        With one rank on a non-periodic axis there is no halo along it, so
        there is nothing to check (`periodic` says whether the decomposed axis
        is periodic).
        """
        radius = float(radius)
        P = self.nparts
        if P == 1 and not periodic:
            return
        length = float(self.bounds[-1] - self.bounds[0])
        if length < P * radius:
            raise DecompositionError(
                f"domain too small for {P} ranks: its length along axis {self.axis} is "
                f"{length:.6g}, but {P} slabs at least as wide as the interaction radius "
                f"{radius:.6g} need {P * radius:.6g}; use at most {max(int(length // radius), 1)} "
                f"ranks or decompose along a longer axis"
            )
        w = self.widths()
        thin = np.flatnonzero(w < radius)
        if thin.size:
            k = int(thin[0])
            raise DecompositionError(
                f"slab {k} [{self.bounds[k]:.6g}, {self.bounds[k + 1]:.6g}) along axis "
                f"{self.axis} has width {w[k]:.6g}, narrower than the interaction radius "
                f"{radius:.6g}: its neighbours' ghosts would need ranks beyond the immediate "
                f"neighbour ({thin.size} thin slab(s); rebalance with min_width=radius or use "
                f"fewer ranks)"
            )

    # ------------------------------------------------------------ persistence
    def to_dict(self) -> dict:
        return {"kind": "slab", "axis": self.axis, "bounds": [float(b) for b in self.bounds]}

    @classmethod
    def from_dict(cls, d: dict) -> "SlabDecomposition":
        if d.get("kind", "slab") != "slab":
            raise DecompositionError(f"not a slab decomposition: kind={d.get('kind')!r}")
        return cls(int(d["axis"]), np.asarray(d["bounds"], dtype=np.float64))

    def __eq__(self, other) -> bool:
        return (
            isinstance(other, SlabDecomposition)
            and self.axis == other.axis
            and np.array_equal(self.bounds, other.bounds)
        )

    def __repr__(self) -> str:
        return f"SlabDecomposition(axis={self.axis}, bounds={self.bounds.tolist()})"


def imbalance(comm, n_local) -> float:
    """max/mean of a per-rank load (particle count or cost); 1.0 is perfect.

    Collective.  The loads are gathered and reduced in the same order on
    every rank, so every rank gets the same bits -- a rebalancing decision
    taken from this value is the same everywhere (a rank-dependent rounding
    of an Allreduce could make one rank rebalance alone and hang).  An
    all-empty run counts as balanced.
    """
    loads = np.zeros(comm.size, dtype=np.float64)
    comm.mpi.Allgather(np.array([float(n_local)]), loads)
    total = float(loads.sum())
    if total <= 0.0:
        return 1.0
    return float(loads.max()) / (total / comm.size)


def longest_axis(domain: Domain) -> int:
    """First axis of maximal length (ties go to the lower axis, deterministic)."""
    return int(np.argmax(domain.length))


# ------------------------------------------------------------------ helpers
def _check_axis(domain: Domain, axis: int) -> int:
    axis = int(axis)
    if not 0 <= axis < domain.dim:
        raise DecompositionError(f"axis {axis} out of range for a {domain.dim}-D domain")
    return axis


def _local_histogram(x, weights, lo: float, hi: float, nbins: int) -> np.ndarray:
    """Histogram on [lo, hi) with out-of-range values clipped into the end bins
    (wall particles outside the box still count towards the end slabs)."""
    x = np.asarray(x, dtype=np.float64).reshape(-1)
    w = None if weights is None else np.asarray(weights, dtype=np.float64).reshape(-1)
    if w is not None and w.size != x.size:
        raise ValueError(f"weights ({w.size}) and positions ({x.size}) differ in length")
    idx = np.floor((x - lo) * (nbins / (hi - lo))).astype(np.int64)
    np.clip(idx, 0, nbins - 1, out=idx)
    return np.bincount(idx, weights=w, minlength=nbins).astype(np.float64)


def _quantile_faces(hist: np.ndarray, lo: float, hi: float, P: int) -> np.ndarray:
    """Faces where the cumulative load reaches k/P of the total, interpolated
    linearly inside the bin (load assumed uniform within a bin)."""
    nbins = hist.size
    cum = np.concatenate(([0.0], np.cumsum(hist)))
    targets = cum[-1] * np.arange(1, P) / P
    # first bin whose upper cumulative value reaches the target
    i = np.searchsorted(cum[1:], targets, side="left")
    i = np.minimum(i, nbins - 1)
    inside = hist[i]
    frac = np.where(inside > 0, (targets - cum[i]) / np.where(inside > 0, inside, 1.0), 0.0)
    width = (hi - lo) / nbins
    faces = lo + (i + np.clip(frac, 0.0, 1.0)) * width
    return np.concatenate(([lo], faces, [hi]))


def _enforce_min_width(bounds: np.ndarray, min_width: float, axis: int) -> np.ndarray:
    """Push faces apart so that every slab is at least `min_width` wide
    (and strictly positive), first upwards from lo, then downwards from hi."""
    b = bounds.copy()
    P = b.size - 1
    length = b[-1] - b[0]
    if min_width * P > length:
        raise DecompositionError(
            f"domain too small for {P} ranks: length {length:.6g} along axis {axis} "
            f"< {P} x minimum slab width {min_width:.6g}"
        )
    # a tiny floor keeps slabs strictly positive even for min_width == 0; a
    # relative pad keeps b[k] - b[k-1] >= min_width despite rounding, so that
    # check(min_width) passes on the result
    w = min(max(min_width * (1.0 + 1e-9), length * 1e-12), length / P)
    for k in range(1, P):
        b[k] = max(b[k], b[k - 1] + w)
    for k in range(P - 1, 0, -1):
        b[k] = min(b[k], b[k + 1] - w)
    return b
