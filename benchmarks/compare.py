"""psph beside PySPH on the same cases: time per particle-step and errors (issue 8).

    scripts/in-env python benchmarks/compare.py            # Taylor-Green N = 100, square drop N = 24
    scripts/in-env python benchmarks/compare.py --quick    # Taylor-Green N = 50, square drop N = 12
        [--cases taylor_green,square_drop] [--tg N[,N..]] [--sd N[,N..]] [--repeat K]
        [--variants matched|std|all] [--psph-rev REV|worktree] [--wait-idle S]
        [--json benchmarks/results.json] [--doc docs/pysph_comparison.md]

Run with psph's python (scripts/in-env).  One invocation runs every code on
every case, one process at a time (a subprocess per run, one core each):

  psph   benchmarks/psph_case.py CASE N: the function behind `python -m psph
         validate CASE --resolution N --json F` (same build, loop, metrics and
         JSON), which also notes the CPU time of the loop; one rank (no mpirun),
         NUMBA_NUM_THREADS=1; psph is imported from a clean export of
         --psph-rev (default HEAD), not from the working tree with other
         people's uncommitted edits.  Its wall_time_s is the time loop only
         (setup excluded; a warm-up run first fills the Numba cache, so the
         first step loads compiled code instead of compiling it).
  PySPH  benchmarks/pysph_tg.py and benchmarks/pysph_square_drop.py with the
         venv of benchmarks/pysph_env.sh (created on demand), --no-openmp,
         OMP_NUM_THREADS=1; timed from the second step (setup, code generation
         and compilation excluded).

Throughput is particle-steps per second of the loop (particles x steps / loop
time), from the CPU time (robust on this shared 2-core machine, where other
jobs take turns on the cores) and from the wall time; the ratio columns are
psph's throughput over PySPH's (> 1: psph faster per step).  A "step" is each
code's own time step: psph's midpoint predictor-corrector evaluates the forces
twice per step, PySPH's PEC integrator once, so the table also gives the ratio
per force evaluation.  The dt of the two codes differ slightly (each uses its
own limits), so the steps to reach t_end differ too.  Before each timed run
the script waits (--wait-idle) for the other processes to leave the cores.

Writes the JSON (every run's full record: benchmarks/results.json, with
--quick benchmarks/results_quick.json) and the markdown tables of both files;
the text under the "Notes" heading of an existing markdown file is kept.
"""
from __future__ import annotations

import argparse
import datetime as _dt
import json
import os
import platform
import shlex
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
PYSPH_PY = os.path.join(HERE, ".pysph-venv", "bin", "python")
NOTES_MARK = "## Notes"
WAIT_IDLE = {"s": 120.0}  # before each timed run, wait up to this long for the machine to go quiet
WARMUP_N = {"taylor_green": 10, "square_drop": 12}  # tiny psph runs that fill the Numba cache

ONE_CORE = {"NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1",
            "MKL_NUM_THREADS": "1"}

# PySPH configurations per case: (label, extra script args).  "matched" is the one closest
# to psph's own configuration of the case; the others are PySPH's example defaults.
_TG_MATCHED = ("wcsph + delta-SPH + Fickian shifting (matched)", ["--scheme", "wcsph", "--variant", "matched"])
_TG_EDAC = ("edac (example default, pb = p0)", ["--scheme", "edac", "--variant", "example"])
_TG_PLAIN = ("wcsph (example default, no delta-SPH, no shifting)", ["--scheme", "wcsph", "--variant", "example"])
_SD_MATCHED = ("adami_stress, cubic spline (matched)", ["--scheme", "adami_stress", "--kernel", "CubicSpline"])
_SD_EXAMPLE = ("morris, quintic spline (example default)", ["--scheme", "morris", "--kernel", "QuinticSpline"])
PYSPH_RUNS = {
    "taylor_green": {"matched": [_TG_MATCHED], "std": [_TG_MATCHED, _TG_EDAC], "all": [_TG_MATCHED, _TG_EDAC, _TG_PLAIN]},
    "square_drop": {"matched": [_SD_MATCHED], "std": [_SD_MATCHED], "all": [_SD_MATCHED, _SD_EXAMPLE]},
}

