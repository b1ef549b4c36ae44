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
    continued by the resubmitted job (psph validate --checkpoint). The scheduler's submit
    command is a stand-in on PATH that records its arguments; the second job gets what
    the resubmission hands it (PBS: PSPH_OUT only, the arguments come from the folder)."""
    import json

    out = tmp_path / "val"
    bindir = tmp_path / "bin"
    bindir.mkdir()
    record = tmp_path / "submitted"
    for name in ("sbatch", "qsub"):
        (bindir / name).write_text(f'#!/bin/sh\necho "$@" > {record}\n')
        (bindir / name).chmod(0o755)
    nodefile = tmp_path / "nodes"
    nodefile.write_text("localhost\nlocalhost\n")
    env = {**os.environ, "NUMBA_NUM_THREADS": "1", "PATH": f"{bindir}:{os.environ['PATH']}",
           "PSPH_VALIDATE": "static_drop --resolution 10 --opt end=0.03", "PSPH_OUT": str(out),
           "PSPH_VENV": str(Path(os.sys.executable).parents[1]), "PSPH_WALLTIME": "3600",
           "PSPH_EXTRA": "--max-steps 6",
           "SLURM_SUBMIT_DIR": str(ROOT), "PBS_O_WORKDIR": str(ROOT), "PBS_NODEFILE": str(nodefile)}
    if script == "slurm.sh":
        env["PSPH_LAUNCH"] = "mpirun -n 2"
    r = subprocess.run(["bash", str(ROOT / "jobs" / script)], env=env, capture_output=True, text=True, timeout=300)
    assert r.returncode == 75, r.stdout + r.stderr[-3000:]
    assert "(fresh start)" in r.stdout and not (out / "result.json").exists()
    submitted = record.read_text().split()
    assert submitted[-1] == f"jobs/{script}"
    if script == "pbs.sh":  # the folder goes along, the arguments are in it
        assert f"PSPH_OUT={out}" in submitted[submitted.index("-v") + 1]
        env.pop("PSPH_VALIDATE")
    assert (out / "validate.args").read_text().strip() == "static_drop --resolution 10 --opt end=0.03"
    record.unlink()
    env.pop("PSPH_EXTRA")
    env.pop("PSPH_WALLTIME")  # the scripts' default budget, 3h55m (refused until session 20)
    r = subprocess.run(["bash", str(ROOT / "jobs" / script)], env=env, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr[-3000:]
    assert "continues from its newest checkpoint" in r.stdout and not record.exists()
    (res,) = json.loads((out / "result.json").read_text())
    assert res["segments"] == 2 and res["resumed_from"]["step"] == 6 and res["ranks"] == 2
    assert res["metrics"]["t_end"] == pytest.approx(0.03)


def test_job_refuses_validate_arguments_it_sets_itself(tmp_path):
    env = {**os.environ, "PSPH_VALIDATE": "static_drop --json x.json", "PSPH_OUT": str(tmp_path / "v"),
           "PSPH_WALLTIME": "60", "PSPH_LAUNCH": "echo", "SLURM_SUBMIT_DIR": str(ROOT)}
    r = subprocess.run(["bash", str(ROOT / "jobs" / "slurm.sh")], env=env, capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "no --checkpoint, --json or quotes" in r.stderr
    env["PSPH_VALIDATE"] = "   "
    r = subprocess.run(["bash", str(ROOT / "jobs" / "slurm.sh")], env=env, capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "holds no arguments" in r.stderr
