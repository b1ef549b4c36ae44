"""PySPH side of the square-drop comparison (run with benchmarks/.pysph-venv/bin/python).

    benchmarks/.pysph-venv/bin/python benchmarks/pysph_square_drop.py --n 24 --json out.json
        [--scheme adami_stress|morris|adami|tvf|shadloo] [--kernel CubicSpline|QuinticSpline]

PySPH's own example pysph.examples.surface_tension.square_droplet (Morris 2000,
Adami et al. 2010): a square of side 0.3 (0.35 < x, y < 0.65) of colour 1 in a
periodic 1 x 1 box, rho0 = 1 both phases, sigma = 1, nu = 0.2, c0 = 20,
h = 1.3 dx, t_end = 1, dt = 0.9 min(0.25 h / (1.1 c0), 0.125 h^2 / nu), PEC
integrator with the transport-velocity step, one core (--no-openmp), no output.
The example's particle spacing dx = 0.0125 is psph's
`validate square_drop --resolution 24` (N = 24 particles across the side,
dx = 0.3 / N); --n changes it (the example's module constants are set before
the application is built; 1 / dx must be an integer: N = 12, 24, 48).

Defaults match psph's case: scheme adami_stress (the momentum-conserving
capillary-stress form of Hu & Adams / Adami et al., psph's interface.form
"stress") and the cubic spline (psph's square_drop kernel).  The example's own
defaults are --scheme morris --kernel QuinticSpline.

Measured with psph's definitions (psph/validate/two_phase.py, _measure):
  pressure jump  mean p inside r < R_e / 2 minus mean p outside r > 1.5 R_e about the
                 drop's centroid, R_e = sqrt(N_drop dx^2 / pi) = 0.3 / sqrt(pi) = 0.1693;
                 sampled every 20 steps, averaged over t >= t_end / 2
  laplace_error  |jump_mean - sigma / R_e| / (sigma / R_e)    (sigma / R_e = 5.908)
  radius_error   rms over the interface points (midpoints of drop-ambient pairs closer
                 than 1.5 dx) of |r - R_e| / R_e at t_end; radius_error_max their max
  spurious_ca    mu max|u| / sigma at t_end
Timing: the solver loop from the start of the second step to the end, divided
by (steps - 1) x particles (setup and compilation excluded).
"""
from __future__ import annotations

import argparse
import json
import math
import platform
import sys
import tempfile
import time

import numpy as np

OBSERVE_EVERY = 20  # as psph's case


def jump_and_radius(x, p, c, dx):
    drop = c > 0.5
    centre = x[drop].mean(axis=0)
    Re = math.sqrt(drop.sum() * dx * dx / math.pi)
    r = np.sqrt(((x - centre) ** 2).sum(axis=1))
    return float(p[r < 0.5 * Re].mean() - p[r > 1.5 * Re].mean()), Re, centre


