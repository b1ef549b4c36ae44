"""Halo exchange on whatever rank count the test runs (1, 2, 3, 4).

Every rank gathers all real particles (fine at test sizes) and checks its own
ghost section against brute force:

* exactness: the set of (gid, periodic shift) ghosts equals the set of images
  that lie in this rank's box grown by `radius` on every axis (the per-axis
  criterion the halo implements), minus this rank's own real particles.  This
  gives both "every neighbour within radius is there, corners included" and
  "nothing farther is sent", and the key set rules out duplicates;
* every field of a ghost equals its owner's, x equals owner x + shift exactly;
* refresh of 'v' and of 'x' after the owners change them.

Assertions are combined over ranks before raising, so a failure on one rank
fails all of them instead of leaving the others in a collective (no hang).
"""
from __future__ import annotations

import itertools

import numpy as np
import pytest
from mpi4py import MPI

from psph.domain import Domain
from psph.parallel.comm import Comm
from psph.parallel.decomposition import SlabDecomposition
from psph.parallel.halo import Halo
from psph.state import CORE_FIELDS, FieldSpec, Particles

pytestmark = pytest.mark.mpi

EXTRA_FIELDS = (
    FieldSpec("C", np.dtype(np.float32), 0, "", "colour, a float32 field"),
    FieldSpec("tag", np.dtype(np.int32), 2, "", "two int32 components"),
)


# ---------------------------------------------------------------- helpers
def world() -> Comm:
    return Comm(MPI.COMM_WORLD)


def assert_everywhere(comm: Comm, ok: bool, msg: str = "") -> None:
    """Raise on every rank if the check failed on any rank."""
    results = comm.mpi.allgather((bool(ok), "" if ok else msg))
    bad = [(r, m) for r, (o, m) in enumerate(results) if not o]
    assert not bad, f"failed on ranks: {bad}"


def global_set(domain: Domain, n: int, seed: int, cluster: bool = False) -> dict:
    """The same random global particle set on every rank (fields are
    functions of gid, so the owner's values are known everywhere)."""
    rng = np.random.default_rng(seed)
    lo, L = np.asarray(domain.lo), domain.length
    u = rng.random((n, domain.dim))
    if cluster:  # denser towards the low end of axis 0 (uneven slabs)
        u[:, 0] = u[:, 0] ** 2
    x = lo + u * L
    gid = rng.permutation(n).astype(np.int64) + 1000  # ids not equal to slots
    return {
        "gid": gid,
        "x": x,
        "v": rng.standard_normal((n, domain.dim)),
        "m": 1.0 + 0.001 * gid,
        "rho": 1000.0 + gid % 17,
        "p": -1.0 * gid,
        "kind": (gid % 2).astype(np.int8),
        "phase": (gid % 3).astype(np.int8),
        "C": np.sin(gid).astype(np.float32),
        "tag": np.stack([gid % 7, gid % 11], axis=1).astype(np.int32),
    }


def local_particles(comm: Comm, domain: Domain, decomp: SlabDecomposition, g: dict) -> Particles:
    mine = decomp.owner(g["x"][:, decomp.axis]) == comm.rank
    p = Particles(domain.dim, capacity=64, fields=CORE_FIELDS + EXTRA_FIELDS)
    p.add_real({k: v[mine] for k, v in g.items()}, int(mine.sum()))
    return p


def gather_real(comm: Comm, p: Particles) -> tuple[dict, np.ndarray]:
    """All ranks' real particles, indexed by gid - min over a dense table, and
    the owner rank of each gid."""
    parts = comm.mpi.allgather({k: p.real(k).copy() for k in p.field_names()})
    allp = {k: np.concatenate([q[k] for q in parts]) for k in parts[0]}
    owner = np.concatenate([np.full(q["gid"].size, r) for r, q in enumerate(parts)])
    return allp, owner


def by_gid(allp: dict, gids: np.ndarray, name: str) -> np.ndarray:
    order = np.argsort(allp["gid"])
    pos = np.searchsorted(allp["gid"], gids, sorter=order)
    return allp[name][order[pos]]


def shifts(domain: Domain) -> np.ndarray:
    """All image shifts (in units of L) allowed by the periodic axes."""
    per_axis = [(-1, 0, 1) if domain.periodic[a] else (0,) for a in range(domain.dim)]
    return np.array(list(itertools.product(*per_axis)), dtype=np.int64)


def ghost_keys(domain: Domain, p: Particles, allp: dict) -> tuple[np.ndarray, bool]:
    """(gid, s_0..s_d) for every ghost; s from the offset to its owner, and a
    flag saying that x == owner x + s*L holds exactly."""
    gids = p.ghost("gid")
    xo = by_gid(allp, gids, "x")
    L = domain.length
    s = np.rint((p.ghost("x") - xo) / L).astype(np.int64)
    exact = np.array_equal(p.ghost("x"), xo + s * L)
    return np.column_stack([gids, s]), exact


