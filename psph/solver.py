"""One evaluation of the right-hand side: the stages of DESIGN.md §2.

Neighbour list and ghosts (a Verlet list, reused across steps).  The ghosts
(periodic images, MPI halo copies; psph/parallel/halo.py) and the neighbour
list are built with a radius of support + skin and then kept, step after
step, as long as no particle has moved more than half the skin since the
build: two particles then have come closer by at most one skin, so every pair
inside the support is still in the list (pairs that have left it contribute
exact zeros).  Between builds the ghosts are refreshed, not rebuilt: the halo
plan of the build (which source slot goes to which ghost slot, with which
periodic shift) is replayed for the fields that change in time
(`step_refresh`: x, v, and rho for the continuity density, C for the diffuse
interface, what open boundaries reset); fields computed during an evaluation
(p, V, wall values, colour gradient, phi) are refreshed by the stage that
computes them, as before; constant fields (m, kind, phase, ...) were copied at
the build.

The owner of the time loop (psph/simulation.py) asks `needs_rebuild` at the
start of every step (collective: the global maximum displacement since the
build, or a changed particle set: `Particles.generation`, bumped by inflow,
outflow, migration, rebalancing).  Only then does it migrate particles to
their owners and wrap periodic positions -- both deferred to the rebuild,
because either would move real particles under the reused list -- and call
`prepare`.  A particle therefore strays at most skin/2 outside its slab (or
the periodic box) between builds; the halo radius support + skin covers that.
Within a step, the corrector also checks the displacement and rebuilds
without migration if needed (`refresh_positions`); that list is then only
used for the corrector, and the next step rebuilds with migration (strays
would otherwise add up beyond what the halo covers).

A reused list has the pairs of the build in the build's order, a fresh one
those of the current positions: sums differ in round-off.  For a restart to
continue bit for bit, the checkpoint carries the positions of the last build
(`build_positions`), and `restore_build` rebuilds the very same list from them.

Stages of an evaluation, each followed by the halo refresh of exactly the
fields the next stage reads on ghosts:

  1. kernel values for every pair (w, W'/r);
  2. density: number-density summation (then refresh rho) or, for the
     continuity equation, the density carried as state;
     EOS on real *and* ghost fluid particles (cheaper than sending p);
  3. walls: extrapolated p, rho, V, viscous velocity (then refresh them);
  4. momentum (+ d rho/dt for the continuity equation);
  5. surface tension (interface.model: csf only): colour gradient n (then
     refresh n), capillary force added to the same accelerations.
     Diffuse interface (interface.model: diffuse) instead, between 3 and 4:
     walls also take the wetting colour (refreshed with the wall fields);
     lap C, grad C -> chemical potential phi (then refresh phi, grad C);
     the mixture viscosity (Eq. 25) feeds the momentum pass; the Korteweg
     stress (or -C grad phi) is added to the accelerations and the
     Cahn-Hilliard rate dC/dt is computed (psph/physics/diffuse.py).

Terms the scene does not enable are not constructed (e.g. no artificial
viscosity pass, no Lennard-Jones pass, no wall stage without walls).
"""
from __future__ import annotations

import math
import time

import numpy as np

from .kernels.neighbours import build_neighbour_list
from .kernels.smoothing import pair_wf_into, w as kernel_w
from .model import Model
from .physics import density, eos, momentum, walls
from .state import Particles


class Timers(dict):
    def add(self, key: str, seconds: float) -> None:
        self[key] = self.get(key, 0.0) + seconds


