"""`python -m psph workprecision`: error against wall-clock time (issue 8).

Runs validation cases of psph.validate through their Python API
(``run_case``) at several resolutions, with each interface model, and writes

    OUT/data/workprecision.json   every run: resolution, particles, steps, wall
                                  times, particle-steps/s, the error metric
                                  and the case's full metrics
    OUT/performance_CASE.png      log-log error against wall time, one line
                                  per model, points labelled by resolution
    OUT/performance.md            the tables, the plots, the command, the
                                  machine and the commit

Cases, their error metric and the default sweep (the case's own defaults for
everything but the end time; the interface model's defaults are whatever
psph.validate.two_phase and psph.physics use at the time of the run):

    static_drop       laplace_error   N = 10, 14, 20, 28, 40 per diameter, t = 0.5
    oscillating_drop  period_error    N = 10, 14, 20, 28 per diameter, t = 1.6 T
    poiseuille        l2_error        N = 10, 14, 20, 28, 40 across, t = 1 (single
                                      phase: one curve, no interface model)

Before the timed runs each (case, model) runs once at a small size for a few
steps so that Numba compilation (or the cache load) is not in the timings.
"wall time" is the whole run_case call (scene set-up, the DI colour
relaxation, the time loop, the measurement); "stepping" is run_case's own
wall_time_s (the time loop alone), from which particle-steps/s comes.

``--replot`` rebuilds the PNGs and performance.md from an existing JSON
without running anything.
"""
from __future__ import annotations

import argparse
import datetime as _dt
import json
import math
import os
import platform
import subprocess
import sys
import time
import warnings
from pathlib import Path

MODEL_LABELS = {"csf": "CSF (basic SPH)", "diffuse": "DI-SPH", None: "WCSPH (single phase)"}
MODEL_STYLE = {"csf": ("tab:blue", "o"), "diffuse": ("tab:red", "s"), None: ("tab:green", "^")}

# One oscillation of the 2D drop (Lamb n = 2, psph/validate/two_phase.py).
_T_OSC = 2 * math.pi / math.sqrt(6.0 / (0.2 ** 3 * 2.0))

SPECS = {
    "static_drop": {
        "metric": "laplace_error", "models": ("csf", "diffuse"),
        "resolutions": (10, 14, 20, 28, 40), "quick_resolutions": (8, 10),
        "opts": {"end": 0.5}, "quick_opts": {"end": 0.04}, "warmup_opts": {"end": 0.01},
        "length": "particles per drop diameter",
        "what": "run to t = 0.5",
        "metric_doc": "|Δp − σ/R_e| / (σ/R_e), Δp averaged over the second half of the run "
                      "(t ∈ [0.25, 0.5])",
    },
    "oscillating_drop": {
        "metric": "period_error", "models": ("csf", "diffuse"),
        "resolutions": (10, 14, 20, 28), "quick_resolutions": (8, 10),
        "opts": {"end": round(1.6 * _T_OSC, 4)}, "quick_opts": {"end": 0.03}, "warmup_opts": {"end": 0.01},
        "length": "particles per drop diameter",
        "what": f"run to t = 1.6 T = {1.6 * _T_OSC:.3f} (Lamb period T = {_T_OSC:.4f})",
        "metric_doc": "|T_measured − T| / T, T_measured from the shape moment I_xx − I_yy of the drop "
                      "as psph.validate.two_phase measures it at this commit (undefined, NaN, where it "
                      "finds no oscillation)",
    },
    "poiseuille": {
        "metric": "l2_error", "models": (None,),
        "resolutions": (10, 14, 20, 28, 40), "quick_resolutions": (8, 10),
        "opts": {}, "quick_opts": {"end": 0.05}, "warmup_opts": {"end": 0.02},
        "length": "particles across the channel",
        "what": "run to t = 1 s = L²/ν (the case's default); single phase: neither CSF nor DI applies, "
                "one curve; the particle count includes the wall particles",
        "metric_doc": "relative L2 velocity error against the Morris et al. (1997) series at the end",
    },
}
DEFAULT_CASES = tuple(SPECS)


# --------------------------------------------------------------------------- running
def _finite(x) -> bool:
    return isinstance(x, (int, float)) and math.isfinite(x)


