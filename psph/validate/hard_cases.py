"""Hard two-phase cases (issue 5): they must run to the end without blow-up,
with bounded kinetic energy, conserved phase masses (and sum of C for DI).

bubble_rest: an air bubble at rest in water, density ratio 1000 (rho 1000 /
1.0 kg/m^3, mu 1e-3 / 1.8e-5 Pa s; option rho_air, 1.2 for air's own density,
833:1, the default of sessions 3-21), sigma = 0.072 N/m, R = 1 mm, in a
periodic 2D box of side 4 mm (3D: ``--opt dim=3``, side 3 mm), no gravity,
run for ``steps`` (default 20,000) steps; option offset (a fraction of dx) moves the
bubble off the lattice, one realisation per value, for an ensemble.  One EOS stiffness B for both
phases: c_air = c_water sqrt(rho_water / rho_air), so the gas sets the step.
c_water = 10 x the capillary velocity sqrt(sigma / (rho_w R)).  Monaghan
artificial viscosity alpha = 0.1 (option alpha); both models use the stress
form (diffuse: the momentum-conserving Korteweg stress, as every other case;
this case's default since session 22) with p_b = sigma / h; ``--opt form=potential`` is the diffuse
potential form of sessions 9-21 with p_b = 0.2 sigma / h.  Why stress: over six
realisations at 1000:1 (option offset, N = 12, 20,000 steps) the stress form's
kinetic energy peaked at 0.013-0.024 of the surface energy in every one and
decayed; the potential form's stayed at 0.003-0.006 in four and burst in two
(0.038 at ~10,000 steps; from ~18,000, air 4.5 m/s at step 20,000 and 0.11 of the
surface energy at ~25,000), and it does not conserve momentum (docs/validation.md,
"Session 22"; those runs used the cubic spline at 1.5 dx).  Kernel: the bubble scenes'
Wendland C2 at h = 1.3 dx since session 25 (options kernel, h_factor): over the same six
offsets its kinetic energy peaks at 0.0013-0.0020 (DI) and 0.0042-0.0075 (CSF) of the
surface energy, 5-10 times below the cubic's, and the late-mean jump is 70-76 Pa (DI) and
69-71 Pa (CSF) against 72 (docs/validation.md "Session 25").

viscous_drop: the square drop of square_drop (side 0.3, sigma = 1, rho = 1)
with viscosity ratio 100: mu_drop = 1, mu_ambient = 0.01; it must relax to
the circle (radius and Laplace jump reported as for square_drop).

filament: a 3D liquid thread of radius R0 = 0.1 along z in a periodic box
(length 9 R0, the fastest-growing Rayleigh-Plateau wavelength about 9.02 R0
for an inviscid thread), side 4 R0, rho = 1, mu = 0.002, sigma = 1 (Oh =
mu / sqrt(rho sigma R0) = 0.0063), perturbed in its radius (below) or, with
the option amplitude, started with a radial velocity u_r = amplitude U_c
cos(2 pi z / L) (U_c = sqrt(sigma / (rho R0))).
It thins at z = L/2 and breaks: the thread's particles (csf: its phase;
diffuse: C > 0, see _observe_filament) form connected components
(particles closer than 1.5 dx); those holding at least 5 % of its particles are
counted over time, and "broken" needs, in two consecutive samples, two or
more of them, an empty neck slab (one wavelength in the periodic box
pinches into one drop joined across z = 0 / L; a rough interface sheds a few
particles now and then: that is no breakup), or (since session 25) the largest
piece no longer spanning the period: a gap along z in it wider than the link
distance, which also sees a thread cut on both sides of a small satellite drop at
the neck (_largest_piece_gap); the neck radius is the area-equivalent radius of the thread's
cross-section at z = L/2 (its particles in a slab about z = L/2 of two or
three whole lattice planes, see _thread_measures).  The
default start is a thread at rest with the radius R0 (1 + 0.1 cos(2 pi z / L))
(option shape_amplitude; 0: a straight cylinder) and no velocity (option
amplitude: the radial velocity above, in units of U_c).  Linear theory (inviscid, equal densities, k R0 = 0.70):
growth rate 0.31 / t_c, t_c = sqrt(rho R0^3 / sigma): from 0.1 R0 the neck
reaches the axis after about ln(10) / 0.31 = 7.4 t_c; the case runs 12 t_c.
Numerics: the quintic spline at h = 1.8 dx (since session 22; the cubic spline at 1.3 dx
before).  Measured with the defaults (docs/validation.md "Session 25"): cut at 6.93 / <= 9.40 /
10.24 t_c (DI) and 10.10 / 10.69 / 10.7-15.9 t_c (CSF) at N = 8 / 10 / 12, the CSF thread
beside a satellite drop; started on the lattice's symmetry planes (offset 0) the CSF thread
stalled at 1.6 dx, one piece.
The varicose mode's amplitude eps(t) (_mode_amplitude, every particle) gives its growth
rate, fitted up to eps = growth_eps_max (option, default 0.15), against the inviscid
two-fluid linear rate for this box (rayleigh_growth_rate: 0.299 / t_c).  Options: offset (the thread off
the lattice's symmetry axes and planes, _filament_build), growth_eps_max, pb_factor or
background_pressure, tvf, and those of the drop cases.
"""
from __future__ import annotations

