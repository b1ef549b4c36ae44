"""The drop monitor on several ranks writes the same drops.csv as on one.

The drop of configs/shear_drop2d.yaml (coarsened for CI) lies across the slab
boundary of a 2-rank run (the slab axis is x, the drop sits in the middle):
the monitor gathers its particles from every rank and orders them by global
id.  Every rank also runs the serial reference on COMM_SELF into its own
folder; rank 0 compares the files (round-off: the simulation itself differs
between rank counts by summation order)."""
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
STEPS = 12
SETS = ["params.N=8", "diagnostics.drop.every=1e-9", "diagnostics.drop.plot=false", "parallel.axis=0"]


def _run(comm: Comm, out: Path) -> None:
    cfg = load(ROOT / "configs" / "shear_drop2d.yaml", overrides=SETS)
    assert Runner(cfg, comm, out_dir=str(out), max_steps=STEPS).run() == 0


def _rows(path: Path) -> tuple[list, np.ndarray]:
    rows = list(csv.reader(open(path)))
    return rows[0], np.array([[float(v) for v in r] for r in rows[1:]])


def test_drop_monitor_same_rows_on_any_rank_count():
    world = Comm(MPI.COMM_WORLD)
    base = Path(world.bcast(tempfile.mkdtemp(prefix="psph_drop_ranks_") if world.rank == 0 else None))
    _run(world, base / "par")
    _run(Comm(MPI.COMM_SELF), base / f"ref{world.rank}")
    world.barrier()
    ok, msg = True, ""
    if world.rank == 0:
        cols, par = _rows(base / "par" / "drops.csv")
        cols_r, ref = _rows(base / "ref0" / "drops.csv")
        ok = cols == cols_r and par.shape == ref.shape == (STEPS + 1, len(cols))
        ok = ok and bool(np.array_equal(np.isnan(par), np.isnan(ref)))  # the angle of the round drop at t = 0
        if ok:
            par, ref = np.nan_to_num(par), np.nan_to_num(ref)
            scale = np.maximum(np.abs(ref).max(axis=0), 1.0)
            dev = np.abs(par - ref) / scale
            ok = bool(dev.max() < 1e-8)
            msg = f"largest relative deviation {dev.max():.3g} in column {cols[int(dev.max(axis=0).argmax())]}"
            ok = ok and bool(np.all(par[:, cols.index("n_components")] == 1))
            ok = ok and bool(par[-1, cols.index("D")] > par[0, cols.index("D")])
        else:
            msg = f"columns/rows differ: {cols} {par.shape} against {cols_r} {ref.shape}"
    ok, msg = world.bcast((ok, msg))
    world.barrier()
    if world.rank == 0:
        shutil.rmtree(base, ignore_errors=True)
    assert ok, msg