def expected_keys(domain: Domain, halo: Halo, allp: dict, owner: np.ndarray, rank: int) -> np.ndarray:
    """Images inside the box grown by radius (closed below, open above, as the
    strict criteria x < lo + r / x >= hi - r imply), minus own real particles."""
    lo, hi = halo.local_box()
    r = halo.radius
    L = domain.length
    keys = []
    for s in shifts(domain):
        y = allp["x"] + s * L
        inside = np.all((y >= lo - r) & (y < hi + r), axis=1)
        if not s.any():
            inside &= owner != rank
        g = allp["gid"][inside]
        keys.append(np.column_stack([g, np.tile(s, (g.size, 1))]))
    return np.concatenate(keys) if keys else np.zeros((0, domain.dim + 1), np.int64)


def rows(a: np.ndarray) -> set:
    return set(map(tuple, a.tolist()))


def check_ghosts(comm: Comm, domain: Domain, halo: Halo, p: Particles) -> np.ndarray:
    allp, owner = gather_real(comm, p)
    keys, exact = ghost_keys(domain, p, allp)
    want = expected_keys(domain, halo, allp, owner, comm.rank)
    n_unique = len(rows(keys))
    assert_everywhere(comm, n_unique == keys.shape[0], f"{keys.shape[0] - n_unique} duplicate ghosts")
    assert_everywhere(comm, exact, "ghost x != owner x + shift")
    missing, extra = rows(want) - rows(keys), rows(keys) - rows(want)
    assert_everywhere(comm, not missing, f"{len(missing)} missing ghosts, e.g. {sorted(missing)[:3]}")
    assert_everywhere(comm, not extra, f"{len(extra)} unneeded ghosts, e.g. {sorted(extra)[:3]}")
    for name in p.field_names():
        if name == "x":
            continue
        same = np.array_equal(p.ghost(name), by_gid(allp, p.ghost("gid"), name))
        assert_everywhere(comm, same, f"ghost field {name} differs from the owner's")
    return keys


CASES = [
    # (lo, hi, periodic, decomposition axis or None, clustered/balanced)
    ((0.0, 0.0), (2.0, 1.0), (True, True), None, False),
    ((0.0, 0.0), (2.0, 1.0), (True, False), None, True),
    ((0.0, 0.0), (2.0, 1.0), (False, True), None, False),
    ((0.0, 0.0, 0.0), (1.2, 0.6, 0.5), (True, True, True), None, False),
    ((0.0, -0.3, 0.0), (0.6, 0.9, 0.5), (True, True, False), 1, False),
    ((0.0, 0.0, 0.0), (1.2, 0.6, 0.5), (False, False, True), None, True),
]


def make_case(comm, lo, hi, periodic, axis, balanced, n, seed=1):
    domain = Domain(lo, hi, periodic)
    radius = 0.12
    g = global_set(domain, n, seed, cluster=balanced)
    if balanced:
        ax = 0 if axis is None else axis
        mine_now = np.arange(n) % comm.size == comm.rank  # any split works for balanced()
        decomp = SlabDecomposition.balanced(comm, domain, g["x"][mine_now, ax], axis=axis, min_width=radius)
    else:
        decomp = SlabDecomposition.uniform(domain, comm.size, axis)
    p = local_particles(comm, domain, decomp, g)
    return domain, decomp, Halo(comm, domain, decomp, radius), p


