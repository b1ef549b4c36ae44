"""Periodic images on one rank (COMM_SELF): the halo is then only the
periodic-image provider, with self exchanges as local copies (no MPI)."""
from __future__ import annotations

import itertools

import numpy as np
import pytest
from mpi4py import MPI

from psph.domain import Domain
from psph.parallel.comm import Comm
from psph.parallel.decomposition import SlabDecomposition
from psph.parallel.halo import Halo
from psph.state import Particles

RADIUS = 0.1


def make(periodic, n=400, seed=2, corners=True):
    domain = Domain((0.0, 0.0), (1.0, 0.7), periodic)
    rng = np.random.default_rng(seed)
    x = rng.random((n, 2)) * domain.length
    if corners:  # one particle in every corner, so corner images must exist
        e = 0.02
        x[:4] = [[e, e], [1 - e, e], [e, 0.7 - e], [1 - e, 0.7 - e]]
    p = Particles(2, capacity=16)
    p.add_real({"gid": np.arange(n) * 3 + 5, "x": x, "v": rng.standard_normal((n, 2)),
                "m": rng.random(n), "phase": (np.arange(n) % 2).astype(np.int8)}, n)
    comm = Comm(MPI.COMM_SELF)
    decomp = SlabDecomposition.uniform(domain, 1)
    return domain, p, Halo(comm, domain, decomp, RADIUS)


def ghost_keys(domain, p):
    """(slot of the source real particle, s0, s1) per ghost, via gid."""
    src = np.searchsorted(p.real("gid"), p.ghost("gid"))
    assert np.array_equal(p.real("gid")[src], p.ghost("gid"))
    s = np.rint((p.ghost("x") - p.real("x")[src]) / domain.length).astype(int)
    assert np.array_equal(p.ghost("x"), p.real("x")[src] + s * domain.length)
    return src, s


def brute_force_images(domain, p, radius):
    """All images (slot, s) != (slot, 0) within Euclidean `radius` of some real particle."""
    x = p.real("x")
    L = domain.length
    per_axis = [(-1, 0, 1) if domain.periodic[a] else (0,) for a in range(2)]
    need = set()
    for s in itertools.product(*per_axis):
        if s == (0, 0):
            continue
        y = x + np.array(s) * L
        d2 = ((y[:, None, :] - x[None, :, :]) ** 2).sum(-1)
        near = np.flatnonzero((d2 < radius**2).any(axis=1))
        need |= {(int(i),) + s for i in near}
    return need


@pytest.mark.parametrize("periodic", [(True, True), (True, False), (False, True), (False, False)])
def test_images_against_brute_force(periodic):
    domain, p, halo = make(periodic)
    halo.build(p)
    src, s = ghost_keys(domain, p)
    keys = set(zip(src.tolist(), *s.T.tolist()))
    assert len(keys) == p.n_ghost, "duplicate images"
    need = brute_force_images(domain, p, RADIUS)
    assert need <= keys, f"missing images: {sorted(need - keys)[:5]}"
    # nothing farther than needed: each image is within radius of the box on every axis
    gx = p.ghost("x")
    assert np.all(gx > np.asarray(domain.lo) - RADIUS) and np.all(gx < np.asarray(domain.hi) + RADIUS)
    # and exactly the per-axis criterion: images whose shifted position lies
    # in [lo - r, hi + r) on both axes
    per_axis = [(-1, 0, 1) if domain.periodic[a] else (0,) for a in range(2)]
    want = set()
    for sh in itertools.product(*per_axis):
        if sh == (0, 0):
            continue
        y = p.real("x") + np.array(sh) * domain.length
        inside = np.all((y >= np.asarray(domain.lo) - RADIUS) & (y < np.asarray(domain.hi) + RADIUS), axis=1)
        want |= {(int(i),) + sh for i in np.flatnonzero(inside)}
    assert keys == want
    # non-periodic axes get no images; periodic ones get corners if both are
    assert np.all(s[:, [a for a in range(2) if not periodic[a]]] == 0)
    if all(periodic):
        corner = {k for k in keys if k[1] != 0 and k[2] != 0}
        assert {(0, 1, 1), (1, -1, 1), (2, 1, -1), (3, -1, -1)} <= corner
    # all other fields copied from the source
    for name in ("gid", "v", "m", "phase"):
        assert np.array_equal(p.ghost(name), p.real(name)[src])
    # one rank: every image is a local copy, nothing goes through MPI
    assert halo.n_sent == 0 and halo.bytes_sent == 0 and halo.n_copied == p.n_ghost
    if not any(periodic):
        assert p.n_ghost == 0


def test_refresh_replays_ghosts_of_ghosts():
    domain, p, halo = make((True, True))
    halo.build(p)
    src, s = ghost_keys(domain, p)
    p.real("v")[:] *= -2.0
    p.real("x")[:] += 1e-4
    halo.refresh(p, ["v", "x"])
    assert np.array_equal(p.ghost("v"), p.real("v")[src])
    assert np.array_equal(p.ghost("x"), p.real("x")[src] + s * domain.length)
    # corner images are ghosts of ghosts: they must carry the new values too
    corner = (s[:, 0] != 0) & (s[:, 1] != 0)
    assert corner.any() and np.array_equal(p.ghost("v")[corner], p.real("v")[src[corner]])


def test_refresh_rejects_stale_plan():
    domain, p, halo = make((True, True))
    halo.build(p)
    p.add_real({"gid": np.array([10**6]), "x": np.array([[0.5, 0.3]])}, 1)
    with pytest.raises(RuntimeError, match="stale"):
        halo.refresh(p, ["v"])


def test_positions_outside_the_box_are_imaged():
    """A particle that left the periodic box (not yet wrapped) still gets its image."""
    domain, p, halo = make((True, True), n=50, corners=False)
    p.real("x")[0] = [1.0 + 0.01, 0.35]  # past hi along x
    halo.build(p)
    src, s = ghost_keys(domain, p)
    assert (0, -1, 0) in set(zip(src.tolist(), *s.T.tolist()))