import math

import numpy as np

from .cases import Case, _flag, with_defaults
from .two_phase import H_FACTOR, KERNEL, OBS, PB_FACTOR, _common, _drop_state, _gather, _interface, _measure, _observe, _square_build


def _kinetic(sim):
    P = sim.P
    fl = P.real("kind") == 0
    v = P.real("v")[fl]
    return sim.comm.sum(float(0.5 * (P.real("m")[fl] * (v ** 2).sum(axis=1)).sum()))


def _phase_masses(sim):
    P = sim.P
    fl = P.real("kind") == 0
    ph = P.real("phase")[fl]
    m = P.real("m")[fl]
    return [sim.comm.sum(float(m[ph == k].sum())) for k in range(len(sim.model.phase_names))]


def _observe_hard(sim, history, opts):
    _observe(sim, history, opts)
    history[-1] = history[-1] + (_kinetic(sim), tuple(_phase_masses(sim)))


def _hard_common(sim, history):
    t, ca, out, series = _common(sim, history)
    ke = np.array([h[OBS + 0] for h in history])
    masses = np.array([h[OBS + 1] for h in history])
    series["kinetic_energy"] = ke.tolist()
    late = t >= 0.75 * t[-1]
    out.update({
        "completed": True,  # an unstable run raises SimulationError before it gets here
        "steps": sim.step,
        "kinetic_energy_max": float(ke.max()),
        "kinetic_energy_final": float(ke[-1]),
        "kinetic_energy_late_over_max": float(ke[late].max() / ke.max()) if ke.max() > 0 else 0.0,
        "phase_mass_drift": float(np.abs(masses - masses[0]).max() / masses[0].max()),
        "spurious_ca_final": float(ca[-1]),
        "spurious_ca_max": float(ca.max()),
    })
    return t, ca, out, series


# --------------------------------------------------------------------------- bubble at rest
BUBBLE_KERNEL, BUBBLE_H_FACTOR = "wendland_c2", 1.3  # as configs/bubble.yaml


