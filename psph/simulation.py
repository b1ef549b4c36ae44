"""A simulation: scene -> decomposed particles -> time loop with monitoring.

`Simulation` owns the state (particles, t, step), the decomposition, the
solver and the integrator.  It knows nothing about MPI beyond the `Comm`
wrapper and nothing about files beyond the `Output` object it is given.

A step begins with the neighbour-list decision (`_begin_step`): reuse the
list and ghosts of an earlier step, or migrate particles to their owners,
wrap periodic positions and rebuild (psph/solver.py).  Migration therefore
happens only at rebuilds, and between them the real particles keep their
order and may sit up to skin/2 outside their slab or the periodic box:
snapshots and diagnostics look through `wrapped_positions`, checkpoints
carry the build positions (`checkpoint_fields`) for an exact restart.
"""
from __future__ import annotations

import math
import time
from contextlib import contextmanager

import numpy as np

from . import log
from . import open_boundaries
from .integrate import MidpointIntegrator
from .model import build_model
from .scene import generate, load_into, make_particles, model_fields
from .solver import Solver
from .state import VECTOR, FieldSpec

# Checkpoint-only field: positions of the last neighbour-list build (Simulation.checkpoint_fields).
BUILD_FIELD = FieldSpec("x_build", np.dtype(np.float64), VECTOR, "m",
                        "positions at the last neighbour-list build (checkpoints only; NaN: rebuild)")


class SimulationError(RuntimeError):
    """The run cannot go on (NaN, exploding velocity); carries the step."""

    def __init__(self, msg: str, step: int):
        self.step = step
        super().__init__(msg)


