"""The run driver: output schedule, checkpoints, restart, signals, exit codes.

Exit codes (documented in README.md):
    0   the run reached its end time or step limit
    1   an internal error (a bug: please report it with the log)
    2   bad input: config, command line, restart file, output folder, rank count
    3   the simulation became unstable (NaN or exploding velocity); the last
        good snapshot and checkpoint are kept
    75  stopped early on SIGTERM/SIGUSR1 or the --walltime budget after writing
        a checkpoint: resubmit with --restart latest (the jobs/ scripts do)
"""
from __future__ import annotations

import csv
import hashlib
import json
import math
import os
import re
import signal
import time
from pathlib import Path

import numpy as np

from . import __version__, log
from .config import ConfigError, dump

EXIT_OK, EXIT_ERROR, EXIT_INPUT, EXIT_UNSTABLE, EXIT_CHECKPOINTED = 0, 1, 2, 3, 75

# Config sections that define the physics of a run: a checkpoint may only be
# continued with the same values (time.end, output and parallel may change).
PHYSICS_KEYS = ("dim", "params", "domain", "resolution", "phases", "eos", "density", "viscosity",
                "body_force", "fluid", "walls", "wall_repulsion")
OPTIONAL_PHYSICS_KEYS = ("inflow", "outflow")  # hashed only when present (earlier hashes stay valid)


class InputError(ValueError):
    """Bad input found while setting up a run (exit code 2)."""


def physics_hash(cfg: dict) -> str:
    from .model import _full_viscous_form

    sub = {k: cfg[k] for k in PHYSICS_KEYS}
    sub.update({k: cfg[k] for k in OPTIONAL_PHYSICS_KEYS if cfg.get(k)})
    # viscosity.form (session 8) is hashed only where it resolves to the full form: a
    # checkpoint of an earlier version (always Morris's form) restarts where Morris's is
    # what runs now, and is refused where the physics changed
    visc = dict(cfg["viscosity"])
    names = list(cfg["phases"])
    form = visc.pop("form", "morris")
    if _full_viscous_form(form, [cfg["phases"][n]["mu"] for n in names], [cfg["phases"][n]["rho0"] for n in names]):
        visc["form"] = "full"
    sub["viscosity"] = visc
    if cfg.get("interface", {}).get("model", "none") != "none":  # (absent: earlier hashes stay valid)
        itf = dict(cfg["interface"])
        # interface.artificial_stress (session 14) is hashed only when on: a checkpoint of an
        # earlier version (no such term) restarts where the term is off
        if not itf.get("artificial_stress"):
            itf.pop("artificial_stress", None)
        if not itf.get("normal_smoothing"):  # (session 16: likewise)
            itf.pop("normal_smoothing", None)
        # interface.colour_smoothing (session 19) acts on csf only; hashed there when on (a csf
        # checkpoint of an earlier version restarts with colour_smoothing: 0)
        if not (itf.get("colour_smoothing") and itf.get("model") == "csf"):
            itf.pop("colour_smoothing", None)
        # interface.tension_calibration (session 18) acts on the diffuse stress form only;
        # hashed there when on (a diffuse checkpoint of an earlier version, uncorrected,
        # is refused by the default and restarts with tension_calibration: false)
        if not (itf.get("tension_calibration") and itf.get("model") == "diffuse" and itf.get("form") == "stress"):
            itf.pop("tension_calibration", None)
        # interface.zero_net_force (session 45) acts on the csf curvature form only; hashed there
        # when on (an earlier curvature-form checkpoint, uncorrected, is refused by the default
        # and restarts with zero_net_force: false; every stress-form checkpoint stays valid)
        if not (itf.get("zero_net_force") and itf.get("model") == "csf" and itf.get("form") == "curvature"):
            itf.pop("zero_net_force", None)
        # interface.curvature_divergence (session 46) acts on the csf curvature form only; hashed
        # there when tangential, the new default (an earlier curvature-form checkpoint, Adami's
        # divergence, is refused by the default and restarts with curvature_divergence: adami)
        if not (itf.get("curvature_divergence") == "tangential" and itf.get("model") == "csf"
                and itf.get("form") == "curvature"):
            itf.pop("curvature_divergence", None)
        # interface.curvature_widths (session 48) acts on the csf curvature form only; hashed
        # there when set (every earlier checkpoint has one width and stays valid)
        if not (itf.get("curvature_widths") and itf.get("model") == "csf" and itf.get("form") == "curvature"):
            itf.pop("curvature_widths", None)
        # interface.contact_angle (null since session 49): the diffuse model reads null as 90, as
        # the earlier default was, and csf had no condition: both hash as the earlier 90.0; an
        # angle set on csf (session 49) is hashed apart, so earlier csf checkpoints stay valid
        # where no angle is set and are refused where one now acts
        ca = itf.get("contact_angle")
        if ca is not None and itf.get("model") == "csf":
            itf["csf_contact_angle"] = float(ca)
        itf["contact_angle"] = 90.0 if ca is None or itf.get("model") == "csf" else ca
        itf.pop("equilibrium_start", None)  # (session 18: the fresh start's colour only, never a restart's)
        # interface.wall_stress (session 32) acts on the diffuse stress form only; hashed there
        # when mirror (earlier checkpoints restart with the walls' own stress)
        if not (itf.get("wall_stress") == "mirror" and itf.get("model") == "diffuse" and itf.get("form") == "stress"):
            itf.pop("wall_stress", None)
        sub["interface"] = itf
    return hashlib.sha256(json.dumps(sub, sort_keys=True, default=str).encode()).hexdigest()[:16]