def _bubble_build(N, opts):
    dim = int(opts.get("dim", 2))
    R = 1e-3
    side = 4e-3 if dim == 2 else 3e-3
    rho_w, mu_w, mu_a, sigma = 1000.0, 1e-3, 1.8e-5, 0.072
    rho_a = float(opts.get("rho_air", 1.0))
    dx = 2.0 * R / N
    # The bubble scenes' kernel (configs/bubble*.yaml: Wendland C2 at h = 1.3 dx) since
    # session 25; the cubic spline at 1.5 dx before (--opt kernel=cubic_spline --opt
    # h_factor=1.5): over the six-offset ensemble it left 5-10 times the kinetic energy in
    # the gas (docs/validation.md "Session 25").
    h_factor = float(opts.get("h_factor", BUBBLE_H_FACTOR))
    u_cap = math.sqrt(sigma / (rho_w * R))
    # Option offset = f: the bubble's centre moved off the lattice by f dx along x and by
    # frac(f phi) dx along y and z (phi the golden ratio), so that every f in [0, 1) puts
    # the interface across a different sub-lattice arrangement: one realisation of the
    # same physical problem each, for an ensemble (the gas at 1000:1 is chaotic enough
    # that a 2e-16 change moved a 20,000-step end speed by a factor 3, docs/validation.md).
    f = float(opts.get("offset", 0.0))
    if not 0.0 <= f < 1.0:  # a larger shift is another f (mod 1) or moves the bubble off the box's centre
        raise ValueError(f"offset = {f} must lie in [0, 1) (a fraction of dx)")
    shift = [f, (f * (1 + math.sqrt(5)) / 2) % 1.0, (f * (1 + math.sqrt(5)) / 2) % 1.0][:dim]
    c = [side / 2 + s * dx for s in shift]
    shape = {"circle": {"center": c, "radius": R}} if dim == 2 else {"sphere": {"center": c, "radius": R}}
    opts = with_defaults(opts)
    # The potential form leaves no pressure dip in the interface: a small background
    # pressure suffices, and p_b / rho_air drives the gas lattice (see docs/model.md).
    pbf = float(opts.get("pb_factor", 0.2 if opts.get("form") == "potential" else PB_FACTOR))
    itf = _interface(opts, sigma, dx)
    itf["liquid"] = "water"
    return {
        "name": "bubble_rest",
        "dim": dim,
        "domain": {"lo": [0.0] * dim, "hi": [side] * dim, "periodic": [True] * dim},
        "resolution": {"dx": dx, "h_factor": h_factor, "kernel": opts.get("kernel", BUBBLE_KERNEL)},
        "phases": {"water": {"rho0": rho_w, "mu": mu_w}, "air": {"rho0": rho_a, "mu": mu_a}},
        "eos": {"sound_speed": float(opts.get("sound_speed", 10.0 * u_cap)),
                "background_pressure": pbf * sigma / (h_factor * dx)},
        # Monaghan artificial viscosity (paper Eq. 7): the air is nearly inviscid at the
        # particle scale (acoustic cell Reynolds number c_air h / nu_air ~ 1000) and its
        # particles, 1000 times lighter, are accelerated 1000 times more by any force
        # residual; without it the velocity in the bubble grows without bound.
        "viscosity": {"artificial_alpha": float(opts.get("alpha", 0.1)),
                      **({"form": opts["viscous_form"]} if "viscous_form" in opts else {})},
        "interface": itf,
        "fluid": [{"shape": {"difference": [{"all": True}, shape]}, "phase": "water"},
                  {"shape": shape, "phase": "air"}],
        "time": {"end": 1.0, "max_steps": int(opts.get("steps", 20000)), **_time_opts(opts)},
    }


def _bubble_measure(sim, history, opts):
    t, ca, out, series = _hard_common(sim, history)
    sigma = sim.model.sigma
    dim = sim.model.dim
    x, v, p, m, water = _drop_state(sim)
    air = ~water
    from .two_phase import _equivalent_radius, _jump

    jump, Re = _jump(x, p, air, sim.model.dx, dim)  # inside the bubble minus outside
    ref = (dim - 1) * sigma / Re
    # The end values are one sample of a noisy gas (an ensemble of offsets at 1000:1, session
    # 22: the end jump 49-77 Pa for 72, its second-half mean 69-72): the second half's means
    # are reported beside them.  _observe measured the jump about the bubble.
    jumps = np.array([h[4] for h in history])
    ke = np.array([h[OBS + 0] for h in history])
    late = t >= 0.5 * t[-1]
    surface = (2 * math.pi * Re) if dim == 2 else 4 * math.pi * Re ** 2
    speed = np.sqrt((v ** 2).sum(axis=1))
    out.update({
        "laplace_error": abs(jump - ref) / ref,
        "pressure_jump": jump,
        "pressure_jump_reference": ref,
        "R_equivalent": Re,
        "max_speed_air": float(speed[air].max()),
        "max_speed_water": float(speed[water].max()),
        "kinetic_over_surface_energy_max": out["kinetic_energy_max"] / (sigma * surface),
        "spurious_ca": float(ca[-1]),
        "pressure_jump_late_mean": float(jumps[late].mean()),
        "laplace_error_late_mean": float(abs(jumps[late].mean() - ref) / ref),
        "kinetic_over_surface_energy_late_mean": float(ke[late].mean() / (sigma * surface)),
        "spurious_ca_late_median": float(np.median(ca[late])),
        "series": series,
    })
    return out