METRICS = {  # shown in the table: (key, label)
    "taylor_green": [("decay_rate_error", "decay-rate error"), ("l1_error", "L1 velocity error")],
    "square_drop": [("laplace_error", "pressure-jump error"), ("radius_error", "radius error (rms)"),
                    ("spurious_ca", "Ca of spurious currents")],
}


PSPH_SRC = {"dir": ROOT}  # where psph is imported from (set by --psph-rev)


def psph_source(rev):
    """A folder holding psph/ at git revision rev (exported once into benchmarks/.psph-src/, keyed on the
    tree of psph/), so the benchmark does not pick up uncommitted edits of the working tree; 'worktree'
    uses the tree as is.  Returns (folder, description)."""
    if rev == "worktree":
        return ROOT, "worktree"

    def git(*a):
        return subprocess.run(["git", *a], cwd=ROOT, capture_output=True, text=True, check=True).stdout.strip()

    sha = git("rev-parse", rev)
    tree = git("rev-parse", f"{sha}:psph")
    dest = os.path.join(HERE, ".psph-src", tree[:12])
    if not os.path.isdir(os.path.join(dest, "psph")):
        os.makedirs(dest, exist_ok=True)
        arch = subprocess.run(["git", "archive", sha, "psph"], cwd=ROOT, capture_output=True, check=True).stdout
        subprocess.run(["tar", "-x", "-C", dest], input=arch, check=True)
    return dest, f"{sha[:12]} (psph/ tree {tree[:12]})"


def _env():
    env = dict(os.environ)
    env.update(ONE_CORE)
    if PSPH_SRC["dir"] != ROOT:
        env["PYTHONPATH"] = PSPH_SRC["dir"] + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    # no MPI launcher variables: psph runs as a singleton (one rank)
    for k in list(env):
        if k.startswith(("PMI_", "OMPI_", "MPI_LOCALNRANKS", "HYDRA_")):
            env.pop(k)
    return env


def _loadavg():
    try:
        return [round(x, 2) for x in os.getloadavg()]
    except OSError:
        return None


def _cpu_times():
    """(busy, total) jiffies of all CPUs from /proc/stat (None where unreadable)."""
    try:
        with open("/proc/stat") as fh:
            f = [int(x) for x in fh.readline().split()[1:]]
    except (OSError, ValueError):
        return None
    idle = f[3] + (f[4] if len(f) > 4 else 0)
    return sum(f) - idle, sum(f)


def busy_cores(interval=1.0):
    """Cores busy over the next `interval` seconds (all processes)."""
    a = _cpu_times()
    time.sleep(interval)
    b = _cpu_times()
    if a is None or b is None or b[1] == a[1]:
        return None
    return (b[0] - a[0]) / (b[1] - a[1]) * (os.cpu_count() or 1)


def wait_idle(limit_s, threshold=0.5):
    """Wait (at most limit_s) until the other processes use less than `threshold` cores."""
    t0 = time.time()
    while True:
        b = busy_cores(2.0)
        if b is None or b < threshold or time.time() - t0 > limit_s:
            return b
        print(f"  (machine busy: {b:.1f} cores in use by others; waiting)", flush=True)


LAST_RUN = {}


