r"""O(N) fixed-radius neighbour search with cell linked lists (1D/2D/3D).

:func:`build_neighbour_list` bins the points ``x[0:n_total]`` into a uniform
grid of cubic cells of edge ``>= radius`` spanning their bounding box (taken
from the points themselves, so any point set works: periodic images and halo
copies are just extra points beyond the real ones; there is no periodic logic
here).  A counting sort orders the points by cell (stable, so ascending index
inside each cell), then every query ``i`` in ``[0, n_query)`` scans the
``3**dim`` cells around its own and keeps each ``j`` in ``[0, n_total)`` with
``j != i`` and

    d*d + e*e + f*f < radius*radius,   (d, e, f) = x_i - x_j

evaluated in float64, left to right, without fused multiply-adds; axes beyond
``dim`` contribute exact zeros.  This is the exact meaning of ``|x_i - x_j| <
radius``.  A brute-force check must use the same expression to agree bit for
bit at ties -- products, not ``**2`` on numpy scalars, which goes through
``pow`` and may differ by an ulp.

The result is a CSR list ``(offsets, nbr)``: the neighbours of ``i`` are
``nbr[offsets[i]:offsets[i+1]]``, sorted ascending by ``j``.  The rows are
therefore a pure function of the point set, identical run to run and
independent of how the points are ordered in space.  Two passes (count, then
fill) with no Python lists and no per-particle allocation; queries are visited
in cell order and the coordinates are copied into cell order first, so the
scans read contiguous memory.  A filled row is a concatenation of at most
``3**dim`` ascending runs (one per cell); a natural merge sort through one
scratch buffer of the longest row's length sorts it in O(k log runs).

The number of cells is capped at ``4*n_total + 64`` (the cell edge is enlarged
when the bounding box is sparse), so memory is O(N) for any point set.  Time
is O(N * neighbours) for point sets that fill their bounding box; a set whose
bounding box is dominated by a few far outliers ends up with most points in
few cells (still correct, but slower: a uniform grid, not a hash).

Free of MPI and I/O.  All work is done in ``@njit(cache=True, fastmath=False)``
functions; :func:`build_neighbour_list` is a thin Python wrapper that picks
the index dtype, and :func:`build_neighbour_list_nb` is the jitted entry point
for jitted callers.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["build_neighbour_list", "build_neighbour_list_nb", "cell_grid"]

# Relative margin added to the cell edge so that rounding in (x - lo)/edge can
# never put two points closer than `radius` more than one cell apart
# (rounding error ~ 2**-52 * cells per axis, far below this for any feasible N).
_EDGE_MARGIN = 1e-5


@njit(cache=True, fastmath=False)
def cell_grid(x, n_total, radius):
    """Grid for the points ``x[0:n_total]``.

    Returns ``(lo, edge, nc)``: the lower corner (float64[3]), the cell edge
    (>= radius, enlarged so that ``prod(nc) <= 4*n_total + 64``) and the
    number of cells per axis (int64[3], 1 on unused axes).
    Raises ValueError on non-finite coordinates.
    """
    dim = x.shape[1]
    lo = np.zeros(3, dtype=np.float64)
    hi = np.zeros(3, dtype=np.float64)
    nc = np.ones(3, dtype=np.int64)
    if n_total == 0:
        return lo, 1.0, nc
    for d in range(dim):
        lo[d] = x[0, d]
        hi[d] = x[0, d]
    for i in range(n_total):
        for d in range(dim):
            v = x[i, d]
            if not math.isfinite(v):
                raise ValueError("build_neighbour_list: non-finite coordinate")
            if v < lo[d]:
                lo[d] = v
            elif v > hi[d]:
                hi[d] = v
    ext = np.zeros(3, dtype=np.float64)
    for d in range(dim):
        ext[d] = hi[d] - lo[d]
        if not math.isfinite(ext[d]):
            raise ValueError("build_neighbour_list: bounding box overflows float64")
    edge = radius * (1.0 + _EDGE_MARGIN)
    if not (edge > 0.0) or not math.isfinite(edge):
        # radius <= 0 finds nothing; radius = inf: one cell holds everything
        edge = 1.0
        for d in range(dim):
            edge = max(edge, 2.0 * ext[d])
    cap = 4.0 * n_total + 64.0
    while True:
        ncf = 1.0
        for d in range(dim):
            ncf *= math.floor(ext[d] / edge) + 1.0
        if ncf <= cap:
            break
        edge *= max(1.1, (ncf / cap) ** (1.0 / dim))
    for d in range(dim):
        nc[d] = np.int64(math.floor(ext[d] / edge)) + 1
    return lo, edge, nc


@njit(cache=True, fastmath=False, inline="always")
def _axis_cell(v, lo, edge, n):
    k = np.int64((v - lo) / edge)
    if k < 0:
        k = 0
    elif k >= n:
        k = n - 1
    return k


@njit(cache=True, fastmath=False)
def _bin_points(x, n_total, radius):
    """Counting sort of the points [0, n_total) by cell (stable).

    Returns ``(nc, pcell, cstart, order, x0, x1, x2)``: cells per axis, the
    cell of every point, CSR start of every cell in ``order``, the point
    indices in cell order (ascending inside a cell) and the coordinates in
    that order, one array per axis (zeros on unused axes, which adds exact
    zeros to the squared distance).
    """
    dim = x.shape[1]
    lo, edge, nc = cell_grid(x, n_total, radius)
    nc0 = nc[0]
    nc1 = nc[1]
    nc2 = nc[2]
    ncell = nc0 * nc1 * nc2
    pcell = np.empty(n_total, dtype=np.int64)
    cstart = np.zeros(ncell + 1, dtype=np.int64)
    for i in range(n_total):
        k0 = _axis_cell(x[i, 0], lo[0], edge, nc0)
        k1 = 0
        k2 = 0
        if dim > 1:
            k1 = _axis_cell(x[i, 1], lo[1], edge, nc1)
        if dim > 2:
            k2 = _axis_cell(x[i, 2], lo[2], edge, nc2)
        c = (k0 * nc1 + k1) * nc2 + k2
        pcell[i] = c
        cstart[c + 1] += 1
    for c in range(ncell):
        cstart[c + 1] += cstart[c]
    order = np.empty(n_total, dtype=np.int64)
    fill = cstart[:-1].copy()
    for i in range(n_total):
        c = pcell[i]
        order[fill[c]] = i
        fill[c] += 1
    # coordinates in cell order: every cell scan reads contiguous memory
    x0 = np.zeros(n_total, dtype=np.float64)
    x1 = np.zeros(n_total, dtype=np.float64)
    x2 = np.zeros(n_total, dtype=np.float64)
    for p in range(n_total):
        o = order[p]
        x0[p] = x[o, 0]
        if dim > 1:
            x1[p] = x[o, 1]
        if dim > 2:
            x2[p] = x[o, 2]
    return nc, pcell, cstart, order, x0, x1, x2


@njit(cache=True, fastmath=False, inline="always")
def _cell_coords(c, nc1, nc2):
    k2 = c % nc2
    k1 = (c // nc2) % nc1
    k0 = c // (nc2 * nc1)
    return k0, k1, k2


@njit(cache=True, fastmath=False)
def _count(n_query, r2max, nc, pcell, cstart, order, x0, x1, x2):
    """Pass 1: CSR offsets.  Queries are visited in cell order.  The query
    itself (distance 0 < r2max) is counted by the scan and subtracted."""
    nc0 = nc[0]
    nc1 = nc[1]
    nc2 = nc[2]
    offsets = np.zeros(n_query + 1, dtype=np.int64)
    for pi in range(order.shape[0]):
        i = order[pi]
        if i >= n_query:
            continue
        k0, k1, k2 = _cell_coords(pcell[i], nc1, nc2)
        xi = x0[pi]
        yi = x1[pi]
        zi = x2[pi]
        cnt = 0
        for a in range(max(k0 - 1, 0), min(k0 + 2, nc0)):
            for b in range(max(k1 - 1, 0), min(k1 + 2, nc1)):
                # cells (a, b, k2-1..k2+1) are consecutive: one strip of points
                cc = (a * nc1 + b) * nc2
                for p in range(cstart[cc + max(k2 - 1, 0)], cstart[cc + min(k2 + 2, nc2)]):
                    dx = xi - x0[p]
                    dy = yi - x1[p]
                    dz = zi - x2[p]
                    if dx * dx + dy * dy + dz * dz < r2max:
                        cnt += 1
        offsets[i + 1] = cnt - 1
    for i in range(n_query):
        offsets[i + 1] += offsets[i]
    return offsets


@njit(cache=True, fastmath=False)
def _merge_sort_row(a, lo, hi, buf):
    """Sort a[lo:hi] ascending: natural bottom-up merge sort through ``buf``
    (len >= hi - lo).  A row is a concatenation of <= 27 sorted runs (one per
    cell), so this costs O(k log(runs)); an already sorted row costs O(k)."""
    n = hi - lo
    while True:
        # count the runs; stop when sorted
        nruns = 1
        for k in range(lo + 1, hi):
            if a[k] < a[k - 1]:
                nruns += 1
        if nruns == 1:
            return
        # merge consecutive pairs of runs into buf, then copy back
        s = lo
        out = 0
        while s < hi:
            m = s + 1
            while m < hi and a[m] >= a[m - 1]:
                m += 1
            e = m
            if m < hi:
                e = m + 1
                while e < hi and a[e] >= a[e - 1]:
                    e += 1
            p = s
            q = m
            while p < m and q < e:
                if a[q] < a[p]:
                    buf[out] = a[q]
                    q += 1
                else:
                    buf[out] = a[p]
                    p += 1
                out += 1
            while p < m:
                buf[out] = a[p]
                p += 1
                out += 1
            while q < e:
                buf[out] = a[q]
                q += 1
                out += 1
            s = e
        for k in range(n):
            a[lo + k] = buf[k]


@njit(cache=True, fastmath=False)
def _fill(n_query, r2max, nc, pcell, cstart, order, x0, x1, x2, offsets, nbr):
    """Pass 2: write every row (same scan and same test as pass 1), then sort
    it by j."""
    nc0 = nc[0]
    nc1 = nc[1]
    nc2 = nc[2]
    kmax = 0
    for i in range(n_query):
        kmax = max(kmax, offsets[i + 1] - offsets[i])
    buf = np.empty(kmax, dtype=nbr.dtype)
    for pi in range(order.shape[0]):
        i = order[pi]
        if i >= n_query:
            continue
        k0, k1, k2 = _cell_coords(pcell[i], nc1, nc2)
        xi = x0[pi]
        yi = x1[pi]
        zi = x2[pi]
        cur = offsets[i]
        end = offsets[i + 1]
        for a in range(max(k0 - 1, 0), min(k0 + 2, nc0)):
            for b in range(max(k1 - 1, 0), min(k1 + 2, nc1)):
                cc = (a * nc1 + b) * nc2
                for p in range(cstart[cc + max(k2 - 1, 0)], cstart[cc + min(k2 + 2, nc2)]):
                    dx = xi - x0[p]
                    dy = yi - x1[p]
                    dz = zi - x2[p]
                    if dx * dx + dy * dy + dz * dz < r2max and p != pi:
                        if cur >= end:
                            raise RuntimeError("build_neighbour_list: count/fill mismatch")
                        nbr[cur] = order[p]
                        cur += 1
        if cur != end:
            raise RuntimeError("build_neighbour_list: count/fill mismatch")
        _merge_sort_row(nbr, offsets[i], end, buf)


@njit(cache=True, fastmath=False)
def build_neighbour_list_nb(x, n_query, n_total, radius, index_dtype):
    """Jitted core of :func:`build_neighbour_list`; ``nbr`` gets ``index_dtype``
    (``np.int32`` or ``np.int64``; the caller picks one that holds n_total-1).
    Callable from other jitted code."""
    dim = x.shape[1]
    if dim < 1 or dim > 3:
        raise ValueError("build_neighbour_list: x must have 1, 2 or 3 columns")
    if n_total < 0 or n_total > x.shape[0]:
        raise ValueError("build_neighbour_list: need 0 <= n_total <= len(x)")
    if n_query < 0 or n_query > n_total:
        raise ValueError("build_neighbour_list: need 0 <= n_query <= n_total")
    r2max = radius * radius
    if n_query == 0 or not (r2max > 0.0):
        # radius <= 0 (or so small that radius**2 underflows): no pairs
        return np.zeros(n_query + 1, dtype=np.int64), np.zeros(0, dtype=index_dtype)
    nc, pcell, cstart, order, x0, x1, x2 = _bin_points(x, n_total, radius)
    offsets = _count(n_query, r2max, nc, pcell, cstart, order, x0, x1, x2)
    nbr = np.empty(offsets[n_query], dtype=index_dtype)
    _fill(n_query, r2max, nc, pcell, cstart, order, x0, x1, x2, offsets, nbr)
    return offsets, nbr


def build_neighbour_list(x, n_query, n_total, radius):
    """All pairs closer than ``radius`` (strict) for queries ``[0, n_query)``
    against points ``[0, n_total)`` of ``x`` (float64, shape (>= n_total, dim),
    dim 1..3, C-contiguous; rows from ``n_total`` on are ignored).

    Returns ``(offsets, nbr)``: ``offsets`` int64 of length ``n_query + 1``;
    ``nbr`` int32 (int64 when ``n_total >= 2**31``) with the neighbours of
    ``i`` in ``nbr[offsets[i]:offsets[i+1]]``, ascending, never ``i`` itself.
    See the module docstring for the exact distance test.
    """
    x = np.ascontiguousarray(x, dtype=np.float64)
    if x.ndim != 2:
        raise ValueError(f"x must have shape (n, dim), got {x.shape}")
    n_query = int(n_query)
    n_total = int(n_total)
    idt = np.int32 if n_total < 2**31 else np.int64
    return build_neighbour_list_nb(x, n_query, n_total, float(radius), idt)
