"""Two-phase validation cases: surface tension, either interface model.

Every case takes ``--opt model=csf|diffuse`` (``python -m psph validate CASE
--model ...``): csf is the sharp-interface "basic SPH" (colour = phase),
diffuse the Cahn-Hilliard DI-SPH (psph/physics/diffuse.py).

static_drop (2D) / static_drop_3d: a drop of radius R = 0.25 at rest in the
centre of a periodic box (side 1 in 2D, 0.75 in 3D; VALIDATION.md, "Two
phase, surface tension"): rho = 1 in both phases, nu = 0.05, sigma = 1, so the Laplace jump is dp = sigma / R = 4 (2D) and
2 sigma / R = 8 (3D); the capillary number of the spurious currents is
Ca_s = mu max|u| / sigma.  The resolution N is the number of particles across
the drop diameter (dx = 2R / N).  Pressure starts at 0 everywhere: the jump is
built by the capillary force.

square_drop: a square of side 0.3 relaxes to a circle of the same area,
R = 0.3 / sqrt(pi) = 0.1693, dp = sigma / R = 5.91 (VALIDATION.md): nu = 0.2,
N particles across the square's side (N = 24: dx = 0.0125).

Numerics of every case (session 16; docs/validation.md "Session 16"): the quintic
spline at h = 1.725 dx (2D) / 1.8 dx (3D), where the particle lattice under the
background pressure has almost no shear modulus (docs/model.md, "Kernels"); the
background pressure p_b = sigma / h (CSF departure 4); the sound speed
c0 = max(20, sqrt(30 sigma / (rho h))), so that the interface layer's pressure dip
(~0.3 sigma / h) compresses it by at most ~1 % (at c0 = 20 the square drop's jump
came out 4.3 / 2.3 / 1.2 % low at c0 = 10 / 20 / 40, N = 24; halving the step at
c0 = 20 changed nothing).

oscillating_drop (2D): the velocity-started drop of Morris (2000): R = 0.2,
rho = 1, sigma = 1, u = V0 (x/r0)(1 - y^2/(r0 r)) e^{-r/r0},
v = -V0 (y/r0)(1 - x^2/(r0 r)) e^{-r/r0}, r0 = 0.05, equal densities: Lamb's
n = 2 period T = 2 pi sqrt(R^3 (rho_d + rho_o) / (6 sigma)) = 0.3245.  Defaults:
nu = 0.01 and the pure n = 2 potential-flow start (amplitude 0.1: deformation rate
0.1 omega R), why at OSC_NU below; `--opt start=morris --opt nu=0.05` is Morris's case.
oscillating_drop_3d: R = 0.2 in a periodic box of side 0.8, started
with the n = 2 potential flow (inside Phi = A (x^2 - y^2), outside the
matching decaying harmonic), T = 2 pi sqrt(R^3 (3 rho_d + 2 rho_o) / (24 sigma)).
The period and damping rate come from a damped-sinusoid fit (with an offset) of
I_xx - I_yy (second moments of the drop: its phase for csf, the colour for
diffuse) from its first extremum on; the zero-crossing period is reported too.
Lamb's period is the inviscid limit: both cases also report the n = 2 mode of the two
viscous fluids at the case's nu (period_viscous, damping_rate_viscous,
period_error_viscous; psph/validate/viscous_modes.py): at nu = 0.01 the physical period is
8.8 % (2D) / 9.9 % (3D) longer than Lamb's.

Options: model (csf | diffuse), form (csf: stress | curvature; diffuse:
stress | potential), kernel, h_factor (the cases of sessions 1-15: kernel=cubic_spline,
h_factor 1.5, square drop 1.3, sound_speed=20), end, background_pressure (default
pb_factor sigma / h, pb_factor = 1), sound_speed, cfl, normal_smoothing (csf stress
form: interface.normal_smoothing), colour_smoothing (csf: interface.colour_smoothing,
0 the sharp colour of sessions 1-18), zero_net_force (csf curvature form:
interface.zero_net_force, default on; 0: the uncorrected body force), curvature_divergence
(csf curvature form: tangential, the default, | adami), curvature_widths (csf curvature
form: "h1,h2" in dx, interface.curvature_widths, the two-width curvature), init_pressure (start with
the Laplace pressure inside the drop; default off); diffuse only: width (in
units of dx, default 1.5), mobility, laplacian (brookshaw | second_derivative),
relax_time, tension_calibration (0: the uncorrected Korteweg stress), equilibrium_start (0: pure +-1 bulks after the relaxation); artificial_stress (Monaghan's epsilon, stress forms: interface.artificial_stress);
nu (static drops: the kinematic viscosity of both fluids, default 0.05); shifting (the particle-shifting coefficient, 0: off), shift_tangential
(0: shift across the interface too; default: tangential next to it), shift_velocity
(U of the shift; default the maximum fluid speed); viscous_form (morris | full,
viscosity.form); tvf (1: the
transport-velocity formulation, p_b only in the advection; background_pressure=0
then means rho c^2).
"""
from __future__ import annotations

