"""Time integration: second-order predictor-corrector (explicit midpoint).

Paper §2.1 marches with "a second-order predictor-corrector scheme".  psph uses
the explicit midpoint rule, which needs no state carried between steps (so a
restart continues bit for bit from x, v, rho alone):

    predictor:  a^n = A(x^n, v^n);          dt from the limits below
                x* = x^n + dt/2 v^n,  v* = v^n + dt/2 a^n,  rho* = rho^n + dt/2 drho^n
                (and C* = C^n + dt/2 dC^n for the diffuse interface, likewise below)
    corrector:  a* = A(x*, v*)
                x^{n+1} = x^n + dt v*,  v^{n+1} = v^n + dt a*,  rho^{n+1} = rho^n + dt drho*
    With eos.transport_velocity the positions move with v + dt/2 a_b instead
    (a_b: the background-pressure acceleration, psph/physics/transport.py):
                x* = x^n + dt/2 v^n + dt^2/8 a_b^n,  x^{n+1} = x^n + dt v* + dt^2/2 a_b*
    and each stage's accelerations take Adami et al.'s extra-stress term of
    v~ - v = dt/2 a_b once dt is known (Solver.transport_offset).

Time-step limits (DESIGN.md §4), the minimum is taken and its name reported:
    acoustic  cfl h / (c_max + |v|_max)          (Eq. 11 without the viscous part)
    viscous   f_v h^2 / nu_max
    force     f_a sqrt(h / |a|_max)
    capillary 0.25 sqrt(rho_mean h^3 / (2 pi sigma))  (only with interface.model != none;
              with interface.curvature_widths h = min(h, h1) and sigma x a, csf (5w))
    cahn_hilliard  f_ch 2 / (M (4 beta lam + 4 kappa lam^2))  (diffuse only; lam: the
              Gershgorin radius of the SPH Laplacian, psph.physics.diffuse.time_step_limit)
    dt_max    from the config
Wall particles move with their prescribed velocity.

Ghosts and the neighbour list: a step expects them ready for x^n (the caller,
psph/simulation.py, either rebuilt them with migration or refreshed the reused
ones: `Solver.needs_rebuild` / `Solver.begin_step`); the corrector refreshes
the ghosts for x* (rebuilding only if a particle moved more than half the
skin since the build).  A step leaves the ghosts in place, stale in the
fields it changed, for the next step's refresh: the list persists across
steps (psph/solver.py).
"""
from __future__ import annotations

import math

import numpy as np

from .model import Model
from .physics import shifting
from .state import Particles


# The full viscous form (psph/physics/momentum.py) also damps the dilatation, a stiffer
# operator than Morris's: the 2D Poiseuille start-up (N = 20, Wendland C2, h = 2 dx) blows
# up at 0.125 h^2/nu and runs at 0.1 and below; its viscous limit is scaled by 0.6 (margin).
FULL_FORM_VISCOUS_SCALE = 0.6


def time_step(model: Model, vmax: float, amax: float, ch_lambda: float = 0.0,
              nu_particles: float = 0.0) -> tuple[float, str]:
    """(dt, name of the binding limit).  nu_particles: the largest mu_i / rho_i of the
    fluid particles where the viscosity is per particle (the diffuse interface's mixture
    rule, Eq. 25: a gas particle whose colour has moved towards the liquid's takes a
    viscosity well above its phase's at its own, gas, density); the phases' largest
    kinematic viscosity is the floor."""
    fv = FULL_FORM_VISCOUS_SCALE if model.viscous_full_factor > 0 else 1.0
    nu = max(model.nu_max, nu_particles)
    limits = {
        "acoustic": model.cfl * model.h / (model.c_max + vmax),
        "viscous": fv * model.viscous_factor * model.h ** 2 / nu if nu > 0 else math.inf,
        "force": model.force_factor * math.sqrt(model.h / amax) if amax > 0 else math.inf,
        "dt_max": model.dt_max,
    }
    if model.interface != "none":  # Brackbill et al. (1992) capillary-wave limit (DESIGN.md §4)
        h_c, sigma_c = model.h, model.sigma
        if model.curvature_h:  # two-width curvature (csf (5w)): the narrow width's waves, tension x a
            h_c, sigma_c = min(h_c, model.curvature_h[0]), sigma_c * model.curvature_weights[0]
        limits["capillary"] = 0.25 * math.sqrt(model.rho_mean * h_c ** 3 / (2.0 * math.pi * sigma_c))
    if model.interface == "diffuse" and not model.ch_subcycled:  # (sub-cycled: its own steps)
        from .physics.diffuse import time_step_limit

        limits["cahn_hilliard"] = time_step_limit(model.mobility, model.beta, model.kappa,
                                                  max(ch_lambda, model.lattice_lambda), model.ch_factor)
    name = min(limits, key=limits.get)
    return limits[name], name


