"""Migration on whatever rank count the test runs (1, 2, 3, 4).

The drift test keeps a serial reference of the whole particle set on every
rank and advances it with the same element-wise operations (x += v*dt, wrap,
reflection), so after each migrate the distributed state must equal the
reference exactly, compared by gid.  Assertions are combined over ranks before
raising (a failure on one rank must not leave the others in a collective).
"""
from __future__ import annotations

import numpy as np
import pytest
from mpi4py import MPI

from psph.domain import Domain
from psph.parallel.comm import Comm
from psph.parallel.decomposition import SlabDecomposition, imbalance
from psph.parallel.halo import Halo
from psph.parallel.migrate import migrate
from psph.state import Particles

pytestmark = pytest.mark.mpi


def world() -> Comm:
    return Comm(MPI.COMM_WORLD)


def assert_everywhere(comm: Comm, ok: bool, msg: str = "") -> None:
    results = comm.mpi.allgather((bool(ok), "" if ok else msg))
    bad = [(r, m) for r, (o, m) in enumerate(results) if not o]
    assert not bad, f"failed on ranks: {bad}"


def new_particles(dim: int, data: dict, mask) -> Particles:
    p = Particles(dim, capacity=32)
    p.add_real({k: v[mask] for k, v in data.items()}, int(np.count_nonzero(mask)))
    return p


def gather(comm: Comm, p: Particles, names=("gid", "x", "v", "m", "phase"), extra=None):
    """All ranks' real particles (one allgather); with `extra`, also the list
    of every rank's `extra` value."""
    parts = comm.mpi.allgather(({k: p.real(k).copy() for k in names}, extra))
    allp = {k: np.concatenate([q[0][k] for q in parts]) for k in names}
    return allp if extra is None else (allp, [q[1] for q in parts])


def in_own_slab(comm: Comm, p: Particles, decomp: SlabDecomposition) -> bool:
    lo, hi = decomp.slab(comm.rank)
    xa = p.real("x")[:, decomp.axis]
    last = comm.rank == comm.size - 1
    return bool(np.all(xa >= lo) and np.all((xa < hi) | (last & (xa <= hi))))


def reflect(x: np.ndarray, v: np.ndarray, domain: Domain) -> None:
    """Mirror positions and velocities at the non-periodic walls, in place."""
    for a in range(domain.dim):
        if domain.periodic[a]:
            continue
        lo, hi = domain.lo[a], domain.hi[a]
        below, above = x[:, a] < lo, x[:, a] >= hi
        x[below, a] = 2 * lo - x[below, a]
        x[above, a] = np.nextafter(2 * hi - x[above, a], lo)
        v[below | above, a] *= -1.0