def _git(*args) -> str:
    try:
        r = subprocess.run(["git", *args], capture_output=True, text=True,
                           cwd=Path(__file__).resolve().parents[1], timeout=20)
        return r.stdout.rstrip("\n") if r.returncode == 0 else ""
    except (OSError, subprocess.SubprocessError):
        return ""


def machine_info() -> dict:
    try:
        load = list(os.getloadavg())
    except OSError:
        load = []
    import numba
    import numpy

    dirty = [ln[3:] for ln in _git("status", "--porcelain", "--untracked-files=no", "--", "psph").splitlines()
             if len(ln) > 3]
    return {
        "host": platform.node(), "cpus": os.cpu_count(), "platform": platform.platform(),
        "python": platform.python_version(), "numpy": numpy.__version__, "numba": numba.__version__,
        "numba_threads": os.environ.get("NUMBA_NUM_THREADS", ""), "load_average": load,
        "commit": _git("rev-parse", "HEAD"), "commit_short": _git("rev-parse", "--short", "HEAD"),
        "commit_subject": _git("log", "-1", "--format=%s"), "uncommitted_psph_files": dirty,
    }


def run_one(case: str, model, N: int, comm, opts: dict) -> dict:
    """One validation run through psph.validate.run_case; returns the work-precision record."""
    from .validate.cases import run_case

    spec = SPECS[case]
    o = dict(opts)
    if model is not None:
        o["model"] = model
    t0, c0 = time.perf_counter(), time.process_time()
    rec = {"case": case, "model": model, "model_label": MODEL_LABELS[model], "resolution": N,
           "error_metric": spec["metric"], "options": o}
    try:
        r = run_case(case, N, comm, o)
    except Exception as e:  # an unstable run is a result too: recorded, not plotted
        rec.update({"failed": f"{type(e).__name__}: {e}", "wall_time_s": time.perf_counter() - t0,
                    "error": float("nan")})
        return rec
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    metrics = {k: v for k, v in r["metrics"].items() if not isinstance(v, (list, dict))}
    err = metrics.get(spec["metric"], float("nan"))
    rec.update({
        "model_name": r["model"], "particles": r["particles"], "steps": r["steps"], "ranks": r["ranks"],
        "wall_time_s": wall, "cpu_time_s": cpu, "stepping_time_s": r["wall_time_s"],
        "particle_steps_per_s": r["particle_steps_per_s"],
        "error": float(err) if err is not None else float("nan"), "metrics": metrics,
    })
    return rec


def _warmup(case, model, comm, N):
    """A few steps of the case (untimed): compiles or loads every Numba kernel it uses."""
    spec = SPECS[case]
    try:
        run_one(case, model, N, comm, dict(spec["warmup_opts"]))
    except Exception:  # noqa: BLE001  (a failing warm-up shows again in the timed run)
        pass


def _spec_record(case) -> dict:
    """The spec of a case as stored in the JSON, with the case's own description (psph.validate)."""
    from .validate.cases import CASES

    rec = {k: v for k, v in SPECS[case].items() if k != "models"}
    rec["what"] = f"{CASES[case].doc[:1].upper()}{CASES[case].doc[1:]}; {SPECS[case]['what']}"
    return rec


def run_sweep(cases, resolutions=None, quick=False, models=None, comm=None, log=print) -> dict:
    from .parallel.comm import world

    comm = comm or world()
    info = machine_info()
    started = _dt.datetime.now(_dt.timezone.utc)
    runs = []
    for case in cases:
        spec = SPECS[case]
        res = list(resolutions or (spec["quick_resolutions"] if quick else spec["resolutions"]))
        opts = dict(spec["quick_opts"] if quick else spec["opts"])
        for model in spec["models"]:
            if models is not None and model is not None and model not in models:
                continue
            with warnings.catch_warnings():  # (numpy's empty-slice warnings of an undefined metric)
                warnings.simplefilter("ignore", RuntimeWarning)
                _warmup(case, model, comm, min(res))
            for N in res:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", RuntimeWarning)
                    rec = run_one(case, model, N, comm, opts)
                runs.append(rec)
                if log and comm.rank == 0:
                    if "failed" in rec:
                        log(f"workprecision {case} {MODEL_LABELS[model]} N={N}: FAILED ({rec['failed']})")
                    else:
                        log(f"workprecision {case} {MODEL_LABELS[model]} N={N}: {rec['particles']} particles, "
                            f"{rec['steps']} steps, {rec['wall_time_s']:.2f} s "
                            f"({rec['particle_steps_per_s']:.3g} particle-steps/s), "
                            f"{spec['metric']} {rec['error']:.4g}")
    finished = _dt.datetime.now(_dt.timezone.utc)
    try:
        info["load_average_end"] = list(os.getloadavg())
    except OSError:
        pass
    return {
        "generated_utc": started.strftime("%Y-%m-%d %H:%M UTC"),
        "finished_utc": finished.strftime("%Y-%m-%d %H:%M UTC"),
        "total_wall_s": (finished - started).total_seconds(),
        "quick": bool(quick), "cases": list(cases), "machine": info,
        "specs": {c: _spec_record(c) for c in cases},
        "runs": runs,
    }


