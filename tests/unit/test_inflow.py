"""Inflow buffers and outlet zones (psph/open_boundaries.py, DESIGN.md §5).

A water box with a buffer at the bottom (8 particles per layer) and an outlet
zone at the top.  The layer count is checked against Q t / (layer volume), the
ids against the counter, the buffer against its lattice, the outlet against
its mass account, and a restart (through the CLI) against an uninterrupted run.
"""
from __future__ import annotations

import copy
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from mpi4py import MPI

from psph.config import ConfigError, validate
from psph.io.snapshot import read_snapshot
from psph.parallel.comm import Comm
from psph.simulation import Simulation

ROOT = Path(__file__).resolve().parents[2]
ENV = {**os.environ, "NUMBA_NUM_THREADS": "1", "PSPH_NO_BAR": "1"}
DX = 1.0e-3
U = 0.2  # buffer speed [m/s]
N_LAYER = 8  # the buffer box is 8 dx wide
Q = U * N_LAYER * DX  # [m^2/s]


def scene(**inflow) -> dict:
    W, H = 0.02, 0.04
    inf = {"shape": {"box": {"lo": [0.006, 0.0], "hi": [0.014, 0.005]}}, "direction": "y+",
           "phase": "water", "flow_rate": Q}
    inf.update(inflow)
    return {
        "name": "inflow_test", "dim": 2,
        "domain": {"lo": [0.0, 0.0], "hi": [W, H]},
        "resolution": {"dx": DX},
        "phases": {"water": {"rho0": 1000.0, "mu": 1.0e-3}},
        "eos": {"velocity_scale": U, "mach": 0.1},
        "density": {"method": "continuity"},
        "fluid": [{"shape": {"all": True}, "phase": "water"}],
        "walls": [{"faces": ["x-", "x+", "y-"]}],
        "inflow": [inf],
        "outflow": [{"shape": {"box": {"lo": [0.0, 0.035], "hi": [W, H]}}, "direction": "y+", "flow_rate": Q}],
        "time": {"end": 1.0},
        "output": {"fields": ["gid", "x", "v", "rho", "p", "kind", "phase", "zone"]},
    }


def run(raw: dict, steps: int) -> Simulation:
    sim = Simulation(validate(copy.deepcopy(raw)), Comm(MPI.COMM_SELF))
    sim.n0 = sim.n_global()
    for _ in range(steps):
        sim.advance(1.0)
    return sim


@pytest.fixture(scope="module")
def sim():
    return run(scene(), 250)


def test_layer_count_follows_the_flow_rate(sim):
    ob = sim.open_bc
    f = ob.inflows[0]
    assert f.pattern.shape[0] == N_LAYER
    assert math.isclose(f.speed, U, rel_tol=1e-12)  # speed = Q / (N dx)
    layer_volume = N_LAYER * DX ** 2
    expected = Q * sim.t / layer_volume  # layers created by time t (the first one after dx / U)
    assert f.layers >= 3
    assert abs(f.layers - expected) < 1.0
    assert f.layers == math.floor(expected + 1e-9)
    assert ob.n_created == f.layers * N_LAYER
    # what was created is in the box (nothing of it has reached the outlet yet)
    assert sim.n_global() == sim.n0 + ob.n_created - sim.n_removed
    assert math.isclose(ob.mass_in, ob.n_created * float(f.template["m"]), rel_tol=1e-12)


def test_new_ids_are_unique_and_consecutive_from_the_counter(sim):
    ob = sim.open_bc
    gid = sim.P.real("gid")
    assert np.unique(gid).size == gid.size
    new = np.sort(gid[gid >= sim.n0])
    assert np.array_equal(new, np.arange(sim.n0, ob.next_gid))
    assert ob.next_gid == sim.n0 + ob.n_created


