"""Single-phase validation cases: Poiseuille, Couette, Taylor-Green, hydrostatic tank."""
from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ..config import validate
from ..simulation import Simulation


# --------------------------------------------------------------------------- references
def poiseuille_series(y, t, L, nu, F, nterms=200):
    """Morris, Fox & Zhu (1997) start-up of plane Poiseuille flow, y in [0, L]."""
    u = F / (2 * nu) * y * (L - y)
    for n in range(nterms):
        k = 2 * n + 1
        u -= 4 * F * L ** 2 / (nu * math.pi ** 3 * k ** 3) * np.sin(k * math.pi * y / L) * math.exp(
            -k * k * math.pi ** 2 * nu * t / L ** 2)
    return u


def couette_series(y, t, L, nu, V0, nterms=400):
    u = V0 * y / L
    for n in range(1, nterms + 1):
        u += 2 * V0 / (n * math.pi) * (-1) ** n * np.sin(n * math.pi * y / L) * math.exp(
            -n * n * math.pi ** 2 * nu * t / L ** 2)
    return u


# --------------------------------------------------------------------------- options
class Options(dict):
    """A case's --opt values that remember which keys the case's build read (with get, [] or
    `in`, present or not).  run_case refuses a key the build never read: a misspelt option,
    or one that this case does not have (`--opt nu=0.2` on static_drop, before that case
    took a viscosity, was silently ignored), would otherwise give a run that looks like the
    intended one."""

    def __init__(self, *args, **kw):
        super().__init__(*args, **kw)
        self.read = set()

    def get(self, key, default=None):
        self.read.add(key)
        return super().get(key, default)

    def __getitem__(self, key):
        self.read.add(key)
        return super().__getitem__(key)

    def __contains__(self, key):
        self.read.add(key)
        return super().__contains__(key)

    def setdefault(self, key, default=None):
        self.read.add(key)
        return super().setdefault(key, default)


def with_defaults(opts, **defaults):
    """opts over defaults, as {**defaults, **opts}, keeping the record of what is read when
    opts is an Options (a plain dict copy would stop recording)."""
    if isinstance(opts, Options):
        out = Options({**defaults, **dict(opts)})
        out.read = opts.read
        return out
    return {**defaults, **opts}


def unused_options(opts: Options) -> list:
    return sorted(k for k in dict.keys(opts) if k not in opts.read)


# --------------------------------------------------------------------------- cases
@dataclass
class Case:
    name: str
    doc: str
    resolutions: tuple  # default sweep (particles across the characteristic length)
    ci_resolution: int
    build: Callable  # (N, opts) -> raw config dict
    measure: Callable  # (sim, history, opts) -> metrics dict
    reference: dict
    observe_every: int = 0  # steps between observe() calls (0: never)
    observe: Callable | None = None
    error_metric: str = ""  # metric used for the convergence order
    opts: dict = field(default_factory=dict)


def _channel(N, opts, moving_top: float | None):
    L, nu, rho = 1e-3, 1e-6, 1000.0
    dx = L / N
    nx = max(int(opts.get("nx", 8)), 6)
    cfg = {
        "name": "couette" if moving_top is not None else "poiseuille",
        "dim": 2,
        "domain": {"lo": [0.0, 0.0], "hi": [nx * dx, L], "periodic": [True, False]},
        "resolution": {"dx": dx, "h_factor": float(opts.get("h_factor", 2.0)), "kernel": opts.get("kernel", "wendland_c2")},
        "phases": {"water": {"rho0": rho, "mu": nu * rho}},
        "eos": {"velocity_scale": 2.5e-5, "mach": 0.1},
        "fluid": [{"shape": {"all": True}, "phase": "water"}],
        "walls": [{"faces": ["y-"]}, {"faces": ["y+"], "velocity": [moving_top or 0.0, 0.0]}],
        "time": {"end": float(opts.get("end", 1.0)),
                 **({"viscous_factor": float(opts["viscous_factor"])} if "viscous_factor" in opts else {})},
        **({"viscosity": {"form": opts["viscous_form"]}} if "viscous_form" in opts else {}),
    }
    if moving_top is None:
        cfg["body_force"] = [2e-4, 0.0]
    return cfg