import math

import numpy as np

from .cases import Case, _flag

# Background pressure (eos.background_pressure) of all cases, p_b = PB_FACTOR sigma / h:
# the traceless capillary stress lowers p by about sigma |n| / 2, |n| ~ 1 / h, inside
# the interface layer; p_b keeps the total pressure positive there (no tensile
# clumping) and grows with the resolution like that dip.  See docs/model.md.
PB_FACTOR = 1.0
DEFAULT_MODEL = "csf"
# Kernel and h / dx of every case (session 16): the quintic where its lattice shear moduli
# under p_b are smallest (scripts/lattice_shear_moduli.py: 2D 1.725, 3D 1.8).
KERNEL, H_FACTOR = "quintic_spline", {2: 1.725, 3: 1.8}
# Sound speed floor from the interface layer: c0^2 >= C0_LAYER sigma / (rho h) keeps the
# layer's pressure dip (~0.3 sigma / h) within ~1 % of rho c0^2 (module docstring).
C0_MIN, C0_LAYER = 20.0, 30.0
DI_WIDTH = 1.5  # the diffuse interface's eps / dx (see _interface)


def _interface(opts, sigma, dx):
    model = opts.get("model", DEFAULT_MODEL)
    itf = {"model": model, "sigma": sigma, "liquid": "drop"}
    if model == "diffuse":
        itf["form"] = opts.get("form", "stress")
        # in units of dx; default DI_WIDTH dx, the eps = h of sessions 1-15 (h = 1.5 dx):
        # the quintic's h = 1.725 dx would widen the profile, which the coarse drops
        # cannot afford (eps / R), and the kernel still resolves 1.5 dx
        itf["width"] = float(opts.get("width", DI_WIDTH)) * dx
        for key in ("mobility", "mobility_rule", "laplacian", "relax_time"):
            if key in opts:
                itf[key] = opts[key]
        for key in ("tension_calibration", "equilibrium_start"):
            if key in opts:
                itf[key] = _flag(opts[key])
    else:
        itf["form"] = opts.get("form", "stress")
    if "artificial_stress" in opts:
        itf["artificial_stress"] = float(opts["artificial_stress"])
    if "normal_smoothing" in opts:
        itf["normal_smoothing"] = _flag(opts["normal_smoothing"])
    if "curvature_divergence" in opts:
        itf["curvature_divergence"] = opts["curvature_divergence"]
    if "zero_net_force" in opts:
        itf["zero_net_force"] = _flag(opts["zero_net_force"])
    if "curvature_widths" in opts:  # "h1,h2" in units of dx (a malformed value goes on to the schema)
        v = opts["curvature_widths"]
        try:
            itf["curvature_widths"] = [float(t) for t in str(v).split(",")]
        except ValueError:
            itf["curvature_widths"] = v
    if "colour_smoothing" in opts:  # (a non-integer goes on to the schema, which names it)
        v = opts["colour_smoothing"]
        itf["colour_smoothing"] = int(v) if isinstance(v, str) and v.strip().isdigit() else v
    return itf


def _drop_config(name, N, opts, drop_shape, dx, nu, end, dp, dim=2, side=1.0, centred=False,
                 drop_velocity=None, ambient_velocity=None):
    rho, sigma = 1.0, 1.0
    p_drop = float(dp) if opts.get("init_pressure", False) else None
    h_factor = float(opts.get("h_factor", H_FACTOR[dim]))
    h = h_factor * dx
    pb = float(opts.get("background_pressure", float(opts.get("pb_factor", PB_FACTOR)) * sigma / h))
    c0 = float(opts.get("sound_speed", max(C0_MIN, math.sqrt(C0_LAYER * sigma / (rho * h)))))
    lo = -0.5 * side if centred else 0.0
    return {
        "name": name,
        "dim": dim,
        "domain": {"lo": [lo] * dim, "hi": [lo + side] * dim, "periodic": [True] * dim},
        "resolution": {"dx": dx, "h_factor": h_factor, "kernel": opts.get("kernel", KERNEL)},
        "phases": {"ambient": {"rho0": rho, "mu": nu * rho}, "drop": {"rho0": rho, "mu": nu * rho}},
        "eos": {"sound_speed": c0,
                "background_pressure": pb,
                **({"transport_velocity": True} if _flag(opts.get("tvf", False)) else {})},
        "interface": _interface(opts, sigma, dx),
        # The ambient phase is the first block (walls, if any, take its phase).
        "fluid": [{"shape": {"difference": [{"all": True}, drop_shape]}, "phase": "ambient",
                   "velocity": ambient_velocity},
                  {"shape": drop_shape, "phase": "drop", "pressure": p_drop, "velocity": drop_velocity}],
        **({"shifting": {"enabled": True, "coefficient": float(opts["shifting"]),
                         **({"interface_tangential": _flag(opts["shift_tangential"])}
                            if "shift_tangential" in opts else {}),
                         **({"velocity_scale": float(opts["shift_velocity"])} if "shift_velocity" in opts else {})}}
           if float(opts.get("shifting", 0)) > 0 else {}),
        **({"viscosity": {"form": opts["viscous_form"]}} if "viscous_form" in opts else {}),
        "time": {"end": float(opts.get("end", end)),
                 **({"cfl": float(opts["cfl"])} if "cfl" in opts else {}),
                 **({"cahn_hilliard": opts["cahn_hilliard"]} if "cahn_hilliard" in opts else {})},
    }