class StopFlag:
    """Set by SIGTERM / SIGUSR1; polled collectively at step boundaries."""

    def __init__(self):
        self.signal = None
        for s in (signal.SIGTERM, signal.SIGUSR1):
            try:
                signal.signal(s, self._handler)
            except (ValueError, OSError):  # not the main thread
                pass

    def _handler(self, signum, frame):
        self.signal = signal.Signals(signum).name


def parse_walltime(text: str | None) -> float | None:
    """Seconds from '3600', '90m', '2h', '3h55m', '1h30m20s' or 'HH:MM:SS' (finite, > 0).
    ('3h55m', the job scripts' default, was refused until session 20: every batch job
    with the default budget exited 2 before its first step.)"""
    if text is None:
        return None
    t = str(text).strip().lower()
    num = r"\d+(?:\.\d*)?"
    sec = None
    if re.fullmatch(num, t):  # a plain number: seconds
        sec = float(t)
    elif re.fullmatch(rf"{num}(?::{num}){{1,2}}", t):  # [HH:]MM:SS
        sec = 0.0
        for part in t.split(":"):
            sec = sec * 60 + float(part)
    else:  # every part with its unit ('2h30' is refused: 30 minutes or 30 seconds?)
        m = re.fullmatch(rf"(?:({num})h)?(?:({num})m)?(?:({num})s)?", t)
        if m and any(m.groups()):
            h, mi, s_ = (float(g) if g else 0.0 for g in m.groups())
            sec = 3600 * h + 60 * mi + s_
    if sec is None or not (0.0 < sec < math.inf):
        raise InputError(f"--walltime: cannot read {text!r} as a positive time "
                         f"(use seconds, 90m, 2h, 3h55m or HH:MM:SS)")
    return sec