def _channel_measure(sim, history, opts, kind):
    L, nu = 1e-3, 1e-6
    P = sim.P
    fl = P.real("kind") == 0
    y = P.real("x")[fl, 1]
    u = P.real("v")[fl, 0]
    ys = np.concatenate(sim.comm.allgather(y))
    us = np.concatenate(sim.comm.allgather(u))
    if kind == "poiseuille":
        ue = poiseuille_series(ys, sim.t, L, nu, 2e-4)
    else:
        ue = couette_series(ys, sim.t, L, nu, 2.5e-5)
    l2 = float(np.sqrt(((us - ue) ** 2).sum() / (ue ** 2).sum()))
    linf = float(np.abs(us - ue).max() / np.abs(ue).max())
    return {"l2_error": l2, "linf_error": linf, "t_end": sim.t}


def _tg_build(N, opts):
    """Taylor-Green at N x N.  Defaults: the regularised configuration that meets
    the 2 % decay-rate target at N = 100: delta+-SPH-like, i.e. particle shifting
    (A = 6), continuity density with delta-SPH diffusion (delta = 0.1), Wendland
    C2 at h = 2 dx, no background pressure.  Options: shifting (bool),
    shift_coefficient, max_shift (dx), density ("continuity" | "summation"),
    density_diffusion, kernel, h_factor, background_pressure, end, tvf (1: the
    transport-velocity formulation of Adami et al. 2013, with density=summation,
    shifting=0 and background_pressure=0 for their p_b = rho c^2).  The unregularised
    standard WCSPH of the original case is {"shifting": False, "density":
    "summation", "h_factor": 1.3}."""
    U, Re = 1.0, 100.0
    dx = 1.0 / N
    return {
        "name": "taylor_green",
        "dim": 2,
        "params": {"U": U},
        "domain": {"lo": [0.0, 0.0], "hi": [1.0, 1.0], "periodic": [True, True]},
        "resolution": {"dx": dx, "h_factor": float(opts.get("h_factor", 2.0)), "kernel": opts.get("kernel", "wendland_c2")},
        "phases": {"fluid": {"rho0": 1.0, "mu": U * 1.0 / Re}},
        "eos": {"sound_speed": 10.0 * U, "background_pressure": float(opts.get("background_pressure", 0.0)),
                **({"transport_velocity": True} if _flag(opts.get("tvf", False)) else {})},
        "density": {"method": opts.get("density", "continuity"),
                    "diffusion": float(opts.get("density_diffusion", 0.1))},
        "fluid": [{
            "shape": {"all": True}, "phase": "fluid",
            "velocity": ["-U*cos(2*pi*x)*sin(2*pi*y)", "U*sin(2*pi*x)*cos(2*pi*y)"],
            "pressure": "-0.25*U*U*(cos(4*pi*x) + cos(4*pi*y))",
        }],
        "shifting": {"enabled": bool(opts.get("shifting", True)),
                     "coefficient": float(opts.get("shift_coefficient", 6.0)),
                     "max_shift": float(opts.get("max_shift", 0.1))},
        "time": {"end": float(opts.get("end", 1.0))},
    }


def _flag(v) -> bool:
    """An on/off option given as a bool, a number or a word."""
    if isinstance(v, str):
        return v.strip().lower() in ("1", "1.0", "true", "yes", "on")
    return bool(v)


def _tg_observe(sim, history, opts):
    v = sim.P.real("v")
    vmax = float(np.sqrt((v ** 2).sum(axis=1).max())) if v.size else 0.0
    history.append((sim.t, sim.comm.max(vmax)))


