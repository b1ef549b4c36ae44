"""The paper's three 3D scenes give the same diagnostics on 2 ranks as on 1 (issue 7).

Each scene runs from its shipped config (coarsened where the config has a
resolution parameter, so that CI can afford it) for a few steps on the world
communicator and, on every rank, as the serial reference on COMM_SELF; rank 0
compares the diagnostics files row by row: the scene's own monitor
(bubbles.csv / drops.csv) and the run's diagnostics.csv (mass, kinetic energy,
momentum, particles created and removed).  The runs differ only in summation
order, so the rows agree to round-off.

- bubble.yaml (diffuse, the default): the slabs cut along x through the
  orifice's axis, so the inflow's new layers, the bubble and the gas at the
  outlet are split between the ranks.  A hemisphere of gas (R = 1.5 mm) is
  seeded on the orifice: at the default flow rate the first injected layer
  reaches the pool only after ~300 steps, and the bubble monitor would
  compare rows of zeros before that.
- shear_drop.yaml and poiseuille_drop.yaml at 6 per diameter with CSF (their
  default), and the shear drop with the diffuse model at its 10 per diameter;
  the drop lies across the slab boundary of the default decomposition.
"""
from __future__ import annotations

import csv
import shutil
import tempfile
from pathlib import Path

import numpy as np
import pytest
from mpi4py import MPI

from psph.config import load
from psph.parallel.comm import Comm
from psph.run import Runner

pytestmark = pytest.mark.mpi
ROOT = Path(__file__).resolve().parents[2]

SEED = ("fluid.0.shape={difference: [{box: {lo: [0.0, 0.0, 0.0], hi: [0.009, 0.009, 0.012]}}, "
        "{sphere: {center: [0.0045, 0.0045, 0.0], radius: 0.0015}}]}")
QUIET = ["output.snapshot_every=1e-9", "output.checkpoint_every_seconds=1e9"]  # a diagnostics row with every snapshot: every step
DROP = ["params.N=6", "diagnostics.drop.every=1e-9", "diagnostics.drop.plot=false"] + QUIET

# (config, overrides, monitor file, steps, columns that must change over the run)
SCENES = {
    "bubble": ("bubble.yaml", [SEED, "parallel.axis=0", "diagnostics.bubbles.every=1e-9"] + QUIET,
               "bubbles.csv", 40, ["attached_z", "attached_area"]),
    "shear_csf": ("shear_drop.yaml", DROP, "drops.csv", 12, ["D"]),
    # the diffuse drop at the config's 10 per diameter: at 6 or 8 its colour relaxes to
    # C < 0 everywhere (a drop 3-4 dx in radius against eps = 1.5 dx) and the monitor,
    # which takes the diffuse drop as C > 0, sees nothing
    "shear_diffuse": ("shear_drop.yaml", DROP[1:] + ["interface.model=diffuse"], "drops.csv", 8, ["D"]),
    "poiseuille_csf": ("poiseuille_drop.yaml", DROP, "drops.csv", 12, ["cx"]),
}


def _number(v: str) -> float:
    return float(v) if v != "" else np.nan


def _rows(path: Path) -> tuple[list, np.ndarray, list]:
    """Header, the numeric columns as an array, and the text columns (diagnostics.csv's
    dt_limit names the binding limit) as lists."""
    rows = list(csv.reader(open(path)))
    cols, body = rows[0], rows[1:]
    text = [j for j in range(len(cols)) if any(r[j] != "" and not _is_number(r[j]) for r in body)]
    nums = np.array([[_number(v) if j not in text else np.nan for j, v in enumerate(r)] for r in body])
    return cols, nums, [[r[j] for r in body] for j in text]


def _is_number(v: str) -> bool:
    try:
        float(v)
    except ValueError:
        return False
    return True