def _run(cmd, log, timeout=3600, cwd=None, idle_wait=None):
    print("+ " + " ".join(shlex.quote(c) for c in cmd), flush=True)
    others_before = wait_idle(WAIT_IDLE["s"] if idle_wait is None else idle_wait)
    import resource
    ru0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    c0 = _cpu_times()
    t0 = time.perf_counter()
    p = subprocess.run(cmd, cwd=cwd or ROOT, env=_env(), capture_output=True, text=True, timeout=timeout)
    wall = time.perf_counter() - t0
    c1 = _cpu_times()
    ru1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (ru1.ru_utime - ru0.ru_utime) + (ru1.ru_stime - ru0.ru_stime)
    busy = (c1[0] - c0[0]) / (c1[1] - c0[1]) * (os.cpu_count() or 1) if c0 and c1 and c1[1] > c0[1] else None
    LAST_RUN.clear()
    LAST_RUN.update({"process_wall_s": wall, "process_cpu_s": cpu, "cpu_share": cpu / wall if wall > 0 else None,
                     "others_busy_cores_before": others_before,
                     # cores used by everything else during the run (ours is cpu / wall)
                     "others_busy_cores_during": max(0.0, busy - cpu / wall) if busy is not None and wall > 0 else None})
    with open(log, "a") as fh:
        fh.write(f"\n$ {' '.join(cmd)}\n{p.stdout}\n{p.stderr}\n")
    if p.returncode != 0:
        tail = "\n".join((p.stdout + p.stderr).strip().splitlines()[-15:])
        raise RuntimeError(f"exit {p.returncode}: {' '.join(cmd)}\n{tail}")
    last = [l for l in p.stdout.splitlines() if l.strip()]
    if last:
        print("  " + last[-1], flush=True)
    return wall


def ensure_pysph(log):
    """The PySPH venv's python, building it on demand; (python, None) or (None, error text)."""
    p = subprocess.run(["bash", os.path.join(HERE, "pysph_env.sh")], cwd=ROOT, capture_output=True, text=True)
    with open(log, "a") as fh:
        fh.write(f"\n$ bash benchmarks/pysph_env.sh\n{p.stdout}\n{p.stderr}\n")
    if p.returncode != 0 or not os.path.exists(PYSPH_PY):
        return None, (p.stderr or p.stdout).strip()
    return PYSPH_PY, None


def psph_case(case, N, tmp, log):
    out = os.path.join(tmp, f"psph_{case}_{N}.json")
    cmd = [sys.executable, os.path.join(HERE, "psph_case.py"), case, str(N), "--json", out]
    la0 = _loadavg()
    _run(cmd, log, cwd=PSPH_SRC["dir"])
    r = json.load(open(out))[0]
    if r["ranks"] != 1:
        raise RuntimeError(f"psph ran on {r['ranks']} ranks, expected 1")
    r.pop("series", None)
    ps = r["particles"] * r["steps"]
    rec = {
        "code": "psph", "label": "validate defaults", "case": case, "resolution": N,
        "particles": r["particles"], "steps": r["steps"], "loop_s": r["wall_time_s"], "loop_cpu_s": r["loop_cpu_s"],
        "force_evaluations_per_step": 2,
        "s_per_particle_step": r["wall_time_s"] / ps, "s_per_particle_step_cpu": r["loop_cpu_s"] / ps,
        "particle_steps_per_s": r["particle_steps_per_s"], "particle_steps_per_cpu_s": ps / r["loop_cpu_s"],
        "metrics": r["metrics"], **LAST_RUN, "loadavg_before": la0, "loadavg_after": _loadavg(),
        "command": f"NUMBA_NUM_THREADS=1 python -m psph validate {case} --resolution {N} --json F",
        "command_with_cpu_time": f"NUMBA_NUM_THREADS=1 python benchmarks/psph_case.py {case} {N} --json F",
        "raw": r,
    }
    return rec


def pysph_case(py, case, N, label, extra, tmp, log):
    out = os.path.join(tmp, f"pysph_{case}_{N}_{abs(hash(label))}.json")
    if case == "taylor_green":
        cmd = [py, os.path.join(HERE, "pysph_tg.py"), "--nx", str(N), "--tf", "1.0"] + extra
    else:
        cmd = [py, os.path.join(HERE, "pysph_square_drop.py"), "--n", str(N)] + extra
    la0 = _loadavg()
    _run(cmd + ["--json", out], log)
    r = json.load(open(out))
    ps = r["particles"] * r["timed_steps"]
    r["s_per_particle_step_cpu"] = r["loop_cpu_s"] / ps
    r["particle_steps_per_cpu_s"] = ps / r["loop_cpu_s"]
    r.update({"label": label, **LAST_RUN, "loadavg_before": la0, "loadavg_after": _loadavg(),
              "command": "OMP_NUM_THREADS=1 " + " ".join(
                  ["benchmarks/.pysph-venv/bin/python", os.path.relpath(cmd[1], ROOT)] + cmd[2:])})
    return r


