r"""Stiffness of the discrete capillary force against an n = 2 deformation (a static measure).

The Laplace cases (static_drop) check the isotropic part of the capillary force: the
pressure jump of a round drop.  A deformed drop is restored by the anisotropic part
(the n n term of the stress forms), which sets the oscillating drop's frequency and
the shear drop's deformation; this module measures that part alone, without time
stepping.

A drop r = R (1 + d f), f = (x^2 - y^2) / r^2 (2D: cos 2t; 3D: sin^2 t cos 2p, a degree-2
harmonic), is laid on the lattice at rest with uniform pressure, for several d.  On the
perfect periodic lattice the pressure and viscous forces vanish, so one evaluation of the
accelerations gives the capillary force alone.  Its power on the mode's velocity field
u = (x, -y[, 0]) (normal speed R f at r = R per unit rate of d; u is linear, so smooth
across the interface band) is

    Q(d) = sum_i m_i a_i . u_i  =  -dE/dd  =  -K d,

with the exact sharp-interface stiffness (surface energy E = sigma (area), volume fixed)

    2D:  K = 3 pi sigma R              (n^2 - 1 = 3, int cos^2 2t dt = pi)
    3D:  K = 64 pi sigma R^2 / 15      ((l - 1)(l + 2) = 4, int f^2 dOmega = 16 pi / 15).

The amplitude is taken from the discrete drop (its phase for csf, C > -1 weighted by
(1 + C) / 2 for diffuse): d = sum V q / (pi R^4) in 2D, sum V q / (16 pi R^5 / 15) in 3D,
q = x^2 - y^2 (the second moment of r = R (1 + d f) to first order in d).  K is the
least-squares slope of Q against d over d in [-0.1, 0.1], and `stiffness_ratio` = K / K_sharp,
K_sharp the same fit's slope for the exact interface at the same amplitudes.

Why not K / K_exact (sessions 16-45, kept as `stiffness_ratio_line`): Q(d) is not linear at
these amplitudes, for the exact interface too.  Its power on u is Q = -sigma dA/dtau =
sigma oint (n_x^2 - n_y^2) dS (the surface's rate of area change under u, div u = 0;
sharp_power below), and through the straight-line fit over [-0.1, 0.1] the exact interface
comes out at K_sharp = 0.9765 (2D) / 0.979 (3D) of K_exact (`sharp_line`): every stiffness of
sessions 16-45 was low by that much (session 46).  A cubic fit would remove it for the
exact interface (0.9996) but doubles the discrete drop's lattice noise at 20 per diameter.
The diffuse model's colour is relaxed at frozen particles first (as in every diffuse scene).
"""
from __future__ import annotations

import copy
import math

import numpy as np

from . import two_phase as tp


def _shape(R: float, d: float, dim: int) -> dict:
    r2 = "maximum(x**2 + y**2, 1e-300)" if dim == 2 else "maximum(x**2 + y**2 + z**2, 1e-300)"
    r = "hypot(x, y)" if dim == 2 else "sqrt(x**2 + y**2 + z**2)"
    return {"where": f"{R} * (1 + {d} * (x**2 - y**2) / {r2}) - {r}"}


def exact_stiffness(R: float, sigma: float, dim: int) -> float:
    return 3.0 * math.pi * sigma * R if dim == 2 else 64.0 * math.pi * sigma * R * R / 15.0