def _compare(par_path: Path, ref_path: Path, min_rows: int, floors=None) -> tuple[bool, str, list, np.ndarray]:
    """Row by row; each column relative to its largest magnitude, or to floors[column]
    where that is larger (a total momentum that is round-off of zero)."""
    cols, par, par_text = _rows(par_path)
    cols_r, ref, ref_text = _rows(ref_path)
    if cols != cols_r or par.shape != ref.shape or par.shape[0] < min_rows:
        return False, f"{par_path.name}: columns/rows differ: {par.shape} against {ref.shape}", cols, par
    if par_text != ref_text:
        return False, f"{par_path.name}: text columns differ", cols, par
    if not np.array_equal(np.isnan(par), np.isnan(ref)):
        return False, f"{par_path.name}: undefined entries differ", cols, par
    par0, ref0 = np.nan_to_num(par), np.nan_to_num(ref)
    scale = np.maximum(np.abs(ref0).max(axis=0), 1e-300)
    for c, f in (floors or {}).items():
        if c in cols:
            scale[cols.index(c)] = max(scale[cols.index(c)], f)
    dev = np.abs(par0 - ref0) / scale
    worst = int(dev.max(axis=0).argmax())
    return bool(dev.max() < 1e-8), f"{par_path.name}: largest relative deviation {dev.max():.3g} in {cols[worst]}", cols, par


@pytest.mark.parametrize("scene", list(SCENES))
def test_scene_diagnostics_same_on_one_and_two_ranks(scene):
    config, sets, monitor, steps, moving = SCENES[scene]
    world = Comm(MPI.COMM_WORLD)
    base = Path(world.bcast(tempfile.mkdtemp(prefix=f"psph_scene_{scene}_") if world.rank == 0 else None))
    cfg = load(ROOT / "configs" / config, overrides=sets)
    assert Runner(cfg, world, out_dir=str(base / "par"), max_steps=steps).run() == 0
    assert Runner(load(ROOT / "configs" / config, overrides=sets), Comm(MPI.COMM_SELF),
                  out_dir=str(base / f"ref{world.rank}"), max_steps=steps).run() == 0
    world.barrier()
    ok, msg = True, ""
    if world.rank == 0:
        # the diagnostics rows: one per step (steps + 1 with the start)
        # (a momentum that is zero to round-off is measured against mass x rms speed)
        cols, ref, _ = _rows(base / "ref0" / "diagnostics.csv")
        p_scale = float(np.sqrt(2.0 * np.nanmax(ref[:, cols.index("mass")] * ref[:, cols.index("kinetic_energy")])))
        floors = {c: p_scale for c in cols if c.startswith("momentum_")}
        ok, msg, cols, par = _compare(base / "par" / "diagnostics.csv", base / "ref0" / "diagnostics.csv", steps,
                                      floors)
        if ok:  # (a drop's velocity or centroid component that is zero to round-off -- the drop
            # on the centre plane -- against the flow's rms speed and the box)
            speed = float(np.sqrt(2.0 * np.nanmax(ref[:, cols.index("kinetic_energy")] / ref[:, cols.index("mass")])))
            box = float(np.max(np.subtract(cfg["domain"]["hi"], cfg["domain"]["lo"])))
            floors = {**{f"v{a}": speed for a in "xyz"}, **{f"c{a}": box for a in "xyz"}}
            ok, msg_m, cols, par = _compare(base / "par" / monitor, base / "ref0" / monitor, steps, floors)
            msg += "; " + msg_m
        if ok:  # a real comparison: the monitor saw one drop / bubble whose shape or place moved
            n = par[:, cols.index("n_components")]
            ok = bool(np.all(n == 1))
            moved = [c for c in moving if not np.isclose(par[-1, cols.index(c)], par[0, cols.index(c)],
                                                          rtol=1e-6, atol=0.0)]
            ok = ok and moved == moving
            msg += f"; components {sorted(set(n.tolist()))}, changed {moved} of {moving}"
        print(f"{scene}: {msg}")  # (the measured deviations: pytest -s)
    ok, msg = world.bcast((ok, msg))
    world.barrier()
    if world.rank == 0:
        shutil.rmtree(base, ignore_errors=True)
    assert ok, msg