def _best(runs):
    """The run with the least loop CPU time; every run's timings are kept under 'trials'."""
    best = dict(min(runs, key=lambda r: r["loop_cpu_s"]))
    best["trials"] = [{k: r.get(k) for k in ("loop_s", "loop_cpu_s", "cpu_share", "others_busy_cores_during")}
                      for r in runs]
    return best


def machine():
    cpu = ""
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    try:
        mem = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2 ** 30
    except (ValueError, OSError):
        mem = 0.0
    try:
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True,
                                text=True).stdout.strip()
    except OSError:
        commit = ""
    return {"cpu": cpu, "cores": os.cpu_count(), "memory_gib": round(mem, 1), "os": platform.platform(),
            "python": platform.python_version(), "psph_commit": commit}


def _fmt(v, digits=3):
    if v is None:
        return "–"
    if isinstance(v, float):
        if v != 0 and (abs(v) < 1e-2 or abs(v) >= 1e4):
            return f"{v:.{digits}g}"
        return f"{v:.{digits}g}"
    return str(v)


def _ratio(ps, r):
    rc = ps["particle_steps_per_cpu_s"] / r["particle_steps_per_cpu_s"]
    rw = ps["particle_steps_per_s"] / r["particle_steps_per_s"]
    return rc, rw, rc * ps["force_evaluations_per_step"] / r["force_evaluations_per_step"]


def _case_table(c):
    L = []
    mcols = METRICS[c["case"]]
    head = ["code / configuration", "particles", "steps", "force evals / step", "loop wall s", "loop CPU s",
            "s / particle-step (CPU)", "particle-steps / s (wall)", "psph / PySPH throughput (CPU)",
            "same (wall)", "per force evaluation (CPU)"] + [lbl for _, lbl in mcols] + ["CPU share / others' cores"]
    L.append("| " + " | ".join(head) + " |")
    L.append("|" + "---|" * len(head))
    ps = c["psph"]
    for r in [ps] + c["pysph"]:
        if r["code"] == "psph":
            ratios = ["1 (reference)", "", ""]
        else:
            rc, rw, re_ = _ratio(ps, r)
            ratios = [f"**{rc:.2f}x**", f"{rw:.2f}x", f"{re_:.2f}x"]
        row = [("psph: " if r["code"] == "psph" else "PySPH: ") + r["label"],
               f"{r['particles']:,}", str(r["steps"]), str(r["force_evaluations_per_step"]),
               f"{r['loop_s']:.1f}", f"{r['loop_cpu_s']:.1f}", f"{r['s_per_particle_step_cpu']:.3g}",
               f"{r['particle_steps_per_s']:.3g}"] + ratios + [_fmt(r["metrics"].get(k)) for k, _ in mcols] + [
               f"{r.get('cpu_share') or 0:.2f} / {r.get('others_busy_cores_during') or 0:.2f}"]
        L.append("| " + " | ".join(row) + " |")
    L.append("")
    return L