def sharp_power(R: float, d: float, dim: int, n: int = 400) -> tuple[float, float]:
    """(Q / sigma, d_moment) of the exact interface r = R (1 + d f): the capillary force's power
    on u, Q = sigma oint (n_x^2 - n_y^2) dS (= -sigma dA/dtau), and the amplitude as the
    discrete measure takes it, the second moment int q dV over pi R^4 (2D) / 16 pi R^5 / 15
    (3D).  Midpoint quadrature in the polar (2D: 50 n points) or spherical angles (n x 2n)."""
    if dim == 2:
        t = (np.arange(50 * n) + 0.5) * (2.0 * math.pi / (50 * n))
        dt = 2.0 * math.pi / (50 * n)
        r = R * (1.0 + d * np.cos(2.0 * t))
        rp = -2.0 * R * d * np.sin(2.0 * t)
        xp, yp = rp * np.cos(t) - r * np.sin(t), rp * np.sin(t) + r * np.cos(t)  # tangent dx/dt
        ds = np.hypot(xp, yp)
        Q = float(((yp ** 2 - xp ** 2) / ds).sum() * dt)  # (n = (yp, -xp) / ds)
        return Q, float((np.cos(2.0 * t) * r ** 4 / 4.0).sum() * dt / (math.pi * R ** 4))
    t = (np.arange(n) + 0.5) * (math.pi / n)
    p = (np.arange(2 * n) + 0.5) * (math.pi / n)
    T, P = np.meshgrid(t, p, indexing="ij")
    dA = (math.pi / n) ** 2
    st, ct, sp, cp = np.sin(T), np.cos(T), np.sin(P), np.cos(P)
    r = R * (1.0 + d * st ** 2 * np.cos(2.0 * P))
    r_t = R * d * 2.0 * st * ct * np.cos(2.0 * P)
    r_p = -2.0 * R * d * st ** 2 * np.sin(2.0 * P)
    # x_t x x_p = r^2 sin t e_r - r r_t sin t e_t - r r_p e_p
    a_r, a_t, a_p = r * r * st, -r * r_t * st, -r * r_p
    Nx = a_r * st * cp + a_t * ct * cp - a_p * sp
    Ny = a_r * st * sp + a_t * ct * sp + a_p * cp
    Nz = a_r * ct - a_t * st
    Q = float(((Nx ** 2 - Ny ** 2) / np.sqrt(Nx ** 2 + Ny ** 2 + Nz ** 2)).sum() * dA)
    mom = float((r ** 5 / 5.0 * st ** 3 * np.cos(2.0 * P)).sum() * dA)
    return Q, mom / (16.0 * math.pi * R ** 5 / 15.0)


def _fit_stiffness(de, Q):
    """(K, relative residual): the slope of the least-squares line Q = -K d + Q0."""
    de, Q = np.asarray(de, dtype=float), np.asarray(Q, dtype=float)
    A = np.vstack([de, np.ones_like(de)]).T
    coef, *_ = np.linalg.lstsq(A, Q, rcond=None)
    resid = float(np.sqrt(np.mean((Q - A @ coef) ** 2)))
    K = -float(coef[0])
    return K, resid / (abs(K) * max(abs(de).max(), 1e-300))


def _capillary_acceleration(N: int, d: float, opts: dict, dim: int, R: float, side: float,
                            jitter: float = 0.0, seed: int = 0):
    """The drop r = R (1 + d f) on the lattice at rest: (simulation, fluid mask, accelerations),
    the accelerations being the capillary force's alone (module docstring).

    jitter > 0 (in units of dx): every fluid particle is first moved by a Gaussian
    displacement of that rms length (the phases stay those of the lattice positions), an
    arrangement like the disordered one a flow leaves.  Pressure forces no longer vanish
    there, so the capillary force is taken as the difference of two evaluations at the same
    positions, with sigma doubled in the second (the stress forms are linear in sigma; the
    background pressure and the sound speed of the cases do not follow sigma here).  csf
    only: the diffuse colour's relaxation would differ between the two."""
    from ..config import validate
    from ..parallel.comm import serial
    from ..simulation import Simulation

    from .cases import Options, unused_options

    o = Options(opts)
    cfg = tp._drop_config("capillary_stiffness", N, o, _shape(R, d, dim), 2.0 * R / N, 0.01, 0.1,
                          None, dim=dim, side=side, centred=True)
    unused = unused_options(o)
    if unused:  # (a typo would otherwise measure the default silently)
        raise ValueError(f"capillary measure: option(s) {', '.join(unused)} not used (it reads: "
                         f"{', '.join(sorted(o.read))})")

    def accelerations(sigma_scale):
        c = copy.deepcopy(cfg)
        c["interface"]["sigma"] = c["interface"]["sigma"] * sigma_scale
        sim = Simulation(validate(c), serial())
        P = sim.P
        fl = P.real("kind") == 0
        if jitter > 0.0:
            rng = np.random.default_rng(seed)
            x = P.real("x")
            x[fl] += rng.normal(0.0, jitter * sim.model.dx / math.sqrt(dim), size=(int(fl.sum()), dim))
        sim._begin_step()
        a = np.zeros((P.n_real, dim))
        diffuse = sim.model.interface == "diffuse"
        sim.solver.evaluate(P, a, np.zeros(P.n_real), np.zeros(P.n_real) if diffuse else None)
        return sim, fl, a

    if jitter <= 0.0:
        return accelerations(1.0)
    if cfg["interface"]["model"] != "csf":
        raise ValueError("capillary measure: jitter is for the csf model only (docstring)")
    sim, fl, a1 = accelerations(1.0)
    _, _, a2 = accelerations(2.0)
    return sim, fl, a2 - a1


