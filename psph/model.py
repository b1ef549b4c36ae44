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
    p_background: float
    c: np.ndarray  # per-phase sound speed at rho0
    body_force: np.ndarray
    density_method: str
    density_diffusion: float  # delta (continuity only)
    alpha: float  # artificial viscosity
    cfl: float
    viscous_factor: float
    force_factor: float
    dt_max: float
    skin: float  # (m) neighbour-list skin
    wall_repulsion: bool = False
    lj_strength: float = 0.0
    params: dict = field(default_factory=dict)
    # Particle shifting (psph.physics.shifting); resolved only when enabled.
    shifting: bool = False
    shift_coefficient: float = 0.0  # A in delta r = -A h U dt grad C
    shift_max: float = 0.0  # (m) cap on |delta r| per step
    shift_velocity: float | None = None  # (m/s) U; None: the current max fluid speed
    shift_surface_threshold: float = 0.0  # Shepard sum below which only tangential shift
    # Surface tension (psph.physics.csf); resolved only when interface.model != none.
    interface: str = "none"  # none | csf
    interface_form: str = ""  # stress | curvature
    sigma: float = 0.0  # (N/m)
    liquid: int = -1  # index of the phase of colour 1
    rho_mean: float = 0.0  # mean of the two phases' rho0, for the capillary time-step limit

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

    def summary(self) -> str:
        ph = ", ".join(
            f"{n} (rho0 {r:g} kg/m^3, mu {m:g} Pa s, c {c:.4g} m/s)"
            for n, r, m, c in zip(self.phase_names, self.rho0, self.mu, self.c)
        )
        return (
            f"{self.dim}D, dx {self.dx:g} m, h {self.h:g} m ({self.kernel}, support {self.support:g} m), "
            f"EOS B {self.B:.4g} Pa gamma {self.gamma:g}, density {self.density_method}; phases: {ph}"
            + (f"; surface tension {self.interface} ({self.interface_form} form), sigma {self.sigma:g} N/m, "
               f"colour 1: {self.phase_names[self.liquid]}" if self.interface != "none" else "")
        )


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
                   liquid=names.index(itf_cfg["liquid"]), rho_mean=float(rho0.mean()))
    sh = cfg.get("shifting") or {}
    shift = {}
    if sh.get("enabled", False):
        shift = dict(
            shifting=True,
            shift_coefficient=float(sh["coefficient"]),
            shift_max=float(sh["max_shift"]) * dx,
            shift_velocity=None if sh["velocity_scale"] is None else float(sh["velocity_scale"]),
            shift_surface_threshold=float(sh["surface_threshold"]),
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
        p_background=eos["background_pressure"],
        c=c,
        body_force=g,
        density_method=cfg["density"]["method"],
        density_diffusion=cfg["density"]["diffusion"] if cfg["density"]["method"] == "continuity" else 0.0,
        alpha=cfg["viscosity"]["artificial_alpha"],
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