def write_doc(results, path):
    """results: [(title, result dict)], each one compare.py invocation."""
    notes = ""
    if os.path.exists(path):
        old = open(path).read()
        if NOTES_MARK in old:
            notes = old[old.index(NOTES_MARK):].rstrip() + "\n"
    L = ["# psph beside PySPH\n"]
    L.append("Generated by `benchmarks/compare.py` (issue 8) from `benchmarks/results.json` (full resolutions) "
             "and `benchmarks/results_quick.json` (`--quick`), which hold every run's full record. Regenerate "
             "with the commands under \"Reproduce\"; the text under \"Notes\" is kept.\n")
    L.append("Throughput = particles x steps / loop time (setup and compilation excluded), one core per run. "
             "The ratio is psph's throughput over PySPH's: > 1 means psph advances a particle by one of its "
             "steps faster. psph's step evaluates the forces twice (midpoint predictor-corrector), PySPH's PEC "
             "step once, and both take nearly the same dt here, so \"per force evaluation\" doubles the ratio. "
             "The machine is shared (2 cores, other jobs running): CPU-time throughput is the primary figure, "
             "the wall-time one is given beside it, with each run's CPU share (CPU time / wall time) and the "
             "cores the other processes used meanwhile.\n")
    # summary
    L.append("## Summary\n")
    L.append("| run | case | N | particles | psph particle-steps / CPU s | PySPH configuration | PySPH particle-steps / CPU s "
             "| psph / PySPH | psph error | PySPH error |")
    L.append("|---|---|---|---|---|---|---|---|---|---|")
    for title, res in results:
        for c in res["cases"]:
            k, lbl = METRICS[c["case"]][0]
            ps = c["psph"]
            for r in c["pysph"]:
                L.append(f"| {title} | {c['case']} | {c['resolution']} | {ps['particles']:,} | "
                         f"{ps['particle_steps_per_cpu_s']:.3g} | {r['label']} | {r['particle_steps_per_cpu_s']:.3g} | "
                         f"**{_ratio(ps, r)[0]:.2f}x** | {lbl} {_fmt(ps['metrics'].get(k))} | "
                         f"{lbl} {_fmt(r['metrics'].get(k))} |")
    L.append("")
    L.append("## Cases\n")
    seen = set()
    for _, res in results:
        for c in res["cases"]:
            if c["case"] not in seen:
                seen.add(c["case"])
                L.append(f"**{c['case']}.** " + c["setup"] + "\n")
    for title, res in results:
        m = res["machine"]
        L.append(f"## {title}: `compare.py {' '.join(res['argv'])}`\n")
        L.append(f"Machine: {m['cpu']}, {m['cores']} cores, {m['memory_gib']} GiB, {m['os']}, Python {m['python']}; "
                 f"psph {res.get('psph_rev', m['psph_commit'])}, PySPH {res.get('pysph_version', '?')}. "
                 f"Date: {res['date']}. psph: one rank, NUMBA_NUM_THREADS=1; PySPH: --no-openmp, "
                 f"OMP_NUM_THREADS=1; one run at a time.\n")
        if res.get("pysph_error"):
            L.append(f"**PySPH could not be installed, only psph ran:**\n\n```\n{res['pysph_error']}\n```\n")
        for c in res["cases"]:
            L.append(f"### {c['case']}, N = {c['resolution']}\n")
            if c.get("repeat", 1) > 1:
                L.append(f"Each code ran {c['repeat']} times, alternating; the table gives each one's fastest run "
                         f"(least loop CPU time); every run's times are under \"trials\" in the JSON.\n")
            L += _case_table(c)
    L.append("## Reproduce\n")
    L.append("    bash benchmarks/pysph_env.sh          # once: PySPH in benchmarks/.pysph-venv (about 3.5 min)")
    for title, res in results:
        L.append("    scripts/in-env python benchmarks/compare.py " + " ".join(res["argv"]))
    srcs = sorted({os.path.relpath(os.path.dirname(os.path.dirname(r["psph_imported_from"])), ROOT)
                   for _, r in results if r.get("psph_imported_from")})
    L.append("\nOr one run at a time (what compare.py runs, in the repository root with psph's environment, "
             "scripts/in-env; to run the same psph revision as compare.py, prefix the psph commands with "
             + " or ".join(f"`PYTHONPATH={d}`" for d in srcs) + " after `git archive` has filled it, "
             "or let compare.py export it):\n")
    cmds = []
    for _, res in results:
        for c in res["cases"]:
            for r in [c["psph"]] + c["pysph"]:
                cmds.append(r["command"])
            cmds.append(c["psph"]["command_with_cpu_time"] + "   # the same psph run, with the loop's CPU time")
    for cmd in dict.fromkeys(cmds):
        L.append("    " + cmd)
    L.append("")
    L.append(notes if notes else NOTES_MARK + "\n\n(none yet)\n")
    with open(path, "w") as fh:
        fh.write("\n".join(L))