def _tg_measure(sim, history, opts):
    Re = 100.0
    b = -8 * math.pi ** 2 / Re
    t = np.array([h[0] for h in history])
    vm = np.array([h[1] for h in history])
    # Least-squares slope of log max|u| against t (skip the first acoustic transient).
    sel = t >= 0.05 * t[-1]
    slope = float(np.polyfit(t[sel], np.log(vm[sel]), 1)[0])
    # L1 error of the velocity against the exact field at the end.
    P = sim.P
    x = P.real("x")
    v = P.real("v")
    e = math.exp(b * sim.t)
    ue = -e * np.cos(2 * math.pi * x[:, 0]) * np.sin(2 * math.pi * x[:, 1])
    ve = e * np.sin(2 * math.pi * x[:, 0]) * np.cos(2 * math.pi * x[:, 1])
    err = sim.comm.sum(float(np.abs(v[:, 0] - ue).sum() + np.abs(v[:, 1] - ve).sum()))
    ref = sim.comm.sum(float(np.abs(ue).sum() + np.abs(ve).sum()))
    return {"decay_rate": slope, "decay_rate_error": abs(slope - b) / abs(b), "l1_error": err / ref,
            "t_end": sim.t}


def _hydro_build(N, opts):
    H, W = 0.1, 0.1
    dx = H / N
    g = 9.81
    return {
        "name": "hydrostatic",
        "dim": 2,
        "params": {"H": H, "g": g, "rho": 1000.0},
        "domain": {"lo": [0.0, 0.0], "hi": [W, 1.5 * H]},
        "resolution": {"dx": dx, "h_factor": float(opts.get("h_factor", 1.3)), "kernel": opts.get("kernel", "cubic_spline")},
        "phases": {"water": {"rho0": 1000.0, "mu": float(opts.get("mu", 1e-3))}},
        "eos": {"velocity_scale": math.sqrt(2 * g * H), "mach": 0.1},
        "density": {"method": "continuity"},
        "viscosity": {"artificial_alpha": float(opts.get("alpha", 0.05))},
        "body_force": [0.0, -g],
        "fluid": [{"shape": {"box": {"lo": [0.0, 0.0], "hi": [W, H]}}, "phase": "water",
                   "pressure": "rho*g*(H - y)"}],
        "walls": [{"faces": ["x-", "x+", "y-"]}],
        "time": {"end": 1e9, "max_steps": int(opts.get("steps", 20000))},
    }


def _hydro_measure(sim, history, opts):
    H, g, rho = 0.1, 9.81, 1000.0
    P = sim.P
    fl = P.real("kind") == 0
    x = P.real("x")[fl]
    p = P.real("p")[fl] - sim.model.p_background
    pe = rho * g * (H - x[:, 1])
    err = sim.comm.max(float(np.abs(p - pe).max()) if p.size else 0.0) / (rho * g * H)
    # Particles must stay inside the walls: x in [0, W], y >= 0 (the top is open).
    lo, hi = (0.0, 0.0), (0.1, None)
    out = int(((x[:, 0] < lo[0]) | (x[:, 0] > hi[0]) | (x[:, 1] < lo[1])).sum())
    crossings = int(sim.comm.sum(out)) + int(sim.n_removed)
    # pressure error away from the free surface (below 0.9 H), for reference
    deep = x[:, 1] < 0.9 * H
    err_deep = sim.comm.max(float(np.abs(p - pe)[deep].max()) if deep.any() else 0.0) / (rho * g * H)
    return {"pressure_error": err, "pressure_error_deep": err_deep, "wall_crossings": crossings,
            "steps": sim.step}


def _poiseuille_measure(sim, history, opts):
    return _channel_measure(sim, history, opts, "poiseuille")


def _couette_measure(sim, history, opts):
    return _channel_measure(sim, history, opts, "couette")