class Simulation:
    def __init__(self, cfg: dict, comm, particles=None, state: dict | None = None):
        from .parallel.decomposition import SlabDecomposition
        from .parallel.migrate import migrate

        self.cfg = cfg
        self.comm = comm
        self.log = log.get("psph.sim")
        self.model = build_model(cfg)
        m = self.model
        scene = generate(cfg, m)
        self.scene_info = scene
        self.domain = scene.domain
        self.n_fluid0, self.n_wall0 = scene.n_fluid, scene.n_wall
        self.open_faces = scene.open_faces
        self.radius = m.halo_radius
        axis = cfg["parallel"]["axis"]
        x_build = None  # (restart: the checkpointed run's last list build, for restore_build)
        if particles is None:
            # Every rank generated the whole lattice; rank 0 alone feeds the
            # balanced decomposition (a global histogram), then each rank keeps
            # its slab.
            ax = axis if axis is not None else int(np.argmax(self.domain.length))
            pos = scene.data["x"][:, ax] if comm.rank == 0 else np.zeros(0)
            self.decomp = SlabDecomposition.balanced(comm, self.domain, pos, axis=ax, min_width=self.radius)
            self.decomp.check(self.radius, periodic=self.domain.periodic[ax])
            own = np.flatnonzero(self.decomp.owner(scene.data["x"][:, ax]) == comm.rank)
            self.P = make_particles(m.dim, extra=model_fields(m) + open_boundaries.fields(cfg))
            load_into(self.P, scene, own)
            self.t = cfg["time"]["start"]
            self.step = 0
            self.mass_out = 0.0
            self.n_removed = 0
        else:
            # Restart: particles are an arbitrary chunk; send them home.
            self.P = particles
            d = state["decomposition"]
            self.decomp = SlabDecomposition.from_dict(d) if d["bounds"] and len(d["bounds"]) == comm.size + 1 \
                else SlabDecomposition.balanced(comm, self.domain, self.P.real("x")[:, d["axis"]], axis=d["axis"],
                                                 min_width=self.radius)
            self.decomp.check(self.radius, periodic=self.domain.periodic[self.decomp.axis])
            x_build = self._take_build_positions(state, d)
            if x_build is None:
                migrate(comm, self.P, self.domain, self.decomp)
            # (else: the writer's rank count and slabs; the rows stay where they were,
            # unmigrated, for restore_build below: the continued run's exact list)
            self.t = state["t"]
            self.step = state["step"]
            self.mass_out = state.get("mass_out", 0.0)
            self.n_removed = state.get("n_removed", 0)
            if open_boundaries.enabled(cfg) and not self.P.has("zone"):
                raise ValueError("the checkpoint has no 'zone' field: it was not written by a scene with "
                                 "inflow/outflow")
        # Inflow buffers and outlet zones (psph/open_boundaries.py); None without them.
        self.open_bc = open_boundaries.OpenBoundaries(cfg, m, scene) if open_boundaries.enabled(cfg) else None
        self._warned_leavers = False
        if self.open_bc is not None and state is not None:
            self.open_bc.load_state(state.get("open_boundaries"))
        del scene
        if m.interface != "none" and not self.P.has("C"):
            # Restart from a run without the interface fields: the colour follows from the phase.
            for spec in model_fields(m):
                self.P.add_field(spec)
            from .scene import initial_colour

            self.P.real("C")[:] = initial_colour(m, self.P.real("phase"))
        self._migrate = migrate
        self.has_walls = comm.sum(int((self.P.real("kind") == 1).sum())) > 0
        self.solver = Solver(m, comm, self.domain, self.decomp, self.has_walls)
        if self.open_bc is not None:
            self.solver.add_step_refresh(self.open_bc.changed_fields(self.P))
        if x_build is not None:
            self.solver.restore_build(self.P, x_build)
        self.integrator = MidpointIntegrator(m, self.solver, comm)
        if m.interface == "diffuse" and particles is None and m.relax_time > 0.0:
            t0 = time.perf_counter()
            n_relax = self.solver.relax_colour(self.P, m.relax_time)
            self.log.info(f"diffuse interface: initial colour relaxed over {m.relax_time:g} interface times "
                          f"({n_relax} Cahn-Hilliard steps, particles frozen, {time.perf_counter() - t0:.2f} s)"
                          + (f"; bulk colour shifted by {self.solver.relax_shift:+.4g} to the interfaces' "
                             f"equilibrium (interface.equilibrium_start)" if m.equilibrium_start else ""))
        if state is not None and m.interface == "diffuse":
            self.solver.relax_shift = float(state.get("colour_shift", 0.0))
        self.dt = state.get("dt", 0.0) if state is not None else 0.0  # (last step's: the rebuild look-ahead)
        self.rebalance_every = cfg["parallel"]["rebalance_every"]
        self.imbalance_threshold = cfg["parallel"]["imbalance_threshold"]
        self.wall_time_steps = 0.0
        self.steps_timed = 0  # steps taken by this process (a restart starts at 0 again)

    # ------------------------------------------------------------------ info
    def n_global(self) -> int:
        return int(self.comm.sum(self.P.n_real))

    def state_dict(self) -> dict:
        """Scalars needed to continue the run exactly (for checkpoints)."""
        return {
            "t": self.t,
            "step": self.step,
            "dt": self.dt,
            "mass_out": self.mass_out,
            "n_removed": self.n_removed,
            "decomposition": self.decomp.to_dict(),
            "integrator": self.integrator.name,
            # (interface.equilibrium_start: the bulk colour's shift, which the mixture
            # viscosity subtracts; a restart does not relax again)
            **({"colour_shift": self.solver.relax_shift} if self.model.interface == "diffuse" else {}),
            **({"open_boundaries": self.open_bc.state_dict()} if self.open_bc is not None else {}),
        }

    def conserved(self) -> dict:
        """Global totals for monitoring: fluid mass, kinetic energy, momentum."""
        P = self.P
        fl = P.real("kind") == 0
        m = P.real("m")[fl]
        v = P.real("v")[fl]
        loc = np.zeros(2 + self.model.dim)
        loc[0] = m.sum()
        loc[1] = 0.5 * (m * (v ** 2).sum(axis=1)).sum()
        loc[2:] = (m[:, None] * v).sum(axis=0)
        tot = self.comm.sum_array(loc)
        return {"mass": float(tot[0]), "kinetic_energy": float(tot[1]), "momentum": tot[2:].tolist(),
                "mass_out": self.mass_out, "n_fluid": int(self.comm.sum(int(fl.sum())))}

    # ------------------------------------------------------------------ stepping
    def advance(self, t_end: float) -> float:
        """One time step (not past t_end): the neighbour-list decision (migration only
        when it rebuilds), the step, outflow, checks, rebalancing when due."""
        t0 = time.perf_counter()
        t_start = self.t
        self._begin_step()
        if self.open_bc is not None:  # (after _begin_step: a migration reorders particles)
            self.open_bc.before_step(self.P)
        dt = self.integrator.step(self.P, self.t, t_end)
        self.t += dt
        self.step += 1
        self.dt = dt
        removed = (0.0, 0)
        if self.open_bc is not None:
            res = self.open_bc.after_step(self.P, t_start, dt, self.decomp, self.comm.rank)
            removed = (res.mass_removed, res.removed)
        self._remove_outflow(removed)
        self._check_finite()
        if self.rebalance_every and self.step % self.rebalance_every == 0 and self.comm.size > 1:
            self.rebalance()
        self.wall_time_steps += time.perf_counter() - t0
        self.steps_timed += 1
        return dt

    def _begin_step(self) -> None:
        """Ghosts and neighbour list for this step: reuse them (refresh the ghosts)
        while the list is valid, else migrate (send particles to their owners, wrap
        periodic positions: deferred to here so that the reused list's indices stay
        valid) and rebuild (psph/solver.py)."""
        if self.solver.needs_rebuild(self.P, self.dt):
            tm = time.perf_counter()
            self._migrate(self.comm, self.P, self.domain, self.decomp)
            self.solver.timers.add("migrate", time.perf_counter() - tm)
            self.solver.begin_step(self.P, rebuild=True)
        else:
            self.solver.begin_step(self.P, rebuild=False)

    # ------------------------------------------------------------------ output views
    @contextmanager
    def wrapped_positions(self):
        """Periodic positions wrapped into the box for the time of the block (a
        snapshot, a diagnostic), then put back bit for bit: between list builds
        they may stray up to skin/2 outside it, and wrapping them for real would
        move particles under the reused list."""
        x = self.P.real("x")
        saved = x.copy()
        self.domain.wrap(x)
        try:
            yield
        finally:
            self.P.real("x")[:] = saved

    @contextmanager
    def checkpoint_fields(self):
        """For the time of a checkpoint write: a field 'x_build' with the positions
        of the last list build (all NaN if the next step rebuilds anyway), so that a
        restart on the same rank count rebuilds the same list (`restore_build`) and
        continues bit for bit with a run that was not interrupted."""
        xb = self.solver.build_positions(self.P)
        valid = not self.comm.any(xb is None)
        self.P.add_field(BUILD_FIELD)
        self.P.real(BUILD_FIELD.name)[:] = xb if valid else np.nan
        try:
            yield
        finally:
            self.P.remove_field(BUILD_FIELD.name)

    def _take_build_positions(self, state: dict, d: dict):
        """Restart: the checkpoint's build positions (removed from the particles), if
        they can be used: written on this rank count with these slabs, and valid on
        every rank; else None (fresh build after migration)."""
        if not self.P.has(BUILD_FIELD.name):
            return None
        xb = self.P.real(BUILD_FIELD.name).copy()
        self.P.remove_field(BUILD_FIELD.name)
        # (bounds for this many ranks: the checkpoint was written on this rank count,
        # so read_checkpoint gave every rank back exactly its rows, in order)
        same = bool(d["bounds"]) and len(d["bounds"]) == self.comm.size + 1
        ok = same and not np.isnan(xb).any()
        return xb if not self.comm.any(not ok) else None

    def rebalance(self, force: bool = False) -> bool:
        from .parallel.decomposition import SlabDecomposition, imbalance

        before = imbalance(self.comm, self.P.n_real)
        if not force and before <= self.imbalance_threshold:
            return False
        ax = self.decomp.axis
        new = SlabDecomposition.balanced(self.comm, self.domain, self.P.real("x")[:, ax], axis=ax,
                                         min_width=self.radius)
        try:
            new.check(self.radius, periodic=self.domain.periodic[ax])
        except ValueError as e:
            self.log.warning(f"rebalance skipped: {e}")
            return False
        self.decomp = new
        self.solver.set_decomposition(new)
        self._migrate(self.comm, self.P, self.domain, self.decomp)
        after = imbalance(self.comm, self.P.n_real)
        self.log.info(f"rebalanced at step {self.step}: imbalance (max/mean particles) {before:.3f} -> {after:.3f}")
        return True

    def _warn_unexpected_leavers(self, gone, t) -> None:
        """Once per rank: a phase that no outlet zone takes (a gas outlet's liquid) left
        through an open face. Such a phase is not meant to leave at all (the pool of the
        bubble scene rising into its headspace and out of the top): the run goes on, but
        the phase's mass is no longer conserved, and the log says so with the numbers."""
        if self._warned_leavers or self.open_bc is None or not self.open_bc.outlets:
            return
        allowed = np.unique(np.concatenate([o.phases for o in self.open_bc.outlets]))
        bad = gone & ~np.isin(self.P.real("phase"), allowed)
        if bad.any():
            self._warned_leavers = True
            names = list(self.cfg["phases"])
            ph = np.unique(self.P.real("phase")[bad])
            self.log.warning(
                f"t = {t:.6g} s: {int(bad.sum())} particle(s) of {', '.join(names[i] for i in ph)} "
                f"({float(self.P.real('m')[bad].sum()):.4g} kg) left through an open face, a phase no "
                f"outlet zone takes: its mass is no longer conserved from here on (mass_out in "
                f"diagnostics.csv counts it; e.g. a pool that rose out of the top of the domain: make "
                f"the headspace taller); this is reported once")

    def _remove_outflow(self, removed=(0.0, 0)) -> None:
        """Fluid particles that left the box through an open face are removed;
        `removed` (mass, count) is what the outlet zones removed on this rank.
        mass_out and n_removed are global (the same on every rank)."""
        if not self.open_faces and self.open_bc is None:
            return
        P = self.P
        mass, count = removed
        if self.open_faces:
            x = P.real("x")
            gone = np.zeros(P.n_real, dtype=bool)
            lo, hi = self.domain.lo, self.domain.hi
            for f in self.open_faces:
                a = "xyz".index(f[0])
                gone |= (x[:, a] < lo[a]) if f[1] == "-" else (x[:, a] > hi[a])
            gone &= P.real("kind") == 0
            if gone.any():
                self._warn_unexpected_leavers(gone, self.t)
                mass += float(P.real("m")[gone].sum())
                count += int(gone.sum())
                P.keep_real(~gone)
        tot = self.comm.sum_array(np.array([mass, float(count)]))
        self.mass_out += float(tot[0])
        self.n_removed += int(round(tot[1]))

    def _check_finite(self) -> None:
        P = self.P
        v = P.real("v")
        x = P.real("x")
        bad = ~(np.isfinite(v).all(axis=1) & np.isfinite(x).all(axis=1) & np.isfinite(P.real("rho")))
        vlim = 10.0 * self.model.c_max
        fast = (v ** 2).sum(axis=1) > vlim * vlim
        culprit = -1
        reason = ""
        if bad.any():
            culprit = int(P.real("gid")[np.flatnonzero(bad)[0]])
            reason = "non-finite position, velocity or density"
        elif fast.any():
            i = int(np.argmax((v ** 2).sum(axis=1)))
            culprit = int(P.real("gid")[i])
            reason = f"velocity {math.sqrt(float((v[i] ** 2).sum())):.3g} m/s exceeds 10 c_max = {vlim:.3g} m/s"
        flags = self.comm.allgather((culprit, reason))
        for g, r in flags:
            if g >= 0:
                raise SimulationError(f"step {self.step} (t = {self.t:.6g} s): particle gid {g}: {r}; "
                                      f"the run is unstable (reduce the time-step factors or check the setup)",
                                      self.step)