def _static_build(N, opts):
    R = 0.25
    return _drop_config("static_drop", N, opts, {"circle": {"center": [0.5, 0.5], "radius": R}},
                        2.0 * R / N, float(opts.get("nu", 0.05)), 1.0, 1.0 / R)


def _static3d_build(N, opts):
    R, side = 0.25, 0.75
    c = 0.5 * side
    return _drop_config("static_drop_3d", N, opts, {"sphere": {"center": [c, c, c], "radius": R}},
                        2.0 * R / N, float(opts.get("nu", 0.05)), 0.5, 2.0 / R, dim=3, side=side)


def _square_build(N, opts):
    side = 0.3
    lo, hi = 0.5 - side / 2, 0.5 + side / 2
    return _drop_config("square_drop", N, opts, {"box": {"lo": [lo, lo], "hi": [hi, hi]}},
                        side / N, 0.2, 1.0, math.sqrt(math.pi) / side)


OSC_R = 0.2


def _osc_period_2d(R=OSC_R, sigma=1.0, rho_d=1.0, rho_o=1.0, n=2):
    return 2 * math.pi / math.sqrt((n ** 3 - n) * sigma / (R ** 3 * (rho_d + rho_o)))


def _osc_period_3d(R=OSC_R, sigma=1.0, rho_d=1.0, rho_o=1.0, n=2):
    return 2 * math.pi / math.sqrt(n * (n - 1) * (n + 1) * (n + 2) * sigma / (R ** 3 * ((n + 1) * rho_d + n * rho_o)))


# Oscillating drop defaults: nu = 0.01 (at Morris's 0.05 the mode is damped at ~0.4 of its
# frequency); there the physical period is still 8.8 % (2D) / 9.9 % (3D) longer than
# Lamb's inviscid one, so the cases report both (period_error: Lamb's, the metric;
# period_error_viscous: the exact viscous mode's, psph/validate/viscous_modes.py).  The
# start is the pure n = 2 potential flow with a deformation rate of 0.1 omega R: Morris's
# field (start=morris) is concentrated in the drop's core (r0 = R / 4), its first
# half-cycle is a transient 25-30 % longer than Lamb's period in both models, and the
# later cycles are small against the particle noise.  p_b = sigma / h as in every case:
# with the cubic spline of sessions 1-15 p_b stiffened and damped the mode (N = 40: 14 %
# fast, damping 7.3 / s against 1.8 / s), and was held at its N = 20 value above N = 20;
# with the quintic it does neither (docs/validation.md, "Session 16").
OSC_NU, OSC_AMP = 0.01, 0.1


def _osc_build(N, opts):
    """2D drop started with the n = 2 potential flow (default), or Morris's (2000)
    velocity field (start=morris: the same field inside and outside)."""
    nu = float(opts.get("nu", OSC_NU))
    if opts.get("start", "potential") == "morris":
        V0, r0 = float(opts.get("V0", 10.0)), 0.05
        e = f"exp(-hypot(x, y) / {r0})"
        r = "maximum(hypot(x, y), 1e-300)"  # (a lattice particle may sit at the centre: u = 0 there)
        vel = [f"{V0} * (x / {r0}) * (1 - y**2 / ({r0} * {r})) * {e}",
               f"-{V0} * (y / {r0}) * (1 - x**2 / ({r0} * {r})) * {e}"]
        inside = outside = vel
    else:
        # Inside Phi = A (x^2 - y^2) = A r^2 cos 2t, outside Phi = B cos 2t / r^2 with
        # B = -A R^4 (continuous normal velocity at r = R); 2 A R = amplitude omega R.
        R = OSC_R
        A = 0.5 * float(opts.get("amplitude", OSC_AMP)) * 2 * math.pi / _osc_period_2d()
        B = -A * R ** 4
        rr = "maximum(hypot(x, y), 1e-300)"
        inside = [f"{2 * A} * x", f"-{2 * A} * y"]
        # Phi_out = B (x^2 - y^2) / r^4: grad = B (2x / r^4 - 4 q x / r^6, -2y / r^4 - 4 q y / r^6)
        q = "(x**2 - y**2)"
        outside = [f"{B} * (2 * x / {rr}**4 - 4 * {q} * x / {rr}**6)",
                   f"{B} * (-2 * y / {rr}**4 - 4 * {q} * y / {rr}**6)"]
    return _drop_config("oscillating_drop", N, opts, {"circle": {"center": [0.0, 0.0], "radius": OSC_R}},
                        2.0 * OSC_R / N, nu, 3.0 * _osc_period_2d(), None, centred=True,
                        drop_velocity=inside, ambient_velocity=outside)


