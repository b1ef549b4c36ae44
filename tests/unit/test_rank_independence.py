"""The physics must not depend on the rank count (DESIGN.md §6).

Runs the same scene on 1, 2, 3 and 4 ranks (3 and 4 oversubscribe the
2-core machine) for 60 steps with the CLI and compares the final snapshots
by global id.
"""
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

from psph.io.snapshot import read_snapshot

STEPS = 60


@pytest.fixture(scope="module")
def runs(tmp_path_factory, root):
    if shutil.which("mpirun") is None:
        pytest.skip("mpirun not found")
    base = tmp_path_factory.mktemp("ranks")
    out = {}
    for n in (1, 2, 3, 4):
        d = base / f"p{n}"
        cmd = ["mpirun", "-n", str(n), sys.executable, "-m", "psph", str(root / "tests/data/rank_check.yaml"),
               "--out", str(d), "--max-steps", str(STEPS)]
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=600,
                           env={**os.environ, "NUMBA_NUM_THREADS": "1"})
        assert r.returncode == 0, r.stderr[-3000:]
        snaps = sorted(d.glob("snap_*.h5"))
        data, attrs = read_snapshot(str(snaps[-1]))
        assert attrs["step"] == STEPS and attrs["ranks"] == n
        order = np.argsort(data["gid"])
        out[n] = {k: v[order] for k, v in data.items()}
    return out


@pytest.mark.parametrize("n", [2, 3, 4])
def test_same_state_on_any_rank_count(runs, n):
    a, b = runs[1], runs[n]
    assert np.array_equal(a["gid"], b["gid"]), "the set of global ids differs"
    L, U, rho0 = 2.0, 0.1, 1000.0
    dx = np.abs(a["x"] - b["x"]).max() / L
    dv = np.abs(a["v"] - b["v"]).max() / U
    drho = np.abs(a["rho"] - b["rho"]).max() / rho0
    # round-off only: summation order differs between rank counts
    assert dx < 1e-10 and dv < 1e-10 and drho < 1e-10, (dx, dv, drho)
    # and the flow really moved (the comparison is not of two resting states)
    assert np.abs(a["v"]).max() > 0.01


def test_too_many_ranks_for_the_domain(tmp_path, root):
    """A domain too small for the rank count is a clear input error, not a hang."""
    from .test_config_errors import GOOD

    cfg = tmp_path / "tiny.yaml"
    cfg.write_text(GOOD)
    cmd = ["mpirun", "-n", "4", sys.executable, "-m", "psph", str(cfg), "--out", str(tmp_path / "o"),
           "--set", "parallel.axis=0", "--max-steps", "2"]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert r.returncode == 2, r.stderr[-2000:]
    assert "too small for 4 ranks" in r.stderr or "narrower than the interaction radius" in r.stderr
    assert not list((tmp_path / "o").glob("snap_*.h5"))