# --------------------------------------------------------------------------- viscous drop
def _viscous_build(N, opts):
    raw = _square_build(N, opts)
    raw["name"] = "viscous_drop"
    ratio = float(opts.get("viscosity_ratio", 100.0))
    raw["phases"]["drop"]["mu"] = float(opts.get("mu_drop", 1.0))
    raw["phases"]["ambient"]["mu"] = raw["phases"]["drop"]["mu"] / ratio
    raw["time"]["end"] = float(opts.get("end", 1.0))
    return raw


def _viscous_measure(sim, history, opts):
    out = _measure(sim, history, opts, 0.3 / math.sqrt(math.pi))
    series = out.pop("series")
    _, _, hard, _ = _hard_common(sim, history)
    out.update(hard)
    series["kinetic_energy"] = [h[OBS + 0] for h in history]
    out["series"] = series
    return out


# --------------------------------------------------------------------------- filament
FIL_R0 = 0.1
FIL_SHAPE = 0.1  # initial radius perturbation eps: R = R0 (1 + eps cos(2 pi z / L))
FIL_MIN_PIECE = 0.05  # a piece of the broken thread: at least this fraction of its particles
FIL_OFFSET = 0.3  # the thread off the lattice's symmetry planes, in dx (option offset; since session 25)
GROWTH_EPS_MAX = 0.15  # the growth-rate fit: mode amplitudes up to this (option growth_eps_max)


def _time_opts(opts):
    """time.cahn_hilliard from --opt cahn_hilliard=coupled|subcycled (diffuse)."""
    return {"cahn_hilliard": opts["cahn_hilliard"]} if "cahn_hilliard" in opts else {}


def _filament_build(N, opts):
    """N: particles across the thread diameter."""
    R0 = FIL_R0
    L = 9.0 * R0
    side = 4.0 * R0
    dx = 2.0 * R0 / N
    # A whole number of spacings along every axis.
    L = round(L / dx) * dx
    side = round(side / dx) * dx
    rho, mu, sigma = 1.0, float(opts.get("mu", 0.002)), 1.0
    Uc = math.sqrt(sigma / (rho * R0))
    amp = float(opts.get("amplitude", 0.0)) * Uc
    eps = float(opts.get("shape_amplitude", FIL_SHAPE))
    if not float(opts.get("growth_eps_max", GROWTH_EPS_MAX)) > 0.0:  # (read by _filament_measure)
        raise ValueError("growth_eps_max must be > 0 (the mode amplitude up to which the growth is fitted)")
    # Option offset (a fraction f of dx, |f| <= 1; default FIL_OFFSET): the thread off the
    # lattice's symmetries -- axis at (c + f dx, c + 0.618 f dx), neck at z = L/2 + 0.382 f dx.
    # At f = 0 (the start of sessions 4-24) the start is mirror-symmetric about x, y, the
    # diagonals and z = L/2 on the lattice, and the update keeps those symmetries to round-off:
    # the CSF thread's last ring of particles around the axis then has no way out, and the
    # thread stalls at 1.6 dx (docs/validation.md "Session 25").
    sx, sy, sz = _filament_offsets(opts, dx)
    c = side / 2
    cx, cy = c + sx, c + sy
    rr = f"sqrt((x - {cx})**2 + (y - {cy})**2)"
    # u_r = amp cos(2 pi z / L) r / R0 inside (a smooth radial field, zero on the axis),
    # decaying as R0 / r outside; its divergence is absorbed by the weak compressibility.
    phase = f"cos(2 * pi * (z - {sz}) / {L})"
    prof_in = f"{amp} * {phase} / {R0}"
    prof_out = f"{amp} * {phase} * {R0} / ({rr})**2"
    vin = [f"{prof_in} * (x - {cx})", f"{prof_in} * (y - {cy})", "0"]
    vout = [f"{prof_out} * (x - {cx})", f"{prof_out} * (y - {cy})", "0"]
    # The thread R(z) = R0 (1 + eps cos(2 pi (z - sz) / L)): thinnest at z = L/2 + sz, where
    # the neck is measured.
    shape = ({"where": f"{R0} * (1 + {eps} * {phase}) - {rr}"} if eps > 0 else
             {"cylinder": {"center": [cx, cy, 0.0], "axis": 2, "radius": R0}})
    # The quintic at 1.8 dx, as the drop cases since session 16 (until session 22 this
    # case kept the cubic spline at 1.3 dx: --opt kernel=cubic_spline --opt h_factor=1.3).
    h_factor = float(opts.get("h_factor", H_FACTOR[3]))
    itf = _interface(opts, sigma, dx)
    itf["liquid"] = "drop"
    return {
        "name": "filament",
        "dim": 3,
        "domain": {"lo": [0.0, 0.0, 0.0], "hi": [side, side, L], "periodic": [True, True, True]},
        "resolution": {"dx": dx, "h_factor": h_factor, "kernel": opts.get("kernel", KERNEL)},
        "phases": {"ambient": {"rho0": rho, "mu": mu}, "drop": {"rho0": rho, "mu": mu}},
        "eos": {"sound_speed": float(opts.get("sound_speed", 10.0 * Uc)),
                "background_pressure": float(opts.get("background_pressure",
                                                      float(opts.get("pb_factor", PB_FACTOR)) * sigma / (h_factor * dx))),
                **({"transport_velocity": True} if _flag(opts.get("tvf", False)) else {})},
        "interface": itf,
        "fluid": [{"shape": {"difference": [{"all": True}, shape]}, "phase": "ambient", "velocity": vout},
                  {"shape": shape, "phase": "drop", "velocity": vin}],
        "time": {"end": float(opts.get("end", 12.0 * math.sqrt(rho * R0 ** 3 / sigma))), **_time_opts(opts)},
    }