OSC3D_AMP = 0.05  # (the 3D start's deformation-rate amplitude; 2D: OSC_AMP)


def _osc3d_build(N, opts):
    """n = 2 potential flow: inside Phi = A (x^2 - y^2), outside Phi = B (x^2 - y^2) / r^5
    with B = -(2/3) A R^5 (continuous normal velocity at r = R).  A sets an initial
    deformation rate 2 A R ~ amp omega R (amp = 0.05 by default)."""
    R = OSC_R
    omega = 2 * math.pi / _osc_period_3d()
    A = 0.5 * float(opts.get("amplitude", OSC3D_AMP)) * omega
    B = -2.0 / 3.0 * A * R ** 5
    rr = "maximum(sqrt(x**2 + y**2 + z**2), 1e-300)"
    inside = [f"{2 * A} * x", f"-{2 * A} * y", "0"]
    q = f"(x**2 - y**2)"
    outside = [f"{B} * (2 * x / {rr}**5 - 5 * {q} * x / {rr}**7)",
               f"{B} * (-2 * y / {rr}**5 - 5 * {q} * y / {rr}**7)",
               f"{B} * (-5 * {q} * z / {rr}**7)"]
    return _drop_config("oscillating_drop_3d", N, opts, {"sphere": {"center": [0.0, 0.0, 0.0], "radius": R}},
                        2.0 * R / N, float(opts.get("nu", OSC_NU)), 2.0 * _osc_period_3d(), None, dim=3,
                        side=0.8, centred=True,
                        drop_velocity=inside, ambient_velocity=outside)


# --------------------------------------------------------------------------- measurements
def _gather(sim, *arrays):
    return [np.concatenate(sim.comm.allgather(np.ascontiguousarray(a))) for a in arrays]


def _drop_state(sim):
    """Global positions, velocities, pressures, masses and drop flags (phase = interface.liquid)
    of the fluid particles."""
    P = sim.P
    fl = P.real("kind") == 0
    p = P.real("p")[fl] - sim.model.p_background
    if sim.model.interface == "diffuse" and sim.model.interface_form == "potential":
        # -C grad phi: the physical pressure is p + C phi (psph/physics/diffuse.py).
        p = p + P.real("C")[fl] * P.real("phi")[fl]
    x, v, p, m, ph = _gather(sim, P.real("x")[fl], P.real("v")[fl], p, P.real("m")[fl], P.real("phase")[fl])
    return x, v, p, m, ph == sim.model.liquid


def _colour_sum(sim):
    """Sum of C over the fluid particles (diffuse: conserved by the Cahn-Hilliard transport)."""
    P = sim.P
    fl = P.real("kind") == 0
    return sim.comm.sum(float(P.real("C")[fl].sum()))


OBS = 8  # length of the tuple _observe appends (the hard cases add theirs after it)


def _observe(sim, history, opts):
    """(t, Ca_s, |total momentum| / (M max|u|), |momentum|, pressure jump, I_xx - I_yy, sum C,
    R_model) every observe_every steps; R_model is the drop's equivalent radius on the model's
    own interface (csf: the phase, as R_e; diffuse: the volume where C > 0, which the
    Cahn-Hilliard transport moves relative to the labelled particles)."""
    x, v, p, m, drop = _drop_state(sim)
    if drop.sum() > (~drop).sum():  # (a bubble of the other phase: measure about it)
        drop = ~drop
    speed = np.sqrt((v ** 2).sum(axis=1))
    umax = float(speed.max()) if speed.size else 0.0
    mu = float(sim.model.mu[sim.model.liquid])
    mom = np.linalg.norm((m[:, None] * v).sum(axis=0))
    mom_rel = float(mom / (m.sum() * umax)) if umax > 0 else 0.0
    jump = _jump(x, p, drop, sim.model.dx, sim.model.dim)[0]
    # Shape moment on the model's own interface (csf: the phase; diffuse: the colour,
    # weighted by (C + 0.9) / 1.8 in [0, 1], which the transport may move relative to the phases: a
    # smooth weight, where the set C > 0 jumps when one particle's C changes sign).
    if sim.model.interface == "diffuse" and drop.sum() <= (~drop).sum():
        P = sim.P
        (C,) = _gather(sim, P.real("C")[P.real("kind") == 0])
        wgt = np.clip((C + 0.9) / 1.8, 0.0, 1.0)  # (0 in the bulk ambient: no far-field bias)
    else:
        wgt = drop.astype(float)
    xc = (wgt[:, None] * x).sum(axis=0) / wgt.sum()
    xd = x - xc
    ixy = float((wgt * (xd[:, 0] ** 2 - xd[:, 1] ** 2)).sum() / wgt.sum())
    csum = _colour_sum(sim) if sim.model.interface == "diffuse" else 0.0
    history.append((sim.t, mu * umax / sim.model.sigma, mom_rel, float(mom), jump, ixy, csum,
                    _model_radius(sim, drop)))


