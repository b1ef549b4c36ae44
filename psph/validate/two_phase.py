"""Two-phase validation cases: surface tension (interface.model: csf).

static_drop: a 2D drop of radius R = 0.25 at rest in the centre of a 1 x 1
periodic box (VALIDATION.md, "Two phase, surface tension"): rho = 1 in both
phases, nu = 0.05, sigma = 1, c0 = 20, h = 1.5 dx, so the Laplace jump is
dp = sigma / R = 4 and the capillary number of the spurious currents is
Ca_s = mu max|u| / sigma.  The resolution N is the number of particles across
the drop diameter (dx = 2R / N; N = 25 is VALIDATION.md's 50 across the box).
Pressure starts at 0 everywhere: the jump is built by the capillary force.

square_drop: a square of side 0.3 relaxes to a circle of the same area,
R = 0.3 / sqrt(pi) = 0.1693, dp = sigma / R = 5.91 (VALIDATION.md): nu = 0.2,
h = 1.3 dx, N particles across the square's side (N = 24: dx = 0.0125).

Both take the options: form (stress | curvature), kernel, h_factor, end,
background_pressure (default pb_factor sigma / h, pb_factor = 1), sound_speed,
init_pressure (start with the Laplace pressure inside the drop; default off).
"""
from __future__ import annotations

import math

import numpy as np

from .cases import Case

# Background pressure (eos.background_pressure) of both cases, p_b = PB_FACTOR sigma / h:
# the traceless capillary stress lowers p by about sigma |n| / 2, |n| ~ 1 / h, inside
# the interface layer; p_b keeps the total pressure positive there (no tensile
# clumping) and grows with the resolution like that dip.  See docs/model.md.
PB_FACTOR = 1.0


def _drop_config(name, N, opts, drop_shape, dx, nu, h_factor, end, dp):
    rho, sigma = 1.0, 1.0
    p_drop = float(dp) if opts.get("init_pressure", False) else None
    h = float(opts.get("h_factor", h_factor)) * dx
    pb = float(opts.get("background_pressure", float(opts.get("pb_factor", PB_FACTOR)) * sigma / h))
    return {
        "name": name,
        "dim": 2,
        "domain": {"lo": [0.0, 0.0], "hi": [1.0, 1.0], "periodic": [True, True]},
        "resolution": {"dx": dx, "h_factor": float(opts.get("h_factor", h_factor)),
                       "kernel": opts.get("kernel", "cubic_spline")},
        "phases": {"ambient": {"rho0": rho, "mu": nu * rho}, "drop": {"rho0": rho, "mu": nu * rho}},
        "eos": {"sound_speed": float(opts.get("sound_speed", 20.0)),
                "background_pressure": pb},
        "interface": {"model": "csf", "sigma": sigma, "liquid": "drop", "form": opts.get("form", "stress")},
        # The ambient phase is the first block (walls, if any, take its phase).
        "fluid": [{"shape": {"difference": [{"all": True}, drop_shape]}, "phase": "ambient"},
                  {"shape": drop_shape, "phase": "drop", "pressure": p_drop}],
        "time": {"end": float(opts.get("end", end))},
    }


def _static_build(N, opts):
    R = 0.25
    return _drop_config("static_drop", N, opts, {"circle": {"center": [0.5, 0.5], "radius": R}},
                        2.0 * R / N, 0.05, 1.5, 1.0, 1.0 / R)


def _square_build(N, opts):
    side = 0.3
    lo, hi = 0.5 - side / 2, 0.5 + side / 2
    return _drop_config("square_drop", N, opts, {"box": {"lo": [lo, lo], "hi": [hi, hi]}},
                        side / N, 0.2, 1.3, 1.0, math.sqrt(math.pi) / side)


# --------------------------------------------------------------------------- measurements
def _gather(sim, *arrays):
    return [np.concatenate(sim.comm.allgather(np.ascontiguousarray(a))) for a in arrays]


def _drop_state(sim):
    """Global positions, velocities, pressures, masses, colour of the fluid particles."""
    P = sim.P
    fl = P.real("kind") == 0
    x, v, p, m, c = _gather(sim, P.real("x")[fl], P.real("v")[fl], P.real("p")[fl] - sim.model.p_background,
                            P.real("m")[fl], P.real("C")[fl])
    return x, v, p, m, c


def _observe(sim, history, opts):
    """(t, Ca_s, |total momentum| / (M max|u|), pressure jump) every observe_every steps."""
    x, v, p, m, c = _drop_state(sim)
    speed = np.sqrt((v ** 2).sum(axis=1))
    umax = float(speed.max()) if speed.size else 0.0
    mu = float(sim.model.mu[sim.model.liquid])
    mom = np.linalg.norm((m[:, None] * v).sum(axis=0))
    mom_rel = float(mom / (m.sum() * umax)) if umax > 0 else 0.0
    jump = _jump(x, p, c, sim.model.dx)[0]
    history.append((sim.t, mu * umax / sim.model.sigma, mom_rel, float(mom), jump))