class Runner:
    def __init__(self, cfg: dict, comm, out_dir: str | None = None, restart: str | None = None,
                 max_steps: int | None = None, end_time: float | None = None, walltime: float | None = None,
                 source: str | None = None, overwrite: bool = False):
        from .io.lock import OutputLock
        from .io.snapshot import check_writable

        self.cfg = cfg
        self.comm = comm
        self.log = log.get("psph.run")
        self.out = Path(out_dir or cfg["output"]["dir"])
        self.t_end = end_time if end_time is not None else cfg["time"]["end"]
        if end_time is not None and not end_time > cfg["time"]["start"]:
            raise InputError(f"--end-time {end_time:g} must be after time.start = {cfg['time']['start']:g}")
        self.max_steps = max_steps if max_steps is not None else cfg["time"]["max_steps"]
        self.walltime = walltime
        self.source = source
        self.restart = restart
        self.wall0 = time.perf_counter()
        self._lock = None
        self.stop = StopFlag()
        from .open_boundaries import ZONE_FIELDS
        from .scene import OPTIONAL_FIELDS, CORE_EXTRA
        from .state import CORE_FIELDS

        # every field some scene can have (a diffuse scene's chemical potential phi included);
        # whether this scene has it is checked in setup(), once its particles exist
        known = {f.name for f in CORE_FIELDS + CORE_EXTRA + OPTIONAL_FIELDS + ZONE_FIELDS}
        unknown = [f for f in cfg["output"]["fields"] if f not in known]
        if unknown:
            raise ConfigError("output.fields", f"unknown field(s) {', '.join(unknown)}; known: {', '.join(sorted(known))}")
        self.ckpt_dir = self.out / "checkpoints"
        old = sorted(self.out.glob("snap_*.h5")) + sorted(self.ckpt_dir.glob("ckpt_*.h5"))
        if old and not restart and not overwrite:
            raise InputError(f"output folder {self.out} already holds a run ({len(old)} snapshot/checkpoint files): "
                             f"continue it with --restart latest, or choose another --out, or pass --overwrite")
        check_writable(comm, self.out)  # OutputError on every rank; nothing written yet
        self._lock = OutputLock(comm, self.out)  # OutputBusy (exit 2) on every rank if another run holds it
        if old and overwrite and not restart:
            comm.barrier()
            if comm.rank == 0:
                for f in old + [self.out / "particles.xdmf", self.out / "diagnostics.csv"]:
                    f.unlink(missing_ok=True)
            comm.barrier()
        self.phash = physics_hash(cfg)

    # ------------------------------------------------------------------ setup
    def setup(self):
        from .io.checkpoint import CheckpointError, find_latest_checkpoint, read_checkpoint
        from .io.xdmf import SnapshotSeries
        from .simulation import Simulation

        cfg, comm = self.cfg, self.comm
        every = cfg["output"]["snapshot_every"]
        if self.restart:
            if self.restart == "latest":
                path = find_latest_checkpoint(comm, self.ckpt_dir)
                if path is None:
                    raise InputError(f"--restart latest: no valid checkpoint under {self.ckpt_dir}")
            else:
                path = self.restart
                if not os.path.isfile(path):
                    raise InputError(f"--restart: checkpoint file not found: {path}")
            try:
                particles, meta = read_checkpoint(comm, path)
            except CheckpointError as e:
                raise InputError(f"--restart: {e}") from None
            if meta.get("physics_hash") != self.phash:
                raise InputError(
                    f"--restart: checkpoint {path} was written with a different physical setup "
                    f"(config keys {', '.join(PHYSICS_KEYS)} must match; only time.end, output and parallel may change)")
            self.sim = Simulation(cfg, comm, particles=particles, state=meta["state"])
            self._restart_meta = meta
            self.next_snapshot = meta["next_snapshot"]
            self.snap_index = meta["snap_index"]
            self.series = SnapshotSeries.from_directory(comm, self.out / "particles.xdmf", t_max=self.sim.t)
            self.log.info(f"restarted from {path} at step {self.sim.step}, t = {self.sim.t:.6g} s "
                          f"on {comm.size} rank(s)")
        else:
            self.sim = Simulation(cfg, comm)
            self.next_snapshot = cfg["time"]["start"]
            self.snap_index = 0
            self.series = SnapshotSeries(comm, self.out / "particles.xdmf")
        self.every = every
        fields = cfg["output"]["fields"]
        unknown = [f for f in fields if not self.sim.P.has(f)]
        if unknown:
            raise ConfigError("output.fields", f"unknown field(s) {', '.join(unknown)}; this scene has "
                                               f"{', '.join(self.sim.P.field_names())}")
        self.fields = fields
        if comm.rank == 0:
            (self.out / "config.resolved.yaml").write_text(dump(cfg))
        self.diag_path = self.out / "diagnostics.csv"
        if comm.rank == 0 and not self.restart:
            self.diag_path.unlink(missing_ok=True)
        self.bubbles = None  # bubble diagnostics (psph/diagnostics/bubbles.py), only when enabled
        if cfg["diagnostics"]["bubbles"]["enabled"]:
            from .diagnostics.bubbles import BubbleMonitor

            self.bubbles = BubbleMonitor(cfg, self.sim, self.out,
                                         restart_state=self._restart_meta.get("bubbles") if self.restart else None)
        self.drop = None  # drop diagnostics (psph/diagnostics/drops.py), only when enabled
        if cfg["diagnostics"]["drop"]["enabled"]:
            from .diagnostics.drops import DropMonitor

            self.drop = DropMonitor(cfg, self.sim, self.out,
                                    restart_state=self._restart_meta.get("drop") if self.restart else None)
        self.last_ckpt_wall = time.perf_counter()
        m = self.sim.model
        self.log.info(f"psph {__version__}: {self.sim.n_global()} particles "
                      f"({self.sim.n_fluid0} fluid, {self.sim.n_wall0} wall) on {comm.size} rank(s); {m.summary()}")
        if self.sim.open_bc is not None:
            self.log.info(f"open boundaries: {self.sim.open_bc.describe()}")

    # ------------------------------------------------------------------ output
    def attrs(self) -> dict:
        s = self.sim
        return {"time": s.t, "step": s.step, "ranks": self.comm.size, "psph_version": __version__,
                "config": dump(self.cfg), "scheme": "wcsph", "kernel": s.model.kernel,
                "units": "SI (m, s, kg, Pa)", "dt": s.dt}

    def snapshot(self) -> None:
        path = self.out / f"snap_{self.snap_index:05d}.h5"
        with self.sim.wrapped_positions():
            self.series.write(self.comm, path, self.sim.P, self.fields, self.attrs())
        self.snap_index += 1
        self.diagnostics()

    def diagnostics(self) -> None:
        c = self.sim.conserved()
        row = {"step": self.sim.step, "t": self.sim.t, "dt": self.sim.dt,
               "dt_limit": self.sim.integrator.last_limit, "mass": c["mass"],
               "kinetic_energy": c["kinetic_energy"], "n_fluid": c["n_fluid"], "mass_out": c["mass_out"]}
        for a, p in enumerate(c["momentum"]):
            row[f"momentum_{'xyz'[a]}"] = p
        if self.sim.open_bc is not None:
            row.update(self.sim.open_bc.diagnostics())
        if self.comm.rank == 0:
            new = not self.diag_path.exists()
            with open(self.diag_path, "a", newline="") as fh:
                w = csv.DictWriter(fh, fieldnames=list(row))
                if new:
                    w.writeheader()
                w.writerow(row)
        self.log.info(f"step {self.sim.step} t {self.sim.t:.6g}: mass {c['mass']:.10g} kg, "
                      f"kinetic energy {c['kinetic_energy']:.6g} J, fluid particles {c['n_fluid']}")

    def checkpoint(self) -> str:
        from .io.checkpoint import write_checkpoint

        meta = {"state": self.sim.state_dict(), "next_snapshot": self.next_snapshot,
                "snap_index": self.snap_index, "physics_hash": self.phash, "psph_version": __version__,
                "config": dump(self.cfg)}
        if self.bubbles is not None:
            meta["bubbles"] = self.bubbles.state_dict()
        if self.drop is not None:
            meta["drop"] = self.drop.state_dict()
        with self.sim.checkpoint_fields():
            path = write_checkpoint(self.comm, self.ckpt_dir, self.sim.step, self.sim.P, meta,
                                    keep=self.cfg["output"]["keep_checkpoints"])
        self.last_ckpt_wall = time.perf_counter()
        self.log.info(f"checkpoint {path} (step {self.sim.step}, t = {self.sim.t:.6g} s)")
        return path

    # ------------------------------------------------------------------ loop
    def run(self) -> int:
        """Set up, step to the end (or a stop), write the last snapshot and checkpoint;
        the exit code.  The output folder is released however it ends."""
        try:
            return self._run()
        finally:
            self.close()

    def close(self) -> None:
        """Release the output folder's lock (run() does it when it returns or raises)."""
        if self._lock is not None:
            self._lock.release()
            self._lock = None

    def _run(self) -> int:
        from .log import Progress

        self.setup()
        sim, comm, cfg = self.sim, self.comm, self.cfg
        if self.snap_index == 0 and sim.t >= self.next_snapshot:
            self.snapshot()
            self.next_snapshot += self.every
        if self.bubbles is not None:
            self.bubbles.maybe_sample(sim)
        if self.drop is not None:
            self.drop.maybe_sample(sim)
        n = sim.n_global()
        prog = Progress(comm.rank, sim.t, self.t_end, n, every_steps=cfg["output"]["log_every"])
        ck_steps = cfg["output"]["checkpoint_every_steps"]
        ck_secs = cfg["output"]["checkpoint_every_seconds"]
        step_wall = 0.0
        code = EXIT_OK
        snap_written = False
        try:
            while sim.t < self.t_end * (1 - 1e-12) and (self.max_steps is None or sim.step < self.max_steps):
                t0 = time.perf_counter()
                sim.advance(self.t_end)
                step_wall = 0.9 * step_wall + 0.1 * (time.perf_counter() - t0) if sim.step > 1 else \
                    time.perf_counter() - t0
                prog.update(sim.step, sim.t, sim.dt, sim.integrator.last_limit, sim.P.n_real * comm.size)
                if self.bubbles is not None:
                    self.bubbles.maybe_sample(sim)
                if self.drop is not None:
                    self.drop.maybe_sample(sim)
                snap_written = False
                if sim.t >= self.next_snapshot * (1 - 1e-12):
                    self.snapshot()
                    snap_written = True
                    while self.next_snapshot <= sim.t * (1 + 1e-12):
                        self.next_snapshot += self.every
                due = (ck_steps and sim.step % ck_steps == 0) or \
                      (time.perf_counter() - self.last_ckpt_wall > ck_secs)
                if comm.any(due):
                    self.checkpoint()
                reason = self.stop.signal
                if self.walltime is not None and \
                        time.perf_counter() - self.wall0 + 3 * step_wall + 30 > self.walltime:
                    reason = reason or "walltime"
                reasons = [r for r in comm.allgather(reason) if r]
                if reasons:
                    prog.close()
                    self.log.warning(f"stopping at step {sim.step} on {reasons[0]}: writing a checkpoint")
                    if not snap_written:
                        self.snapshot()
                    self.checkpoint()
                    self.log.warning(f"checkpoint written; exit code {EXIT_CHECKPOINTED}: "
                                     f"continue with --restart latest")
                    if self.bubbles is not None:
                        self.bubbles.finish()
                    if self.drop is not None:
                        self.drop.finish()
                    return EXIT_CHECKPOINTED
        finally:
            prog.close()
        if not snap_written:
            self.snapshot()
        self.checkpoint()
        self.report()
        if self.bubbles is not None:
            self.bubbles.finish()
        if self.drop is not None:
            self.drop.finish()
        return code

    def report(self) -> None:
        sim = self.sim
        wall = sim.wall_time_steps
        n = sim.n_global()
        timers = {k: self.comm.max(v) for k, v in sorted(sim.solver.timers.items())}
        tot = sum(timers.values()) or 1.0
        split = ", ".join(f"{k} {100 * v / tot:.0f}%" for k, v in timers.items())
        # (per step of this process: after a restart sim.step counts the earlier segments too)
        self.log.info(f"done: step {sim.step}, t = {sim.t:.6g} s, {wall:.1f} s in the time loop, "
                      f"{n * sim.steps_timed / max(wall, 1e-12):.3g} particle-steps/s on {self.comm.size} rank(s); "
                      f"time split: {split}; {rebuild_summary(sim.solver.rebuild_stats())}")