def _model_radius(sim, drop):
    """Equivalent radius of the drop on the model's own interface: from the number of
    labelled drop particles (csf) or from the volume of the fluid with C > 0 on the drop's
    side of the interface (diffuse; C > 0 is interface.liquid: for a bubble of the other
    phase the complement)."""
    dim = sim.model.dim
    if sim.model.interface != "diffuse":
        return _equivalent_radius(int(drop.sum()), sim.model.dx, dim)
    P = sim.P
    fl = P.real("kind") == 0
    C, vol, ph = P.real("C")[fl], P.real("vol")[fl], P.real("phase")[fl]
    liquid_drop = sim.comm.sum(int((ph == sim.model.liquid).sum())) == int(drop.sum())
    inside = C > 0.0 if liquid_drop else C <= 0.0
    v = sim.comm.sum(float(vol[inside].sum()))
    return math.sqrt(v / math.pi) if dim == 2 else (3.0 * v / (4.0 * math.pi)) ** (1.0 / 3.0)


def _equivalent_radius(n_drop, dx, dim):
    return math.sqrt(n_drop * dx * dx / math.pi) if dim == 2 else (3.0 * n_drop * dx ** 3 / (4.0 * math.pi)) ** (1 / 3)


def _jump(x, p, drop, dx, dim=2):
    """Pressure jump: mean p inside r < R_e/2 minus mean p outside r > 1.5 R_e (about the
    drop's centroid; R_e from the drop's volume, N_drop dx^d = pi R_e^2 or 4/3 pi R_e^3);
    returns (jump, R_e)."""
    centre = x[drop].mean(axis=0)
    Re = _equivalent_radius(int(drop.sum()), dx, dim)
    r = np.sqrt(((x - centre) ** 2).sum(axis=1))
    inside = r < 0.5 * Re
    outside = r > 1.5 * Re
    return float(p[inside].mean() - p[outside].mean()), Re


def _model_interior(sim, drop):
    """(interior, C): the drop on the model's own interface (csf: the phase; diffuse:
    C > 0) and the diffuse colour of the fluid particles (None for csf)."""
    if sim.model.interface != "diffuse":
        return drop, None
    P = sim.P
    fl = P.real("kind") == 0
    (C,) = _gather(sim, P.real("C")[fl])
    return C > 0.0, C  # (drop = the phase of interface.liquid, whose colour is +1)


def _interface_radii(x, drop, dx, C=None):
    """Distances from the drop's centroid of the interface points, one per drop-ambient
    pair closer than 1.5 dx: the pair's midpoint (a sharp interface, csf), or, given the
    diffuse colour C, the point of the pair's segment where C, interpolated linearly,
    is 0.  On the initial lattice the midpoints' rms deviation from R_e is 0.28 dx / R_e
    for the circle (1.4 % at 40 particles per diameter; 2.1 % for the square drop's circle
    at N = 24) and 11 % (max 25 %) for the square of square_drop.  That floor is the
    sharp interface's, whose particles order themselves along it; the diffuse interface
    crosses the particles where C is 0, and the midpoints would put the floor's lattice
    scatter on it (session 18: the DI square drop at N = 24, 2.8 % with midpoints)."""
    from ..kernels.neighbours import build_neighbour_list

    centre = x[drop].mean(axis=0)
    pts = np.ascontiguousarray(np.concatenate([x[drop], x[~drop]]))
    nd = int(drop.sum())
    offsets, nbr = build_neighbour_list(pts, nd, pts.shape[0], 1.5 * dx)
    rows = np.repeat(np.arange(nd), np.diff(offsets))
    amb = nbr >= nd
    i, j = rows[amb], nbr[amb]
    if C is None:
        s = np.full(i.size, 0.5)
    else:
        Cs = np.concatenate([C[drop], C[~drop]])
        s = Cs[i] / (Cs[i] - Cs[j])  # (C_i > 0 >= C_j: s in (0, 1])
    pt = pts[i] + s[:, None] * (pts[j] - pts[i])
    return np.sqrt(((pt - centre) ** 2).sum(axis=1))


def _common(sim, history):
    t = np.array([h[0] for h in history])
    ca = np.array([h[1] for h in history])
    out = {
        "momentum_rel_max": float(max(h[2] for h in history)),
        "momentum_abs_max": float(max(h[3] for h in history)),
        "t_end": sim.t,
    }
    series = {"t": t.tolist(), "spurious_ca": ca.tolist(), "pressure_jump": [h[4] for h in history],
              "momentum_abs": [h[3] for h in history]}
    if sim.model.interface == "diffuse":
        cs = np.array([h[6] for h in history])
        scale = max(float(np.abs(cs).max()), 1.0)
        out["colour_sum_drift"] = float(np.abs(cs - cs[0]).max() / scale)
        out["mobility"] = sim.model.mobility
        out["interface_width"] = sim.model.eps
        series["colour_sum"] = cs.tolist()
    return t, ca, out, series


