"""Inflow on several ranks creates the same particles as on one.

The slabs are cut across the buffer (parallel.axis 0 and a buffer spanning the
slab face), so every new layer is split between the ranks: each rank creates
only the particles it owns, from the same global counter.  Every rank also
runs the serial reference on COMM_SELF; the states are compared by global id.
"""
from __future__ import annotations

import copy

import numpy as np
import pytest
from mpi4py import MPI

from psph.config import validate
from psph.parallel.comm import Comm
from psph.simulation import Simulation

pytestmark = pytest.mark.mpi
DX = 1.0e-3
U = 0.2
STEPS = 120  # a layer every 25 steps


def scene() -> dict:
    W, H = 0.02, 0.03
    return {
        "name": "inflow_ranks", "dim": 2,
        "domain": {"lo": [0.0, 0.0], "hi": [W, H]},
        "resolution": {"dx": DX},
        "phases": {"water": {"rho0": 1000.0, "mu": 1.0e-3}},
        "eos": {"velocity_scale": U, "mach": 0.1},
        "density": {"method": "continuity"},
        "fluid": [{"shape": {"all": True}, "phase": "water"}],
        "walls": [{"faces": ["x-", "x+", "y-"]}],
        "inflow": [{"shape": {"box": {"lo": [0.004, 0.0], "hi": [0.016, 0.005]}}, "direction": "y+",
                    "phase": "water", "velocity": U}],
        "outflow": [{"shape": {"box": {"lo": [0.0, 0.025], "hi": [W, H]}}, "direction": "y+",
                     "velocity": 0.12}],
        "time": {"end": 1.0},
        "parallel": {"axis": 0, "rebalance_every": 0},
    }


def _run(comm: Comm) -> dict:
    sim = Simulation(validate(copy.deepcopy(scene())), comm)
    for _ in range(STEPS):
        sim.advance(1.0)
    P = sim.P
    parts = {k: np.concatenate(comm.allgather(P.real(k).copy())) for k in ("gid", "x", "v", "zone")}
    order = np.argsort(parts["gid"])
    out = {k: v[order] for k, v in parts.items()}
    out["state"] = sim.open_bc.state_dict()
    out["n_removed"] = sim.n_removed
    out["mass_out"] = sim.mass_out
    out["decomp"] = sim.decomp.bounds.copy()
    return out


def test_inflow_creates_the_same_particles_on_any_rank_count():
    world = Comm(MPI.COMM_WORLD)
    par = _run(world)
    ref = _run(Comm(MPI.COMM_SELF))
    # the buffer straddles a slab face (else the test would not test the split)
    if world.size > 1:
        faces = par["decomp"][1:-1]
        assert np.any((faces > 0.004) & (faces < 0.016)), faces
    ok = np.array_equal(par["gid"], ref["gid"])
    dx = float(np.abs(par["x"] - ref["x"]).max()) if ok else np.inf
    dv = float(np.abs(par["v"] - ref["v"]).max()) if ok else np.inf
    zone = ok and np.array_equal(par["zone"], ref["zone"])
    a, b = par["state"], ref["state"]
    # counters exact; the advance since the last layer to round-off (dt is a reduction)
    same_state = (a["next_gid"] == b["next_gid"] and a["n_created"] == b["n_created"]
                  and [f["layers"] for f in a["inflow"]] == [f["layers"] for f in b["inflow"]]
                  and all(abs(f["advance"] - g["advance"]) < 1e-12 for f, g in zip(a["inflow"], b["inflow"]))
                  and abs(a["mass_in"] - b["mass_in"]) < 1e-12 * b["mass_in"])
    res = world.mpi.allgather((ok, dx, dv, zone, same_state, par["n_removed"], ref["n_removed"],
                               par["mass_out"], ref["mass_out"]))
    for r, (o, ex, ev, z, st, nr_p, nr_r, mo_p, mo_r) in enumerate(res):
        assert o, f"rank {r}: the set of global ids differs"
        assert ex < 1e-12 and ev < 1e-10, (r, ex, ev)
        assert z, f"rank {r}: zone tags differ"
        assert st, f"rank {r}: inflow state (counter, advance) differs"
        assert nr_p == nr_r and abs(mo_p - mo_r) < 1e-12 * max(mo_r, 1.0), (r, nr_p, nr_r)
    assert ref["state"]["n_created"] >= 3 * 12  # layers were made (12 particles each)
    assert ref["n_removed"] > 0  # and the outlet removed some