def _filament_offsets(opts, dx):
    """(x, y, z) shifts of the thread's axis and neck for the option offset (see _filament_build)."""
    f = float(opts.get("offset", FIL_OFFSET))
    if not abs(f) <= 1.0:
        raise ValueError(f"offset must be a fraction of dx in [-1, 1], got {f}")
    return f * dx, 0.618 * f * dx, 0.382 * f * dx


def _components(x, dx, box, periodic):
    """Sizes (particle counts) of the connected components of a point set (pairs
    closer than 1.5 dx), periodic."""
    return np.bincount(_component_labels(x, dx, box, periodic)) if x.shape[0] else np.zeros(0, dtype=np.int64)


def _component_labels(x, dx, box, periodic):
    """Component labels 0..k-1 of a point set, pairs closer than 1.5 dx, joined across the
    periodic faces (psph.diagnostics.drops.periodic_components)."""
    from ..diagnostics.drops import periodic_components

    lo, hi = box
    return periodic_components(x, 1.5 * dx, lo, hi, periodic)


def _largest_piece_gap(z, labels, L):
    """The widest gap along z (periodic, length L) in the z-coordinates of the largest
    component: at most the link distance (1.5 dx) while the thread spans the period -- every
    link of a chain around it moves z by less -- and wider once it is cut anywhere.  A
    thread that pinches off a satellite at its neck (the inviscid thread does) keeps particles
    in the neck slab and the satellite is a small piece, so neither the slab nor the count of
    large pieces sees that breakup; the largest piece's gap does."""
    if z.size == 0:
        return float(L)
    big = labels == np.argmax(np.bincount(labels))
    zs = np.sort(np.mod(z[big], L))
    return float(max(np.diff(zs).max(initial=0.0), zs[0] + L - zs[-1]))


def _thread_measures(x, drop, dx, lo, hi, periodic, z_shift=0.0):
    """(neck radius, pieces, the largest piece's z-gap) of the thread made of the particles
    flagged `drop`; the neck is at z = L/2 + z_shift (the option offset's shift, less than
    dx / 2)."""
    L = hi[2] - lo[2]
    xd = x[drop]
    # Neck radius: the area-equivalent radius of the thread's cross-section at z = L/2,
    # from the count of its particles in a slab about z = L/2 (each one dx^3): robust
    # against a stray particle, where the outermost particle's radius is not.  The
    # slab's faces lie midway between the start lattice's planes (z = (k + 1/2) dx):
    # with an even number of spacings along z, |z - L/2| < dx holds two planes; with
    # an odd number, L/2 is itself a plane and +-dx would be two more, counted or not
    # by round-off, so the slab is |z - L/2| < 1.5 dx, three planes.
    half = dx if round(L / dx) % 2 == 0 else 1.5 * dx
    # (A neck shifted by less than dx / 2 keeps the same number of planes in the slab.)
    n_slab = int((np.abs(xd[:, 2] - (lo[2] + 0.5 * L + z_shift)) < half).sum())
    r_neck = math.sqrt(n_slab * dx ** 3 / (2.0 * half * math.pi))
    # Pieces of the thread: components holding at least FIL_MIN_PIECE of its particles
    # (a few particles shed from a rough interface are not a breakup).
    labels = _component_labels(xd, dx, (lo, hi), periodic)
    sizes = np.bincount(labels) if xd.shape[0] else np.zeros(0, dtype=np.int64)
    ncomp = int((sizes >= max(8, FIL_MIN_PIECE * xd.shape[0])).sum()) if xd.shape[0] else 0
    return r_neck, ncomp, _largest_piece_gap(xd[:, 2] - lo[2], labels, L)