def _measure(sim, history, opts, R_nominal):
    sigma = sim.model.sigma
    dim = sim.model.dim
    x, v, p, m, drop = _drop_state(sim)
    jump, Re = _jump(x, p, drop, sim.model.dx, dim)
    ref = (dim - 1) * sigma / Re
    ref_nominal = (dim - 1) * sigma / R_nominal
    t, ca, out, series = _common(sim, history)
    late = t >= 0.5 * t[-1]
    jumps = np.array([h[4] for h in history])
    jump_mean = float(jumps[late].mean())  # the acoustic ringing of WCSPH averaged out
    # Against the Laplace law of the model's own drop: diffuse, the C > 0 volume (the
    # Cahn-Hilliard transport lets the drop give colour to the ambient until the bulk
    # values carry the Gibbs-Thomson shift, so R_C < R_e); csf, the same as laplace_error.
    r_model = np.array([h[7] for h in history])
    own = float((jumps[late] * r_model[late]).mean() / ((dim - 1) * sigma)) - 1.0
    series["R_model"] = r_model.tolist()
    # The interface of the model itself: the phase for csf, the sign of C for diffuse
    # (the Cahn-Hilliard transport may move C relative to the particles' phases).
    interior, colour = _model_interior(sim, drop)
    r_if = _interface_radii(x, interior, sim.model.dx, colour)
    # Spurious currents near the interface only (|r - R_e| < 2 h): the bulk far from the
    # drop also moves while the initial square lattice relaxes (pairs of lattice defects).
    rr = np.sqrt(((x - x[drop].mean(axis=0)) ** 2).sum(axis=1))
    near = np.abs(rr - Re) < 2.0 * sim.model.h
    speed = np.sqrt((v ** 2).sum(axis=1))
    mu = float(sim.model.mu[sim.model.liquid])
    # Decay of the spurious currents: mean Ca over the last quarter against the second quarter.
    q2 = (t >= 0.25 * t[-1]) & (t < 0.5 * t[-1])
    q4 = t >= 0.75 * t[-1]
    out.update({
        "laplace_error": abs(jump_mean - ref) / ref,
        "pressure_jump": jump_mean,
        "laplace_error_final": abs(jump - ref) / ref,
        "pressure_jump_reference": ref,
        "laplace_error_nominal_R": abs(jump_mean - ref_nominal) / ref_nominal,
        "laplace_error_own_radius": abs(own),
        "R_model": float(r_model[late].mean()),
        "pressure_jump_late_std": float(np.std(jumps[late]) / ref),
        "R_equivalent": Re,
        # the interface's own mean radius at the end (csf: the pair midpoints; diffuse:
        # where C = 0 on the pairs' segments), and the Laplace law of the late mean jump on it.  R_model counts the
        # particles with C > 0, which stay on the lattice: at N = 24 the square drop's
        # circle has no lattice point between r = 0.1655 and 0.1692, and the count says
        # 0.1657 where C = 0 lies at 0.1683 (session 18)
        "R_interface": float(r_if.mean()),
        "laplace_error_interface": abs(jump_mean * float(r_if.mean()) / ((dim - 1) * sigma) - 1.0),
        "radius_error": float(np.sqrt(((r_if - Re) ** 2).mean()) / Re),
        "radius_error_max": float(np.abs(r_if - Re).max() / Re),
        "spurious_ca": float(ca[-1]),
        "spurious_ca_max_late": float(ca[late].max()),
        "spurious_ca_decay": float(ca[q4].mean() / ca[q2].mean()) if q2.any() and ca[q2].mean() > 0 else 0.0,
        "spurious_ca_interface": mu * float(speed[near].max()) / sigma if near.any() else 0.0,
        "series": series,
    })
    return out


def _zero_crossings(t, s):
    """Times where s changes sign (linear interpolation)."""
    idx = np.flatnonzero(np.sign(s[:-1]) * np.sign(s[1:]) < 0)
    return t[idx] - s[idx] * (t[idx + 1] - t[idx]) / (s[idx + 1] - s[idx])