CASES: dict[str, Case] = {
    "poiseuille": Case(
        "poiseuille", "plane Poiseuille start-up between no-slip walls (Morris, Fox & Zhu 1997)",
        (10, 20, 40), 20, lambda N, o: _channel(N, o, None), _poiseuille_measure,
        {"L": 1e-3, "nu": 1e-6, "F": 2e-4, "u_max": 2.5e-5, "solution": "series, VALIDATION.md"},
        error_metric="l2_error"),
    "couette": Case(
        "couette", "plane Couette start-up, top wall at V0 = 2.5e-5 m/s",
        (10, 20, 40), 20, lambda N, o: _channel(N, o, 2.5e-5), _couette_measure,
        {"L": 1e-3, "nu": 1e-6, "V0": 2.5e-5, "solution": "series, VALIDATION.md"},
        error_metric="l2_error"),
    "taylor_green": Case(
        "taylor_green", "Taylor-Green vortex, periodic unit square, Re = 100",
        (25, 50, 100), 30, _tg_build, _tg_measure,
        {"Re": 100, "U": 1.0, "decay_rate": -8 * math.pi ** 2 / 100},
        observe_every=10, observe=_tg_observe, error_metric="decay_rate_error"),
    "hydrostatic": Case(
        "hydrostatic", "water column at rest in a tank with gravity, 20,000 steps",
        (10, 20, 40), 20, _hydro_build, _hydro_measure,
        {"H": 0.1, "rho": 1000.0, "g": 9.81, "solution": "p = rho g (H - y)"},
        error_metric="pressure_error"),
}

from .hard_cases import CASES as _HARD  # noqa: E402  (bubble_rest, viscous_drop, filament)
from .two_phase import CASES as _TWO_PHASE  # noqa: E402  (static_drop(_3d), square_drop, oscillating_drop(_3d))

CASES.update(_TWO_PHASE)
CASES.update(_HARD)