def test_buffer_stays_a_lattice_and_moves_at_the_prescribed_speed(sim):
    P = sim.P
    buf = P.real("zone") == 1
    x, v = P.real("x")[buf], P.real("v")[buf]
    rows = np.unique(np.round(x[:, 1] / DX, 6))
    assert np.allclose(np.diff(rows), 1.0, atol=1e-6)  # layers exactly one spacing apart
    assert all(np.count_nonzero(np.isclose(x[:, 1] / DX, r, atol=1e-6)) == N_LAYER for r in rows)
    assert np.all(x[:, 1] <= 0.005) and np.all(x[:, 1] >= 0.0)
    assert np.allclose(v, [0.0, U], atol=1e-14)
    # released particles (above the exit) are ordinary fluid and keep moving up
    gid = P.real("gid")
    released = (gid >= sim.n0) & (P.real("zone") == 0)
    assert released.any()
    assert np.all(P.real("x")[released, 1] > 0.005)


def test_outlet_moves_and_removes_with_mass_accounted():
    sim = run(scene(), 260)
    P = sim.P
    out = P.real("zone") == -1
    assert out.any()
    u_out = Q / 0.02  # Q / the zone's width
    assert np.allclose(P.real("v")[out], [0.0, u_out], atol=1e-14)
    assert sim.n_removed > 0
    m = P.real("m")[P.real("kind") == 0]
    assert math.isclose(sim.mass_out, sim.n_removed * float(m[0]), rel_tol=1e-9)  # equal masses here
    total = float(m.sum()) + sim.mass_out - sim.open_bc.mass_in
    initial = sim.n_fluid0 * float(m[0])
    assert math.isclose(total, initial, rel_tol=1e-12)


def test_ramp_delays_the_layers_by_half_the_ramp_time():
    tau = 0.01
    sim = run(scene(ramp_time=tau), 250)
    f = sim.open_bc.inflows[0]
    # advance = U (t - tau / 2) for t > tau (the cosine ramp's mean is 1/2)
    assert sim.t > tau
    assert math.isclose(f.advance + f.layers * DX, U * (sim.t - tau / 2), rel_tol=1e-3)
    assert np.allclose(sim.P.real("v")[sim.P.real("zone") == 1], [0.0, U])


def test_velocity_instead_of_flow_rate():
    sim = run(scene(flow_rate=None, velocity=0.1), 5)
    assert math.isclose(sim.open_bc.inflows[0].speed, 0.1)


@pytest.mark.parametrize("change, key", [
    ({"velocity": 0.1}, "inflow[0].flow_rate"),  # both given
    ({"flow_rate": None}, "inflow[0].flow_rate"),  # neither
    ({"shape": {"box": {"lo": [0.006, 0.0], "hi": [0.014, 0.003]}}}, "inflow[0].shape"),  # shorter than the support
    ({"phase": "air"}, "inflow[0].phase"),
    ({"direction": "z+"}, "inflow[0].direction"),
    ({"flow_rate": "Qx"}, "inflow[0].flow_rate"),  # unknown name
])
def test_bad_inflow_is_rejected_with_the_key(change, key):
    with pytest.raises(ConfigError) as e:
        validate(scene(**change))
    assert e.value.key == key


def test_no_zone_field_without_open_boundaries():
    raw = scene()
    del raw["inflow"], raw["outflow"]
    raw["output"]["fields"] = ["gid", "x"]
    sim = Simulation(validate(raw), Comm(MPI.COMM_SELF))
    assert not sim.P.has("zone") and sim.open_bc is None