def _fit_damped(t, s, omega_ref):
    """Least-squares fit s = a + exp(-g t) (b cos w t + c sin w t) (numpy only).

    The offset a absorbs a drop that settles slightly elongated (the particle
    arrangement left by the flow holds a residual deformation of ~1 % in both
    models); zero crossings of s are biased by it.  For each (w, g) on a grid the
    fit is linear in (a, b, c); the best grid point is refined twice on finer
    grids.  Returns (w, g, rms residual / max|s - a|)."""
    def solve(w, g):
        e = np.exp(-g * t)
        A = np.stack([np.ones_like(t), e * np.cos(w * t), e * np.sin(w * t)], axis=1)
        coef, *_ = np.linalg.lstsq(A, s, rcond=None)
        r = s - A @ coef
        return float(r @ r), coef

    best = None
    w_lo, w_hi, g_lo, g_hi = 0.3 * omega_ref, 2.5 * omega_ref, 0.0, 2.0 * omega_ref
    for _ in range(3):
        for w in np.linspace(w_lo, w_hi, 61):
            for g in np.linspace(g_lo, g_hi, 41):
                res, coef = solve(w, g)
                if best is None or res < best[0]:
                    best = (res, w, g, coef)
        dw, dg = (w_hi - w_lo) / 30, (g_hi - g_lo) / 20
        w_lo, w_hi = best[1] - dw, best[1] + dw
        g_lo, g_hi = max(best[2] - dg, 0.0), best[2] + dg
    res, w, g, coef = best
    scale = float(np.abs(s - coef[0]).max()) or 1.0
    return float(w), float(g), math.sqrt(res / t.size) / scale


def _osc_viscous(opts, dim=2):
    """The case's viscous normal mode (psph/validate/viscous_modes.py): (period, damping rate)
    of the n = 2 mode at the case's nu, both fluids alike (rho = sigma = 1, R = OSC_R)."""
    from .viscous_modes import normal_mode_2d, normal_mode_3d

    nu = float(opts.get("nu", OSC_NU))
    if not nu > 0.0:  # an inviscid run: Lamb's mode, undamped
        return (_osc_period_2d() if dim == 2 else _osc_period_3d()), 0.0
    s = (normal_mode_2d if dim == 2 else normal_mode_3d)(2, OSC_R, 1.0, 1.0, 1.0, nu, nu)
    return 2.0 * math.pi / s.imag, -s.real


def _measure_oscillation(sim, history, opts, period_ref, viscous=None):
    """viscous: (period, damping rate) of the viscous linear mode at the case's nu (or None),
    reported beside Lamb's inviscid period_ref."""
    t, ca, out, series = _common(sim, history)
    s = np.array([h[5] for h in history])
    series["Ixx_minus_Iyy"] = s.tolist()
    zc = _zero_crossings(t, s)
    # The first crossing is the start (s(0) = 0 for a velocity-started drop): skip the
    # crossings before a quarter period.
    zc = zc[zc > 0.25 * period_ref]
    # A signal that creeps along zero crosses it many times in a row: keep only crossings
    # at least a quarter of the reference period after the previous one (noise filter).
    kept = []
    for z in zc:
        if not kept or z - kept[-1] > 0.25 * period_ref:
            kept.append(z)
    zc = np.array(kept)
    if zc.size >= 3:
        period = float(2.0 * np.diff(zc).mean())
    elif zc.size == 2:
        period = float(2.0 * (zc[1] - zc[0]))
    else:
        period = float("nan")
    # Damping: the extrema of |s| between successive crossings, fitted exponentially.
    peaks_t, peaks = [], []
    edges = np.concatenate([[0.0], zc, [t[-1]]])
    for a, b in zip(edges[:-1], edges[1:]):
        sel = (t >= a) & (t <= b)
        if sel.sum() >= 3:
            k = int(np.argmax(np.abs(s[sel])))
            peaks_t.append(float(t[sel][k]))
            peaks.append(float(abs(s[sel][k])))
    damping = float("nan")
    if len(peaks) >= 3:
        pt, pk = np.array(peaks_t[1:-1] or peaks_t), np.array(peaks[1:-1] or peaks)
        if pk.size >= 2 and np.all(pk > 0):
            damping = float(-np.polyfit(pt, np.log(pk), 1)[0])
    # The period and damping rate from a damped-sinusoid fit from the first extremum on
    # (the velocity start is not a pure n = 2 mode before it).
    omega_ref = 2.0 * math.pi / period_ref
    k0 = int(np.argmax(np.abs(s[t <= 0.5 * period_ref]))) if (t <= 0.5 * period_ref).any() else 0
    fit_sel = t >= t[k0]
    w_fit, g_fit, fit_resid = (_fit_damped(t[fit_sel], s[fit_sel], omega_ref) if fit_sel.sum() >= 8
                               else (float("nan"),) * 3)
    period_fit = 2.0 * math.pi / w_fit if w_fit > 0 else float("nan")
    # Undamped (natural) frequency of a linear oscillator with the fitted damping, the
    # quantity Lamb's inviscid formula gives: sqrt(w^2 + g^2).
    period_natural = 2.0 * math.pi / math.hypot(w_fit, g_fit) if w_fit > 0 else float("nan")
    out.update({
        "period_error": abs(period_fit - period_ref) / period_ref if math.isfinite(period_fit) else float("nan"),
        # (signed: + a period longer than Lamb's; period_error is its magnitude)
        "period_signed_error": (period_fit - period_ref) / period_ref if math.isfinite(period_fit) else float("nan"),
        "period": period_fit,
        "period_natural": period_natural,
        "period_natural_error": abs(period_natural - period_ref) / period_ref
        if math.isfinite(period_natural) else float("nan"),
        "damping_rate_fit": g_fit,
        "fit_residual": fit_resid,
        "period_zero_crossings": period,
        "period_error_zero_crossings": abs(period - period_ref) / period_ref if math.isfinite(period)
        else float("nan"),
        "period_reference": period_ref,
        "n_zero_crossings": int(zc.size),
        "damping_rate": damping,
        "amplitude_first": peaks[0] if peaks else 0.0,
    })
    if viscous is not None:
        # Lamb's period is the inviscid limit; at the case's nu the interface's vorticity layer
        # lengthens the period (nu = 0.01: by 8.8 % in 2D, 9.9 % in 3D) and damps the mode.
        T_v, g_v = viscous
        out.update({"period_viscous": T_v, "damping_rate_viscous": g_v,
                    "period_error_viscous": abs(period_fit - T_v) / T_v if math.isfinite(period_fit)
                    else float("nan"),
                    "period_signed_error_viscous": (period_fit - T_v) / T_v if math.isfinite(period_fit)
                    else float("nan")})
    out["series"] = series
    return out