SETUP = {
    "taylor_green": (
        "2D Taylor–Green vortex, Re = 100 (U = 1, L = 1, nu = 0.01, rho0 = 1), periodic unit square, "
        "N x N particles, c0 = 10, t_end = 1, Wendland C2 at h = 2 dx in both codes (PySPH: WendlandQuintic). "
        "psph: its validate defaults (continuity density with delta-SPH diffusion delta = 0.1, Fickian "
        "shifting A = 6 after every step, no background pressure, midpoint predictor–corrector, "
        "dt = 0.25 h / (c0 + |u|max)). PySPH: pysph.examples.taylor_green with its WCSPHScheme (Tait EOS, "
        "continuity density, laminar viscosity, XSPH, PEC integrator, dt = 0.25 h / (c0 + U)) plus its "
        "delta-SPH (--delta-sph) and Fickian shifting every step with velocity correction (--shift-freq 1 "
        "--shift-kind fickian --shift-parameter 6 --shift-correct-vel): the same ingredients as psph's. "
        "PySPH edac: the example's EDAC scheme (pressure evolution instead of an EOS, transport velocity "
        "with background pressure p0 = c0^2 rho0, PEC), same kernel, h and dt; PySPH's most accurate "
        "weakly compressible Taylor-Green. "
        "Errors, the same definitions for both (psph/validate/cases.py): the decay-rate error "
        "|b_fit - b| / |b| of the least-squares slope of log max|u| over t >= 0.05 (b = -8 pi^2 nu), and the "
        "L1 velocity error at t_end."),
    "square_drop": (
        "2D square drop (side 0.3, N particles across it, dx = 0.3 / N) relaxing to a circle in a periodic "
        "1 x 1 box: rho = 1 both phases, sigma = 1, nu = 0.2, c0 = 20, h = 1.3 dx, cubic spline in both, "
        "t_end = 1; R = 0.3 / sqrt(pi) = 0.1693, dp = sigma / R = 5.91. psph: its validate defaults (CSF, "
        "capillary-stress form, background pressure sigma / h, summation density). PySPH: "
        "pysph.examples.surface_tension.square_droplet with its adami_stress scheme (Adami et al. 2010 "
        "stress form, Tait EOS gamma 1 with p0 = c0^2, transport-velocity PEC step, "
        "dt = 0.9 min(0.25 h / (1.1 c0), 0.125 h^2 / nu)). Errors, psph's definitions for both "
        "(psph/validate/two_phase.py): the pressure jump (mean p inside r < R/2 minus outside r > 1.5 R, "
        "averaged over t >= 0.5) against sigma / R; the rms radius error of the interface points at t_end; "
        "Ca = mu max|u| / sigma at t_end."),
}