# --------------------------------------------------------------------------- output
def _fmt(x, digits=3):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "—"
    if isinstance(x, int):
        return f"{x:,}"
    if x == 0:
        return "0"
    if abs(x) >= 1e4 or abs(x) < 1e-2:
        return f"{x:.{digits - 1}e}"
    return f"{x:.{digits}g}"


def _fmt_err(x):
    if not _finite(x):
        return "—"
    return f"{100 * x:.2f} %" if x >= 1e-3 else f"{x:.2e}"


def observed_orders(runs) -> list:
    """log(e1/e2)/log(N2/N1) between successive resolutions with finite positive errors."""
    ok = [r for r in sorted(runs, key=lambda r: r["resolution"]) if _finite(r.get("error")) and r["error"] > 0]
    return [(a["resolution"], b["resolution"], math.log(a["error"] / b["error"]) / math.log(b["resolution"] / a["resolution"]))
            for a, b in zip(ok, ok[1:])]


def work_slope(runs):
    """Least-squares slope of log(error) against log(wall time) (NaN with fewer than two points)."""
    pts = [(math.log(r["wall_time_s"]), math.log(r["error"])) for r in runs
           if _finite(r.get("error")) and r["error"] > 0 and r.get("wall_time_s", 0) > 0 and "failed" not in r]
    if len(pts) < 2:
        return float("nan")
    mx = sum(p[0] for p in pts) / len(pts)
    my = sum(p[1] for p in pts) / len(pts)
    sxx = sum((p[0] - mx) ** 2 for p in pts)
    return sum((p[0] - mx) * (p[1] - my) for p in pts) / sxx if sxx > 0 else float("nan")


def _suspect(rec) -> str:
    """Why a finite error is not a measurement of what the metric means ('' if it is)."""
    m = rec.get("metrics", {})
    if rec["case"] == "oscillating_drop" and _finite(m.get("period")) and _finite(m.get("t_end")) \
            and m["period"] > m["t_end"]:
        return "fitted period longer than the run"
    return ""


def _note(rec) -> str:
    if "failed" in rec:
        return f"run failed: {rec['failed'][:120]}"
    m = rec.get("metrics", {})
    notes = []
    if rec["case"] == "oscillating_drop":
        nz = m.get("n_zero_crossings")
        T = m.get("period")
        if not _finite(rec.get("error")):
            notes.append(f"no period: {nz} zero crossing(s) of I_xx − I_yy after T/4")
        else:
            s = f"T = {_fmt(T, 4)}"
            if _finite(m.get("fit_residual")):
                s += f" (damped-sine fit, residual {_fmt(m['fit_residual'], 2)})"
            notes.append(s)
            if _suspect(rec):
                notes.append(f"T longer than the run (t = {_fmt(m.get('t_end'), 3)}): no full oscillation seen")
            notes.append(f"{nz} zero crossing(s) after T/4"
                         + (f", T from them {_fmt(m['period_zero_crossings'], 4)}"
                            if _finite(m.get("period_zero_crossings")) else ""))
    elif rec["case"] == "static_drop":
        notes.append(f"Δp = {_fmt(m.get('pressure_jump'), 4)} (σ/R_e = {_fmt(m.get('pressure_jump_reference'), 4)}), "
                     f"Ca_s = {_fmt(m.get('spurious_ca'))}")
    elif not _finite(rec.get("error")):
        notes.append("metric not defined")
    return "; ".join(notes)