def run_case(name: str, N: int, comm, opts: dict | None = None, progress: float | None = None,
             checkpoint: dict | None = None) -> dict | None:
    """Run one case at resolution N; returns the JSON-ready result object, or None
    when the run stopped early with a checkpoint written (checkpoint's max_steps or
    walltime).
    progress: seconds of wall time between progress lines on stderr (rank 0; None: none),
    for the long cases (a 3D drop at 40 per diameter runs for an hour or more).
    checkpoint: {"dir": folder, "every": seconds or None, "max_steps": int or None,
    "walltime": seconds or None}: continue from the folder's newest checkpoint of this
    case if there is one, and write one there every `every` s, on stopping and at the end
    (psph/validate/checkpointing.py)."""
    case = CASES[name]
    opts = Options(opts or {})
    try:
        raw = case.build(N, opts)
    except (ValueError, TypeError) as e:  # a value the build cannot read (--opt nu=abc): the CLI's exit 2
        given = ", ".join(f"{k}={v}" for k, v in dict.items(opts))
        raise ValueError(f"validate {name}: option value not understood ({e}); given: {given}") from None
    unused = unused_options(opts)
    if unused:
        raise ValueError(f"validate {name}: option(s) {', '.join(unused)} not used by this case"
                         f"{' with model ' + str(dict.get(opts, 'model')) if 'model' in dict.keys(opts) else ''}"
                         f" (it reads: {', '.join(sorted(opts.read))})")
    opts = dict(opts)
    cfg = validate(raw, source=f"<validate {name}>")
    history: list = []
    wall_before, segments, resumed = 0.0, 1, None
    if checkpoint is not None:
        from . import checkpointing

        key = checkpointing.case_key(name, N, opts, cfg)
        found = checkpointing.load(comm, checkpoint["dir"], key)
        schedule = checkpointing.Schedule(comm, checkpoint.get("every"), checkpoint.get("max_steps"),
                                          checkpoint.get("walltime"))
    if checkpoint is not None and found is not None:
        particles, meta = found
        sim = Simulation(cfg, comm, particles=particles, state=meta["state"])
        history = [tuple(h) for h in meta["history"]]
        wall_before, segments = float(meta["wall_time_s"]), int(meta["segments"]) + 1
        resumed = {"path": meta["path"], "step": sim.step, "t": sim.t}
        if sim.t > cfg["time"]["end"] * (1 + 1e-12):  # (measured at its t, not at the end asked for)
            raise checkpointing.ResumeError(f"--checkpoint: {meta['path']} is at t = {sim.t:.6g}, past the end "
                                            f"asked for ({cfg['time']['end']:.6g}): raise end or use another folder")
        if comm.rank == 0:
            print(f"validate {name} N={N}: continuing from {meta['path']} (step {sim.step}, t = {sim.t:.6g})",
                  file=sys.stderr, flush=True)
            from .. import __version__

            if meta.get("psph_version") != __version__:
                print(f"validate {name} N={N}: warning: the checkpoint was written by psph "
                      f"{meta.get('psph_version')}, this is {__version__}", file=sys.stderr, flush=True)
    else:
        sim = Simulation(cfg, comm)
        if case.observe:
            case.observe(sim, history, opts)
    t_end = cfg["time"]["end"]
    max_steps = cfg["time"]["max_steps"]
    n = sim.n_global()
    t0 = time.perf_counter()
    t_next = t0 + progress if progress else None
    while sim.t < t_end * (1 - 1e-12) and (max_steps is None or sim.step < max_steps):
        sim.advance(t_end)
        if case.observe and sim.step % case.observe_every == 0:
            case.observe(sim, history, opts)
        if t_next is not None and comm.rank == 0 and time.perf_counter() >= t_next:
            t_next += progress
            _progress_line(name, N, sim.t, t_end, sim.step, wall_before + time.perf_counter() - t0)
        if checkpoint is not None:
            write, stop = schedule.after_step()
            if sim.t >= t_end * (1 - 1e-12) or (max_steps is not None and sim.step >= max_steps):
                break  # done: the closing write and the figures below, not a stop
            if write:
                path = checkpointing.save(comm, checkpoint["dir"], sim, key, history,
                                          wall_before + time.perf_counter() - t0, segments)
            if stop:
                if comm.rank == 0:
                    print(f"validate {name} N={N}: stopped ({schedule.reason}) at step {sim.step}, "
                          f"t = {sim.t:.6g} of {t_end:.6g}; "
                          f"checkpoint {path}: run the same command again to continue", file=sys.stderr, flush=True)
                return None
    wall = wall_before + time.perf_counter() - t0
    if checkpoint is not None:  # (before the closing sample: a continuation must not see it twice)
        checkpointing.save(comm, checkpoint["dir"], sim, key, history, wall, segments)
    if case.observe:
        case.observe(sim, history, opts)
    metrics = case.measure(sim, history, opts)
    series = metrics.pop("series", None)  # optional time series of a case (e.g. static_drop)
    out = {
        "case": name,
        "model": "wcsph" if sim.model.interface == "none" else f"wcsph+{sim.model.interface}-{sim.model.interface_form}",
        "resolution": N,
        "particles": n,
        "steps": sim.step,
        "wall_time_s": wall,
        "particle_steps_per_s": n * sim.step / wall if wall > 0 else 0.0,
        "ranks": comm.size,
        **({"segments": segments, "resumed_from": resumed} if checkpoint is not None else {}),
        "metrics": metrics,
        "reference": case.reference,
        "options": opts,
    }
    if series is not None:
        out["series"] = series
    return out


def _progress_line(name: str, N: int, t: float, t_end: float, step: int, wall: float) -> None:
    """One line on stderr: simulated time, steps, wall time, and the wall time left
    if the remaining simulated time costs what the elapsed did."""
    frac = t / t_end if t_end > 0 else 1.0
    left = wall * (1.0 - frac) / frac if frac > 0 else float("nan")
    print(f"validate {name} N={N}: t = {t:.4g} of {t_end:.4g} ({100 * frac:.0f} %), step {step}, "
          f"{wall:.0f} s, about {left:.0f} s left", file=sys.stderr, flush=True)


def convergence_orders(results: list, metric: str) -> list:
    """Observed order between successive resolutions: log(e1/e2)/log(N2/N1)."""
    out = []
    for a, b in zip(results, results[1:]):
        e1, e2 = a["metrics"][metric], b["metrics"][metric]
        if e1 > 0 and e2 > 0:
            out.append(math.log(e1 / e2) / math.log(b["resolution"] / a["resolution"]))
        else:
            out.append(float("nan"))
    return out