def main(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="smaller resolutions (TG 50, square drop 12)")
    ap.add_argument("--cases", default="taylor_green,square_drop")
    ap.add_argument("--tg", default=None, help="Taylor-Green N, or a comma-separated list (default 100, --quick 50)")
    ap.add_argument("--sd", default=None, help="square-drop N, or a list (default 24, --quick 12)")
    ap.add_argument("--repeat", type=int, default=1,
                    help="run each code K times, alternating, and keep its fastest run (default 1)")
    ap.add_argument("--variants", default="std", choices=["matched", "std", "all"],
                    help="PySPH configurations: matched (the one closest to psph's), std (also PySPH's EDAC "
                         "Taylor-Green, the default), all (also the example defaults: plain wcsph, morris/quintic)")
    ap.add_argument("--psph-rev", default="HEAD",
                    help="git revision of psph to run (exported into benchmarks/.psph-src/; default HEAD), "
                         "or 'worktree' for the working tree with its uncommitted edits")
    ap.add_argument("--wait-idle", type=float, default=120.0, metavar="S",
                    help="before each timed run wait up to S seconds until other processes use < 0.5 cores")
    ap.add_argument("--json", default=None, help="default benchmarks/results.json, with --quick results_quick.json")
    ap.add_argument("--doc", default=os.path.join(ROOT, "docs", "pysph_comparison.md"))
    args = ap.parse_args(argv)
    if args.json is None:
        args.json = os.path.join(HERE, "results_quick.json" if args.quick else "results.json")
    res_N = {"taylor_green": [int(x) for x in (args.tg or ("50" if args.quick else "100")).split(",")],
             "square_drop": [int(x) for x in (args.sd or ("12" if args.quick else "24")).split(",")]}
    cases = [c.strip() for c in args.cases.split(",") if c.strip()]
    for c in cases:
        if c not in res_N:
            ap.error(f"unknown case {c!r}")

    PSPH_SRC["dir"], psph_rev = psph_source(args.psph_rev)
    WAIT_IDLE["s"] = args.wait_idle
    log = os.path.join(HERE, "compare.log")
    open(log, "w").close()
    tmp = tempfile.mkdtemp(prefix="psph_vs_pysph_")
    res = {"date": _dt.datetime.now().isoformat(timespec="seconds"), "machine": machine(),
           "argv": argv, "quick": args.quick, "psph_rev": psph_rev, "cases": []}
    where = subprocess.run([sys.executable, "-c", "import psph; print(psph.__file__)"], cwd=PSPH_SRC["dir"],
                           env=_env(), capture_output=True, text=True).stdout.strip()
    res["psph_imported_from"] = where
    print(f"psph {psph_rev} from {where}", flush=True)
    py, err = ensure_pysph(log)
    if err:
        print("PySPH unavailable (only psph runs):\n" + err, file=sys.stderr, flush=True)
        res["pysph_error"] = err
    else:
        res["pysph_version"] = subprocess.run([py, "-c", "import pysph; print(pysph.__version__)"],
                                              capture_output=True, text=True).stdout.strip()

    # Warm-up: fill psph's Numba cache (compiles on a fresh checkout) so the timed runs load it.
    for c in cases:
        _run([sys.executable, "-m", "psph", "validate", c, "--resolution", str(WARMUP_N[c]), "--opt", "end=0.005"], log,
             cwd=PSPH_SRC["dir"], idle_wait=0)

    for c in cases:
        for N in res_N[c]:
            entry = {"case": c, "resolution": N, "setup": SETUP[c], "psph": None, "pysph": [], "repeat": args.repeat}
            variants = PYSPH_RUNS[c][args.variants] if py else []
            trials = {"psph": []}
            for v in variants:
                trials[v[0]] = []
            for _ in range(args.repeat):  # alternate the codes, keep each one's fastest run (least CPU time)
                trials["psph"].append(psph_case(c, N, tmp, log))
                for label, extra in variants:
                    trials[label].append(pysph_case(py, c, N, label, extra, tmp, log))
            entry["psph"] = _best(trials["psph"])
            entry["pysph"] = [_best(trials[label]) for label, _ in variants]
            res["cases"].append(entry)
            with open(args.json, "w") as fh:  # after every case: a partial result survives an interruption
                json.dump(res, fh, indent=2, default=float)

    with open(args.json, "w") as fh:
        json.dump(res, fh, indent=2, default=float)
    docs = []
    for title, f in (("Full resolutions", os.path.join(HERE, "results.json")),
                     ("Quick", os.path.join(HERE, "results_quick.json"))):
        if os.path.abspath(f) == os.path.abspath(args.json):
            docs.append((title, res))
        elif os.path.exists(f):
            docs.append((title, json.load(open(f))))
    if os.path.abspath(args.json) not in [os.path.abspath(os.path.join(HERE, x)) for x in ("results.json", "results_quick.json")]:
        docs.append(("This run", res))
    write_doc(docs, args.doc)
    print(f"wrote {os.path.relpath(args.json, ROOT)} and {os.path.relpath(args.doc, ROOT)}")
    for c in res["cases"]:
        ps = c["psph"]
        for r in c["pysph"]:
            print(f"{c['case']} N={c['resolution']}: psph {ps['particle_steps_per_cpu_s']:.3g} vs PySPH "
                  f"[{r['label']}] {r['particle_steps_per_cpu_s']:.3g} particle-steps per CPU second: ratio "
                  f"{ps['particle_steps_per_cpu_s'] / r['particle_steps_per_cpu_s']:.2f} "
                  f"(wall: {ps['particle_steps_per_s'] / r['particle_steps_per_s']:.2f})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
