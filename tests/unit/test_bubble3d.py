"""The 3D bubble scene (configs/bubble.yaml) at CI size: the shipped config,
with a narrower and shallower pool, runs 900 steps on one rank (~45 s; at
the shipped background pressure of 150 Pa the first few-particle pieces of
gas leave the orifice one by one for ~600 steps before a bubble stands); the
inflow buffer creates gas particles with ids from the counter, and the bubble
monitor writes bubbles.csv, the end-of-run summary with the references and
the pictures."""
from __future__ import annotations

import copy
import csv
import math
from pathlib import Path

import numpy as np
import yaml
from mpi4py import MPI

from psph.config import validate
from psph.io.snapshot import read_snapshot
from psph.parallel.comm import Comm
from psph.run import Runner

ROOT = Path(__file__).resolve().parents[2]


def small_scene(out: Path, steps: int) -> dict:
    """configs/bubble.yaml in a 5 mm wide, 4 mm deep pool (the orifice and the tube as shipped),
    the inflow at three times the flow rate with a short ramp so that layers appear within the run."""
    raw = yaml.safe_load((ROOT / "configs/bubble.yaml").read_text())
    raw = copy.deepcopy(raw)
    # the orifice axis (x = y) as the config resolves it (the scene writes it as params.xo)
    c = validate(copy.deepcopy(raw))["inflow"][0]["shape"]["cylinder"]["center"][0]
    lo, hi = c - 0.0025, c + 0.0025
    H = 0.004
    raw["params"]["H"] = H
    raw["params"]["Q"] = 3.0 * float(raw["params"]["Q"])
    raw["domain"]["lo"][:2] = [lo, lo]
    raw["domain"]["hi"] = [hi, hi, H + 0.003]
    raw["fluid"][0]["shape"] = {"box": {"lo": [lo, lo, 0.0], "hi": [hi, hi, H]}}
    raw["outflow"][0]["shape"] = {"box": {"lo": [lo, lo, H + 0.001], "hi": [hi, hi, H + 0.003]}}
    raw["diagnostics"]["bubbles"]["region"] = {"box": {"lo": [lo, lo, 0.0], "hi": [hi, hi, H - 0.0005]}}
    raw["diagnostics"]["bubbles"]["every"] = 5.0e-5  # ~40 samples
    raw["inflow"][0]["ramp_time"] = 2.0e-4
    raw["outflow"][0]["ramp_time"] = 2.0e-4
    if raw["interface"]["model"] == "diffuse":
        raw["interface"]["relax_time"] = 1.0
    raw["time"] = {"end": 1.0, "max_steps": steps}
    raw["output"] = {**raw["output"], "dir": str(out), "snapshot_every": 2.5e-4}
    return raw


def test_bubble3d_scene_injects_gas_and_monitors_it(tmp_path):
    out = tmp_path / "out"
    cfg = validate(small_scene(out, 900))
    r = Runner(cfg, Comm(MPI.COMM_SELF))
    assert r.run() == 0
    snaps = sorted(out.glob("snap_*.h5"))
    first, _ = read_snapshot(str(snaps[0]))
    last, attrs = read_snapshot(str(snaps[-1]))
    assert attrs["step"] == 900
    gid = last["gid"]
    assert len(gid) == len(np.unique(gid))
    n_start = len(first["gid"])
    new = gid[gid >= n_start]
    assert new.size >= 24, "the inflow must have created at least two layers (12 particles each)"
    # new ids come from the counter (consecutive from the scene's particle count, a layer of 12 at a
    # time); a few may have left through the outlet already
    diag = list(csv.DictReader(open(out / "diagnostics.csv")))
    created = int(diag[-1]["n_created"])
    assert created % 12 == 0 and int(diag[-1]["next_gid"]) == n_start + created
    assert new.max() < n_start + created
    # created particles that are gone left through an open boundary (the gas outlet, or back down
    # the bore and out of its open bottom face: at the shipped p_b = 150 Pa and this scene's 0.2 ms
    # ramp some of the first layers flow back, 12 of 108 in one run): the fluid count balances
    n0, n1 = int(diag[0]["n_fluid"]), int(diag[-1]["n_fluid"])
    removed = n0 + created - n1
    assert 0 <= created - new.size <= removed
    assert float(diag[-1]["mass_out"]) > 0.0 or removed == 0
    rows = list(csv.DictReader(open(out / "bubbles.csv")))
    assert len(rows) >= 10
    # the first layers leave the buffer one by one (the attached gas comes and goes while it is a
    # few particles), then a bubble stands on the orifice and grows
    vols = np.array([float(r_["attached_volume"]) for r_ in rows])
    late = np.array([int(r_["attached"]) for r_ in rows[-6:]])
    assert late.all(), "gas must stand above the orifice at the end"
    q = len(vols) // 4
    assert vols[-q:].mean() > vols[:q].mean() and vols[-q:].mean() > 2.0e-9, "the attached bubble must grow"
    summary = (out / "bubble_summary.txt").read_text()
    assert "reference Davidson-Schueler volume" in summary and "reference Tate volume" in summary
    # Tate's diameter is the orifice's (the inflow tube's), not the wider attachment zone's
    tate = math.pi * 0.002 * 0.072 / (999.0 * 9.81)
    assert f"{tate * 1e9:.3g} mm^3" in summary
    assert (out / "bubbles.png").exists() and (out / "bubble_last.png").exists()
    assert (out / "particles.xdmf").exists()