def interface_radii(x, drop, dx, centre):
    """Midpoints of drop-ambient pairs closer than 1.5 dx, distances from the centroid
    (psph's _interface_radii; brute force over the ambient particles near the drop)."""
    xd = x[drop]
    xa = x[~drop]
    lo, hi = xd.min(axis=0) - 2 * dx, xd.max(axis=0) + 2 * dx
    xa = xa[np.all((xa >= lo) & (xa <= hi), axis=1)]
    d2 = ((xd[:, None, :] - xa[None, :, :]) ** 2).sum(axis=2)
    i, j = np.nonzero(d2 < (1.5 * dx) ** 2)
    mid = 0.5 * (xd[i] + xa[j])
    return np.sqrt(((mid - centre) ** 2).sum(axis=1))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=24, help="particles across the square's side (dx = 0.3 / n)")
    ap.add_argument("--tf", type=float, default=1.0)
    ap.add_argument("--scheme", default="adami_stress", choices=["morris", "tvf", "adami_stress", "adami", "shadloo"])
    ap.add_argument("--kernel", default="CubicSpline")
    ap.add_argument("--max-steps", type=int, default=None)
    ap.add_argument("--json")
    args = ap.parse_args(argv)

    import pysph
    import pysph.examples.surface_tension.square_droplet as sd

    # Resolution: the example keeps dx, h0, dt, epsilon as module constants.
    dx = 0.3 / args.n
    if abs(1.0 / dx - round(1.0 / dx)) > 1e-9:
        ap.error(f"1/dx = {1 / dx} must be an integer (n = 12, 24, 48, ...)")
    sd.dx = sd.dy = dx
    sd.dxb2 = sd.dyb2 = 0.5 * dx
    sd.volume = dx * dx
    sd.h0 = sd.hdx * dx
    sd.epsilon = 0.01 / sd.h0
    sd.dt_cfl = 0.25 * sd.h0 / (1.1 * sd.c0)
    sd.dt_viscous = 0.125 * sd.h0 ** 2 / sd.nu
    sd.dt = 0.9 * min(sd.dt_cfl, sd.dt_viscous, sd.dt_force)
    sigma, mu = sd.sigma, sd.nu * sd.rho0

    class SD(sd.SquareDroplet):
        hist: list = []
        t_loop0 = None
        c_loop0 = None

        def state(self):
            pa = self.particles[0]
            real = pa.tag == 0
            x = np.column_stack([pa.x[real], pa.y[real]])
            v = np.column_stack([pa.u[real], pa.v[real]])
            return x, v, pa.p[real].copy(), pa.color[real].copy()

        def observe(self, t):
            x, v, p, c = self.state()
            jump = jump_and_radius(x, p, c, dx)[0]
            umax = float(np.sqrt((v ** 2).sum(axis=1)).max())
            self.hist.append((t, mu * umax / sigma, jump))

        def pre_step(self, solver):
            if solver.count == 1:
                self.t_loop0 = time.perf_counter()
                self.c_loop0 = time.process_time()

        def post_step(self, solver):
            if (solver.count + 1) % OBSERVE_EVERY == 0:
                self.observe(solver.t + solver.dt)

    outdir = tempfile.mkdtemp(prefix="pysph_sd_")
    pargv = ["--scheme", args.scheme, "--kernel", args.kernel, "--tf", repr(args.tf),
             "--disable-output", "--no-openmp", "-q", "-d", outdir]
    if args.max_steps:
        pargv += ["--max-steps", str(args.max_steps)]
    app = SD(fname="pysph_square_drop")
    t0 = time.perf_counter()
    app.setup(pargv)
    setup_s = time.perf_counter() - t0
    solver = app.solver
    pa = app.particles[0]
    n = int((pa.tag == 0).sum())
    app.observe(0.0)
    t1 = time.perf_counter()
    c1 = time.process_time()
    solver.solve(show_progress=False)
    t2 = time.perf_counter()
    c2 = time.process_time()
    steps = int(solver.count)
    t_end = float(solver.t)
    if app.hist[-1][0] < t_end - 1e-12:
        app.observe(t_end)
    loop_s = t2 - (app.t_loop0 if app.t_loop0 is not None else t1)
    loop_cpu_s = c2 - (app.c_loop0 if app.c_loop0 is not None else c1)
    timed_steps = steps - 1 if app.t_loop0 is not None else steps

    x, v, p, c = app.state()
    jump, Re, centre = jump_and_radius(x, p, c, dx)
    ref = sigma / Re
    R_nom = 0.3 / math.sqrt(math.pi)
    t = np.array([h[0] for h in app.hist])
    ca = np.array([h[1] for h in app.hist])
    jumps = np.array([h[2] for h in app.hist])
    late = t >= 0.5 * t[-1]
    jump_mean = float(jumps[late].mean())
    r_if = interface_radii(x, c > 0.5, dx, centre)
    metrics = {
        "laplace_error": abs(jump_mean - ref) / ref,
        "pressure_jump": jump_mean,
        "laplace_error_final": abs(jump - ref) / ref,
        "pressure_jump_reference": ref,
        "laplace_error_nominal_R": abs(jump_mean - sigma / R_nom) / (sigma / R_nom),
        "pressure_jump_late_std": float(np.std(jumps[late]) / ref),
        "R_equivalent": Re,
        "radius_error": float(np.sqrt(((r_if - Re) ** 2).mean()) / Re),
        "radius_error_max": float(np.abs(r_if - Re).max() / Re),
        "spurious_ca": float(ca[-1]),
        "spurious_ca_max_late": float(ca[late].max()),
        "t_end": t_end,
    }
    res = {
        "code": "pysph",
        "pysph_version": pysph.__version__,
        "case": "square_drop",
        "scheme": args.scheme,
        "resolution": args.n,
        "dx": dx,
        "particles": n,
        "steps": steps,
        "dt": float(solver.dt),
        "integrator": type(solver.integrator).__name__,
        "force_evaluations_per_step": 1 if type(solver.integrator).__name__ == "PECIntegrator" else 2,
        "kernel": type(solver.kernel).__name__,
        "hdx": sd.hdx,
        "setup_s": setup_s,
        "solve_s": t2 - t1,
        "loop_s": loop_s,
        "loop_cpu_s": loop_cpu_s,
        "timed_steps": timed_steps,
        "s_per_particle_step": loop_s / (timed_steps * n),
        "particle_steps_per_s": timed_steps * n / loop_s,
        "metrics": metrics,
        "argv": pargv,
        "python": platform.python_version(),
    }
    print(f"pysph square_drop {args.scheme}/{args.kernel} n={args.n}: {n} particles, {steps} steps, "
          f"loop {loop_s:.2f} s (CPU {loop_cpu_s:.2f} s), {res['particle_steps_per_s']:.3g} particle-steps/s; jump {jump_mean:.3f} "
          f"(laplace_error {metrics['laplace_error']:.4f}), radius_error {metrics['radius_error']:.4f}, "
          f"spurious_ca {metrics['spurious_ca']:.3g}", flush=True)
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(res, fh, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