def _groups(data, case):
    runs = [r for r in data["runs"] if r["case"] == case]
    models = []
    for r in runs:
        if r["model"] not in models:
            models.append(r["model"])
    return [(m, [r for r in runs if r["model"] == m]) for m in models]


def table_markdown(data, case) -> str:
    spec = data.get("specs", {}).get(case, SPECS.get(case, {}))
    metric = spec.get("metric", "error")
    lines = [f"| model | N | particles | steps | wall time (s) | of which stepping (s) | CPU time (s) | "
             f"particle-steps/s | {metric} | note |", "|---|---|---|---|---|---|---|---|---|---|"]
    for model, runs in _groups(data, case):
        for r in sorted(runs, key=lambda r: r["resolution"]):
            lines.append("| " + " | ".join([
                MODEL_LABELS.get(model, str(model)), str(r["resolution"]), _fmt(r.get("particles")),
                _fmt(r.get("steps")), _fmt(r.get("wall_time_s")), _fmt(r.get("stepping_time_s")),
                _fmt(r.get("cpu_time_s")),
                _fmt(r.get("particle_steps_per_s")), _fmt_err(r.get("error")), _note(r)]) + " |")
    return "\n".join(lines)


def summary_lines(data, case) -> list:
    out = []
    for model, runs in _groups(data, case):
        label = MODEL_LABELS.get(model, str(model))
        ok = [r for r in runs if _finite(r.get("error"))]
        missing = [r["resolution"] for r in runs if not _finite(r.get("error"))]
        if not ok:
            out.append(f"- {label}: the metric is not defined at any resolution (N = "
                       f"{', '.join(map(str, missing))}); nothing to plot.")
            continue
        best = min(ok, key=lambda r: r["error"])
        orders = observed_orders(runs)
        s = (f"- {label}: lowest error {_fmt_err(best['error'])} at N = {best['resolution']} "
             f"({_fmt(best['wall_time_s'])} s); observed order in N: "
             + (", ".join(f"{a}→{b}: {o:.2f}" for a, b, o in orders) if orders else "—")
             + f"; slope d log(error) / d log(wall time): {_fmt(work_slope(runs), 2)}")
        if missing:
            s += f"; metric undefined (not plotted) at N = {', '.join(map(str, missing))}"
        out.append(s + ".")
    return out