def _power_and_amplitude(N: int, d: float, opts: dict, dim: int, R: float, side: float,
                         jitter: float = 0.0, seed: int = 0):
    sim, fl, a = _capillary_acceleration(N, d, opts, dim, R, side, jitter, seed)
    P = sim.P
    diffuse = sim.model.interface == "diffuse"
    x, m, V = P.real("x")[fl], P.real("m")[fl], P.real("vol")[fl]
    u = np.zeros_like(x)
    u[:, 0], u[:, 1] = x[:, 0], -x[:, 1]
    Q = float((m[:, None] * a[fl] * u).sum())
    if diffuse:
        frac = 0.5 * (1.0 + P.real("C")[fl])
    else:
        frac = (P.real("phase")[fl] == sim.model.liquid).astype(float)
    q = x[:, 0] ** 2 - x[:, 1] ** 2
    norm = math.pi * R ** 4 if dim == 2 else 16.0 * math.pi * R ** 5 / 15.0
    return Q, float((frac * V * q).sum() / norm), sim.model.sigma


def laplace_integral(N: int, opts: dict | None = None, dim: int = 2) -> dict:
    """The isotropic part: the capillary force's radial integral across the interface of the
    round lattice drop at rest, J = int_{R/2}^{3R/2} f_r dr = sum_i m_i a_r,i / (2 pi r_i)
    (3D: / (4 pi r_i^2)), against the sharp interface's (d - 1) sigma / R.  At rest the
    pressure jump balances J, so `laplace_ratio` = J / ((d - 1) sigma / R) is the jump the
    force asks for, before the arrangement or the background pressure take a part of it
    (the Laplace cases' error is this plus what the run adds)."""
    opts = dict(opts or {})
    R, side = tp.OSC_R, (1.0 if dim == 2 else 0.8)
    sim, fl, a = _capillary_acceleration(N, 0.0, opts, dim, R, side)
    x, m = sim.P.real("x")[fl], sim.P.real("m")[fl]
    r = np.sqrt((x ** 2).sum(axis=1))
    band = (r > 0.5 * R) & (r < 1.5 * R)
    a_r = (a[fl][band] * x[band]).sum(axis=1) / r[band]
    shell = 2.0 * math.pi * r[band] if dim == 2 else 4.0 * math.pi * r[band] ** 2
    J = -float((m[band] * a_r / shell).sum())  # (the force points into the drop)
    ref = (dim - 1) * sim.model.sigma / R
    return {"laplace_ratio": J / ref, "J": J, "reference": ref, "N": N, "dim": dim, "options": opts}


def mode2_stiffness(N: int, opts: dict | None = None, dim: int = 2,
                    amplitudes=tuple(np.linspace(-0.1, 0.1, 9)), jitter: float = 0.0,
                    seed: int = 0) -> dict:
    """K / K_sharp of the capillary force (docstring above) for the model and form in
    opts (the two-phase cases' options: model, form, h_factor, kernel, width, ...).
    jitter (csf): rms displacement of the fluid particles off the lattice, in dx, the same
    draw (seed) for every amplitude (_capillary_acceleration)."""
    if not (math.isfinite(jitter) and jitter >= 0.0):
        raise ValueError(f"capillary measure: jitter must be a displacement >= 0 (in dx), got {jitter!r}")
    opts = dict(opts or {})
    R, side = tp.OSC_R, (1.0 if dim == 2 else 0.8)
    rows = [_power_and_amplitude(N, d, opts, dim, R, side, jitter, seed) for d in amplitudes]
    Q = np.array([r[0] for r in rows])
    de = np.array([r[1] for r in rows])
    sigma = rows[0][2]
    K, resid = _fit_stiffness(de, Q)
    K_exact = exact_stiffness(R, sigma, dim)
    sharp = [sharp_power(R, d, dim) for d in amplitudes]
    K_sharp, _ = _fit_stiffness([s[1] for s in sharp], [sigma * s[0] for s in sharp])
    return {"stiffness_ratio": K / K_sharp, "K": K, "K_sharp": K_sharp, "K_exact": K_exact,
            "stiffness_ratio_line": K / K_exact, "sharp_line": K_sharp / K_exact,
            "fit_residual": resid,
            "amplitudes": de.tolist(), "power": Q.tolist(), "N": N, "dim": dim, "options": opts,
            "jitter": jitter, "seed": seed}