def rebuild_summary(st: dict) -> str:
    """One line of neighbour-list reuse statistics (run log, bench)."""
    n = st["builds"] + st["inner_rebuilds"]
    if n == 0:
        return f"neighbour list: no build in {st['steps']} steps (reused throughout)"
    return (f"neighbour list: {n} builds in {st['steps']} steps "
            f"({st['steps_per_build']:.1f} steps per build; {st['inner_rebuilds']} of them inside a step)")


def estimate(cfg: dict) -> dict:
    """What `psph check` prints: counts, first time step and its limit, cost."""
    from .integrate import time_step
    from .model import build_model
    from .scene import generate

    m = build_model(cfg)
    sc = generate(cfg, m)
    fl = sc.data["kind"] == 0
    v = sc.data["v"][fl]
    vmax = float(np.sqrt((v ** 2).sum(axis=1).max())) if v.size else 0.0
    amax = float(np.linalg.norm(m.body_force))
    dt, limit = time_step(m, vmax, amax)
    span = cfg["time"]["end"] - cfg["time"]["start"]
    steps = int(np.ceil(span / dt))
    if cfg["time"]["max_steps"] is not None:
        steps = min(steps, cfg["time"]["max_steps"])
    return {"fluid_particles": sc.n_fluid, "wall_particles": sc.n_wall, "particles": sc.count,
            "dt": dt, "dt_limit": limit, "steps": steps, "particle_steps": steps * sc.count,
            "model": m.summary(), "open_faces": sc.open_faces,
            "domain": {"lo": [float(v) for v in sc.domain.lo], "hi": [float(v) for v in sc.domain.hi],
                       "periodic": list(sc.domain.periodic)}}
