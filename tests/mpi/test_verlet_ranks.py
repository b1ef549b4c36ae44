"""Neighbour-list reuse on several ranks (psph/solver.py, issue 8).

With the list and the ghosts (halo copies across the slab faces, periodic
images across the seam) kept over several steps, particles stray up to half
the skin out of their slab before the next rebuild migrates them.  The state
must equal a run that rebuilds every step to round-off, the rebuild decision
must be the same on every rank (it is collective), and the serial reference
run on COMM_SELF must agree as well.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from mpi4py import MPI

from psph.config import load
from psph.parallel.comm import Comm
from psph.simulation import Simulation

pytestmark = pytest.mark.mpi
ROOT = Path(__file__).resolve().parents[2]
SCENE = ROOT / "tests" / "data" / "rank_check.yaml"
STEPS = 40


def _run(comm: Comm, rebuild_every_step: bool):
    sim = Simulation(load(str(SCENE)), comm)
    if rebuild_every_step:
        orig = sim.solver.needs_rebuild
        sim.solver.needs_rebuild = lambda P, dt=0.0: orig(P, dt) or True
    strayed = 0
    for _ in range(STEPS):
        sim.advance(100.0)
        lo, hi = sim.decomp.slab(comm.rank)
        xa = sim.P.real("x")[:, sim.decomp.axis]
        strayed += int(((xa < lo) | (xa >= hi)).sum())
    P = sim.P
    x = P.real("x").copy()
    sim.domain.wrap(x)
    parts = {"gid": P.real("gid"), "x": x, "v": P.real("v"), "rho": P.real("rho")}
    parts = {k: np.concatenate(comm.allgather(v.copy())) for k, v in parts.items()}
    o = np.argsort(parts["gid"])
    return {k: v[o] for k, v in parts.items()}, sim.solver.rebuild_stats(), comm.sum(strayed)


def _close(a, b):
    L, U, rho0 = 2.0, 0.1, 1000.0
    return (np.array_equal(a["gid"], b["gid"]), float(np.abs(a["x"] - b["x"]).max()) / L,
            float(np.abs(a["v"] - b["v"]).max()) / U, float(np.abs(a["rho"] - b["rho"]).max()) / rho0)


def test_reuse_on_two_ranks_equals_rebuild_and_serial():
    world = Comm(MPI.COMM_WORLD)
    reuse, st, strayed = _run(world, False)
    fresh, sf, _ = _run(world, True)
    serial, _, _ = _run(Comm(MPI.COMM_SELF), False)
    checks = [_close(reuse, fresh), _close(reuse, serial)]
    stats = world.mpi.allgather(st)
    for r, s in enumerate(stats):
        assert s == stats[0], f"rank {r}: the rebuild decisions differ between ranks: {stats}"
    for ok, dx, dv, drho in checks:
        assert ok, "the set of global ids differs"
        # round-off only (the tolerance of the rank-count comparison)
        assert dx < 1e-10 and dv < 1e-10 and drho < 1e-10, (dx, dv, drho)
    assert sf["builds"] == STEPS
    assert st["builds"] + st["inner_rebuilds"] < STEPS / 2, st  # reused
    assert strayed > 0  # particles really were outside their slab between builds
    assert np.abs(reuse["v"]).max() > 0.01