def plot_case(data, case, path) -> bool:
    """log-log error against wall time, one line per model; False if matplotlib is missing."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return False
    spec = data.get("specs", {}).get(case, SPECS.get(case, {}))
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    notes, plotted = [], 0
    for k, (model, runs) in enumerate(_groups(data, case)):
        color, marker = MODEL_STYLE.get(model, ("k", "x"))
        offset = (5, 5) if k % 2 == 0 else (5, -12)  # (the labels of two models apart)
        label = MODEL_LABELS.get(model, str(model))
        ok = sorted([r for r in runs if _finite(r.get("error")) and r["error"] > 0 and r.get("wall_time_s", 0) > 0
                     and "failed" not in r], key=lambda r: r["resolution"])
        bad = [r["resolution"] for r in runs if r not in ok]
        if bad:
            notes.append(f"{label}: no {spec.get('metric', 'error')} at N = {', '.join(map(str, bad))}")
        if not ok:
            ax.plot([], [], marker=marker, color=color, linestyle="none",
                    label=f"{label} (no {spec.get('metric', 'error')}: nothing to plot)")
            continue
        plotted += 1
        ax.plot([r["wall_time_s"] for r in ok], [r["error"] for r in ok], marker=marker, color=color,
                label=label if model is not None else f"{label}: CSF / DI not applicable")
        odd = [r for r in ok if _suspect(r)]
        if odd:
            ax.plot([r["wall_time_s"] for r in odd], [r["error"] for r in odd], marker=marker, color=color,
                    linestyle="none", markerfacecolor="white", markersize=9)
            notes.append(f"{label}, hollow: {_suspect(odd[0])} (N = {', '.join(str(r['resolution']) for r in odd)})")
        for r in ok:
            ax.annotate(str(r["resolution"]), (r["wall_time_s"], r["error"]), textcoords="offset points",
                        xytext=offset, fontsize=8, color=color)
    ax.set_xscale("log")
    ax.set_yscale("log")
    from matplotlib.ticker import FuncFormatter

    fmt = FuncFormatter(lambda v, _: f"{v:g}")
    for axis in (ax.xaxis, ax.yaxis):
        axis.set_major_formatter(fmt)
        axis.set_minor_formatter(FuncFormatter(lambda v, _: f"{v:g}" if f"{v:.0e}"[0] in "25" else ""))
    ax.set_xlabel("wall time of the run (s, one core)")
    ax.set_ylabel(spec.get("metric", "error"))
    ax.set_title(f"{case}: {spec.get('metric', 'error')} against wall time\n(labels: N, {spec.get('length', '')})",
                 fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=9)
    if notes:
        ax.text(0.02, 0.02, "\n".join(notes), transform=ax.transAxes, fontsize=8, va="bottom", color="0.3")
    if not plotted:
        ax.text(0.5, 0.5, "no finite error to plot", transform=ax.transAxes, ha="center")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return True


def command_line(data) -> str:
    return data.get("command") or "python -m psph workprecision"


def _n_res(data) -> str:
    counts = sorted({len({r["resolution"] for r in data.get("runs", []) if r["case"] == c})
                     for c in data.get("cases", [])})
    return " or ".join(str(c) for c in counts) or "no"


def render_markdown(data, plots: dict) -> str:
    m = data.get("machine", {})
    dirty = m.get("uncommitted_psph_files") or []
    commit = m.get("commit_short") or "unknown"
    tree = ("the working tree had uncommitted changes in " + ", ".join(f"`{f}`" for f in dirty)
            if dirty else "clean tree under `psph/`")
    load = m.get("load_average") or []
    load_end = m.get("load_average_end") or []
    head = [
        "# Performance: error against wall-clock time",
        "",
        "<!-- generated by `python -m psph workprecision`; do not edit by hand -->",
        "",
        "Work-precision of the validation cases: the error metric of each case against the wall-clock",
        f"time of the run, at {_n_res(data)} resolutions, for the sharp-interface CSF model (\"basic SPH\") and the",
        "Cahn–Hilliard diffuse interface (DI-SPH) on the same axes. Every run goes through",
        "`psph.validate.run_case` with the case's default options (only the end time of the two drops is set), so the",
        "figures follow whatever the model defaults are at the commit below.",
        "",
        "Regenerate everything on this page (tables, plots, `docs/data/workprecision.json`) with one command:",
        "",
        f"    {command_line(data)}",
        "",
        "(`--quick` runs tiny resolutions as a smoke test; `--replot` rebuilds the page and the plots",
        "from the JSON without running; `--cases`, `--resolutions`, `--models` select.)",
        "",
        f"Generated {data.get('generated_utc', '?')} – {data.get('finished_utc', '?')} "
        f"({_fmt(data.get('total_wall_s'))} s in all) at commit `{commit}`"
        + (f" (\"{m.get('commit_subject')}\")" if m.get("commit_subject") else "") + f", {tree}.",
        "",
        "**Machine and load caveat.** The machine is a shared 2-core box "
        f"({m.get('cpus', '?')} CPUs, {m.get('platform', '?')}, Python {m.get('python', '?')}, "
        f"Numba {m.get('numba', '?')}, one Numba thread, one MPI rank) on which other jobs ran at the same time "
        f"(load average {', '.join(f'{x:.2f}' for x in load) or '?'} at the start, "
        f"{', '.join(f'{x:.2f}' for x in load_end) or '?'} at the end). Timings are comparable only within one run "
        "of the command, and even there to perhaps ±30 %; the errors do not depend on the load.",
        "",
        "*Wall time* is the whole `run_case` call: scene set-up (for DI the frozen-particle colour relaxation),",
        "the time loop and the measurement; *stepping* is the time loop alone (run_case's `wall_time_s`),",
        "from which particle-steps/s is computed; *CPU time* is the process time of the whole call, which the",
        "other jobs on the machine inflate much less than the wall time. Each case and model first runs a few untimed steps so that",
        "Numba compilation is not in the timings. N is the resolution of the case (see each section).",
        "",
    ]
    body = []
    for case in data.get("cases", []):
        spec = data.get("specs", {}).get(case, SPECS.get(case, {}))
        body += [f"## {case}", "", f"{spec.get('what', '')}. N = {spec.get('length', '')}. "
                 f"Error metric `{spec.get('metric', '')}`: {spec.get('metric_doc', '')}.", ""]
        if case in plots:
            body += [f"![{case}: error against wall time]({plots[case]})", ""]
        body += [table_markdown(data, case), ""]
        body += summary_lines(data, case) + [""]
    return "\n".join(head + body).rstrip() + "\n"


def write_outputs(data, out_dir) -> dict:
    """JSON, one PNG per case and performance.md under out_dir; returns the paths."""
    out = Path(out_dir)
    (out / "data").mkdir(parents=True, exist_ok=True)
    jpath = out / "data" / "workprecision.json"
    with open(jpath, "w") as fh:
        json.dump(data, fh, indent=2, default=float)
    plots = {}
    for case in data.get("cases", []):
        name = f"performance_{case}.png"
        if plot_case(data, case, out / name):
            plots[case] = name
    md = out / "performance.md"
    md.write_text(render_markdown(data, plots))
    return {"json": str(jpath), "markdown": str(md), "plots": [str(out / p) for p in plots.values()]}


# --------------------------------------------------------------------------- CLI
def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m psph workprecision", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--cases", default=",".join(DEFAULT_CASES),
                   help="comma-separated from: " + ", ".join(SPECS) + " (default: all)")
    p.add_argument("--resolutions", metavar="N,N,...",
                   help="resolutions for every selected case (default: each case's sweep)")
    p.add_argument("--models", metavar="csf,diffuse", help="interface models of the two-phase cases (default: both)")
    p.add_argument("--quick", action="store_true", help="tiny resolutions and short runs (a smoke test)")
    p.add_argument("--out", default="docs", metavar="DIR",
                   help="folder for performance.md, performance_*.png and data/workprecision.json (default: docs)")
    p.add_argument("--replot", action="store_true",
                   help="run nothing: rebuild the plots and performance.md from OUT/data/workprecision.json")
    return p


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    a = parser().parse_args(argv)
    if a.replot:
        jpath = Path(a.out) / "data" / "workprecision.json"
        try:
            data = json.loads(jpath.read_text())
        except (OSError, ValueError) as e:
            print(f"psph workprecision: error: cannot read {jpath}: {e}", file=sys.stderr)
            return 2
        paths = write_outputs(data, a.out)
        print(f"workprecision: rewrote {paths['markdown']} and {len(paths['plots'])} plot(s) from {jpath}")
        return 0
    cases = [c.strip() for c in a.cases.split(",") if c.strip()]
    bad = [c for c in cases if c not in SPECS]
    if bad or not cases:
        print(f"psph workprecision: error: unknown case(s) {', '.join(bad) or '(none)'}; "
              f"choose from {', '.join(SPECS)}", file=sys.stderr)
        return 2
    res = None
    if a.resolutions:
        try:
            res = [int(x) for x in a.resolutions.split(",") if x.strip()]
        except ValueError:
            res = []
        if not res or any(r <= 0 for r in res):
            print("psph workprecision: error: --resolutions needs positive integers, e.g. 10,14,20,28",
                  file=sys.stderr)
            return 2
    models = None
    if a.models:
        models = [m.strip() for m in a.models.split(",") if m.strip()]
        if not models or any(m not in ("csf", "diffuse") for m in models):
            print("psph workprecision: error: --models takes csf and/or diffuse", file=sys.stderr)
            return 2

    from .parallel.comm import world
    from . import log

    comm = world()
    log.setup(comm.rank, comm.size, level=30)  # warnings only: one line per run is printed below
    data = run_sweep(cases, res, a.quick, models, comm)
    data["command"] = "python -m psph workprecision" + (f" {' '.join(argv)}" if argv else "")
    if comm.rank == 0:
        paths = write_outputs(data, a.out)
        print(f"workprecision: wrote {paths['json']}, {paths['markdown']}, {len(paths['plots'])} plot(s) "
              f"({data['total_wall_s']:.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