@pytest.mark.parametrize(
    "lo,hi,periodic",
    [
        ((0.0, 0.0), (2.0, 1.0), (True, False)),  # across slab faces and the periodic end
        ((0.0, 0.0), (2.0, 1.0), (False, True)),  # decomposed axis bounded by walls
        ((0.0, 0.0, 0.0), (1.0, 1.5, 0.5), (True, True, True)),
    ],
)
def test_drift_many_steps(lo, hi, periodic):
    comm = world()
    domain = Domain(lo, hi, periodic)
    decomp = SlabDecomposition.uniform(domain, comm.size)
    n, steps, dt = 500, 200, 0.01
    rng = np.random.default_rng(3)
    L = domain.length
    # ~0.1 slab widths per step along the slabs; on wall-bounded axes at most
    # 0.4 L per step even for the fast ones (one reflection must suffice)
    vscale = 2.0 * L
    vscale[decomp.axis] = 10.0 * L[decomp.axis] / comm.size
    vscale = np.where(domain.periodic, vscale, np.minimum(vscale, 3.3 * L))
    ref = {
        "gid": rng.permutation(n).astype(np.int64),
        "x": np.asarray(lo) + rng.random((n, domain.dim)) * L,
        "v": rng.uniform(-1.0, 1.0, (n, domain.dim)) * vscale,
        "m": rng.random(n),
        "phase": rng.integers(0, 3, n).astype(np.int8),
    }
    fast = rng.random(n) < 0.05  # a few jump over several slabs in one step
    ref["v"][fast] *= 12.0
    # start from a distribution that ignores the slabs (round robin by slot)
    slot_rank = np.arange(n) % comm.size
    p = new_particles(domain.dim, ref, slot_rank == comm.rank)
    prev_owner = slot_rank
    ok, failed_at, total_moved, wraps = True, None, 0, 0
    for step in range(steps + 1):
        if step:
            for x, v in ((p.real("x"), p.real("v")), (ref["x"], ref["v"])):
                x += v * dt
                reflect(x, v, domain)
        left = migrate(comm, p, domain, decomp)
        xa = ref["x"][:, decomp.axis]
        wraps += int(np.count_nonzero((xa < lo[decomp.axis]) | (xa >= hi[decomp.axis])))
        domain.wrap(ref["x"])
        owner = decomp.owner(ref["x"][:, decomp.axis])
        moved = int(np.count_nonzero(owner != prev_owner))
        total_moved += moved
        prev_owner = owner
        ok &= in_own_slab(comm, p, decomp) and p.n_ghost == 0
        allp, lefts = gather(comm, p, extra=left)
        ok &= sum(lefts) == moved
        order, ref_order = np.argsort(allp["gid"]), np.argsort(ref["gid"])
        ok &= allp["gid"].size == n and np.array_equal(allp["gid"][order], np.arange(n))
        for name in ("x", "v", "m", "phase"):
            ok &= np.array_equal(allp[name][order], ref[name][ref_order])
        ok &= np.array_equal(np.sort(p.real("gid")), np.sort(ref["gid"][owner == comm.rank]))
        if not ok and failed_at is None:
            failed_at = step  # keep stepping: every rank runs the same collectives
    assert_everywhere(comm, ok, f"first failure at step {failed_at}")
    # the motion really exercised the exchange: many slab changes, and
    # crossings of the periodic end of the decomposed axis where there is one
    assert total_moved > 5 * n or comm.size == 1
    assert wraps > 0 or not periodic[decomp.axis]


def _wrapped(x: np.ndarray, domain: Domain) -> np.ndarray:
    y = x.copy()
    domain.wrap(y)
    return y


def test_arrivals_sorted_stayers_keep_order():
    comm = world()
    domain = Domain((0.0,), (1.0,), (True,))
    decomp = SlabDecomposition.uniform(domain, comm.size)
    n = 400
    rng = np.random.default_rng(11)
    data = {"gid": rng.permutation(n).astype(np.int64), "x": rng.random((n, 1))}
    p = new_particles(1, data, np.arange(n) % comm.size == comm.rank)
    stay_before = p.real("gid")[decomp.owner(p.real("x")[:, 0]) == comm.rank].copy()
    migrate(comm, p, domain, decomp)
    k = stay_before.size
    ok = np.array_equal(p.real("gid")[:k], stay_before)
    arrived = p.real("gid")[k:]
    ok &= bool(np.all(np.diff(arrived) > 0))
    assert_everywhere(comm, ok, "stayers reordered or arrivals not sorted by gid")