class Solver:
    # Fields that change during a step and are read on ghosts before any stage
    # recomputes them: refreshed for the corrector and at the start of a step
    # that reuses the list (all fields are copied at a build).
    STATE_REFRESH = ["x", "v"]

    def __init__(self, model: Model, comm, domain, decomp, has_walls: bool):
        from .parallel.halo import Halo

        self.model = model
        self.comm = comm
        self.halo = Halo(comm, domain, decomp, radius=model.halo_radius)
        self.has_walls = has_walls
        self.relax_shift = 0.0  # (relax_colour: the bulk colour's equilibrium shift)
        self.w0 = float(kernel_w(model.kid, 0.0, model.h, model.dim))
        self.timers = Timers()
        self.offsets = None
        self.nbr = None
        self.offsets_c = None  # the two-width curvature's interface rows (csf (5w)), else None
        self.nbr_c = None
        self.x_build = None
        self._generation = None  # Particles.generation the list was built for
        self._pending = False  # a rebuild inside a step (no migration): rebuild next step
        self.n_rebuilds = 0  # rebuilds inside steps (corrector)
        self.n_builds = 0  # builds at the start of a step (with migration)
        self.n_steps = 0  # steps begun (begin_step), for steps per build
        self._wbuf = np.empty(0)
        self._wbuf_c = np.empty((2, 0))  # pair values at the two curvature widths (csf (5w))
        self._fbuf_c = np.empty((2, 0))
        self._t_halo = 0.0  # (_surface_tension: its halo time so far)
        self._rbuf = np.empty(0)
        self.w_dx = float(kernel_w(model.kid, model.dx, model.h, model.dim))  # W at the lattice spacing
        self.w0 = float(kernel_w(model.kid, 0.0, model.h, model.dim))  # W(0), the self term
        self._fbuf = np.empty(0)
        self._qbuf = np.empty((0, 3, 3))
        self._abuf = np.empty(0)  # pair weights of the sub-cycled Cahn-Hilliard step
        self._bbuf = np.empty(0)
        self._jbuf = np.empty(0, dtype=np.int64)
        self.refresh_state = list(self.STATE_REFRESH)
        if model.density_method == "continuity":
            self.refresh_state.append("rho")
        self.refresh_walls = ["p", "rho", "vol", "vv"]
        # Surface tension: the colour C is constant (the phase) and copied at build;
        # the colour gradient is refreshed between its two passes (each width's: csf (5w)).
        self.refresh_csf = (["cn", "cn2"] if model.curvature_h else ["cn"]) if model.interface == "csf" else []
        self.diffuse = model.interface == "diffuse"
        self.ch_lambda = 0.0  # Gershgorin radius of the SPH Laplacian, last evaluation (diffuse)
        self.nu_mixture = 0.0  # largest mu_i / rho_i of the real fluid particles, last evaluation (diffuse)
        if self.diffuse:
            # C is transported: the corrector needs the new C on ghosts; walls get their
            # wetting colour after the wall pass; phi (and grad C for the stress) after stage 3b.
            self.refresh_state.append("C")
            self.refresh_walls = self.refresh_walls + ["C"]
            self.refresh_phi = ["phi", "gC"] if model.interface_form == "stress" else ["phi"]  # (phi: transport)
        self.step_refresh = list(self.refresh_state)  # (+ open-boundary fields: add_step_refresh)

    def add_step_refresh(self, names) -> None:
        """Further fields to refresh on ghosts at the start of a reusing step (fields
        that code outside the integrator changes between steps, e.g. open boundaries)."""
        for nm in names:
            if nm not in self.step_refresh:
                self.step_refresh.append(nm)

    def set_decomposition(self, decomp) -> None:
        self.halo.set_decomposition(decomp)

    # ------------------------------------------------------------------ ghosts
    def prepare(self, P: Particles) -> None:
        """Build ghosts and the neighbour list for the current real particles."""
        t0 = time.perf_counter()
        self.halo.build(P)
        t1 = time.perf_counter()
        m = self.model
        self.offsets, self.nbr = build_neighbour_list(P.arrays["x"], P.n_real, P.n, m.support + m.skin)
        if m.curvature_h:  # csf (5w): the interface's rows at the wide width's support
            from .physics import csf

            A, n_real = P.arrays, P.n_real
            off, nbr = build_neighbour_list(A["x"], n_real, P.n, m.interface_support + m.skin)
            keep, grown = np.empty(n_real), np.empty(n_real)
            csf.sees_other_colour(n_real, off, nbr, A["kind"], A["C"], keep)
            for _ in range(m.colour_smoothing):  # each Shepard pass reaches one support further
                A["cc"][:n_real] = keep  # (cc as scratch: every evaluation recomputes it first)
                self.halo.refresh(P, ["cc"])
                csf.dilate(n_real, off, nbr, A["kind"], A["cc"], grown)
                keep, grown = grown, keep
            self.offsets_c, self.nbr_c = csf.interface_rows(n_real, off, nbr, A["kind"], keep)
        self.x_build = P.real("x").copy()
        self._generation = P.generation
        self._pending = False
        t2 = time.perf_counter()
        self.timers.add("halo", t1 - t0)
        self.timers.add("neighbours", t2 - t1)

    def list_invalid(self, P: Particles) -> bool:
        """This rank's list cannot be reused whatever the displacement: never built,
        the particle set changed since, or a rebuild inside the last step."""
        return self.nbr is None or self._pending or P.generation != self._generation

    def max_displacement(self, P: Particles) -> float:
        """Largest distance a real particle of this rank moved since the build."""
        if P.n_real == 0:
            return 0.0
        disp = P.real("x") - self.x_build
        return float(np.sqrt((disp * disp).sum(axis=1).max()))

    # Look-ahead of the start-of-step check, as a fraction of the last step's dt:
    # the corrector evaluates half a step further on, and a rebuild there costs a
    # second one at the next step (see refresh_positions).  0.75 = that half step
    # with a 50 % margin for a speeding-up flow.  Efficiency only: the corrector's
    # own check keeps the list correct whatever happens.  Stateless (x, v and the
    # last dt are in a checkpoint), so a restart takes the same decisions.
    LOOKAHEAD = 0.75

    def predicted_displacement(self, P: Particles, dt: float) -> float:
        """max over this rank's real particles of |x - x_build| + LOOKAHEAD dt |v|."""
        if P.n_real == 0:
            return 0.0
        disp = P.real("x") - self.x_build
        v = P.real("v")
        d = np.sqrt((disp * disp).sum(axis=1)) + (self.LOOKAHEAD * dt) * np.sqrt((v * v).sum(axis=1))
        return float(d.max())

    def needs_rebuild(self, P: Particles, dt_last: float = 0.0) -> bool:
        """Collective: True on every rank if any rank's list is invalid or any
        particle will have moved more than half the skin since the build by the
        corrector of this step (predicted with the last step's dt)."""
        t0 = time.perf_counter()
        d = math.inf if self.list_invalid(P) else self.predicted_displacement(P, dt_last)
        rebuild = 2.0 * self.comm.max(d) > self.model.skin
        self.timers.add("halo", time.perf_counter() - t0)
        return rebuild

    def begin_step(self, P: Particles, rebuild: bool) -> None:
        """Start of a step: `prepare` (after the caller's migration) or refresh the
        time-dependent fields of the reused ghosts."""
        self.n_steps += 1
        if rebuild:
            self.n_builds += 1
            self.prepare(P)
            return
        t0 = time.perf_counter()
        self.halo.refresh(P, self.step_refresh)
        self.timers.add("halo", time.perf_counter() - t0)

    def reset_counters(self) -> None:
        self.n_rebuilds = self.n_builds = self.n_steps = 0

    def rebuild_stats(self) -> dict:
        """Counters since the last reset: steps, builds, steps per build, rebuilds inside steps."""
        builds = self.n_builds + self.n_rebuilds
        return {"steps": self.n_steps, "builds": self.n_builds, "inner_rebuilds": self.n_rebuilds,
                "steps_per_build": self.n_steps / builds if builds else math.inf}

    # ---------------------------------------------------------- restart
    def build_positions(self, P: Particles) -> np.ndarray | None:
        """Positions of the real particles at the last build, if the list is still
        valid for them (what a checkpoint stores for `restore_build`); else None."""
        return None if self.list_invalid(P) else self.x_build

    def restore_build(self, P: Particles, x_build: np.ndarray) -> None:
        """Rebuild the list of a checkpointed run exactly: same particles in the same
        order (the checkpoint's rows on the writer's rank count, not migrated), at
        the positions of its last build; then the current positions come back (the
        next step's refresh sends them to the ghosts)."""
        x = P.real("x").copy()
        P.real("x")[:] = x_build
        self.prepare(P)
        P.real("x")[:] = x
        self.x_build = np.array(x_build, copy=True)

    def refresh_positions(self, P: Particles) -> None:
        """Corrector stage: new x, v (, rho) on ghosts; rebuild if moved too far."""
        t0 = time.perf_counter()
        dmax = self.comm.max(self.max_displacement(P))
        if 2.0 * dmax > self.model.skin:
            # No migration inside a step (it would reorder the integrator's arrays):
            # particles stray further out of their slab than between builds, so
            # this list serves the corrector only; the next step rebuilds.
            self.timers.add("halo", time.perf_counter() - t0)
            self.n_rebuilds += 1
            self.prepare(P)  # (times itself: halo, neighbours)
            self._pending = True
            return
        self.halo.refresh(P, self.refresh_state)
        self.timers.add("halo", time.perf_counter() - t0)

    def pair_values(self):
        """(W, W'/r) per pair of the last evaluation (views of the reused buffers)."""
        npair = self.nbr.shape[0]
        return self._wbuf[:npair], self._fbuf[:npair]

    # ------------------------------------------------------------------ RHS
    def evaluate(self, P: Particles, a: np.ndarray, drho: np.ndarray | None, dC: np.ndarray | None = None,
                 ab: np.ndarray | None = None) -> float:
        """Accelerations (and d rho/dt, dC/dt for the diffuse interface, and the
        background-pressure acceleration of the transport velocity into `ab` when
        eos.transport_velocity) of the real particles; returns max |a|."""
        m = self.model
        n_real, n = P.n_real, P.n
        A = P.arrays
        t0 = time.perf_counter()
        npair = self.nbr.shape[0]
        if self._wbuf.shape[0] < npair:  # grow, never shrink: no per-step allocation
            self._wbuf = np.empty(int(npair * 1.2) + 16)
            self._fbuf = np.empty(int(npair * 1.2) + 16)
        w, f = self._wbuf[:npair], self._fbuf[:npair]
        pair_wf_into(m.kid, m.dim, m.h, A["x"], self.offsets, self.nbr, n_real, w, f)
        t1 = time.perf_counter()
        self.timers.add("kernel", t1 - t0)

        if m.density_method == "summation":
            sigma = np.empty(n_real)
            density.number_density(n_real, self.offsets, self.nbr, w, self.w0, A["kind"], A["m"],
                                   sigma, A["rho"], A["vol"])
            t2 = time.perf_counter()
            self.halo.refresh(P, ["rho"])
            t3 = time.perf_counter()
            self.timers.add("density", t2 - t1)
            self.timers.add("halo", t3 - t2)
            t1 = t3
        # Fluid volumes for all (real + ghost) fluid particles from m / rho.
        fl = A["kind"][:n] == 0
        A["vol"][:n][fl] = A["m"][:n][fl] / A["rho"][:n][fl]
        eos.pressure(0, n, A["kind"], A["phase"], A["rho"], m.rho0, m.B, m.gamma, m.p_background, A["p"])
        A["vv"][:n][fl] = A["v"][:n][fl]
        t2 = time.perf_counter()
        self.timers.add("eos", t2 - t1)

        if self.has_walls:
            walls.extrapolate(n_real, self.offsets, self.nbr, w, A["x"], A["v"], A["kind"], A["phase"],
                              A["slip"], A["rho"], A["p"], A["m"], A["vwall"], m.body_force,
                              m.rho0, m.B, m.gamma, m.p_background, m.dim, A["vv"], A["vol"])
            if self.diffuse:
                from .physics import diffuse

                diffuse.wall_colour(n_real, self.offsets, self.nbr, w, A["x"], A["kind"], A["C"], m.cos_theta,
                                    m.eps, m.dim, A["C"])
            t3 = time.perf_counter()
            self.halo.refresh(P, self.refresh_walls)
            t4 = time.perf_counter()
            self.timers.add("walls", t3 - t2)
            self.timers.add("halo", t4 - t3)
            t2 = t4

        t_di = 0.0
        if self.diffuse:
            t_di = time.perf_counter()
            prop, mu, c = self._diffuse_potential(P)
            t_di = time.perf_counter() - t_di
        else:
            prop, mu, c = A["phase"], m.mu, m.c
        full = m.viscous_full_factor > 0.0
        if full:  # the full viscous form's per-particle factors, on ghosts too
            momentum.full_form_factors(n_real, self.offsets, self.nbr, f, A["x"], A["vol"], A["kind"], m.dim,
                                       m.viscous_full_factor, A["kv"])
            self.halo.refresh(P, ["kv"])
        amax2 = momentum.accelerate(n_real, self.offsets, self.nbr, f, A["x"], A["v"], A["vv"], A["kind"],
                                    prop, A["slip"], A["m"], A["rho"], A["p"], A["vol"], mu,
                                    m.body_force, m.alpha, m.h, c, m.dim, full, A["kv"] if full else A["vol"], a)
        if m.wall_repulsion and self.has_walls:
            walls.lennard_jones(n_real, self.offsets, self.nbr, A["x"], A["kind"], m.dx, m.lj_strength, m.dim, a)
            fl_r = A["kind"][:n_real] == 0
            amax2 = float((a[fl_r] ** 2).sum(axis=1).max()) if fl_r.any() else 0.0
        t_st = 0.0
        if m.interface == "csf":
            t_st = time.perf_counter()
            amax2 = self._surface_tension(P, f, a)
            t_st = time.perf_counter() - t_st
        elif self.diffuse:
            t_st = time.perf_counter()
            amax2 = self._diffuse_force(P, f, a, dC)
            t_st = time.perf_counter() - t_st + t_di
        if drho is not None:
            density.continuity(n_real, self.offsets, self.nbr, f, A["x"], A["v"], A["vwall"], A["kind"],
                               A["rho"], A["vol"], m.dim, drho)
            if m.density_diffusion > 0.0:
                density.diffusion(n_real, self.offsets, self.nbr, f, A["x"], A["kind"], A["phase"], A["rho"],
                                  A["vol"], m.rho0, m.body_force, m.B, m.gamma,
                                  m.density_diffusion * m.h * m.c0, m.dim, drho)
        self.timers.add("momentum", time.perf_counter() - t2 - t_st)
        if ab is not None:
            from .physics import transport

            t5 = time.perf_counter()
            transport.background_acceleration(n_real, self.offsets, self.nbr, f, A["x"], A["kind"], A["m"],
                                              A["vol"], m.p_transport, m.dim, ab)
            self.timers.add("transport", time.perf_counter() - t5)
        return float(np.sqrt(amax2))

    def transport_offset(self, P: Particles, ab: np.ndarray, dt: float, a: np.ndarray) -> None:
        """Transport-velocity formulation, once the stage's dt is known: the offset
        v~ - v = dt/2 a_b of the real fluid particles (refreshed on ghosts) and
        Adami et al.'s extra-stress term added to the accelerations a."""
        from .physics import transport

        m = self.model
        A = P.arrays
        n_real = P.n_real
        t0 = time.perf_counter()
        fl = A["kind"][:n_real] == 0
        A["dvt"][:n_real][fl] = (0.5 * dt) * ab[fl]
        t1 = time.perf_counter()
        self.halo.refresh(P, ["dvt"])
        t2 = time.perf_counter()
        transport.offset_stress_force(n_real, self.offsets, self.nbr, self._fbuf, A["x"], A["v"], A["dvt"],
                                      A["kind"], A["m"], A["rho"], A["vol"], m.dim, a)
        self.timers.add("transport", (t1 - t0) + (time.perf_counter() - t2))
        self.timers.add("halo", t2 - t1)

    def _surface_tension(self, P: Particles, f: np.ndarray, a: np.ndarray) -> float:
        """Stage 5 (psph/physics/csf.py): adds the capillary acceleration to a; returns max |a|^2."""
        from .physics import csf

        m = self.model
        A = P.arrays
        n_real = P.n_real
        t0 = time.perf_counter()
        npair = self.nbr.shape[0]
        self._t_halo = 0.0
        if m.interface_form == "stress":
            self._colour_normal(P, self.offsets, self.nbr, self._wbuf[:npair], f, self.w0, "cn", m.h)
            cn = A["cn"]
            if m.normal_smoothing:  # Eq. (2'): the stress's direction from the layer's mean gradient
                csf.smooth_normals(n_real, self.offsets, self.nbr, self._wbuf[:npair], A["kind"], A["vol"], cn,
                                   self.w0, m.dim, A["cs"])
                t4 = time.perf_counter()
                self.halo.refresh(P, ["cs"])
                self._t_halo += time.perf_counter() - t4
                cn = A["cs"]
            q = np.empty((P.n, 3, 3))
            csf.volume_stress(P.n, A["kind"], A["vol"], cn, m.sigma, m.dim, q)
            csf.stress_force(n_real, self.offsets, self.nbr, f, A["x"], A["kind"], A["m"], q, m.dim, a,
                             bool(m.csf_contact) and self.has_walls)
            if m.artificial_stress > 0.0:
                self._artificial_stress(P, f, A["cn"], m.sigma, True, a)
        else:
            kappa = np.empty(n_real)
            # one width (the scene's h and its pair values), or (5w) the two of
            # interface.curvature_widths, each with its own kernel values on the (wider) list
            if m.curvature_h:
                offsets, nbr = self.offsets_c, self.nbr_c
                nc = nbr.shape[0]
                if self._wbuf_c.shape[1] < nc:
                    self._wbuf_c = np.empty((2, int(nc * 1.2) + 16))
                    self._fbuf_c = np.empty((2, int(nc * 1.2) + 16))
                widths = []
                for k, (hk, coef) in enumerate(zip(m.curvature_h, m.curvature_weights)):
                    wk, fk = self._wbuf_c[k, :nc], self._fbuf_c[k, :nc]
                    tk = time.perf_counter()
                    pair_wf_into(m.kid, m.dim, hk, A["x"], offsets, nbr, n_real, wk, fk)
                    tk = time.perf_counter() - tk
                    self.timers.add("kernel", tk)
                    t0 += tk  # (not csf's time as well)
                    w0k = float(kernel_w(m.kid, 0.0, hk, m.dim))
                    widths.append((hk, coef, wk, fk, w0k, "cn" if k == 0 else "cn2"))
            else:
                offsets, nbr = self.offsets, self.nbr
                widths = [(m.h, 1.0, self._wbuf[:npair], f, self.w0, "cn")]
            a_cap = np.zeros((n_real, a.shape[1])) if (m.zero_net_force or m.curvature_h) else a
            for hk, coef, wk, fk, w0k, name in widths:
                self._colour_normal(P, offsets, nbr, wk, fk, w0k, name, hk)
                csf.curvature_force(n_real, offsets, nbr, fk, A["x"], A["kind"], A["rho"], A["vol"],
                                    A[name], m.sigma * coef, csf.NORMAL_EPS / hk, m.dim, a_cap, kappa,
                                    m.curvature_tangential)
            if m.zero_net_force:  # Eq. (5z): the capillary part alone, its global net force taken back
                eps_n = csf.NORMAL_EPS / widths[0][0]
                local = np.empty(4)
                csf.curvature_net_force(n_real, A["kind"], A["m"], A["vol"], A["cn"], a_cap, eps_n, m.dim, local)
                t5 = time.perf_counter()
                net = self.comm.sum_array(local)  # (timed with the halo: the pass's communication)
                self._t_halo += time.perf_counter() - t5
                if net[3] > 0.0:
                    csf.remove_net_force(n_real, A["kind"], A["m"], A["vol"], A["cn"], net, eps_n, m.dim, a_cap)
            if a_cap is not a:
                a[:n_real] += a_cap
        fl_r = A["kind"][:n_real] == 0
        amax2 = float((a[fl_r] ** 2).sum(axis=1).max()) if fl_r.any() else 0.0
        self.timers.add("csf", time.perf_counter() - t0 - self._t_halo)
        self.timers.add("halo", self._t_halo)
        return amax2

    def _colour_normal(self, P: Particles, offsets, nbr, w: np.ndarray, f: np.ndarray, w0: float,
                       name: str, h: float) -> None:
        """Eq. (1) (after (1s)'s Shepard passes when interface.colour_smoothing, and with (1w)'s
        wall angle when interface.contact_angle) on the list (offsets, nbr) with its pair values
        w, f of the smoothing length h into the field `name`, refreshed on ghosts."""
        from .physics import csf

        m = self.model
        A = P.arrays
        n_real = P.n_real
        colour = A["C"]
        if m.colour_smoothing > 0:  # Eq. (1s): the normal from the Shepard-smoothed colour
            cc = A["cc"]
            src = colour
            tmp = np.empty(n_real)
            for _ in range(m.colour_smoothing):
                csf.smooth_colour(n_real, offsets, nbr, w, A["kind"], A["vol"], src, w0, tmp)
                cc[:n_real] = tmp
                th = time.perf_counter()
                self.halo.refresh(P, ["cc"])
                self._t_halo += time.perf_counter() - th
                src = cc
            colour = cc
        csf.colour_gradient(n_real, offsets, nbr, f, A["x"], A["kind"], colour, A["rho"], A["vol"],
                            m.dim, A[name])
        if m.csf_contact and self.has_walls:  # Eq. (1w): the normals next to walls turned to the angle
            csf.contact_angle_normals(n_real, offsets, nbr, f, A["x"], A["kind"], A["vol"], A[name],
                                      m.csf_contact[0], m.csf_contact[1], csf.NORMAL_EPS / h, m.dim)
        t1 = time.perf_counter()
        self.halo.refresh(P, [name])
        self._t_halo += time.perf_counter() - t1

    def _artificial_stress(self, P: Particles, f: np.ndarray, grad: np.ndarray, coef: float, per_length: bool,
                           a: np.ndarray) -> None:
        """interface.artificial_stress (psph/physics/csf.py): the short-range repulsion where the
        total stress is tensile; p and the gradient (cn / gC) are current on ghosts."""
        from .physics import csf

        m = self.model
        A = P.arrays
        if self._rbuf.shape[0] < P.n:
            self._rbuf = np.empty(int(P.n * 1.2) + 16)
        r = self._rbuf[:P.n]
        csf.artificial_stress(P.n, A["kind"], A["vol"], A["p"], grad, coef, m.dim, m.artificial_stress, per_length, r)
        npair = self.nbr.shape[0]
        csf.artificial_stress_force(P.n_real, self.offsets, self.nbr, self._wbuf[:npair], f, A["x"], A["kind"],
                                    A["m"], r, 1.0 / self.w_dx, m.dim, a)

    # ------------------------------------------------------------------ diffuse interface
    def _diffuse_potential(self, P: Particles):
        """Stage 3b (psph/physics/diffuse.py): lap C, grad C, phi (refreshed on ghosts);
        returns the (index, viscosity, sound speed) tables of the momentum pass: per
        particle, with the mixture viscosity of Eq. 25."""
        from .physics import diffuse

        m = self.model
        A = P.arrays
        n_real, n = P.n_real, P.n
        t0 = time.perf_counter()
        lap = np.empty(n_real)
        diffuse.colour_derivatives(n_real, self.offsets, self.nbr, self._fbuf, A["x"], A["kind"], A["C"],
                                   A["vol"], m.kid, m.h, m.dim, m.laplacian, lap, A["gC"])
        diffuse.chemical_potential(n_real, A["kind"], A["C"], lap, m.beta, m.kappa, A["phi"])
        t1 = time.perf_counter()
        self.halo.refresh(P, self.refresh_phi)
        t2 = time.perf_counter()
        mu = np.empty(n)
        liq = m.liquid
        gas = 1 - liq
        diffuse.mixture_viscosity(n, A["kind"], A["phase"], A["C"], float(m.mu[liq]), float(m.mu[gas]), liq, mu,
                                  self.relax_shift)
        # for the viscous time-step limit: at a density ratio a gas particle with a colour
        # towards the liquid's has a viscosity above its phase's at the gas density
        fl_r = A["kind"][:n_real] == 0
        self.nu_mixture = float((mu[:n_real][fl_r] / A["rho"][:n_real][fl_r]).max()) if fl_r.any() else 0.0
        # The momentum pass indexes its viscosity and sound-speed tables by this array:
        # the phase for sharp models, here the particle itself (per-particle viscosity).
        index = np.arange(n, dtype=np.int64)
        c = m.c[A["phase"][:n]]
        t3 = time.perf_counter()
        self.timers.add("diffuse", (t1 - t0) + (t3 - t2))
        self.timers.add("halo", t2 - t1)
        return index, mu, c

    def _diffuse_force(self, P: Particles, f: np.ndarray, a: np.ndarray, dC: np.ndarray | None) -> float:
        """Stage 4b: capillary force of the diffuse interface and dC/dt; returns max |a|^2."""
        from .physics import csf, diffuse

        m = self.model
        A = P.arrays
        n_real = P.n_real
        t0 = time.perf_counter()
        stress = m.interface_form == "stress"
        if stress:
            if self._qbuf.shape[0] < P.n:
                self._qbuf = np.empty((int(P.n * 1.2) + 16, 3, 3))
            q = self._qbuf[:P.n]
            # Korteweg (Eq. 4), walls included with the gradient of their wetting colour
            # (wall_stress mirror: the walls' stress is not read, they keep q = 0)
            csf.volume_stress(P.n, A["kind"], A["vol"], A["gC"], m.kappa * m.tension_scale, m.dim, q, False,
                              self.has_walls and not m.wall_stress_mirror)
        else:
            q = self._qbuf[:0]
        out = dC if dC is not None else np.empty(n_real)
        # One pass: capillary force + Cahn-Hilliard transport (the fusion halves the
        # pair traffic of this stage; bench 2d_di).
        self.ch_lambda = diffuse.force_and_transport(n_real, self.offsets, self.nbr, f, A["x"], A["kind"], A["m"], q,
                                                     A["C"], A["phi"], A["rho"], A["vol"], m.kid, m.h, m.dim,
                                                     m.laplacian, stress, m.mobility, a, out, m.wall_stress_mirror)
        if stress and m.artificial_stress > 0.0:  # (the tension of the stress applied above)
            self._artificial_stress(P, f, A["gC"], m.kappa * m.tension_scale, False, a)
        self.timers.add("diffuse", time.perf_counter() - t0)
        fl_r = A["kind"][:n_real] == 0
        return float((a[fl_r] ** 2).sum(axis=1).max()) if fl_r.any() else 0.0

    def relax_colour(self, P: Particles, interface_times: float) -> int:
        """Fresh start of a diffuse scene: relax the sharp initial colour towards the
        equilibrium profile with the Cahn-Hilliard equation alone (particles frozen,
        forward Euler in pseudo-time at the explicit limit); returns the step count.
        Conserves the sum of C like the transport in a step does."""
        from .physics import diffuse
        from .kernels.smoothing import pair_wf_into

        m = self.model
        if interface_times <= 0.0:
            return 0
        self.prepare(P)
        A = P.arrays
        n_real = P.n_real
        npair = self.nbr.shape[0]
        w, f = np.empty(npair), np.empty(npair)
        pair_wf_into(m.kid, m.dim, m.h, A["x"], self.offsets, self.nbr, n_real, w, f)
        fl = A["kind"][:P.n] == 0
        A["vol"][:P.n][fl] = A["m"][:P.n][fl] / A["rho"][:P.n][fl]
        lam = self.comm.max(m.lattice_lambda)
        dt = diffuse.time_step_limit(m.mobility, m.beta, m.kappa, lam, 0.5)
        steps = int(math.ceil(interface_times * m.interface_time / dt))
        # (equilibrium_start: half the relaxation, the shift, the other half; the same
        # pseudo-time in all, which the capillary-stiffness measure is sensitive to, and
        # the second-derivative Laplacian, not negative semi-definite, lets grow slowly)
        first = (steps + 1) // 2 if m.equilibrium_start else steps
        self._relax_loop(P, w, f, first, dt, lam)
        self.relax_shift = 0.0
        if m.equilibrium_start:
            # interface.equilibrium_start: the relaxed profiles are at their local
            # equilibrium, whose chemical potential is the Gibbs-Thomson value phi_0 of
            # their curvature; the bulk phases, still at +-1, are not, and would take the
            # colour that saturates them from the drops (which then shrink, most where
            # eps / R is large).  Shift C by phi_0 / f''(+-1) = phi_0 / (2 beta), phi_0
            # the |grad C|-weighted mean of phi over the interfaces, and relax again:
            # the bulks then start at the curved interfaces' equilibrium.
            fl_r = A["kind"][:n_real] == 0
            g = np.sqrt((A["gC"][:n_real][fl_r] ** 2).sum(axis=1)) * A["vol"][:n_real][fl_r]
            wsum = self.comm.sum(float(g.sum()))
            if wsum > 0.0:
                phi0 = self.comm.sum(float((g * A["phi"][:n_real][fl_r]).sum())) / wsum
                self.relax_shift = phi0 / (2.0 * m.beta)
                A["C"][:n_real][fl_r] += self.relax_shift
                self.halo.refresh(P, ["C"])
            self._relax_loop(P, w, f, steps - first, dt, lam)
        P.clear_ghosts()
        return steps

    def cahn_hilliard_substeps(self, P: Particles, C_start: np.ndarray, dt: float) -> int:
        """Sub-cycled Cahn-Hilliard (time.cahn_hilliard: subcycled): C^{n+1} from C^n
        (C_start, the real particles) by as many explicit steps of Eq. (3) over dt as
        its stability limit needs, on the geometry of the last evaluation (the
        corrector's midpoint positions, its kernel values and volumes: particles
        frozen, as the midpoint rule evaluates the rate there).  Advection of C is the
        particles' motion itself; the split only moves the diffusion off the
        hydrodynamic step.  The pair weights of both Laplacians are computed once
        (diffuse.laplacian_weights); each sub-step is then two sparse products with
        a halo refresh after each.  Returns the number of sub-steps."""
        from .physics import diffuse

        m = self.model
        A = P.arrays
        n_real = P.n_real
        t0 = time.perf_counter()
        A["C"][:n_real] = C_start
        self.halo.refresh(P, ["C"])
        w, f = self.pair_values()
        off, jj, wa, wb, lam = self._frozen_laplacians(P, f)
        lam = self.comm.max(max(lam, m.lattice_lambda))
        dt_ch = diffuse.time_step_limit(m.mobility, m.beta, m.kappa, lam, m.ch_factor)
        steps = max(1, int(math.ceil(dt / dt_ch * (1.0 - 1e-12))))
        h = dt / steps
        lap = np.empty(n_real)
        dC = np.empty(n_real)
        fl_r = A["kind"][:n_real] == 0
        for _ in range(steps):
            if self.has_walls:
                diffuse.wall_colour(n_real, self.offsets, self.nbr, w, A["x"], A["kind"], A["C"], m.cos_theta,
                                    m.eps, m.dim, A["C"])
                self.halo.refresh(P, ["C"])
            diffuse.weighted_laplacian(n_real, off, jj, A["kind"], A["C"], wa, 1.0, lap)
            diffuse.chemical_potential(n_real, A["kind"], A["C"], lap, m.beta, m.kappa, A["phi"])
            self.halo.refresh(P, ["phi"])
            diffuse.weighted_laplacian(n_real, off, jj, A["kind"], A["phi"], wb, m.mobility, dC)
            A["C"][:n_real][fl_r] += h * dC[fl_r]
            self.halo.refresh(P, ["C"])
        self.timers.add("cahn_hilliard", time.perf_counter() - t0)
        return steps

    def _frozen_laplacians(self, P: Particles, f):
        """The compacted pairs and weights of the two Cahn-Hilliard Laplacians on the
        current (frozen) geometry, diffuse.laplacian_weights into buffers kept between
        calls: (off, jj, wa, wb, lam), lam this rank's largest Gershgorin radius."""
        from .physics import diffuse

        m = self.model
        A = P.arrays
        n_real = P.n_real
        npair = self.nbr.shape[0]
        if self._abuf.shape[0] < npair:
            self._abuf = np.empty(int(npair * 1.2) + 16)
            self._bbuf = np.empty(int(npair * 1.2) + 16)
            self._jbuf = np.empty(int(npair * 1.2) + 16, dtype=self.nbr.dtype)
        off = np.empty(n_real + 1, dtype=self.offsets.dtype)
        lam = diffuse.laplacian_weights(n_real, self.offsets, self.nbr, f, A["x"], A["kind"], A["vol"], m.kid,
                                        m.h, m.dim, m.laplacian, off, self._jbuf, self._abuf, self._bbuf)
        nz = int(off[n_real])
        return off, self._jbuf[:nz], self._abuf[:nz], self._bbuf[:nz], float(lam)

    def _relax_loop(self, P: Particles, w, f, steps: int, dt: float, lam: float) -> None:
        """`steps` forward-Euler steps of the Cahn-Hilliard equation alone on frozen
        particles (wall colour, lap C, phi, transport; C refreshed on ghosts after each);
        dt shortens if the Laplacian's Gershgorin radius exceeds lam (a disordered start):
        after the first step, as when the radius was measured in each step's transport.
        The particles do not move, so both Laplacians are sparse products with weights
        computed once (_frozen_laplacians, as the sub-cycled step): about a fifth of the
        cost of evaluating the kernel pairs each step (colour_derivatives, transport),
        which give the same sums up to round-off.  grad C (for the equilibrium shift) is
        evaluated in the last step only, at the colour that step starts from."""
        from .physics import diffuse

        if steps <= 0:
            return
        m = self.model
        A = P.arrays
        n_real = P.n_real
        off, jj, wa, wb, lam_w = self._frozen_laplacians(P, f)
        lam_w = self.comm.max(lam_w)
        lap = np.empty(n_real)
        dC = np.empty(n_real)
        fl_r = A["kind"][:n_real] == 0
        has_walls = self.has_walls
        for step in range(steps):
            if has_walls:
                diffuse.wall_colour(n_real, self.offsets, self.nbr, w, A["x"], A["kind"], A["C"], m.cos_theta,
                                    m.eps, m.dim, A["C"])
                self.halo.refresh(P, ["C"])
            if step == steps - 1:
                diffuse.colour_derivatives(n_real, self.offsets, self.nbr, f, A["x"], A["kind"], A["C"], A["vol"],
                                           m.kid, m.h, m.dim, m.laplacian, lap, A["gC"])
            else:
                diffuse.weighted_laplacian(n_real, off, jj, A["kind"], A["C"], wa, 1.0, lap)
            diffuse.chemical_potential(n_real, A["kind"], A["C"], lap, m.beta, m.kappa, A["phi"])
            self.halo.refresh(P, ["phi"])
            diffuse.weighted_laplacian(n_real, off, jj, A["kind"], A["phi"], wb, m.mobility, dC)
            A["C"][:n_real][fl_r] += dt * dC[fl_r]
            self.halo.refresh(P, ["C"])
            if step == 0 and lam_w > lam:  # (disordered start) stay inside the stability bound
                lam = lam_w
                dt = diffuse.time_step_limit(m.mobility, m.beta, m.kappa, lam, 0.5)
