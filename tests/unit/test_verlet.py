"""Neighbour-list (Verlet) reuse across steps (psph/solver.py, issue 8).

The list and the ghosts persist while no particle moved more than half the
skin since the build; between builds the ghosts are refreshed.  Against a run
that rebuilds every step the state must agree to round-off (the pairs are
summed in another order), a displacement beyond skin/2 or a change of the
particle set must trigger a rebuild, and `restore_build` (restart) must give
back the very list of the run that wrote the checkpoint.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from psph.config import load
from psph.parallel.comm import world
from psph.simulation import Simulation
from psph.solver import Solver
from psph.state import Particles

ROOT = Path(__file__).resolve().parents[2]
SCENE = ROOT / "tests" / "data" / "rank_check.yaml"
STEPS = 40


def _sim(**parallel) -> Simulation:
    cfg = load(str(SCENE), overrides=[f"parallel.{k}={v}" for k, v in parallel.items()])
    return Simulation(cfg, world())


def _state(sim: Simulation) -> dict:
    P = sim.P
    o = np.argsort(P.real("gid"))
    x = P.real("x")[o].copy()
    sim.domain.wrap(x)
    return {"gid": P.real("gid")[o], "x": x, "v": P.real("v")[o], "rho": P.real("rho")[o]}


def _always_rebuild(sim: Simulation) -> None:
    orig = sim.solver.needs_rebuild
    sim.solver.needs_rebuild = lambda P, dt=0.0: orig(P, dt) or True


def test_reuse_equals_rebuild_every_step():
    reuse, fresh = _sim(), _sim()
    _always_rebuild(fresh)
    for _ in range(STEPS):
        reuse.advance(100.0)
        fresh.advance(100.0)
    a, b = _state(reuse), _state(fresh)
    assert np.array_equal(a["gid"], b["gid"])
    L, U, rho0 = 2.0, 0.1, 1000.0
    dx = np.abs(a["x"] - b["x"]).max() / L
    dv = np.abs(a["v"] - b["v"]).max() / U
    drho = np.abs(a["rho"] - b["rho"]).max() / rho0
    # round-off only (the same tolerance as between rank counts)
    assert dx < 1e-10 and dv < 1e-10 and drho < 1e-10, (dx, dv, drho)
    assert np.abs(a["v"]).max() > 0.01  # the flow moved
    st, sf = reuse.solver.rebuild_stats(), fresh.solver.rebuild_stats()
    assert st["steps"] == sf["steps"] == STEPS
    assert sf["builds"] == STEPS
    assert st["builds"] + st["inner_rebuilds"] < STEPS / 2, st  # the list really was reused
    assert st["steps_per_build"] == pytest.approx(STEPS / (st["builds"] + st["inner_rebuilds"]))


def test_rebuild_when_displacement_exceeds_half_skin():
    sim = _sim()
    sim.advance(100.0)  # builds
    s, P = sim.solver, sim.P
    assert not s.needs_rebuild(P, 0.0)
    x0 = P.real("x").copy()
    e = np.zeros(P.dim)
    e[0] = 1.0
    P.real("x")[3] = x0[3] + (0.49 * s.model.skin) * e - (P.real("x")[3] - s.x_build[3])
    assert not s.needs_rebuild(P, 0.0)
    P.real("x")[3] = s.x_build[3] + (0.51 * s.model.skin) * e
    assert s.needs_rebuild(P, 0.0)
    # the look-ahead: 0.49 skin now, plus 0.75 dt |v| on the way to the corrector
    P.real("x")[3] = s.x_build[3] + (0.49 * s.model.skin) * e
    v = np.linalg.norm(P.real("v")[3])
    assert s.needs_rebuild(P, 0.1 * s.model.skin / max(v, 1e-30))
    P.real("x")[:] = x0


def test_rebuild_when_the_particle_set_changes():
    sim = _sim()
    sim.advance(100.0)
    s, P = sim.solver, sim.P
    assert not s.list_invalid(P) and not s.needs_rebuild(P, 0.0)
    P.keep_real(np.arange(P.n_real))  # same particles, but the ghosts are dropped
    assert s.list_invalid(P) and s.needs_rebuild(P, 0.0)
    sim.advance(100.0)
    assert s.rebuild_stats()["builds"] == 2


def test_rebuild_inside_a_step_forces_one_at_the_next():
    sim = _sim()
    sim.advance(100.0)
    s, P = sim.solver, sim.P
    P.real("x")[0] += 0.6 * s.model.skin
    s.refresh_positions(P)  # the corrector's check
    assert s.n_rebuilds == 1
    assert s.list_invalid(P) and s.needs_rebuild(P, 0.0)
    assert s.build_positions(P) is None  # a checkpoint now asks for a fresh build


def test_counters_and_report_line():
    from psph.run import rebuild_summary

    sim = _sim()
    for _ in range(10):
        sim.advance(100.0)
    st = sim.solver.rebuild_stats()
    assert st["steps"] == 10 and 1 <= st["builds"] <= 10
    line = rebuild_summary(st)
    assert "steps per build" in line and f"in {st['steps']} steps" in line
    sim.solver.reset_counters()
    assert sim.solver.rebuild_stats()["steps"] == 0


def _copy_real(P: Particles) -> Particles:
    Q = Particles(P.dim, fields=list(P.specs.values()))
    Q.add_real({nm: P.real(nm).copy() for nm in P.field_names()}, P.n_real)
    return Q


def test_restore_build_gives_the_same_list():
    sim = _sim()
    for _ in range(STEPS // 4):
        sim.advance(100.0)
    s = sim.solver
    xb = s.build_positions(sim.P)
    if xb is None:  # (the next step rebuilds: take one more)
        sim.advance(100.0)
        xb = s.build_positions(sim.P)
    assert xb is not None
    assert np.abs(sim.P.real("x") - xb).max() > 0.0  # the particles moved since the build
    Q = _copy_real(sim.P)
    other = Solver(sim.model, sim.comm, sim.domain, sim.decomp, sim.has_walls)
    other.restore_build(Q, xb.copy())
    assert np.array_equal(other.offsets, s.offsets) and np.array_equal(other.nbr, s.nbr)
    assert np.array_equal(Q.real("x"), sim.P.real("x"))  # current positions are back
    assert Q.n == sim.P.n and np.array_equal(Q.ghost("gid"), sim.P.ghost("gid"))
    other.begin_step(Q, rebuild=False)
    sim.solver.begin_step(sim.P, rebuild=False)
    for nm in s.step_refresh:
        assert np.array_equal(Q.ghost(nm), sim.P.ghost(nm)), nm


def test_wrapped_positions_restores_bit_for_bit():
    sim = _sim()
    P = sim.P
    P.real("x")[0, 0] = sim.domain.hi[0] + 0.01  # strayed over the periodic face
    x = P.real("x").copy()
    with sim.wrapped_positions():
        assert (P.real("x")[:, 0] < sim.domain.hi[0]).all()
    assert np.array_equal(P.real("x"), x)
