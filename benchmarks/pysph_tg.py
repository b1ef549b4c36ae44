"""PySPH side of the Taylor-Green comparison (run with benchmarks/.pysph-venv/bin/python).

    benchmarks/.pysph-venv/bin/python benchmarks/pysph_tg.py --nx 50 --tf 1.0 --json out.json
        [--scheme wcsph|edac] [--variant matched|example]

The 2D Taylor-Green vortex at Re = 100 (U = 1, L = 1, nu = 0.01, rho0 = 1,
c0 = 10 U) on an nx x nx lattice in the periodic unit square, set up by PySPH's
own example application pysph.examples.taylor_green (subclassed here only to
record max|u| over time and to time the loop), with psph's resolution choices
(psph/validate/cases.py, case taylor_green): Wendland C2 (PySPH's
WendlandQuintic) at h = 2 dx, one core (--no-openmp), no output files.

Schemes (--scheme, --variant):
  wcsph matched  PySPH's WCSPHScheme as configured by the example (Tait EOS,
                 gamma 7, continuity density, laminar viscosity, XSPH, PEC
                 integrator, dt = 0.25 h / (c0 + U)), with the regularisation
                 closest to psph's default: delta-SPH (--delta-sph, delta 0.1)
                 and Fickian particle shifting after every step (--shift-freq 1
                 --shift-kind fickian --shift-parameter 6, with the velocity
                 correction).  [default]
  wcsph example  The same scheme with nothing added (the example's wcsph run).
  wcsph example --extra=--delta-sph   ... and so on: --extra passes options on.
  edac  example  PySPH's EDAC scheme (transport velocity, background pressure
                 p0 = c0^2 rho0), the example's recommended weakly compressible run.

Measured, with exactly the definitions of psph's validate case (_tg_measure):
  decay_rate        least-squares slope of log max|u| against t over t >= 0.05 t_end
                    (max|u| sampled at t = 0, every 10 steps and at the end)
  decay_rate_error  |slope - b| / |b|,  b = -8 pi^2 nu = -0.7896
  l1_error          sum(|u - u_e| + |v - v_e|) / sum(|u_e| + |v_e|) at t_end
Timing: wall time of the solver loop from the start of the second step to the
end (setup, code generation/compilation and the first step, which builds the
shifting tool's evaluator, are excluded), divided by (steps - 1) x particles.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import platform
import sys
import tempfile
import time

import numpy as np

OBSERVE_EVERY = 10  # steps between max|u| samples, as psph's case (observe_every=10)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--nx", type=int, default=50)
    ap.add_argument("--tf", type=float, default=1.0)
    ap.add_argument("--hdx", type=float, default=2.0)
    ap.add_argument("--kernel", default="WendlandQuintic")
    ap.add_argument("--scheme", default="wcsph", choices=["wcsph", "edac"])
    ap.add_argument("--variant", default="matched", choices=["matched", "example"])
    ap.add_argument("--shift-parameter", type=float, default=6.0,
                    help="Fickian shifting constant A (matched variant; psph: shifting.coefficient = 6)")
    ap.add_argument("--max-steps", type=int, default=None, help="stop after this many steps (quick timing)")
    ap.add_argument("--json", help="write the result object here")
    ap.add_argument("--extra", default="", help="more options for PySPH's application, one string given "
                    "with '=', e.g. --extra=--delta-sph or --extra='--pb-factor 0.5' (appended last)")
    args = ap.parse_args(argv)

    from pysph.examples.taylor_green import TaylorGreen, exact_solution
    import pysph

    re_ = 100.0
    b = -8.0 * math.pi ** 2 / re_

    class TG(TaylorGreen):
        hist: list = []
        t_loop0 = None
        c_loop0 = None

        def _vmax(self, solver):
            pa = self.particles[0]
            real = pa.tag == 0
            return float(np.sqrt(pa.u[real] ** 2 + pa.v[real] ** 2).max())

        def pre_step(self, solver):
            if solver.count == 1:  # start of the second step: everything is compiled now
                self.t_loop0 = time.perf_counter()
                self.c_loop0 = time.process_time()

        def post_step(self, solver):
            # called before solver.count / solver.t advance
            if (solver.count + 1) % OBSERVE_EVERY == 0:
                self.hist.append((solver.t + solver.dt, self._vmax(solver)))

    outdir = tempfile.mkdtemp(prefix="pysph_tg_")
    pargv = ["--nx", str(args.nx), "--hdx", str(args.hdx), "--kernel", args.kernel,
             "--tf", repr(args.tf), "--scheme", args.scheme, "--disable-output", "--no-openmp",
             "-q", "-d", outdir, "--re", str(re_)]
    if args.max_steps:
        pargv += ["--max-steps", str(args.max_steps)]
    if args.scheme == "wcsph" and args.variant == "matched":
        pargv += ["--delta-sph", "--shift-freq", "1", "--shift-kind", "fickian",
                  "--shift-parameter", repr(args.shift_parameter), "--shift-correct-vel"]
    pargv += args.extra.split()
    app = TG(fname="pysph_tg")
    t0 = time.perf_counter()
    app.setup(pargv)
    setup_s = time.perf_counter() - t0
    solver = app.solver
    pa = app.particles[0]
    n = int((pa.tag == 0).sum())
    app.hist.append((0.0, app._vmax(solver)))
    t1 = time.perf_counter()
    c1 = time.process_time()
    solver.solve(show_progress=False)
    t2 = time.perf_counter()
    c2 = time.process_time()
    steps = int(solver.count)
    t_end = float(solver.t)
    if not app.hist or app.hist[-1][0] < t_end - 1e-12:
        app.hist.append((t_end, app._vmax(solver)))
    loop_s = t2 - (app.t_loop0 if app.t_loop0 is not None else t1)
    loop_cpu_s = c2 - (app.c_loop0 if app.c_loop0 is not None else c1)
    timed_steps = steps - 1 if app.t_loop0 is not None else steps

    t = np.array([h[0] for h in app.hist])
    vm = np.array([h[1] for h in app.hist])
    sel = t >= 0.05 * t[-1]
    slope = float(np.polyfit(t[sel], np.log(vm[sel]), 1)[0])
    real = pa.tag == 0
    x, y, u, v = pa.x[real], pa.y[real], pa.u[real], pa.v[real]
    ue, ve, _ = exact_solution(1.0, b, t_end, x, y)
    l1 = float((np.abs(u - ue).sum() + np.abs(v - ve).sum()) / (np.abs(ue).sum() + np.abs(ve).sum()))

    res = {
        "code": "pysph",
        "pysph_version": pysph.__version__,
        "case": "taylor_green",
        "scheme": args.scheme,
        "variant": args.variant + (" " + args.extra if args.extra else ""),
        "resolution": args.nx,
        "particles": n,
        "steps": steps,
        "dt": float(solver.dt),
        "integrator": type(solver.integrator).__name__,
        "force_evaluations_per_step": 1 if type(solver.integrator).__name__ == "PECIntegrator" else 2,
        "kernel": type(solver.kernel).__name__,
        "hdx": args.hdx,
        "setup_s": setup_s,
        "solve_s": t2 - t1,
        "loop_s": loop_s,
        "loop_cpu_s": loop_cpu_s,
        "timed_steps": timed_steps,
        "s_per_particle_step": loop_s / (timed_steps * n),
        "particle_steps_per_s": timed_steps * n / loop_s,
        "metrics": {"decay_rate": slope, "decay_rate_error": abs(slope - b) / abs(b), "l1_error": l1,
                    "t_end": t_end},
        "argv": pargv,
        "omp": bool(getattr(app.options, "with_openmp", False)),
        "python": platform.python_version(),
    }
    print(f"pysph taylor_green {args.scheme}/{args.variant} nx={args.nx}: {n} particles, {steps} steps, "
          f"loop {loop_s:.2f} s (CPU {loop_cpu_s:.2f} s), {res['particle_steps_per_s']:.3g} particle-steps/s; decay_rate {slope:.4f} "
          f"(error {res['metrics']['decay_rate_error']:.4f}), l1_error {l1:.4f}", flush=True)
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(res, fh, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
