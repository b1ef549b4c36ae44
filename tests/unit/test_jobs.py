"""The batch scripts' body, run without a scheduler (scheduler variables set by hand)."""
import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("script", ["slurm.sh", "pbs.sh"])
def test_job_checkpoints_resubmits_and_finishes(tmp_path, script):
    out = tmp_path / "run"
    marker = tmp_path / "resubmitted"
    nodefile = tmp_path / "nodes"
    nodefile.write_text("localhost\nlocalhost\n")
    env = {**os.environ, "NUMBA_NUM_THREADS": "1", "PSPH_NO_BAR": "1",
           "PSPH_CONFIG": str(ROOT / "tests/data/rank_check.yaml"), "PSPH_OUT": str(out),
           "PSPH_VENV": str(Path(os.sys.executable).parents[1]),
           "PSPH_WALLTIME": "31", "PSPH_SUBMIT": f"touch {marker}",
           "SLURM_SUBMIT_DIR": str(ROOT), "SLURM_JOB_ID": "1",
           "PBS_O_WORKDIR": str(ROOT), "PBS_NODEFILE": str(nodefile)}
    if script == "slurm.sh":
        env["PSPH_LAUNCH"] = "mpirun -n 2"  # no srun here
    # 1st job: the wall-time budget runs out -> checkpoint, exit 75, resubmit
    r = subprocess.run(["bash", str(ROOT / "jobs" / script)], env=env, capture_output=True, text=True, timeout=300)
    assert r.returncode == 75, r.stdout + r.stderr[-3000:]
    assert marker.exists(), "the job must resubmit itself"
    assert "fresh start" in r.stdout
    cks = sorted((out / "checkpoints").glob("ckpt_*.h5"))
    stopped = int(cks[-1].stem.split("_")[1])
    # 2nd job: continues from the checkpoint and completes
    marker.unlink()
    env["PSPH_WALLTIME"] = "3600"
    env["PSPH_EXTRA"] = f"--max-steps {stopped + 4}"
    r = subprocess.run(["bash", str(ROOT / "jobs" / script)], env=env, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr[-3000:]
    assert "--restart latest" in r.stdout and "run complete" in r.stdout
    assert not marker.exists(), "a finished run must not resubmit"
    assert (out / f"checkpoints/ckpt_{stopped + 4:09d}.h5").exists()


@pytest.mark.parametrize("script", ["slurm.sh", "pbs.sh"])
def test_job_runs_a_validation_case_over_two_jobs(tmp_path, script):
    """PSPH_VALIDATE: a validation case instead of a scene, checkpointed in PSPH_OUT and
    continued by the resubmitted job (psph validate --checkpoint)."""
    import json

    out = tmp_path / "val"
    marker = tmp_path / "resubmitted"
    nodefile = tmp_path / "nodes"
    nodefile.write_text("localhost\nlocalhost\n")
    env = {**os.environ, "NUMBA_NUM_THREADS": "1",
           "PSPH_VALIDATE": "static_drop --resolution 10 --opt end=0.03", "PSPH_OUT": str(out),
           "PSPH_VENV": str(Path(os.sys.executable).parents[1]), "PSPH_WALLTIME": "3600",
           "PSPH_EXTRA": "--max-steps 6", "PSPH_SUBMIT": f"touch {marker}",
           "SLURM_SUBMIT_DIR": str(ROOT), "PBS_O_WORKDIR": str(ROOT), "PBS_NODEFILE": str(nodefile)}
    if script == "slurm.sh":
        env["PSPH_LAUNCH"] = "mpirun -n 2"
    r = subprocess.run(["bash", str(ROOT / "jobs" / script)], env=env, capture_output=True, text=True, timeout=300)
    assert r.returncode == 75, r.stdout + r.stderr[-3000:]
    assert marker.exists() and "(fresh start)" in r.stdout
    assert not (out / "result.json").exists()
    marker.unlink()
    env.pop("PSPH_EXTRA")
    env.pop("PSPH_WALLTIME")  # the scripts' default budget, 3h55m (refused until session 20)
    r = subprocess.run(["bash", str(ROOT / "jobs" / script)], env=env, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr[-3000:]
    assert "continues from its newest checkpoint" in r.stdout and not marker.exists()
    (res,) = json.loads((out / "result.json").read_text())
    assert res["segments"] == 2 and res["resumed_from"]["step"] == 6 and res["ranks"] == 2
    assert res["metrics"]["t_end"] == pytest.approx(0.03)