# ----------------------------------------------------------------------------- restart
def psph(cfg_path, *args):
    r = subprocess.run([sys.executable, "-m", "psph", str(cfg_path), *args], capture_output=True, text=True,
                       env=ENV, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    return r


def final(out: Path):
    data, attrs = read_snapshot(str(sorted(out.glob("snap_*.h5"))[-1]))
    o = np.argsort(data["gid"])
    return {k: v[o] for k, v in data.items()}, attrs


def test_restart_continues_the_id_counter(tmp_path):
    cfg = tmp_path / "inflow.yaml"
    cfg.write_text(yaml.safe_dump(scene()))
    n = 60  # a layer every 25 steps: layers are created before and after the restart
    ref, cut = tmp_path / "ref", tmp_path / "cut"
    psph(cfg, "--out", str(ref), "--max-steps", str(2 * n))
    psph(cfg, "--out", str(cut), "--max-steps", str(n))
    first, _ = final(cut)
    r = psph(cfg, "--out", str(cut), "--max-steps", str(2 * n), "--restart", "latest")
    assert "restarted from" in r.stderr
    a, _ = final(ref)
    b, attrs = final(cut)
    assert attrs["step"] == 2 * n
    assert b["gid"].size > first["gid"].size  # layers were created after the restart
    assert np.array_equal(a["gid"], b["gid"])
    for k in ("x", "v", "rho", "zone"):
        assert np.array_equal(a[k], b[k]), k
    # the counter in diagnostics.csv: every row of the restarted run continues the first one
    rows = list(__import__("csv").DictReader(open(cut / "diagnostics.csv")))
    gids = [int(r["next_gid"]) for r in rows]
    assert gids == sorted(gids) and gids[-1] == int(b["gid"].max()) + 1


def test_restart_on_two_ranks_continues_the_same_ids(tmp_path):
    """Written on 1 rank, continued on 2: the same particles (ids, positions to round-off)."""
    cfg = tmp_path / "inflow.yaml"
    raw = scene()
    raw["parallel"] = {"axis": 0}  # slabs across the buffer: new layers are split between the ranks
    cfg.write_text(yaml.safe_dump(raw))
    n = 60
    ref, cut = tmp_path / "ref", tmp_path / "cut"
    psph(cfg, "--out", str(ref), "--max-steps", str(2 * n))
    psph(cfg, "--out", str(cut), "--max-steps", str(n))
    r = subprocess.run(["mpirun", "-n", "2", sys.executable, "-m", "psph", str(cfg), "--out", str(cut),
                        "--max-steps", str(2 * n), "--restart", "latest"], capture_output=True, text=True, env=ENV,
                       timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    a, _ = final(ref)
    b, attrs = final(cut)
    assert attrs["ranks"] == 2 and attrs["step"] == 2 * n
    assert np.array_equal(a["gid"], b["gid"])
    assert np.abs(a["x"] - b["x"]).max() < 1e-12
    assert np.array_equal(a["zone"], b["zone"])


def test_a_phase_no_outlet_takes_leaving_through_an_open_face_is_reported(caplog):
    """A gas outlet (phases: [air]) over a pool that rises out of the top of the box: the
    water leaving through the open face is counted in mass_out and reported once, with the
    phase named (the bubble scene's thin headspace, docs/validation.md Session 26)."""
    raw = scene()
    raw["phases"]["air"] = {"rho0": 1.0, "mu": 1.8e-5}
    raw["outflow"][0]["phases"] = ["air"]
    raw["fluid"][0]["velocity"] = [0.0, 1.0]  # the pool moves up: its top layer crosses y = H in ~0.5 ms
    with caplog.at_level("WARNING"):
        sim = run(raw, 130)
    assert sim.mass_out > 0.0  # water left through the top (no air to take: the zone stays empty)
    assert not np.any(sim.P.real("zone") == -1)
    msgs = [r.getMessage() for r in caplog.records if "left through an open face" in r.getMessage()]
    assert len(msgs) == 1 and "water" in msgs[0] and "no longer conserved" in msgs[0]


def test_no_report_when_the_outlet_takes_the_phase(caplog):
    raw = scene()
    raw["fluid"][0]["velocity"] = [0.0, 1.0]  # the same rising pool; the outlet takes every phase
    with caplog.at_level("WARNING"):
        sim = run(raw, 130)
    assert sim.mass_out > 0.0
    assert not any("left through an open face" in r.getMessage() for r in caplog.records)