def _jump(x, p, c, dx):
    """Pressure jump: mean p inside r < R_e/2 minus mean p outside r > 1.5 R_e (about the
    drop's centroid; R_e from the drop's volume, N_drop dx^2 = pi R_e^2); returns (jump, R_e)."""
    drop = c > 0.5
    centre = x[drop].mean(axis=0)
    Re = math.sqrt(drop.sum() * dx * dx / math.pi)
    r = np.sqrt(((x - centre) ** 2).sum(axis=1))
    inside = r < 0.5 * Re
    outside = r > 1.5 * Re
    return float(p[inside].mean() - p[outside].mean()), Re


def _interface_radii(x, drop, dx):
    """Distances from the drop's centroid of the interface points: the midpoints of all
    drop-ambient pairs closer than 1.5 dx.  On the initial lattice their rms deviation
    from R_e is 0.28 dx / R_e for the circle (1.4 % at 40 particles per diameter) and
    11 % (max 25 %) for the square of square_drop."""
    from ..kernels.neighbours import build_neighbour_list

    centre = x[drop].mean(axis=0)
    pts = np.ascontiguousarray(np.concatenate([x[drop], x[~drop]]))
    nd = int(drop.sum())
    offsets, nbr = build_neighbour_list(pts, nd, pts.shape[0], 1.5 * dx)
    rows = np.repeat(np.arange(nd), np.diff(offsets))
    amb = nbr >= nd
    mid = 0.5 * (pts[rows[amb]] + pts[nbr[amb]])
    return np.sqrt(((mid - centre) ** 2).sum(axis=1))


def _measure(sim, history, opts, R_nominal):
    sigma = sim.model.sigma
    x, v, p, m, c = _drop_state(sim)
    jump, Re = _jump(x, p, c, sim.model.dx)
    ref = sigma / Re
    t = np.array([h[0] for h in history])
    ca = np.array([h[1] for h in history])
    late = t >= 0.5 * t[-1]
    jumps = np.array([h[4] for h in history])
    jump_mean = float(jumps[late].mean())  # the acoustic ringing of WCSPH averaged out
    drop = c > 0.5
    r_if = _interface_radii(x, drop, sim.model.dx)
    # Spurious currents near the interface only (|r - R_e| < 2 h): the bulk far from the
    # drop also moves while the initial square lattice relaxes (pairs of lattice defects).
    rr = np.sqrt(((x - x[drop].mean(axis=0)) ** 2).sum(axis=1))
    near = np.abs(rr - Re) < 2.0 * sim.model.h
    speed = np.sqrt((v ** 2).sum(axis=1))
    mu = float(sim.model.mu[sim.model.liquid])
    return {
        "laplace_error": abs(jump_mean - ref) / ref,
        "pressure_jump": jump_mean,
        "laplace_error_final": abs(jump - ref) / ref,
        "pressure_jump_reference": ref,
        "laplace_error_nominal_R": abs(jump_mean - sigma / R_nominal) / (sigma / R_nominal),
        "pressure_jump_late_std": float(np.std(jumps[late]) / ref),
        "R_equivalent": Re,
        "radius_error": float(np.sqrt(((r_if - Re) ** 2).mean()) / Re),
        "radius_error_max": float(np.abs(r_if - Re).max() / Re),
        "spurious_ca": float(ca[-1]),
        "spurious_ca_max_late": float(ca[late].max()),
        "spurious_ca_interface": mu * float(speed[near].max()) / sigma if near.any() else 0.0,
        "momentum_rel_max": float(max(h[2] for h in history)),
        "momentum_abs_max": float(max(h[3] for h in history)),
        "t_end": sim.t,
        "series": {"t": t.tolist(), "spurious_ca": ca.tolist(), "pressure_jump": jumps.tolist(),
                   "momentum_abs": [h[3] for h in history]},
    }


CASES = {
    "static_drop": Case(
        "static_drop", "2D drop at rest, R = 0.25 in a periodic 1 x 1 box: Laplace jump sigma/R, spurious currents",
        (20, 40, 80), 20, _static_build, lambda s, h, o: _measure(s, h, o, 0.25),
        {"R": 0.25, "sigma": 1.0, "rho": 1.0, "nu": 0.05, "c0": 20.0, "dp": 4.0, "solution": "dp = sigma / R (2D)"},
        observe_every=20, observe=_observe, error_metric="laplace_error"),
    "square_drop": Case(
        "square_drop", "2D square drop (side 0.3) relaxing to a circle: R = 0.3/sqrt(pi), dp = sigma/R",
        (12, 24, 48), 12, _square_build, lambda s, h, o: _measure(s, h, o, 0.3 / math.sqrt(math.pi)),
        {"side": 0.3, "R": 0.3 / math.sqrt(math.pi), "sigma": 1.0, "nu": 0.2, "c0": 20.0,
         "dp": math.sqrt(math.pi) / 0.3, "solution": "dp = sigma / R, R = side / sqrt(pi)"},
        observe_every=20, observe=_observe, error_metric="laplace_error"),
}