def _bessel_i(nu: int, x: float) -> float:
    """Modified Bessel function I_nu(x) = (1/pi) int_0^pi exp(x cos t) cos(nu t) dt
    (the trapezoidal rule on a smooth periodic integrand: exact to round-off)."""
    t = np.linspace(0.0, math.pi, 2001)
    y = np.exp(x * np.cos(t)) * np.cos(nu * t)
    return float((y.sum() - 0.5 * (y[0] + y[-1])) * (t[1] - t[0]) / math.pi)


def _bessel_k(nu: int, x: float) -> float:
    """Modified Bessel function K_nu(x) = int_0^inf exp(-x cosh t) cosh(nu t) dt."""
    t = np.linspace(0.0, 30.0, 60001)
    y = np.exp(-x * np.cosh(t)) * np.cosh(nu * t)
    return float((y.sum() - 0.5 * (y[0] + y[-1])) * (t[1] - t[0]))


def rayleigh_growth_rate(kR: float, outer_radius: float = math.inf, density_ratio: float = 1.0) -> float:
    """Growth rate, in units of 1 / t_c (t_c = sqrt(rho_i R^3 / sigma)), of the varicose mode
    R (1 + eps cos kz) of an inviscid liquid thread of radius R in an inviscid outer fluid
    (density rho_o = density_ratio rho_i) filling the space to r = outer_radius (in units
    of R; a rigid, impermeable cylinder there; inf: unbounded):
        omega^2 t_c^2 = x (1 - x^2) / (I0(x)/I1(x) + (rho_o/rho_i) (K0(x) + c I0(x)) / (K1(x) - c I1(x))),
    x = kR, c = K1(x b) / I1(x b), b = outer_radius (c = 0 unbounded: Rayleigh's thread
    with Tomotika's inviscid outer fluid).  The outer potential K0(kr) + c I0(kr) has no
    radial flux at r = b.  Unstable for x < 1 only; returns 0 otherwise."""
    x = float(kR)
    if not 0.0 < x < 1.0:
        return 0.0
    c = 0.0 if math.isinf(outer_radius) else _bessel_k(1, x * outer_radius) / _bessel_i(1, x * outer_radius)
    inner = _bessel_i(0, x) / _bessel_i(1, x)
    outer = (_bessel_k(0, x) + c * _bessel_i(0, x)) / (_bessel_k(1, x) - c * _bessel_i(1, x))
    return math.sqrt(x * (1.0 - x * x) / (inner + density_ratio * outer))


def _mode_amplitude(z, vol, frac, L, R0):
    """eps of the thread's varicose mode from its cross-section area A(z), the liquid
    volume per length: A = pi R0^2 (1 + eps cos(2 pi z / L))^2 has the first Fourier
    coefficient 2 pi R0^2 eps exactly (the eps^2 term feeds the mean and the second
    harmonic), so eps = (2 / L) sum_i V_i f_i cos(2 pi z_i / L) / (2 pi R0^2), f_i the
    particle's liquid fraction (csf: its label; diffuse: (1 + C) / 2, whose sum the
    Cahn-Hilliard transport conserves).  Every particle contributes: unlike the neck
    slab's count it does not move in steps of whole particles."""
    proj = float((vol * frac * np.cos(2.0 * math.pi * z / L)).sum())
    return (2.0 / L) * proj / (2.0 * math.pi * R0 ** 2)