# ------------------------------------------------------------------ tests
@pytest.mark.parametrize("lo,hi,periodic,axis,balanced", CASES)
def test_build_is_exact_and_refresh_follows_owners(lo, hi, periodic, axis, balanced):
    comm = world()
    n = 700 if len(lo) == 2 else 1200
    domain, decomp, halo, p = make_case(comm, lo, hi, periodic, axis, balanced, n)
    halo.build(p)
    keys = check_ghosts(comm, domain, halo, p)

    # plan bookkeeping: ghosts are exactly the plan's receive slots, in order
    start = p.n_real
    for ex in halo.plan:
        assert ex.recv_start == start
        start += ex.n_recv
    assert start == p.n
    remote_recv = sum(ex.n_recv for ex in halo.plan if not ex.local)
    assert_everywhere(comm, comm.sum(halo.n_sent) == comm.sum(remote_recv), "n_sent != remote receives")
    if comm.size == 1:
        assert halo.n_sent == 0 and halo.bytes_sent == 0  # self images are local copies

    # refresh v: the owners change it, the ghosts follow
    g_real = p.real("gid")
    p.real("v")[:] = np.cos(g_real)[:, None] * np.arange(1, domain.dim + 1)
    m_before = p.ghost("m").copy()
    x_before = p.ghost("x").copy()
    halo.refresh(p, ["v"])
    gh = p.ghost("gid")
    want_v = np.cos(gh)[:, None] * np.arange(1, domain.dim + 1)
    assert_everywhere(comm, np.array_equal(p.ghost("v"), want_v), "refreshed v differs")
    assert_everywhere(comm, np.array_equal(p.ghost("m"), m_before), "refresh touched m")
    assert_everywhere(comm, np.array_equal(p.ghost("x"), x_before), "refresh of v touched x")

    # refresh x: ghost x = owner's new x + the same shift as at build
    x_real0 = p.real("x").copy()
    p.real("x")[:] += 1e-3 * np.sin(g_real)[:, None]
    halo.refresh(p, ["x"])
    allp, _ = gather_real(comm, p)
    want_x = by_gid(allp, gh, "x") + keys[:, 1:] * domain.length
    assert_everywhere(comm, np.array_equal(p.ghost("x"), want_x), "refreshed x != owner x + shift")

    # several fields in one message; a build from the original positions
    # reproduces the original ghosts in the same slots (deterministic order)
    halo.refresh(p, ["rho", "C", "tag"])
    p.real("x")[:] = x_real0
    halo.build(p)
    same = p.n_ghost == gh.size and np.array_equal(p.ghost("gid"), gh) and np.array_equal(p.ghost("x"), x_before)
    assert_everywhere(comm, same, "rebuild from the same state gave different ghosts")


def test_particles_slightly_outside_their_slab():
    """Particles moved (by < skin/2 per axis) after migration, not migrated
    again: every neighbour within the support radius is still a ghost."""
    comm = world()
    domain = Domain((0.0, 0.0), (2.0, 1.0), (True, True))
    support, skin = 0.1, 0.04
    g = global_set(domain, 700, seed=5)
    decomp = SlabDecomposition.uniform(domain, comm.size)
    p = local_particles(comm, domain, decomp, g)
    rng = np.random.default_rng(100 + comm.rank)
    p.real("x")[:] += rng.uniform(-0.49 * skin, 0.49 * skin, size=p.real("x").shape)  # no wrap
    halo = Halo(comm, domain, decomp, support + skin)
    halo.build(p)

    allp, owner = gather_real(comm, p)
    keys, exact = ghost_keys(domain, p, allp)
    assert_everywhere(comm, exact, "ghost x != owner x + shift")
    assert_everywhere(comm, len(rows(keys)) == keys.shape[0], "duplicate ghosts")
    xr = p.real("x")
    need = set()
    for s in shifts(domain):
        y = allp["x"] + s * domain.length
        cand = ~((owner == comm.rank) & (not s.any()))
        if xr.shape[0]:
            d2 = ((y[cand, None, :] - xr[None, :, :]) ** 2).sum(-1)
            near = np.flatnonzero(cand)[(d2 < support**2).any(axis=1)]
            need |= {(int(gid),) + tuple(int(v) for v in s) for gid in allp["gid"][near]}
    missing = need - rows(keys)
    assert_everywhere(comm, not missing, f"{len(missing)} neighbours within support missing")


def test_empty_ranks_build_and_refresh():
    """All particles inside slab 0: the other ranks have no real particles
    (and on a non-periodic axis receive nothing from most neighbours)."""
    comm = world()
    domain = Domain((0.0, 0.0), (2.0, 1.0), (True, True))
    decomp = SlabDecomposition.uniform(domain, comm.size)
    g = global_set(domain, 300, seed=7)
    g["x"][:, 0] = decomp.bounds[0] + g["x"][:, 0] / 2.0 * (decomp.bounds[1] - decomp.bounds[0])
    p = local_particles(comm, domain, decomp, g)
    assert_everywhere(comm, (p.n_real == 0) == (comm.rank > 0), "particles not all on rank 0")
    halo = Halo(comm, domain, decomp, 0.12)
    halo.build(p)
    check_ghosts(comm, domain, halo, p)
    p.real("v")[:] = 3.0
    halo.refresh(p, ["v", "x"])
    assert_everywhere(comm, np.all(p.ghost("v") == 3.0), "refresh on sparse ranks")


def test_no_particles_at_all():
    comm = world()
    domain = Domain((0.0, 0.0, 0.0), (1.2, 0.6, 0.5), (True, True, True))
    decomp = SlabDecomposition.uniform(domain, comm.size)
    p = Particles(3, fields=CORE_FIELDS + EXTRA_FIELDS)
    halo = Halo(comm, domain, decomp, 0.1)
    halo.build(p)
    halo.refresh(p, ["x", "v", "tag"])
    assert p.n == 0 and p.n_real == 0
    assert all(ex.n_recv == 0 and ex.n_send == 0 for ex in halo.plan)
