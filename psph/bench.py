"""`python -m psph bench`: throughput, time split, memory, scaling, compile time.

The parent process launches one worker per (case, rank count) under mpirun,
all in the same invocation so that ratios (2 ranks / 1 rank) are measured on
the same machine state.  Each worker builds the scene, runs a few warm-up
steps (Numba compile or cache load), then times a fixed number of steps and
prints one JSON line.

Cases (single-phase WCSPH, periodic boxes, Wendland C2, h = 1.3 dx):
    2d    Taylor-Green vortex, 224 x 224 = 50,176 particles
    3d    3D Taylor-Green-type vortex, 37^3 = 50,653 particles
    3d200 the same at 59^3 = 205,379 particles (scaling case)

Two-phase cases (the static drop of psph.validate.two_phase, 224 x 224 =
50,176 particles, 112 particles per drop diameter, cubic spline h = 1.5 dx):
    2d_csf   sharp-interface CSF (stress form)
    2d_di    Cahn-Hilliard diffuse interface (stress form, Brookshaw Laplacian), defaults
             (acoustic mobility, coupled: no extra steps)
    2d_di_capillary  the same with interface.mobility_rule: capillary (9x the mobility,
             sub-cycled Cahn-Hilliard steps: about 11 per step here)
When both run, the DI / CSF step-cost ratio is printed (issue 8: <= 1.5).

3D CSF cases (the 3D static drop, 24 particles per diameter, 46,656 particles, the cases'
quintic at 1.8 dx, sharp colour):
    3d_csf            stress form
    3d_csf_curv       curvature form (tangential divergence, zero net force)
    3d_csf_curv_w     the same with interface.curvature_widths [2.2, 2.8] (csf (5w))
When they run, each one's step cost over 3d_csf's is printed, with the cost per
step of the time loop (the two-width's capillary limit also shortens the step: check the
`dt_limit` of a run).
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import subprocess
import sys
import time

CASES = {
    "2d": {"dim": 2, "n": 224},
    "3d": {"dim": 3, "n": 37},
    "3d200": {"dim": 3, "n": 59},
    "2d_csf": {"dim": 2, "n": 224, "model": "csf"},
    "2d_di": {"dim": 2, "n": 224, "model": "diffuse"},
    "2d_di_capillary": {"dim": 2, "n": 224, "model": "diffuse", "opts": {"mobility_rule": "capillary"}},
    "3d_csf": {"dim": 3, "n": 24, "model": "csf", "case": "static_drop_3d", "opts": {"colour_smoothing": "0"}},
    "3d_csf_curv": {"dim": 3, "n": 24, "model": "csf", "case": "static_drop_3d",
                    "opts": {"colour_smoothing": "0", "form": "curvature"}},
    "3d_csf_curv_w": {"dim": 3, "n": 24, "model": "csf", "case": "static_drop_3d",
                      "opts": {"colour_smoothing": "0", "form": "curvature", "curvature_widths": "2.2,2.8"}},
}


def case_config(name: str) -> dict:
    c = CASES[name]
    if "model" in c:
        from .validate.two_phase import CASES as TWO_PHASE

        case = c.get("case", "static_drop")
        n = c["n"] if case == "static_drop_3d" else c["n"] // 2  # (2D: a 112-per-diameter drop in 224^2)
        raw = TWO_PHASE[case].build(n, {"model": c["model"], "end": 1e9, **c.get("opts", {})})
        raw["name"] = f"bench_{name}"
        return raw
    n, dim = c["n"], c["dim"]
    dx = 1.0 / n
    if dim == 2:
        vel = ["-cos(2*pi*x)*sin(2*pi*y)", "sin(2*pi*x)*cos(2*pi*y)"]
    else:
        vel = ["sin(2*pi*x)*cos(2*pi*y)*cos(2*pi*z)", "-cos(2*pi*x)*sin(2*pi*y)*cos(2*pi*z)", "0"]
    return {
        "name": f"bench_{name}", "dim": dim,
        "domain": {"lo": [0.0] * dim, "hi": [1.0] * dim, "periodic": [True] * dim},
        "resolution": {"dx": dx, "h_factor": 1.3, "kernel": "wendland_c2"},
        "phases": {"fluid": {"rho0": 1.0, "mu": 0.01}},
        "eos": {"sound_speed": 10.0},
        "fluid": [{"shape": {"all": True}, "phase": "fluid", "velocity": vel}],
        "time": {"end": 1e9},
    }


def worker(name: str, steps: int, warmup: int, overrides=()) -> dict:
    from .config import apply_override, validate
    from .parallel.comm import world
    from .simulation import Simulation

    comm = world()
    t0 = time.perf_counter()
    raw = case_config(name)
    for o in overrides:
        apply_override(raw, o)
    cfg = validate(raw)
    sim = Simulation(cfg, comm)
    t_setup = time.perf_counter() - t0
    t1 = time.perf_counter()
    sim.advance(1e9)  # first step: compile or load the Numba cache
    t_first = time.perf_counter() - t1
    for _ in range(max(warmup - 1, 0)):
        sim.advance(1e9)
    sim.solver.timers.clear()
    sim.solver.halo.reset_counters()
    sim.solver.reset_counters()
    comm.barrier()
    t2 = time.perf_counter()
    for _ in range(steps):
        sim.advance(1e9)
    comm.barrier()
    wall = time.perf_counter() - t2
    n = sim.n_global()
    timers = {k: comm.max(v) for k, v in sorted(sim.solver.timers.items())}
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024  # bytes (Linux: kB)
    rss_tot = comm.sum(rss)
    return {
        "case": name, "overrides": list(overrides), "ranks": comm.size, "particles": n, "steps": steps,
        "wall_time_s": wall,
        "particle_steps_per_s": n * steps / wall,
        "particle_steps_per_s_per_core": n * steps / wall / comm.size,
        "time_split_s": timers, "comm_fraction": timers.get("halo", 0.0) / wall if wall else 0.0,
        "migrate_fraction": timers.get("migrate", 0.0) / wall if wall else 0.0,
        "setup_s": t_setup, "first_step_s": t_first,
        "peak_rss_bytes_total": rss_tot, "peak_rss_bytes_per_particle": rss_tot / n,
        "field_bytes_per_particle": sim.P.nbytes_per_particle(),
        "halo_bytes_sent": comm.sum(sim.solver.halo.bytes_sent),
        "neighbour_list": sim.solver.rebuild_stats(),
    }


def io_worker(n_total: int, directory: str) -> dict:
    """Write a snapshot and a checkpoint of n_total 3D particles; time them."""
    import numpy as np

    from .io.checkpoint import write_checkpoint
    from .io.snapshot import write_snapshot
    from .parallel.comm import world
    from .scene import make_particles

    comm = world()
    n = n_total // comm.size + (1 if comm.rank < n_total % comm.size else 0)
    P = make_particles(3)
    rng = np.random.default_rng(comm.rank)
    start = comm.exscan_int(n)
    P.add_real({"gid": np.arange(start, start + n), "x": rng.random((n, 3)), "v": rng.random((n, 3)),
                "rho": rng.random(n), "p": rng.random(n), "m": rng.random(n)}, n)
    fields = ["gid", "x", "v", "rho", "p", "kind", "phase"]
    snap_bytes = comm.sum(sum(P.real(f).nbytes for f in fields))
    ckpt_bytes = comm.sum(sum(P.real(f).nbytes for f in P.field_names()))
    out = {}
    for rep in range(2):  # the first write also creates the file system's metadata
        comm.barrier()
        t0 = time.perf_counter()
        write_snapshot(comm, os.path.join(directory, f"snap_{rep}.h5"), P, fields, {"time": 0.0})
        comm.barrier()
        t1 = time.perf_counter()
        write_checkpoint(comm, os.path.join(directory, "ck"), rep, P, {"t": 0.0}, keep=1)
        comm.barrier()
        t2 = time.perf_counter()
        out = {"snapshot_s": t1 - t0, "checkpoint_s": t2 - t1}
    return {"case": "io", "ranks": comm.size, "particles": n_total, "snapshot_bytes": snap_bytes,
            "checkpoint_bytes": ckpt_bytes, **out,
            "snapshot_MB_per_s": snap_bytes / out["snapshot_s"] / 1e6,
            "checkpoint_MB_per_s": ckpt_bytes / out["checkpoint_s"] / 1e6}


def dd_speed(directory: str, mbytes: int = 512) -> float:
    """Raw sequential write speed of the disk (MB/s) by dd with a final fsync."""
    path = os.path.join(directory, "dd.bin")
    t0 = time.perf_counter()
    subprocess.run(["dd", "if=/dev/zero", f"of={path}", "bs=1M", f"count={mbytes}", "conv=fsync"],
                   capture_output=True, check=True)
    dt = time.perf_counter() - t0
    os.unlink(path)
    return mbytes * 1.048576 / dt


def _launch(name: str, ranks: int, steps: int, warmup: int, env: dict, overrides=()) -> dict:
    cmd = [sys.executable, "-m", "psph.bench", "--worker", name, "--steps", str(steps), "--warmup", str(warmup)]
    for o in overrides:
        cmd += ["--set", o]
    if ranks > 1 or shutil.which("mpirun"):
        cmd = ["mpirun", "-n", str(ranks)] + cmd
    r = subprocess.run(cmd, capture_output=True, text=True, env=env)
    if r.returncode != 0:
        raise RuntimeError(f"bench worker {name} on {ranks} rank(s) failed:\n{r.stderr[-3000:]}")
    lines = [ln for ln in r.stdout.splitlines() if ln.startswith("{")]
    return json.loads(lines[-1])


def main(argv=None) -> int:
    from .run import rebuild_summary

    p = argparse.ArgumentParser(prog="python -m psph bench", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--cases", default="2d,3d", help="comma-separated from: " + ", ".join(CASES))
    p.add_argument("--ranks", default="1,2", help="rank counts to compare, e.g. 1,2")
    p.add_argument("--steps", type=int, default=20, help="timed steps per run")
    p.add_argument("--warmup", type=int, default=2, help="untimed steps first (compile/cache load)")
    p.add_argument("--json", metavar="FILE", help="write all results as JSON")
    p.add_argument("--cold", action="store_true", help="also measure a cold Numba start (empty cache dir)")
    p.add_argument("--io", action="store_true",
                   help="instead: snapshot and checkpoint write throughput against dd, 1M particles")
    p.add_argument("--io-particles", type=int, default=1_000_000)
    p.add_argument("--dir", default=None, help="folder for the I/O test files (default: a temporary folder in .)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="config override for every case, e.g. parallel.skin=0.2 (repeatable)")
    p.add_argument("--worker", help=argparse.SUPPRESS)
    a = p.parse_args(argv)
    if a.worker == "io":
        res = io_worker(a.io_particles, a.dir)
        from .parallel.comm import world

        if world().rank == 0:
            print(json.dumps(res), flush=True)
        return 0
    if a.io:
        import tempfile

        env = {**os.environ, "NUMBA_NUM_THREADS": "1"}
        results = []
        with tempfile.TemporaryDirectory(dir=a.dir or ".") as d:
            raw = dd_speed(d)
            print(f"disk: dd sequential write with fsync {raw:.0f} MB/s", flush=True)
            for k in [int(r) for r in a.ranks.split(",")]:
                cmd = ["mpirun", "-n", str(k), sys.executable, "-m", "psph.bench", "--worker", "io",
                       "--io-particles", str(a.io_particles), "--dir", d]
                r = subprocess.run(cmd, capture_output=True, text=True, env=env)
                if r.returncode:
                    print(r.stderr[-3000:], file=sys.stderr)
                    return 1
                res = json.loads([ln for ln in r.stdout.splitlines() if ln.startswith("{")][-1])
                res["dd_MB_per_s"] = raw
                results.append(res)
                print(f"io {k} rank(s), {res['particles']} particles: snapshot {res['snapshot_bytes'] / 1e6:.0f} MB "
                      f"in {res['snapshot_s']:.2f} s ({res['snapshot_MB_per_s']:.0f} MB/s, "
                      f"{res['snapshot_MB_per_s'] / raw:.2f} of dd); checkpoint {res['checkpoint_bytes'] / 1e6:.0f} MB "
                      f"in {res['checkpoint_s']:.2f} s ({res['checkpoint_MB_per_s']:.0f} MB/s, "
                      f"{res['checkpoint_MB_per_s'] / raw:.2f} of dd)", flush=True)
        if a.json:
            with open(a.json, "w") as fh:
                json.dump(results, fh, indent=2)
        return 0
    if a.worker:
        res = worker(a.worker, a.steps, a.warmup, a.set)
        from .parallel.comm import world

        if world().rank == 0:
            print(json.dumps(res), flush=True)
        return 0
    cases = [c.strip() for c in a.cases.split(",") if c.strip()]
    bad = [c for c in cases if c not in CASES]
    if bad:
        print(f"psph bench: error: unknown case(s) {', '.join(bad)}; choose from {', '.join(CASES)}", file=sys.stderr)
        return 2
    ranks = [int(r) for r in a.ranks.split(",")]
    env = {**os.environ, "NUMBA_NUM_THREADS": "1"}
    results = []
    for c in cases:
        if a.cold:
            import tempfile

            with tempfile.TemporaryDirectory() as d:
                r = _launch(c, 1, 1, 1, {**env, "NUMBA_CACHE_DIR": d})
                print(f"{c}: cold start (compile) first step {r['first_step_s']:.1f} s", flush=True)
                r["cold"] = True
                results.append(r)
        base = None
        for k in ranks:
            r = _launch(c, k, a.steps, a.warmup, env, a.set)
            results.append(r)
            if k == ranks[0]:
                base = r
            sp = base["wall_time_s"] / r["wall_time_s"] * (r["steps"] / base["steps"]) if base else 1.0
            split = ", ".join(f"{n} {100 * v / r['wall_time_s']:.0f}%" for n, v in r["time_split_s"].items())
            print(f"{c}: {r['particles']} particles, {k} rank(s): {r['particle_steps_per_s']:.3g} particle-steps/s "
                  f"({r['particle_steps_per_s_per_core']:.3g} per core), speed-up {sp:.2f}x over {ranks[0]} rank(s); "
                  f"warm first step {r['first_step_s']:.2f} s; memory {r['peak_rss_bytes_per_particle']:.0f} B/particle "
                  f"(fields {r['field_bytes_per_particle']} B); halo {100 * r['comm_fraction']:.1f}% of step time; "
                  f"split: {split}"
                  + (f"; {rebuild_summary(r['neighbour_list'])}" if "neighbour_list" in r else ""), flush=True)
    first = {r["case"]: r for r in reversed(results) if not r.get("cold")}
    for name in ("2d_di", "2d_di_capillary"):
        if "2d_csf" not in first or name not in first or first["2d_csf"]["ranks"] != first[name]["ranks"]:
            continue
        di, cs = first[name], first["2d_csf"]
        ratio = (di["wall_time_s"] / di["steps"]) / (cs["wall_time_s"] / cs["steps"])
        print(f"two-phase step cost, {di['ranks']} rank(s): {name} / 2d_csf = {ratio:.2f} "
              f"(DI {di['wall_time_s'] / di['steps'] * 1e3:.1f} ms/step: "
              + ", ".join(f"{n} {1e3 * v / di['steps']:.1f}" for n, v in di["time_split_s"].items())
              + f"; CSF {cs['wall_time_s'] / cs['steps'] * 1e3:.1f} ms/step: "
              + ", ".join(f"{n} {1e3 * v / cs['steps']:.1f}" for n, v in cs["time_split_s"].items()) + ")",
              flush=True)
        results.append({"case": "di_over_csf" if name == "2d_di" else "di_capillary_over_csf", "ranks": di["ranks"],
                        "step_cost_ratio": ratio})
    for name in ("3d_csf_curv", "3d_csf_curv_w"):
        if "3d_csf" not in first or name not in first or first["3d_csf"]["ranks"] != first[name]["ranks"]:
            continue
        r, base = first[name], first["3d_csf"]
        ratio = (r["wall_time_s"] / r["steps"]) / (base["wall_time_s"] / base["steps"])
        print(f"3D CSF step cost, {r['ranks']} rank(s): {name} / 3d_csf = {ratio:.2f}", flush=True)
        results.append({"case": f"{name}_over_3d_csf", "ranks": r["ranks"], "step_cost_ratio": ratio})
    if a.json:
        with open(a.json, "w") as fh:
            json.dump(results, fh, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