def fit_growth_rate(t, eps, eps_max: float, rates=None):
    """omega of eps(t) = A exp(omega t) + B exp(-omega t), the linear mode's general
    solution (any initial velocity: a thread at rest is A = B), least squares over the
    samples up to the first with eps > eps_max (the linear regime); omega scanned on a
    fine grid, A and B linear.  Returns (omega, samples used); nan when fewer than 5."""
    t = np.asarray(t, float)
    eps = np.asarray(eps, float)
    over = np.flatnonzero(eps > eps_max)
    n = int(over[0]) if over.size else eps.size
    if n < 5:
        return float("nan"), n
    tt, ee = t[:n], eps[:n]
    span = tt[-1] - tt[0]
    if rates is None:
        rates = np.linspace(0.01, 20.0, 4000) / max(span, 1e-300)
    best, best_w = math.inf, float("nan")
    for w in rates:
        M = np.stack([np.exp(w * (tt - tt[0])), np.exp(-w * (tt - tt[0]))], axis=1)
        coef, *_ = np.linalg.lstsq(M, ee, rcond=None)
        res = float(((M @ coef - ee) ** 2).sum())
        if res < best:
            best, best_w = res, float(w)
    return best_w, n


def _observe_filament(sim, history, opts):
    """Appends (neck radius, pieces, neck radius of the phase labels, their pieces, mode
    amplitude, the labels' mode amplitude, the largest piece's z-gap, the labels' one).

    The thread is its phase's particles for csf; for diffuse it is the particles
    with C > 0 (C = 0 is the diffuse interface; the DropMonitor's convention): a
    DI thread pinches in C -- the Cahn-Hilliard flux empties the neck of the
    liquid's order parameter -- while the particles that carry the liquid's label
    may stay there, so a label count stops at the neck's last particles
    (measured: 0.27 R0 at N = 12) and never sees the breakup.  The label-based
    measures are kept beside it."""
    _observe_hard(sim, history, opts)
    x, v, p, m, drop = _drop_state(sim)
    dom = sim.domain
    dx = sim.model.dx
    P = sim.P
    fl = P.real("kind") == 0
    vol = _gather(sim, P.real("m")[fl] / P.real("rho")[fl])[0]
    L = dom.hi[2] - dom.lo[2]
    sz = _filament_offsets(opts, dx)[2]
    z = x[:, 2] - dom.lo[2] - sz  # (the mode's phase: thickest at z = sz)
    labels = _thread_measures(x, drop, dx, dom.lo, dom.hi, dom.periodic, sz)
    eps_labels = _mode_amplitude(z, vol, drop.astype(float), L, FIL_R0)
    if sim.model.interface == "diffuse":
        C = _gather(sim, P.real("C")[fl])[0]  # C = +1: interface.liquid, the thread
        own = _thread_measures(x, C > 0.0, dx, dom.lo, dom.hi, dom.periodic, sz)
        eps_own = _mode_amplitude(z, vol, 0.5 * (1.0 + C), L, FIL_R0)
    else:
        own = labels
        eps_own = eps_labels
    history[-1] = history[-1] + own[:2] + labels[:2] + (eps_own, eps_labels, own[2], labels[2])


def _breakup_samples(ncomp, r_neck, gap=None, link=None) -> np.ndarray:
    """Indices of the samples at which the thread counts as broken: in that sample and
    the next, two or more pieces, or no thread particle left in the neck slab (one
    wavelength in a periodic box pinches into ONE drop, joined across z = 0 / L: the
    piece count alone never sees that breakup), or (given gap and link) the largest
    piece's z-gap wider than the link distance: it no longer spans the period, cut
    somewhere -- off the neck, beside a satellite (_largest_piece_gap).  One bad sample
    is noise."""
    cut = (np.asarray(ncomp) >= 2) | (np.asarray(r_neck, float) <= 0.0)
    if gap is not None:
        cut = cut | (np.asarray(gap, float) > link)
    return np.flatnonzero(cut[:-1] & cut[1:]) if cut.size > 1 else np.flatnonzero(cut)


