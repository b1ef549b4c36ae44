"""Checkpoints of a validation run (`python -m psph validate CASE --checkpoint DIR`).

A 3D drop at 40 particles per diameter runs for one to three hours on two
cores; a batch job's wall-time limit (or a working session) may end first.  With
a checkpoint folder the run writes the particles and the case's history (the
samples its metrics are computed from) every `every` seconds of wall time, when
it stops early (`--max-steps`, `--walltime`, SIGTERM or SIGUSR1) and at its end; the same command
run again continues from the newest checkpoint, on the same or another rank
count.  On the same rank count the continued run is the uninterrupted one, bit
for bit (the particles' own restart, psph/io/checkpoint.py and
Simulation.checkpoint_fields, with the history carried along).

A checkpoint belongs to one case, resolution and set of options: the key below
(with the physics hash of the scene it builds, psph/run.py) must match, so a
folder of another run is refused rather than continued.  The option `end` is
left out of the key, so a finished run can be taken further by raising it (that
continuation is not bit-identical to a run made with the longer end from the
start: the first run's last step was shortened to land on its end).
"""
from __future__ import annotations

import json
import time

from ..io.checkpoint import CheckpointError, find_latest_checkpoint, read_checkpoint, write_checkpoint


class ResumeError(ValueError):
    """A checkpoint folder that cannot be continued by this case (another run's, damaged)."""


def case_key(name: str, N: int, opts: dict, cfg: dict) -> dict:
    from ..run import physics_hash

    kept = {k: v for k, v in dict(opts).items() if k != "end"}
    return {"case": name, "resolution": int(N), "opts": json.loads(json.dumps(kept, sort_keys=True, default=str)),
            "physics_hash": physics_hash(cfg)}


def load(comm, directory, key: dict):
    """(particles, meta) of the newest valid checkpoint under `directory`, or None if
    the folder holds none; ResumeError if it is another run's, or if checkpoint files are
    there but none verifies (a silent fresh start would overwrite them)."""
    from ..io.checkpoint import checkpoint_info, list_checkpoints

    files = comm.bcast(len(list_checkpoints(directory)) if comm.rank == 0 else None)
    if files == 0:
        return None
    path = find_latest_checkpoint(comm, directory)  # (damaged newer ones are skipped, logged)
    if path is None:
        raise ResumeError(f"--checkpoint: none of the {files} checkpoint file(s) in {directory} verifies "
                          f"(damaged or unreadable): move them away to start afresh")
    verdict = None
    if comm.rank == 0:  # the key from the header alone, before reading the particles
        try:
            theirs = checkpoint_info(path)["meta"].get("validate")
        except CheckpointError as e:
            theirs = {"error": str(e)}
        if theirs != key:
            if theirs is None:
                what = "not a validation checkpoint (a scene's?)"
            elif "error" in theirs:
                what = f"unreadable ({theirs['error']})"
            else:
                what = (f"case {theirs.get('case')} at resolution {theirs.get('resolution')} with options "
                        f"{theirs.get('opts')}" + (" (another physical setup)" if theirs.get("physics_hash") !=
                                                   key["physics_hash"] else ""))
            verdict = (f"--checkpoint: {path} is {what}, not {key['case']} at resolution {key['resolution']} "
                       f"with options {key['opts']}: use another folder")
    verdict = comm.bcast(verdict)
    if verdict:
        raise ResumeError(verdict)
    try:
        particles, meta = read_checkpoint(comm, path)
    except CheckpointError as e:
        raise ResumeError(f"--checkpoint: {e}") from None
    meta["path"] = path
    return particles, meta


def save(comm, directory, sim, key: dict, history: list, wall: float, segments: int, keep: int = 2) -> str:
    """Write a checkpoint of `sim` with the case's history and the wall time so far."""
    from .. import __version__

    meta = {"state": sim.state_dict(), "validate": key, "history": history, "wall_time_s": wall,
            "segments": segments, "psph_version": __version__}
    with sim.checkpoint_fields():
        return write_checkpoint(comm, directory, sim.step, sim.P, meta, keep=keep)


class Schedule:
    """When to write (every `every` s of wall time) and when to stop early (after
    `max_steps` steps of this invocation, when `walltime` s are nearly spent, or on
    SIGTERM / SIGUSR1, a batch system's warning: psph/run.py StopFlag).  Each rank
    decides, and a write or a stop on any rank is one on all (every rank takes the
    same branch)."""

    def __init__(self, comm, every: float | None, max_steps: int | None, walltime: float | None):
        from ..run import StopFlag

        self.comm = comm
        self.every = every
        self.max_steps = max_steps
        self.walltime = walltime
        self.flag = StopFlag()
        self.t0 = self.last = time.perf_counter()
        self.slowest_step = 0.0
        self.steps = 0
        self._t_step = None  # (the first step is not timed: it follows the setup, and compiles)
        self.reason = None

    def after_step(self) -> tuple[bool, bool]:
        """(write a checkpoint now, stop now) after one more step."""
        now = time.perf_counter()
        if self._t_step is not None:
            self.slowest_step = max(self.slowest_step, now - self._t_step)
        self._t_step = now
        self.steps += 1
        reason = self.flag.signal
        if self.max_steps is not None and self.steps >= self.max_steps:
            reason = reason or "max-steps"
        # stop while there is time for two more of the slowest steps and the write
        if self.walltime is not None and now - self.t0 + 2.0 * self.slowest_step + 30.0 >= self.walltime:
            reason = reason or "walltime"
        reasons = [r for r in self.comm.allgather(reason) if r]
        stop = bool(reasons)
        write = stop or self.comm.any(self.every is not None and now - self.last >= self.every)
        if stop:
            self.reason = reasons[0]
        if write:
            self.last = now
        return write, stop