class MidpointIntegrator:
    name = "midpoint-pc"

    def __init__(self, model: Model, solver, comm):
        self.model = model
        self.solver = solver
        self.comm = comm
        self.last_limit = ""
        self.last_amax = 0.0
        self.last_ch_substeps = 0  # (time.cahn_hilliard: subcycled) Cahn-Hilliard steps in the last step

    def step(self, P: Particles, t: float, t_end: float | None = None) -> float:
        """Advance the real particles by one step; returns dt.  The solver's ghosts
        and list must be current for x^n on entry (Solver.begin_step); the ghosts'
        time-dependent fields are stale after (refreshed at the next step's start)."""
        model, solver = self.model, self.solver
        n = P.n_real
        cont = model.density_method == "continuity"
        a = np.zeros((n, model.dim))
        drho = np.zeros(n) if cont else None
        di = model.interface == "diffuse"
        dC = np.zeros(n) if di else None
        tvf = model.p_transport > 0.0  # transport velocity: v~ = v + dt/2 a_b (psph/physics/transport.py)
        ab = np.zeros((n, model.dim)) if tvf else None
        fluid = P.real("kind") == 0
        wall = ~fluid

        amax = solver.evaluate(P, a, drho, dC, ab)
        v = P.real("v")
        vmax = float(np.sqrt((v[fluid] ** 2).sum(axis=1).max())) if fluid.any() else 0.0
        vmax = self.comm.max(vmax)
        amax = self.comm.max(amax)
        lam = self.comm.max(solver.ch_lambda) if di else 0.0
        nu = self.comm.max(solver.nu_mixture) if di else 0.0
        dt, limit = time_step(model, vmax, amax, lam, nu)
        if t_end is not None and t + dt > t_end:
            dt = max(t_end - t, 0.0)
        self.last_limit = limit
        self.last_amax = amax
        if tvf:
            solver.transport_offset(P, ab, dt, a)

        x = P.real("x")
        rho = P.real("rho")
        x0 = x.copy()
        v0 = v.copy()
        rho0 = rho.copy() if cont else None
        half = 0.5 * dt
        x[fluid] += half * v0[fluid]
        if tvf:  # over the half step the particles move with v + (dt/4) a_b
            x[fluid] += (0.5 * half * half) * ab[fluid]
        v[fluid] += half * a[fluid]
        if wall.any():
            vw = P.real("vwall")
            x[wall] += half * vw[wall]
        if cont:
            rho[fluid] += half * drho[fluid]
        sub = di and model.ch_subcycled
        if di:
            C = P.real("C")
            C0 = C.copy()
            if not sub:  # (sub-cycled: the forces of both stages see C^n; C moves after)
                C[fluid] += half * dC[fluid]
        vhalf = v.copy()

        solver.refresh_positions(P)
        solver.evaluate(P, a, drho, dC, ab)
        if tvf:
            solver.transport_offset(P, ab, dt, a)
        # --- particle shifting hook (psph/physics/shifting.py; only if shifting.enabled):
        # computed from the corrector state just evaluated (x*, v*, rho*, ghosts
        # current, same neighbour list: no extra halo refresh), applied after the update.
        shift = shifting.compute(model, solver.offsets, solver.nbr, P, dt, vmax,
                                 *solver.pair_values()) if model.shifting else None
        if sub:  # C^n -> C^{n+1} on the corrector's (midpoint) geometry, before x moves
            self.last_ch_substeps = solver.cahn_hilliard_substeps(P, C0[:P.n_real], dt)

        # Re-fetch the views: a neighbour-list rebuild in refresh_positions may
        # have grown (reallocated) the particle arrays.
        x, v, rho = P.real("x"), P.real("v"), P.real("rho")
        x[:] = x0
        x[fluid] += dt * vhalf[fluid]
        if tvf:  # x^{n+1} = x^n + dt v~*, v~* = v* + dt/2 a_b(x*)  (Adami et al. 2013, Eq. 14)
            x[fluid] += (0.5 * dt * dt) * ab[fluid]
        v[fluid] = v0[fluid] + dt * a[fluid]
        if wall.any():
            x[wall] += dt * P.real("vwall")[wall]
        if cont:
            rho[fluid] = rho0[fluid] + dt * drho[fluid]
        if di and not sub:
            C = P.real("C")
            C[fluid] = C0[fluid] + dt * dC[fluid]
        if shift is not None:  # particle shifting hook: x += delta r, Taylor-corrected v (, rho)
            shifting.apply(P, shift)
            self.last_shift_capped = shift.n_capped
        return dt