@pytest.mark.parametrize("weighted", [False, True])
def test_redistribute_from_rank0_balanced(weighted):
    """Restart-like redistribution: all particles start on rank 0.

    Tolerance: the balanced faces are quantiles of a histogram with 256 bins
    per rank, interpolated linearly inside the bin, so each face is off by at
    most the load of the one bin it falls in; a slab has two faces, hence
    |load_r - total/P| <= 2 * (largest bin load).  That bound is also checked
    to be small (< 5 % of the mean here), so the test is not vacuous.
    """
    comm = world()
    P = comm.size
    domain = Domain((0.0, 0.0), (4.0, 1.0), (True, False))
    n = 20000
    rng = np.random.default_rng(17)
    xa = rng.normal(1.5, 0.6, 2 * n)
    xa = xa[(xa > 0.0) & (xa < 4.0)][:n]  # rejection, not clipping (no pile-up in an end bin)
    x = np.column_stack([xa, rng.random(n)])
    w = np.where(x[:, 0] > 2.0, 4.0, 1.0) if weighted else np.ones(n)
    data = {"gid": np.arange(n, dtype=np.int64), "x": x, "m": w}
    p = new_particles(2, data, np.full(n, comm.rank == 0))
    decomp = SlabDecomposition.balanced(
        comm, domain, p.real("x")[:, 0], weights=p.real("m") if weighted else None, min_width=0.1
    )
    left = migrate(comm, p, domain, decomp)

    nbins = 256 * P
    hist = np.bincount(np.minimum((x[:, 0] / 4.0 * nbins).astype(int), nbins - 1), weights=w, minlength=nbins)
    tol = 2 * hist.max()
    load = float(p.real("m").sum())
    mean = w.sum() / P
    assert tol < 0.05 * w.sum() / P or P == 1
    ok = abs(load - mean) <= tol
    ok &= in_own_slab(comm, p, decomp)
    ok &= comm.sum(left) == n - comm.sum(p.n_real if comm.rank == 0 else 0)
    allg = gather(comm, p, ("gid",))["gid"]
    ok &= np.array_equal(np.sort(allg), np.arange(n))
    if comm.rank > 0:
        ok &= bool(np.all(np.diff(p.real("gid")) > 0))  # all arrivals, sorted by gid
    assert_everywhere(comm, ok, f"load {load:.1f} vs mean {mean:.1f} (tol {tol:.1f})")
    if not weighted:
        assert imbalance(comm, p.n_real) <= 1.0 + tol * P / n


def test_rank_without_particles():
    """All particles in the first slab, then all moved into the last one:
    empty ranks take part in migrate and halo without hanging."""
    comm = world()
    domain = Domain((0.0, 0.0), (2.0, 1.0), (True, True))
    decomp = SlabDecomposition.uniform(domain, comm.size)
    halo = Halo(comm, domain, decomp, 0.1)
    n = 200
    rng = np.random.default_rng(23)
    lo0, hi0 = decomp.slab(0)
    x = np.column_stack([lo0 + rng.random(n) * (hi0 - lo0), rng.random(n)])
    data = {"gid": np.arange(n, dtype=np.int64), "x": x}
    p = new_particles(2, data, np.full(n, comm.rank == 0))
    ok = True
    for target, nxt in ((0, comm.size - 1), (comm.size - 1, 0), (0, 0)):
        migrate(comm, p, domain, decomp)
        halo.build(p)
        halo.refresh(p, ["x", "v"])
        ok &= (p.n_real == n) == (comm.rank == target)
        ok &= (p.n_real == 0) == (comm.rank != target)
        ok &= in_own_slab(comm, p, decomp)
        allg = gather(comm, p, ("gid",))["gid"]
        ok &= np.array_equal(np.sort(allg), np.arange(n))
        lo, hi = decomp.slab(nxt)  # move everything into the next target's slab
        p.real("x")[:, 0] = lo + (hi - lo) * rng.random(p.n_real)
    assert_everywhere(comm, ok, "empty-rank round trip failed")

    # nobody has anything
    empty = Particles(2)
    assert migrate(comm, empty, domain, decomp) == 0
    halo.build(empty)
    assert empty.n == 0


def test_rebalance_with_new_decomposition():
    """Migrate to a balanced decomposition made from the current state, and
    back to the uniform one: gid set preserved, everyone in its slab."""
    comm = world()
    domain = Domain((0.0, 0.0), (3.0, 1.0), (True, True))
    uni = SlabDecomposition.uniform(domain, comm.size)
    n = 3000
    rng = np.random.default_rng(29)
    x = np.column_stack([3.0 * rng.random(n) ** 2, rng.random(n)])  # quartiles wider than min_width
    data = {"gid": np.arange(n, dtype=np.int64), "x": x}
    p = new_particles(2, data, uni.owner(x[:, 0]) == comm.rank)
    bal = SlabDecomposition.balanced(comm, domain, p.real("x")[:, 0], min_width=0.1)
    bal = SlabDecomposition.from_dict(comm.bcast(bal.to_dict()))  # as after a checkpoint
    ok = True
    for d in (bal, uni, bal):
        migrate(comm, p, domain, d)
        ok &= in_own_slab(comm, p, d)
        ok &= np.array_equal(np.sort(gather(comm, p, ("gid",))["gid"]), np.arange(n))
    assert_everywhere(comm, ok, "rebalancing lost or misplaced particles")
    assert imbalance(comm, p.n_real) < 1.1
