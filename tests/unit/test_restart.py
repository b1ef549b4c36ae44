"""Checkpoints and restart through the CLI (DESIGN.md §7, issue 6).

Reference: an uninterrupted run of the rank-check scene on 2 ranks.  Against
it: N steps + restart + N steps on 2 ranks (bit for bit), restarts on 1 and
3 ranks (round-off), a damaged newest checkpoint, SIGKILL during the run,
SIGTERM (exit 75, then finish).
"""
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from psph.io.snapshot import read_snapshot

ROOT = Path(__file__).resolve().parents[2]
SCENE = str(ROOT / "tests" / "data" / "rank_check.yaml")
ENV = {**os.environ, "NUMBA_NUM_THREADS": "1", "PSPH_NO_BAR": "1"}
N = 20


def psph(ranks, *args, check=True, timeout=600):
    cmd = [sys.executable, "-m", "psph", SCENE, *args]
    if ranks:
        cmd = ["mpirun", "-n", str(ranks)] + cmd
    r = subprocess.run(cmd, capture_output=True, text=True, env=ENV, timeout=timeout)
    if check:
        assert r.returncode == 0, r.stderr[-4000:]
    return r


def final_state(out: Path):
    snap = sorted(out.glob("snap_*.h5"))[-1]
    data, attrs = read_snapshot(str(snap))
    o = np.argsort(data["gid"])
    return {k: v[o] for k, v in data.items()}, attrs


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    out = tmp_path_factory.mktemp("ref")
    psph(2, "--out", str(out), "--max-steps", str(2 * N))
    return final_state(out)


def assert_bitwise(a, b):
    assert np.array_equal(a["gid"], b["gid"])
    for k in ("x", "v", "rho", "p"):
        assert np.array_equal(a[k], b[k]), f"{k} differs: max {np.abs(a[k] - b[k]).max()}"


def test_restart_same_ranks_is_bitwise(tmp_path, reference):
    ref, ref_attrs = reference
    psph(2, "--out", str(tmp_path), "--max-steps", str(N))
    r = psph(2, "--out", str(tmp_path), "--max-steps", str(2 * N), "--restart", "latest")
    assert "restarted from" in r.stderr
    got, attrs = final_state(tmp_path)
    assert attrs["step"] == ref_attrs["step"] == 2 * N
    assert attrs["time"] == ref_attrs["time"]
    assert_bitwise(ref, got)


@pytest.mark.parametrize("ranks", [1, 3])
def test_restart_on_other_rank_count(tmp_path, reference, ranks):
    ref, _ = reference
    psph(2, "--out", str(tmp_path), "--max-steps", str(N))
    psph(ranks, "--out", str(tmp_path), "--max-steps", str(2 * N), "--restart", "latest")
    got, attrs = final_state(tmp_path)
    assert attrs["ranks"] == ranks and attrs["step"] == 2 * N
    assert np.array_equal(ref["gid"], got["gid"])
    assert np.abs(ref["x"] - got["x"]).max() / 2.0 < 1e-10
    assert np.abs(ref["v"] - got["v"]).max() / 0.1 < 1e-10
    assert np.abs(ref["rho"] - got["rho"]).max() / 1000.0 < 1e-10


def test_damaged_newest_checkpoint_falls_back(tmp_path, reference):
    ref, _ = reference
    psph(2, "--out", str(tmp_path), "--max-steps", str(N + 5), "--set", "output.checkpoint_every_steps=" + str(N))
    ck = tmp_path / "checkpoints"
    newest = ck / f"ckpt_{N + 5:09d}.h5"
    assert newest.exists() and (ck / f"ckpt_{N:09d}.h5").exists()
    with open(newest, "r+b") as fh:  # truncate it, as a full disk or a kill would
        fh.truncate(newest.stat().st_size // 2)
    (ck / f"ckpt_{N + 9:09d}.h5.tmp").write_bytes(b"partial write")  # a kill during a write
    r = psph(2, "--out", str(tmp_path), "--max-steps", str(2 * N), "--restart", "latest")
    assert f"ckpt_{N:09d}.h5" in r.stderr  # restarted from the previous, complete one
    got, _ = final_state(tmp_path)
    assert_bitwise(ref, got)


def test_sigkill_then_restart(tmp_path, reference):
    ref, _ = reference
    cmd = [sys.executable, "-m", "psph", SCENE, "--out", str(tmp_path), "--max-steps", "100000",
           "--set", "output.checkpoint_every_steps=1"]
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=ENV)
    ck = tmp_path / "checkpoints"
    t0 = time.time()
    while len(list(ck.glob("ckpt_*.h5"))) < 3 and time.time() - t0 < 120:
        time.sleep(0.05)
    p.send_signal(signal.SIGKILL)  # anywhere: possibly in the middle of a checkpoint write
    p.wait()
    assert p.returncode == -signal.SIGKILL
    r = psph(0, "--out", str(tmp_path), "--max-steps", str(2 * N), "--restart", "latest")
    assert "restarted from" in r.stderr
    got, attrs = final_state(tmp_path)
    assert attrs["step"] == 2 * N
    # The killed run was serial and the reference ran on 2 ranks: round-off.
    assert np.abs(ref["x"] - got["x"]).max() / 2.0 < 1e-10


