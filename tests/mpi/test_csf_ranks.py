"""Surface tension (interface.model: csf) on several ranks equals the serial run.

The colour gradient of pass 1 is refreshed on the ghosts (MPI halo copies and
periodic images) before pass 2 reads it; a missing or stale refresh shows up
here as a difference between P ranks and one.  Every rank also runs the serial
reference on COMM_SELF; the states are compared by global id.
"""
from __future__ import annotations

import numpy as np
import pytest
from mpi4py import MPI

from psph.config import validate
from psph.parallel.comm import Comm
from psph.simulation import Simulation
from psph.validate.cases import CASES

pytestmark = pytest.mark.mpi
STEPS = 40


def _run(comm: Comm, form: str, extra: dict | None = None) -> dict:
    extra = dict(extra or {})
    shift = extra.pop("shift", None)
    raw = CASES["static_drop"].build(12, {"end": 1.0, "form": form, **extra})
    if shift is not None:  # off the lattice's symmetry centre: the curvature form's net force is not 0
        circle = {"circle": {"center": [0.5 + shift[0], 0.5 + shift[1]], "radius": 0.25}}
        raw["fluid"][0]["shape"] = {"difference": [{"all": True}, circle]}
        raw["fluid"][1]["shape"] = circle
    return _stepped_state(comm, raw, ("gid", "x", "v", "p", "cn"))


def _stepped_state(comm: Comm, raw: dict, keys) -> dict:
    """The fields `keys` of all ranks' real particles after STEPS steps, ordered by global id."""
    sim = Simulation(validate(raw), comm)
    for _ in range(STEPS):
        sim.advance(1.0)
    P = sim.P
    parts = {k: np.concatenate(comm.allgather(P.real(k).copy())) for k in keys}
    order = np.argsort(parts["gid"])
    return {k: v[order] for k, v in parts.items()}


@pytest.mark.parametrize("form, extra", [
    ("stress", None),
    ("curvature", None),
    # off-centre: the zero net force (the default with this form) sums the net force over the
    # ranks (an Allreduce) before it takes it back; and without it
    ("curvature", {"shift": (0.013, 0.007)}),
    ("curvature", {"shift": (0.013, 0.007), "zero_net_force": "0"}),
    # the two-width curvature: its interface rows at the wider support, whose ghosts the halo
    # must reach, and a second colour gradient ("cn2") refreshed there
    ("curvature", {"shift": (0.013, 0.007), "curvature_widths": "1.5,2.2"}),
    # the artificial stress reads p and the normal on ghosts (p_b low enough that it acts)
    ("stress", {"artificial_stress": 0.3, "pb_factor": 0.25}),
    # the smoothed normal reads the colour gradient on ghosts, and its own result ("cs") is
    # refreshed before the stress reads it there (quintic kernel, as the cases use it with)
    ("stress", {"normal_smoothing": 1, "kernel": "quintic_spline", "h_factor": 1.725}),
    # the smoothed colour (the default, one pass) is refreshed on ghosts after each pass;
    # two passes read the first pass's result there, and 0 is the sharp colour
    ("stress", {"colour_smoothing": 2}),
    ("stress", {"colour_smoothing": 0}),
])
def test_csf_same_state_on_any_rank_count(form, extra):
    world = Comm(MPI.COMM_WORLD)
    par = _run(world, form, extra)
    ref = _run(Comm(MPI.COMM_SELF), form, extra)
    ok = np.array_equal(par["gid"], ref["gid"])
    dx = float(np.abs(par["x"] - ref["x"]).max())
    dv = float(np.abs(par["v"] - ref["v"]).max())
    dp = float(np.abs(par["p"] - ref["p"]).max())
    vmax = float(np.abs(ref["v"]).max())
    res = world.mpi.allgather((ok, dx, dv, dp, vmax))
    for r, (o, ex, ev, ep, vm) in enumerate(res):
        assert o, f"rank {r}: the set of global ids differs"
        # round-off only (summation order differs between rank counts)
        assert ex < 1e-12 and ev < 1e-10 * max(vm, 1.0) and ep < 1e-9, (r, ex, ev, ep)
        assert vm > 1e-4  # the capillary force really moved the particles


def _run_on_wall(comm: Comm, form: str) -> dict:
    """The csf contact angle (psph/physics/csf.py (1w), (3m)): the 2D cap on a wall of
    scripts/sessile_bubble2d.yaml at equal densities, set at 60 degrees; the wall normals
    read wall neighbours on ghosts, and the turned normal is refreshed there."""
    from pathlib import Path

    import yaml

    from psph.config import apply_override

    raw = yaml.safe_load((Path(__file__).resolve().parents[2] / "scripts" / "sessile_bubble2d.yaml").read_text())
    for o in ("interface.model=csf", f"interface.form={form}", "interface.contact_angle=60",
              "interface.zero_net_force=false", "phases.air.rho0=1000.0", "phases.air.mu=1.0e-3",
              "resolution.dx=2.5e-4", "eos.background_pressure=300.0", "output.snapshot_every=1.0",
              "diagnostics.bubbles.enabled=false"):
        apply_override(raw, o)
    return _stepped_state(comm, raw, ("gid", "x", "v", "p", "kind"))


@pytest.mark.parametrize("form", ["stress", "curvature"])
def test_csf_contact_angle_same_state_on_any_rank_count(form):
    world = Comm(MPI.COMM_WORLD)
    par = _run_on_wall(world, form)
    ref = _run_on_wall(Comm(MPI.COMM_SELF), form)
    fl = ref["kind"] == 0
    ok = np.array_equal(par["gid"], ref["gid"])
    dx = float(np.abs(par["x"][fl] - ref["x"][fl]).max())
    dv = float(np.abs(par["v"][fl] - ref["v"][fl]).max())
    vmax = float(np.abs(ref["v"][fl]).max())
    res = world.mpi.allgather((ok, dx, dv, vmax))
    for r, (o, ex, ev, vm) in enumerate(res):
        assert o, f"rank {r}: the set of global ids differs"
        assert ex < 1e-12 and ev < 1e-10 * max(vm, 1e-3), (r, ex, ev)
        assert vm > 1e-5  # the capillary force really moved the particles
