"""Resolved physical and numerical parameters of a scene.

Everything a kernel needs as a number is computed here once, from the
validated config: smoothing length, kernel id, per-phase reference densities
and viscosities, the EOS stiffness B shared by all phases, sound speeds.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .kernels.smoothing import get_kernel
from .physics import momentum


@dataclass
class Model:
    dim: int
    dx: float
    h: float
    kernel: str
    kid: int
    support: float  # interaction radius (m)
    phase_names: list
    rho0: np.ndarray  # per phase
    mu: np.ndarray  # per phase, dynamic viscosity
    gamma: float
    B: float  # EOS stiffness, same for every phase (pressure continuity)
    p_background: float  # in the EOS (0 with the transport-velocity formulation)
    c: np.ndarray  # per-phase sound speed at rho0
    body_force: np.ndarray
    density_method: str
    density_diffusion: float  # delta (continuity only)
    alpha: float  # artificial viscosity
    viscous_full_factor: float  # viscosity.form full: its lattice factor (~ d + 2); morris: 0 (physics/momentum.py)
    cfl: float
    viscous_factor: float
    force_factor: float
    dt_max: float
    skin: float  # (m) neighbour-list skin
    wall_repulsion: bool = False
    # Transport-velocity formulation (psph.physics.transport): the background pressure
    # drives only the advection; 0: off.
    p_transport: float = 0.0
    lj_strength: float = 0.0
    params: dict = field(default_factory=dict)
    # Particle shifting (psph.physics.shifting); resolved only when enabled.
    shifting: bool = False
    shift_coefficient: float = 0.0  # A in delta r = -A h U dt grad C
    shift_max: float = 0.0  # (m) cap on |delta r| per step
    shift_velocity: float | None = None  # (m/s) U; None: the current max fluid speed
    shift_surface_threshold: float = 0.0  # Shepard sum below which only tangential shift
    shift_interface_tangential: bool = False  # next to another phase: tangential shift only
    # Surface tension (psph.physics.csf); resolved only when interface.model != none.
    interface: str = "none"  # none | csf | diffuse
    interface_form: str = ""  # csf: stress | curvature; diffuse: stress | potential
    sigma: float = 0.0  # (N/m)
    liquid: int = -1  # index of the phase of colour 1
    rho_mean: float = 0.0  # mean of the two phases' rho0, for the capillary time-step limit
    artificial_stress: float = 0.0  # Monaghan's epsilon (stress forms; 0: off)
    normal_smoothing: bool = False  # csf stress form: the stress's direction from the layer's mean normal
    colour_smoothing: int = 0  # csf: Shepard passes over the colour before its gradient (psph.physics.csf (1s))
    zero_net_force: bool = False  # csf curvature form: the net capillary force taken back (psph.physics.csf (5z))
    curvature_tangential: bool = True  # csf curvature form: kappa by (4t), else Adami et al.'s (4)
    # csf curvature form, interface.curvature_widths: the two smoothing lengths (m) of the
    # two-width curvature and their weights (a, -b) (psph.physics.csf (5w)); () = one width, h
    curvature_h: tuple = ()
    curvature_weights: tuple = ()
    interface_support: float = 0.0  # (m) the widest curvature width's support (0: none beyond h's)
    # Diffuse interface (psph.physics.diffuse); resolved only when interface.model == diffuse.
    eps: float = 0.0  # (m) interface width
    kappa: float = 0.0  # gradient-energy coefficient (N)
    beta: float = 0.0  # bulk free-energy coefficient (N/m^2)
    mobility: float = 0.0  # M (m^4 / (N s))
    mobility_auto: bool = False
    laplacian: int = 0  # psph.physics.diffuse.LAPLACIANS index
    cos_theta: float = 0.0  # wetting coefficient k_w = cos(contact angle)
    ch_factor: float = 0.5  # safety factor of the Cahn-Hilliard time-step limit
    ch_subcycled: bool = False  # time.cahn_hilliard: subcycled (Solver.cahn_hilliard_substeps)
    lattice_lambda: float = 0.0  # Gershgorin radius of the SPH Laplacian on the initial lattice (1/m^2)
    relax_time: float = 0.0  # initial relaxation, in interface times eps^2 / (M beta)
    tension_scale: float = 1.0  # sigma / sigma_h of the Korteweg stress (interface.tension_calibration)
    equilibrium_start: bool = False  # shift the bulk colour to the interfaces' equilibrium after the relaxation
    wall_stress_mirror: bool = False  # interface.wall_stress: mirror (the fluid particle's stress for its wall neighbours')
    # csf, interface.contact_angle set: the normals next to walls turned to the angle
    # (psph.physics.csf (1w)); (cos, sin) of it, or () for none
    csf_contact: tuple = ()

    @property
    def c_max(self) -> float:
        return float(self.c.max())

    @property
    def c0(self) -> float:
        """Sound speed of the densest phase (the reference of the EOS)."""
        return float(self.c[np.argmax(self.rho0)])

    @property
    def nu_max(self) -> float:
        return float((self.mu / self.rho0).max())

    @property
    def halo_radius(self) -> float:
        """The ghosts' reach: the widest support any pass needs (the scene's, or the two-width
        curvature's wider one, csf (5w)), plus the neighbour lists' skin."""
        return max(self.support, self.interface_support) + self.skin

    def summary(self) -> str:
        ph = ", ".join(
            f"{n} (rho0 {r:g} kg/m^3, mu {m:g} Pa s, c {c:.4g} m/s)"
            for n, r, m, c in zip(self.phase_names, self.rho0, self.mu, self.c)
        )
        return (
            f"{self.dim}D, dx {self.dx:g} m, h {self.h:g} m ({self.kernel}, support {self.support:g} m), "
            f"EOS B {self.B:.4g} Pa gamma {self.gamma:g}, density {self.density_method}, viscous form "
            f"{'full (factor %.4g)' % self.viscous_full_factor if self.viscous_full_factor > 0 else 'morris'}; "
            f"phases: {ph}"
            + (f"; surface tension {self.interface} ({self.interface_form} form"
               f"{', zero net force' if self.zero_net_force else ''}"
               f"{', Adami curvature' if self.interface_form == 'curvature' and not self.curvature_tangential else ''}"
               f"{', two-width curvature h ' + ' / '.join(f'{v:g}' for v in self.curvature_h) + ' m' if self.curvature_h else ''}"
               f"{', contact angle %g deg at walls' % math.degrees(math.atan2(self.csf_contact[1], self.csf_contact[0])) if self.csf_contact else ''}"
               f"), sigma {self.sigma:g} N/m, "
               f"colour 1: {self.phase_names[self.liquid]}" if self.interface != "none" else "")
            + (f"; Cahn-Hilliard: width {self.eps:g} m, mobility {self.mobility:.4g} m^4/(N s)"
               f"{' (auto)' if self.mobility_auto else ''}, interface time {self.interface_time:.4g} s, "
               f"{'sub-cycled' if self.ch_subcycled else 'coupled'} time integration, "
               f"contact angle {math.degrees(math.acos(max(-1.0, min(1.0, self.cos_theta)))):g} deg"
               + (f", Korteweg stress x {self.tension_scale:.4f} (discrete flat-interface tension "
                  f"{1.0 / self.tension_scale:.4f} sigma)" if self.tension_scale != 1.0 else "")
               + (", walls close the stress sum with the fluid particle's own stress (wall_stress mirror)"
                  if self.wall_stress_mirror else "")
               if self.interface == "diffuse" else "")
        )

    @property
    def interface_time(self) -> float:
        """Relaxation time of the diffuse profile, eps^2 / (M beta)."""
        return self.eps ** 2 / (self.mobility * self.beta) if self.mobility > 0 else math.inf


def build_model(cfg: dict) -> Model:
    dim = cfg["dim"]
    res = cfg["resolution"]
    dx = res["dx"]
    h = res["h_factor"] * dx
    kinfo = get_kernel(res["kernel"])
    names = list(cfg["phases"])
    rho0 = np.array([cfg["phases"][n]["rho0"] for n in names], dtype=np.float64)
    mu = np.array([cfg["phases"][n]["mu"] for n in names], dtype=np.float64)
    eos = cfg["eos"]
    tvf = bool(eos["transport_velocity"])
    gamma = eos["gamma"]
    c0 = eos["sound_speed"]
    if c0 is None:
        c0 = eos["velocity_scale"] / eos["mach"]
    # c0 is the sound speed of the densest phase; one B for all phases keeps
    # the pressure continuous across an interface at rest, so lighter phases
    # are acoustically faster: c_k = c0 sqrt(rho0_max / rho0_k).
    rho_ref = float(rho0.max())
    B = rho_ref * c0 * c0 / gamma
    c = np.sqrt(gamma * B / rho0)
    t = cfg["time"]
    support = kinfo.support * h
    lj = cfg["wall_repulsion"]
    g = np.asarray(cfg["body_force"], dtype=np.float64)
    strength = lj["strength"]
    if lj["enabled"] and strength is None:
        gnorm = float(np.linalg.norm(g))
        strength = 15.0 * gnorm * dx if gnorm > 0 else 15.0 * c0 * c0 * dx / float(
            np.min(np.asarray(cfg["domain"]["hi"]) - np.asarray(cfg["domain"]["lo"]))
        )
    itf_cfg = cfg.get("interface") or {}
    itf = {}
    if itf_cfg.get("model", "none") != "none":
        itf = dict(interface=itf_cfg["model"], interface_form=itf_cfg["form"], sigma=float(itf_cfg["sigma"]),
                   liquid=names.index(itf_cfg["liquid"]), rho_mean=float(rho0.mean()),
                   artificial_stress=float(itf_cfg.get("artificial_stress", 0.0)),
                   normal_smoothing=bool(itf_cfg.get("normal_smoothing", False)),
                   zero_net_force=bool(itf_cfg.get("zero_net_force") or False),
                   curvature_tangential=itf_cfg.get("curvature_divergence", "tangential") == "tangential",
                   colour_smoothing=int(itf_cfg.get("colour_smoothing", 0)) if itf_cfg["model"] == "csf" else 0)
        ca = itf_cfg.get("contact_angle")
        if ca is not None and itf_cfg["model"] == "csf":
            th = math.radians(float(ca))
            itf.update(csf_contact=(math.cos(th), math.sin(th)))
        cw = itf_cfg.get("curvature_widths")
        if cw is not None and itf_cfg["model"] == "csf":  # (psph.physics.csf (5w); schema: curvature form)
            h1, h2 = float(cw[0]) * dx, float(cw[1]) * dx
            a = h2 * h2 / (h2 * h2 - h1 * h1)
            itf.update(curvature_h=(h1, h2), curvature_weights=(a, 1.0 - a),
                       interface_support=kinfo.support * h2)
    if itf_cfg.get("model", "none") == "diffuse":
        itf.update(_diffuse_parameters(itf_cfg, dim, dx, h, kinfo.kid, support, t, c, float(rho0.mean())))
    sh = cfg.get("shifting") or {}
    shift = {}
    if sh.get("enabled", False):
        shift = dict(
            shifting=True,
            shift_coefficient=float(sh["coefficient"]),
            shift_max=float(sh["max_shift"]) * dx,
            shift_velocity=None if sh["velocity_scale"] is None else float(sh["velocity_scale"]),
            shift_surface_threshold=float(sh["surface_threshold"]),
            shift_interface_tangential=bool(sh["interface_tangential"]) if sh["interface_tangential"] is not None
            else itf_cfg.get("model", "none") != "none",
        )
    return Model(
        dim=dim,
        dx=dx,
        h=h,
        kernel=kinfo.name,
        kid=kinfo.kid,
        support=support,
        phase_names=names,
        rho0=rho0,
        mu=mu,
        gamma=gamma,
        B=B,
        p_background=0.0 if tvf else eos["background_pressure"],
        p_transport=(eos["background_pressure"] or rho_ref * c0 * c0) if tvf else 0.0,
        c=c,
        body_force=g,
        density_method=cfg["density"]["method"],
        density_diffusion=cfg["density"]["diffusion"] if cfg["density"]["method"] == "continuity" else 0.0,
        alpha=cfg["viscosity"]["artificial_alpha"],
        viscous_full_factor=(momentum.full_form_factor(kinfo.kid, h / dx, dim)
                             if _full_viscous_form(cfg["viscosity"]["form"], mu, rho0) else 0.0),
        cfl=t["cfl"],
        viscous_factor=t["viscous_factor"],
        force_factor=t["force_factor"],
        dt_max=t["dt_max"] if t["dt_max"] is not None else math.inf,
        skin=cfg["parallel"]["skin"] * support,
        wall_repulsion=lj["enabled"],
        lj_strength=float(strength or 0.0),
        params=dict(cfg["params"]),
        **shift,
        **itf,
    )


def lattice_laplacian_radius(form: int, kid: int, dim: int, dx: float, h: float, support: float) -> float:
    """sum_j V_j |g_ij| of the SPH Laplacian (psph.physics.diffuse) over the
    neighbours of a particle of the square / cubic lattice of spacing dx."""
    from .kernels.smoothing import d2wdr2, dwdr
    from .physics.diffuse import ETA2_FACTOR

    k = int(math.ceil(support / dx))
    ax = np.arange(-k, k + 1) * dx
    grids = np.meshgrid(*([ax] * dim), indexing="ij")
    r = np.sqrt(sum(g ** 2 for g in grids)).ravel()
    r = r[(r > 0) & (r < support)]
    total = 0.0
    for ri in r:
        fk = dwdr(kid, ri, h, dim) / ri
        if form == 0:
            g = -2.0 * fk * ri * ri / (ri * ri + ETA2_FACTOR * h * h)
        else:
            g = d2wdr2(kid, ri, h, dim) + (dim - 1) * fk
        total += abs(g)
    return total * dx ** dim


# viscosity.form auto: the full form only up to this density ratio (docs/model.md: at 1000:1
# it leaves the light phase's particle noise undamped).
FULL_FORM_MAX_DENSITY_RATIO = 10.0


def _full_viscous_form(form: str, mu, rho0) -> bool:
    """viscosity.form: `auto` takes the full form where the phases' viscosities differ
    (Morris's lacks grad(mu) . (grad v)^T there, psph/physics/momentum.py) and their
    densities are within FULL_FORM_MAX_DENSITY_RATIO, Morris's otherwise."""
    if form != "auto":
        return form == "full"
    mu, rho0 = np.asarray(mu, float), np.asarray(rho0, float)
    if mu.size < 2 or not np.ptp(mu) > 1e-12 * np.abs(mu).max():
        return False
    return bool(rho0.max() <= FULL_FORM_MAX_DENSITY_RATIO * rho0.min())


def _diffuse_parameters(itf: dict, dim: int, dx: float, h: float, kid: int, support: float,
                        t: dict, c: np.ndarray, rho_mean: float) -> dict:
    """Cahn-Hilliard coefficients from sigma, the width and the mobility (DESIGN.md §3)."""
    from .physics import diffuse

    # Default width = h: a profile narrower than the kernel is smoothed by the SPH
    # gradient, and kappa int |grad C|^2 then falls short of sigma (static drop, N = 20:
    # Laplace error 5.7 % at eps = dx, 1.1 % at eps = h = 1.5 dx; docs/validation.md).
    eps = float(itf["width"]) if itf["width"] is not None else h
    kappa, beta = diffuse.coefficients(float(itf["sigma"]), eps)
    form = diffuse.laplacian_id(itf["laplacian"])
    lam = lattice_laplacian_radius(form, kid, dim, dx, h, support)
    M = itf["mobility"]
    auto = M is None
    # The largest mobility whose Cahn-Hilliard limit on the initial lattice equals the
    # acoustic limit at rest: up to it the coupled scheme costs no extra steps.  (The
    # Gershgorin radius grows a little as the lattice disorders, so the CH limit can bind
    # slightly below the acoustic one later; it is reported like the others.)
    dt_acoustic = t["cfl"] * h / float(c.max())
    M_acoustic = t["cahn_hilliard_factor"] * 2.0 / (dt_acoustic * 4.0 * (beta * lam + kappa * lam * lam))
    if auto:
        # mobility_rule acoustic (default): M_acoustic, free in steps.  capillary:
        # the profile must relax faster than the interface moves: its relaxation time
        # eps^2 / (M beta) (the "interface time") is at most the capillary time at the
        # interface's own scale, sqrt(rho eps^3 / sigma), the fastest capillary motion the
        # profile can carry (about 10 capillary time-step limits).  Where the acoustic step
        # allows a larger M for free (density ratio 1000: the gas's sound speed makes the
        # step short) that one is taken.  With M_acoustic on the equal-density drop at 20
        # particles per diameter (7.5 x below this rule) the profile lags the flow and the
        # Morris drop is over-damped; but the coarse viscous and square drops relax worse
        # with the larger M (docs/validation.md), so it is not the default.
        # M_rule ~ eps^1.5 -> 0 with the resolution.
        M = M_acoustic
        if itf["mobility_rule"] == "capillary":
            t_cap = math.sqrt(rho_mean * eps ** 3 / float(itf["sigma"]))
            M = max(eps * eps / (beta * t_cap), M_acoustic)
    # The discrete tension of the profile (diffuse.planar_tension_ratio): the Korteweg
    # stress is scaled so that a flat interface on the lattice carries sigma itself.  The
    # potential form is left as the paper has it (its jump comes from phi, whose
    # measurement would need the same factor: not done).
    scale = 1.0
    if itf.get("tension_calibration", False) and itf["form"] == "stress":
        scale = 1.0 / diffuse.planar_tension_ratio(kid, dim, h, dx, eps, form)
    # auto: sub-cycle only where the coupled scheme would shorten the step.
    mode = t["cahn_hilliard"]
    subcycled = mode == "subcycled" or (mode == "auto" and float(M) > M_acoustic * (1.0 + 1e-9))
    return dict(eps=eps, kappa=kappa, beta=beta, mobility=float(M), mobility_auto=auto, laplacian=form,
                cos_theta=math.cos(math.radians(90.0 if itf["contact_angle"] is None else float(itf["contact_angle"]))),
                ch_factor=float(t["cahn_hilliard_factor"]), lattice_lambda=lam,
                ch_subcycled=subcycled,
                relax_time=float(itf["relax_time"]), tension_scale=scale,
                equilibrium_start=bool(itf.get("equilibrium_start", False)),
                wall_stress_mirror=itf.get("wall_stress", "wall") == "mirror" and itf["form"] == "stress")