def test_sigterm_checkpoints_and_exits_75(tmp_path):
    cmd = [sys.executable, "-m", "psph", SCENE, "--out", str(tmp_path), "--max-steps", "100000"]
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, env=ENV)
    t0 = time.time()
    while not list(tmp_path.glob("snap_*.h5")) and time.time() - t0 < 120:
        time.sleep(0.05)
    time.sleep(1.0)
    p.send_signal(signal.SIGTERM)
    _, err = p.communicate(timeout=120)
    assert p.returncode == 75, err[-3000:]
    assert "SIGTERM" in err
    cks = sorted((tmp_path / "checkpoints").glob("ckpt_*.h5"))
    assert cks
    stopped_at = int(cks[-1].stem.split("_")[1])
    r = psph(0, "--out", str(tmp_path), "--max-steps", str(stopped_at + 5), "--restart", "latest")
    _, attrs = final_state(tmp_path)
    assert attrs["step"] == stopped_at + 5


def test_walltime_budget_exits_75(tmp_path):
    r = psph(0, "--out", str(tmp_path), "--max-steps", "100000", "--walltime", "31", check=False, timeout=300)
    assert r.returncode == 75, r.stderr[-3000:]
    assert "walltime" in r.stderr
    assert list((tmp_path / "checkpoints").glob("ckpt_*.h5"))


def test_incompatible_checkpoint_rejected(tmp_path):
    psph(0, "--out", str(tmp_path), "--max-steps", "3")
    r = psph(0, "--out", str(tmp_path), "--max-steps", "6", "--restart", "latest",
             "--set", "phases.liquid.mu=2.0", check=False)
    assert r.returncode == 2 and "different physical setup" in r.stderr


BUBBLE = str(ROOT / "tests" / "data" / "bubble_restart2d.yaml")


def test_bubble_scene_restart_is_bitwise_with_colour_inflow_and_rebalancing(tmp_path):
    """The bubble scenes' machinery across a restart on 2 ranks: DI-SPH with a contact
    angle (C and the wall colour), inflow layers created before and after the cut, an
    outlet zone and a rebalance every 10 steps: bit for bit, C included."""
    def run(out, steps, *extra):
        cmd = ["mpirun", "-n", "2", sys.executable, "-m", "psph", BUBBLE, "--out", str(out),
               "--max-steps", str(steps), *extra]
        r = subprocess.run(cmd, capture_output=True, text=True, env=ENV, timeout=600)
        assert r.returncode == 0, r.stderr[-4000:]
        return r

    n = 120
    run(tmp_path / "ref", 2 * n)
    run(tmp_path / "cut", n)
    first, _ = final_state(tmp_path / "cut")
    r = run(tmp_path / "cut", 2 * n, "--restart", "latest")
    assert "restarted from" in r.stderr and "rebalanced at step" in r.stderr
    ref, ref_attrs = final_state(tmp_path / "ref")
    got, attrs = final_state(tmp_path / "cut")
    assert attrs["step"] == ref_attrs["step"] == 2 * n and attrs["time"] == ref_attrs["time"]
    assert got["gid"].max() > first["gid"].max()  # inflow layers were created after the restart
    assert not np.isin(first["gid"], got["gid"]).all()  # and the outlet removed particles
    assert_bitwise(ref, got)
    for k in ("C", "phase", "zone"):
        assert np.array_equal(ref[k], got[k]), f"{k} differs"