_REF_DROP = {"sigma": 1.0, "rho": 1.0, "nu": 0.05, "c0": 20.0}

CASES = {
    "static_drop": Case(
        "static_drop", "2D drop at rest, R = 0.25 in a periodic 1 x 1 box: Laplace jump sigma/R, spurious currents",
        (20, 40, 80), 20, _static_build, lambda s, h, o: _measure(s, h, o, 0.25),
        {"R": 0.25, **_REF_DROP, "dp": 4.0, "solution": "dp = sigma / R (2D)"},
        observe_every=20, observe=_observe, error_metric="laplace_error"),
    "static_drop_3d": Case(
        "static_drop_3d", "3D drop at rest, R = 0.25 in a periodic 0.75^3 box: Laplace jump 2 sigma/R",
        (10, 20, 30), 10, _static3d_build, lambda s, h, o: _measure(s, h, o, 0.25),
        {"R": 0.25, **_REF_DROP, "dp": 8.0, "solution": "dp = 2 sigma / R (3D)"},
        observe_every=10, observe=_observe, error_metric="laplace_error"),
    "square_drop": Case(
        "square_drop", "2D square drop (side 0.3) relaxing to a circle: R = 0.3/sqrt(pi), dp = sigma/R",
        (12, 24, 48), 12, _square_build, lambda s, h, o: _measure(s, h, o, 0.3 / math.sqrt(math.pi)),
        {"side": 0.3, "R": 0.3 / math.sqrt(math.pi), "sigma": 1.0, "nu": 0.2, "c0": 20.0,
         "dp": math.sqrt(math.pi) / 0.3, "solution": "dp = sigma / R, R = side / sqrt(pi)"},
        observe_every=20, observe=_observe, error_metric="laplace_error"),
    "oscillating_drop": Case(
        "oscillating_drop", "2D drop started with the n = 2 potential flow, R = 0.2: Lamb n = 2 period 0.3245",
        (20, 40, 80), 20, _osc_build,
        lambda s, h, o: _measure_oscillation(s, h, o, _osc_period_2d(), _osc_viscous(o)),
        {"R": OSC_R, **_REF_DROP, "nu": OSC_NU, "amplitude": OSC_AMP, "start": "potential n = 2",
         "background_pressure": "sigma / h up to N = 20, then held at that value",
         "period": _osc_period_2d(),
         "solution": "omega^2 = (n^3 - n) sigma / (R^3 (rho_d + rho_o)), n = 2",
         "period_viscous": "the n = 2 mode of the two viscous fluids at the case's nu "
                           "(psph/validate/viscous_modes.py; nu = 0.01: 1.088 x Lamb's, damping 1.81 /s)"},
        observe_every=5, observe=_observe, error_metric="period_error"),
    "oscillating_drop_3d": Case(
        "oscillating_drop_3d", "3D drop, R = 0.2, started with the n = 2 potential flow: Lamb period",
        (10, 20, 30), 10, _osc3d_build,
        lambda s, h, o: _measure_oscillation(s, h, o, _osc_period_3d(), _osc_viscous(o, 3)),
        {"R": OSC_R, **_REF_DROP, "nu": OSC_NU, "amplitude": OSC3D_AMP, "start": "potential n = 2",
         "background_pressure": "sigma / h up to N = 20, then held at that value",
         "period": _osc_period_3d(),
         "solution": "omega^2 = n(n-1)(n+1)(n+2) sigma / (R^3 ((n+1) rho_d + n rho_o)), n = 2",
         "period_viscous": "the n = 2 mode of the two viscous fluids at the case's nu "
                           "(psph/validate/viscous_modes.py; nu = 0.01: 1.099 x Lamb's, damping 2.58 /s)"},
        observe_every=5, observe=_observe, error_metric="period_error"),
}