def _filament_measure(sim, history, opts):
    t, ca, out, series = _hard_common(sim, history)
    r_neck = np.array([h[OBS + 2] for h in history])
    ncomp = np.array([h[OBS + 3] for h in history])
    dx = sim.model.dx
    gap = np.array([h[OBS + 8] for h in history])
    broke = _breakup_samples(ncomp, r_neck, gap, 1.5 * dx)
    tc = math.sqrt(1.0 * FIL_R0 ** 3 / sim.model.sigma)
    eps = np.array([h[OBS + 6] for h in history])
    series.update({"neck_radius": r_neck.tolist(), "components": ncomp.tolist(), "mode_amplitude": eps.tolist(),
                   "largest_piece_gap": gap.tolist()})
    if sim.model.interface == "diffuse":  # the phase labels' thread, beside the C > 0 one
        series.update({"neck_radius_labels": [h[OBS + 4] for h in history], "components_labels": [h[OBS + 5] for h in history],
                       "mode_amplitude_labels": [h[OBS + 7] for h in history],
                       "largest_piece_gap_labels": [h[OBS + 9] for h in history]})
        out["neck_radius_labels_min_over_R0"] = float(min(h[OBS + 4] for h in history) / FIL_R0)
    # Growth of the varicose mode against linear theory: the fit over the linear regime,
    # eps up to growth_eps_max, and the inviscid two-fluid rate for this box (its square
    # cross-section as the cylinder of equal area).  The measured local rate falls through
    # the run (0.27-0.29 / t_c at 1-2 t_c, ~0.23 by eps 0.2-0.25, N = 8-12, both models; with
    # time, not amplitude: a start at eps 0.027 falls alike), so the window is kept short
    # (docs/validation.md "Session 24").
    dom = sim.domain
    L = dom.hi[2] - dom.lo[2]
    side = dom.hi[0] - dom.lo[0]
    theory = rayleigh_growth_rate(2.0 * math.pi * FIL_R0 / L, side / (math.sqrt(math.pi) * FIL_R0))
    eps_max = float(opts.get("growth_eps_max", GROWTH_EPS_MAX))
    w, n_fit = fit_growth_rate(t, eps, eps_max)
    out.update({
        "mode_amplitude_initial": float(eps[0]),
        "growth_rate_over_tc": float(w * tc),
        "growth_rate_theory_over_tc": theory,
        "growth_rate_error": float(w * tc / theory - 1.0) if theory > 0 else float("nan"),
        "growth_fit_samples": int(n_fit),
        "growth_fit_eps_max": eps_max,
        "growth_fit_span_over_tc": float((t[n_fit - 1] - t[0]) / tc) if n_fit else 0.0,
    })
    out.update({
        "broken": bool(broke.size > 0),
        "breakup_time": float(t[broke[0]]) if broke.size else float("nan"),
        "breakup_time_over_tc": float(t[broke[0]] / tc) if broke.size else float("nan"),
        "capillary_time": tc,
        "neck_radius_min_over_R0": float(r_neck.min() / FIL_R0),
        "largest_piece_gap_max_over_dx": float(gap.max() / dx),
        "components_final": int(ncomp[-1]),
        "series": series,
    })
    return out


CASES = {
    "bubble_rest": Case(
        "bubble_rest", "air bubble at rest in water (rho 1000 / 1.0, option rho_air; sigma 0.072), R = 1 mm, 20,000 steps",
        (20,), 16, _bubble_build, _bubble_measure,
        {"R": 1e-3, "rho_water": 1000.0, "rho_air": 1.0, "sigma": 0.072, "dp_2d": 72.0,
         "solution": "fluid at rest; dp = sigma / R (2D)"},
        observe_every=200, observe=_observe_hard, error_metric="laplace_error"),
    "viscous_drop": Case(
        "viscous_drop", "square drop with viscosity ratio 100 (mu_drop 1, mu_ambient 0.01) relaxing to a circle",
        (12, 24), 12, _viscous_build, _viscous_measure,
        {"side": 0.3, "R": 0.3 / math.sqrt(math.pi), "sigma": 1.0, "viscosity_ratio": 100.0,
         "dp": math.sqrt(math.pi) / 0.3},
        observe_every=50, observe=_observe_hard, error_metric="laplace_error"),
    "filament": Case(
        "filament", "3D thread (R0 = 0.1, length 9 R0, periodic) breaking up by the Rayleigh-Plateau instability",
        (10,), 8, _filament_build, _filament_measure,
        {"R0": FIL_R0, "sigma": 1.0, "rho": 1.0, "mu": 0.002,
         "solution": "inviscid Rayleigh-Plateau: fastest mode k R0 = 0.697, breakup after a few capillary times"},
        observe_every=20, observe=_observe_filament, error_metric=""),
}
