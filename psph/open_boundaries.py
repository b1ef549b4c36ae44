"""Open boundaries: inflow buffers and outlet zones (DESIGN.md §5).

Both are regions in which fluid particles do not follow the equations of
motion but move rigidly with a prescribed velocity.  They are ordinary fluid
particles otherwise (density, pressure, colour, and the forces they exert on
their neighbours are computed as for any other particle), so the fluid next
to a region sees a full kernel support.  A per-particle tag ``zone`` tells
them apart; it is registered only in scenes that have an ``inflow`` or an
``outflow`` section:

    zone = 0        an ordinary particle
    zone = 1 + k    in the buffer of inflow k
    zone = -1 - k   in outlet zone k

Inflow (``inflow: [...]``).  The buffer is a prism along the flow direction
(a box, or in 3D a cylinder along that axis).  The scene fills its lattice
points with particles of the inflow phase, at the buffer pressure, before any
fluid block (scene.py).  Every step the whole buffer moves by ``u dt`` along
the direction.  When the most upstream layer has advanced one spacing from
the entry row, a new layer is created exactly one spacing behind it (so the
buffer stays a perfect lattice); particles that cross the exit plane become
ordinary fluid particles with the buffer's velocity.  A layer is the
cross-section pattern of the entry row (N lattice points); with a flow rate
Q the speed is u = Q / (N dx^(dim-1)), so the injected particle volume is
exactly Q t (N dx^(dim-1) is the lattice's discrete cross-section; a
cylinder's geometric area differs from it by the lattice discretisation).

New particles get global ids from a counter, ``next_gid``, that starts at the
scene's particle count and is the same on every rank: every rank computes the
whole layer (positions and ids in the pattern's order), keeps the particles
its slab owns (`SlabDecomposition.owner`) and advances the counter by N.  The
counter, the buffer's advance since the last layer and the created mass are
in the checkpoint, so a restart on any rank count continues the same ids.
The other fields of a new particle are those the scene gave the buffer
particles (phase, mass, density, colour, ...: a template row taken from the
replicated scene), which also keep the buffer particles' state fields at
their inflow values every step (the continuity density, a transported
colour).

Outflow (``outflow: [...]``).  A fluid particle of the selected phases that is
inside an outlet zone at the end of a step joins it: from then on it moves
with the zone's velocity (plug flow along the direction), and with the
continuity density its density is held at the EOS density of the outlet's
gauge pressure, so the zone is a reservoir at that pressure that withdraws
fluid at the prescribed rate.  It is removed (its mass accounted in
``mass_out``) when it crosses the zone's exit plane.  Why not just an open
face: an open face is a free surface at *absolute* pressure zero, so with an
``eos.background_pressure`` p_b > 0 (which surface tension needs) the fluid
next to it is blown out by p_b; a prescribed-velocity zone is not, and a zone
at least one kernel support thick hides the truncated support at the exit
from the fluid.  For a bubble column the zone sits at the top of a gas
headspace and its rate equals the injected flow rate: the liquid is nearly
incompressible, so what is injected at the bottom leaves at the top.

The prescribed motion is applied after the integrator's step
(`OpenBoundaries.after_step`): x = x^n + dt u, v = u for every zone particle,
whatever the integrator did with them (the integrator is not told about
zones; the only trace of its update is in the corrector's midpoint velocity
of zone particles, which enters their neighbours' viscous and continuity
sums for half a step).  Free of MPI: the caller passes the decomposition and
the rank; the global sums are the caller's (simulation.py).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import log
from .expressions import evaluate
from .geometry import Box, Cylinder, build_shape
from .state import FieldSpec

ZONE_FIELDS = (
    FieldSpec("zone", np.dtype(np.int8), 0, "",
              "open boundaries: 0 ordinary, 1+k in the buffer of inflow k, -1-k in outlet zone k"),
)


def enabled(cfg: dict) -> bool:
    """True when the scene has an inflow or an outflow (else nothing here is built)."""
    return bool(cfg.get("inflow")) or bool(cfg.get("outflow"))


def fields(cfg: dict) -> tuple:
    return ZONE_FIELDS if enabled(cfg) else ()


def parse_direction(face: str) -> tuple[int, int]:
    """'y+' -> (1, +1)."""
    return "xyz".index(face[0]), (1 if face[1] == "+" else -1)


def scalar(value, cfg: dict) -> float:
    """A config number or expression of `params` (evaluated at the origin)."""
    return float(evaluate(value, np.zeros((1, cfg["dim"])), cfg["params"])[0])


def prism_extent(shape, axis: int) -> tuple[float, float]:
    """Extent of a box (or an axis-aligned cylinder) along `axis`."""
    if isinstance(shape, Box):
        return float(shape.lo[axis]), float(shape.hi[axis])
    if isinstance(shape, Cylinder):
        return float(shape.lo), float(shape.hi)
    raise TypeError(f"not a prism: {shape!r}")


def cross_section_area(shape, axis: int, dim: int) -> float:
    """Geometric cross-section of a box or cylinder normal to `axis` (2D: a length)."""
    if isinstance(shape, Box):
        ext = np.asarray(shape.hi, float) - np.asarray(shape.lo, float)
        return float(np.prod([ext[a] for a in range(dim) if a != axis]))
    return math.pi * shape.radius ** 2


# --------------------------------------------------------------------------- scene side
def buffer_blocks(cfg: dict, model, pts: np.ndarray, available: np.ndarray) -> list[dict]:
    """The inflow buffers as extra fluid blocks for scene.generate: one dict per
    inflow with the lattice mask it takes (`mask`, taken before every configured
    fluid block), its phase, velocity vector and gauge pressure."""
    out = []
    dim = cfg["dim"]
    for k, inf in enumerate(cfg.get("inflow") or []):
        shape = build_shape(inf["shape"], dim)
        axis, sign = parse_direction(inf["direction"])
        mask = available & shape.contains(pts)
        if not mask.any():
            raise ValueError(f"inflow[{k}]: its shape holds no lattice point of the fluid box")
        along = pts[mask, axis]
        entry = along.min() if sign > 0 else along.max()
        n_layer = int(np.count_nonzero(np.abs(along - entry) < 0.25 * model.dx))
        speed = inflow_speed(inf, cfg, n_layer, model.dx)
        vel = [0.0] * dim
        vel[axis] = sign * speed
        out.append({"mask": mask, "shape": inf["shape"], "phase": inf["phase"], "velocity": vel,
                    "pressure": scalar(inf["pressure"], cfg)})
    return out


def inflow_speed(inf: dict, cfg: dict, n_layer: int, dx: float) -> float:
    if inf["velocity"] is not None:
        return scalar(inf["velocity"], cfg)
    return scalar(inf["flow_rate"], cfg) / (n_layer * dx ** (cfg["dim"] - 1))


def scene_zones(cfg: dict, fluid_block: np.ndarray, n_wall: int) -> np.ndarray:
    """The zone tag of the generated particles: buffer blocks follow the
    configured fluid blocks (scene.generate), walls are 0."""
    nb = len(cfg["fluid"])
    z = np.where(fluid_block >= nb, fluid_block - nb + 1, 0).astype(np.int8)
    return np.concatenate([z, np.zeros(n_wall, np.int8)])


# --------------------------------------------------------------------------- run side
@dataclass
class Inflow:
    index: int
    code: int  # zone tag of its buffer particles
    axis: int
    sign: int
    speed: float
    velocity: np.ndarray  # (dim,)
    exit: float  # coordinate of the exit plane along axis
    entry_row: float  # coordinate of the entry row at t = 0
    pattern: np.ndarray  # (N, dim): one layer, axis coordinate 0
    template: dict  # field -> value of one buffer particle
    layer_volume: float  # N dx^dim
    layer_mass: float
    ramp: float = 0.0  # (s) the speed rises as (1 - cos(pi t / ramp)) / 2 over this time
    advance: float = 0.0  # distance the newest layer has moved from the entry row
    layers: int = 0  # layers created so far


@dataclass
class Outlet:
    index: int
    code: int
    axis: int
    sign: int
    speed: float
    velocity: np.ndarray
    shape: object
    exit: float
    phases: np.ndarray  # phase indices that may join
    rho: np.ndarray | None  # per phase: density held in the zone (continuity only), or None
    ramp: float = 0.0


@dataclass
class StepResult:
    created: int = 0  # particles created on this rank
    created_global: int = 0  # in the whole layer(s), all ranks
    mass_in_global: float = 0.0
    removed: int = 0  # on this rank
    mass_removed: float = 0.0  # on this rank


# Fields a new particle does not take from the template (set per particle), and
# fields of a buffer particle that are not reset to the template every step.
_PER_PARTICLE = ("gid", "x", "zone")


class OpenBoundaries:
    """Inflow buffers and outlet zones of a scene (see the module docstring)."""

    def __init__(self, cfg: dict, model, scene):
        self.dim = cfg["dim"]
        self.dx = model.dx
        self.continuity = model.density_method == "continuity"
        data = scene.data
        zone = data["zone"]
        x = data["x"]
        self.inflows: list[Inflow] = []
        for k, inf in enumerate(cfg.get("inflow") or []):
            axis, sign = parse_direction(inf["direction"])
            code = k + 1
            idx = np.flatnonzero(zone == code)  # gid order
            along = x[idx, axis]
            entry = float(along.min() if sign > 0 else along.max())
            row = idx[np.abs(along - entry) < 0.25 * self.dx]
            pattern = x[row].copy()
            pattern[:, axis] = 0.0
            shape = build_shape(inf["shape"], self.dim)
            lo, hi = prism_extent(shape, axis)
            t0 = int(idx[0])
            template = {nm: np.array(arr[t0], copy=True) for nm, arr in data.items() if nm not in _PER_PARTICLE}
            vel = np.asarray(template["v"], float).copy()
            n_layer = pattern.shape[0]
            self.inflows.append(Inflow(
                index=k, code=code, axis=axis, sign=sign, speed=float(abs(vel[axis])), velocity=vel,
                exit=hi if sign > 0 else lo, entry_row=entry, pattern=pattern, template=template,
                layer_volume=n_layer * self.dx ** self.dim, layer_mass=n_layer * float(template["m"]),
                ramp=float(inf["ramp_time"])))
        self.outlets: list[Outlet] = []
        names = list(cfg["phases"])
        for k, out in enumerate(cfg.get("outflow") or []):
            axis, sign = parse_direction(out["direction"])
            shape = build_shape(out["shape"], self.dim)
            lo, hi = prism_extent(shape, axis)
            if out["velocity"] is not None:
                speed = scalar(out["velocity"], cfg)
            else:
                speed = scalar(out["flow_rate"], cfg) / cross_section_area(shape, axis, self.dim)
            vel = np.zeros(self.dim)
            vel[axis] = sign * speed
            phases = np.array([names.index(p) for p in (out["phases"] or names)], dtype=np.int8)
            rho = None
            if self.continuity and out["pressure"] is not None:
                p = scalar(out["pressure"], cfg)
                rho = model.rho0 * (1.0 + p / model.B) ** (1.0 / model.gamma)
            self.outlets.append(Outlet(index=k, code=-1 - k, axis=axis, sign=sign, speed=speed, velocity=vel,
                                       shape=shape, exit=hi if sign > 0 else lo, phases=phases, rho=rho,
                                       ramp=float(out["ramp_time"])))
        self.t_start = float(cfg["time"]["start"])
        self.next_gid = int(scene.count)
        self.mass_in = 0.0
        self.n_created = 0
        self._idx = None
        self._x0 = None
        self._warned_intruders = False

    # ------------------------------------------------------------------ state
    def state_dict(self) -> dict:
        return {"next_gid": self.next_gid, "mass_in": self.mass_in, "n_created": self.n_created,
                "inflow": [{"advance": f.advance, "layers": f.layers} for f in self.inflows]}

    def load_state(self, d: dict | None) -> None:
        if not d:
            return
        self.next_gid = int(d["next_gid"])
        self.mass_in = float(d["mass_in"])
        self.n_created = int(d["n_created"])
        for f, s in zip(self.inflows, d["inflow"]):
            f.advance = float(s["advance"])
            f.layers = int(s["layers"])

    def diagnostics(self) -> dict:
        return {"mass_in": self.mass_in, "n_created": self.n_created, "next_gid": self.next_gid}

    def describe(self) -> str:
        parts = []
        for f in self.inflows:
            parts.append(f"inflow {f.index}: {f.pattern.shape[0]} particles per layer, speed {f.speed:.4g} m/s "
                         f"along {'xyz'[f.axis]}{'+' if f.sign > 0 else '-'}, "
                         f"flow rate {f.speed * f.pattern.shape[0] * self.dx ** (self.dim - 1):.4g} "
                         f"m^{self.dim}/s, one layer every {self.dx / f.speed:.4g} s" if f.speed > 0 else
                         f"inflow {f.index}: speed 0")
        for o in self.outlets:
            parts.append(f"outlet {o.index}: speed {o.speed:.4g} m/s along {'xyz'[o.axis]}{'+' if o.sign > 0 else '-'}")
        return "; ".join(parts)

    # ------------------------------------------------------------------ stepping
    def ramp(self, b, t: float) -> float:
        """Factor of the full speed of inflow/outlet b at time t (smooth start)."""
        s = t - self.t_start
        if b.ramp <= 0.0 or s >= b.ramp:
            return 1.0
        return 0.5 * (1.0 - math.cos(math.pi * max(s, 0.0) / b.ramp))

    def velocities(self, zone: np.ndarray, t: float) -> np.ndarray:
        """Prescribed velocity at time t of each zone particle (rows of `zone` != 0)."""
        v = np.zeros((zone.size, self.dim))
        for b in self.inflows + self.outlets:
            v[zone == b.code] = self.ramp(b, t) * b.velocity
        return v

    def changed_fields(self, P) -> list[str]:
        """Fields `after_step` may change on existing particles (prescribed x, v, the
        zone tag, the template fields of buffer particles): a reused halo refreshes
        them on ghosts at the start of the next step (psph/solver.py)."""
        names = {"x", "v", "zone", "rho"}
        for f in self.inflows:
            names.update(f.template)
        return [nm for nm in P.field_names() if nm in names and nm != "gid"]

    def before_step(self, P) -> None:
        """Remember the zone particles and their positions at the start of the step."""
        zone = P.real("zone")
        self._idx = np.flatnonzero(zone != 0)
        self._x0 = P.real("x")[self._idx].copy()

    def after_step(self, P, t: float, dt: float, decomp, rank: int) -> StepResult:
        """After the step from t to t + dt: prescribed motion, release at buffer
        exits, joining and leaving outlet zones, new inflow layers (on the owner
        rank only)."""
        res = StepResult()
        idx = self._idx
        t1 = t + dt
        if idx is not None and idx.size:
            zone = P.real("zone")[idx]
            P.real("x")[idx] = self._x0 + dt * self.velocities(zone, t + 0.5 * dt)  # midpoint of the ramp
            P.real("v")[idx] = self.velocities(zone, t1)
            for f in self.inflows:
                sel = idx[zone == f.code]
                if sel.size:
                    for nm, val in f.template.items():
                        if nm != "v" and P.has(nm):
                            P.real(nm)[sel] = val
            for o in self.outlets:
                if o.rho is not None:
                    sel = idx[zone == o.code]
                    if sel.size:
                        P.real("rho")[sel] = o.rho[P.real("phase")[sel]]
        self._idx = self._x0 = None
        x = P.real("x")
        zone = P.real("zone")
        # buffer exits: the particles become ordinary fluid
        for f in self.inflows:
            past = (zone == f.code) & (f.sign * (x[:, f.axis] - f.exit) > 0.0)
            zone[past] = 0
        # outlet zones: ordinary fluid particles of the selected phases inside join
        if self.outlets:
            kind = P.real("kind")
            phase = P.real("phase")
            for o in self.outlets:
                cand = np.flatnonzero((zone == 0) & (kind == 0))
                if cand.size:
                    inside = o.shape.contains(x[cand])
                    allowed = np.isin(phase[cand], o.phases)
                    if not self._warned_intruders and np.any(inside & ~allowed):
                        self._warned_intruders = True
                        log.get("psph.open_boundaries").warning(
                            f"outlet {o.index}: {int(np.count_nonzero(inside & ~allowed))} particle(s) of a phase "
                            f"that may not leave through it entered the zone (e.g. the liquid reached a gas "
                            f"outlet: make the headspace taller); this is reported once")
                    cand = cand[allowed & inside]
                    zone[cand] = o.code
                    P.real("v")[cand] = self.ramp(o, t1) * o.velocity
                    if o.rho is not None:
                        P.real("rho")[cand] = o.rho[phase[cand]]
            gone = np.zeros(P.n_real, dtype=bool)
            for o in self.outlets:
                gone |= (zone == o.code) & (o.sign * (x[:, o.axis] - o.exit) > 0.0)
            if gone.any():
                res.removed = int(gone.sum())
                res.mass_removed = float(P.real("m")[gone].sum())
                P.keep_real(~gone)
        # new inflow layers
        for f in self.inflows:
            f.advance += self.ramp(f, t + 0.5 * dt) * f.speed * dt
            while f.advance >= self.dx * (1.0 - 1e-9):
                f.advance = max(f.advance - self.dx, 0.0)
                res.created += self._create_layer(P, f, decomp, rank)
                n = f.pattern.shape[0]
                res.created_global += n
                res.mass_in_global += f.layer_mass
        self.n_created += res.created_global
        self.mass_in += res.mass_in_global
        return res

    def _create_layer(self, P, f: Inflow, decomp, rank: int) -> int:
        """One layer one spacing behind the newest one; ids from the counter."""
        n = f.pattern.shape[0]
        xs = f.pattern.copy()
        xs[:, f.axis] = f.entry_row + f.sign * f.advance
        gids = self.next_gid + np.arange(n, dtype=np.int64)
        self.next_gid += n
        f.layers += 1
        mine = np.flatnonzero(decomp.owner(xs[:, decomp.axis]) == rank)
        if mine.size == 0:
            return 0
        data = {nm: np.broadcast_to(val, (mine.size,) + np.shape(val)) for nm, val in f.template.items()
                if P.has(nm)}
        data["gid"] = gids[mine]
        data["x"] = xs[mine]
        data["zone"] = np.full(mine.size, f.code, dtype=np.int8)
        P.add_real(data, int(mine.size))
        return int(mine.size)


# --------------------------------------------------------------------------- config checks
def check_config(cfg: dict, ctx) -> None:
    """Cross-key checks of `inflow` and `outflow` (called by schema.physical_checks)."""
    from .geometry import ShapeError
    from .kernels.smoothing import get_kernel

    dim = cfg["dim"]
    phases = cfg["phases"]
    dx = cfg["resolution"]["dx"]
    support = get_kernel(cfg["resolution"]["kernel"]).support * cfg["resolution"]["h_factor"] * dx
    lo_d = np.asarray(cfg["domain"]["lo"], float)
    hi_d = np.asarray(cfg["domain"]["hi"], float)
    for sec in ("inflow", "outflow"):
        for i, blk in enumerate(cfg.get(sec) or []):
            path = (sec, i)
            try:
                shape = build_shape(blk["shape"], dim, "shape")
            except ShapeError as e:
                raise ctx.error(path + tuple(e.path.split(".")), str(e)) from None
            axis, _ = parse_direction(blk["direction"])
            if axis >= dim:
                raise ctx.error(path + ("direction",), f"axis {'xyz'[axis]} does not exist in {dim}D")
            if cfg["domain"]["periodic"][axis]:
                raise ctx.error(path + ("direction",), f"axis {'xyz'[axis]} is periodic")
            if not (isinstance(shape, Box) or (isinstance(shape, Cylinder) and dim == 3 and shape.axis == axis
                                                and math.isfinite(shape.lo) and math.isfinite(shape.hi))):
                raise ctx.error(path + ("shape",), "must be a box (or, in 3D, a cylinder along the direction "
                                                   "axis with finite lo and hi)")
            lo, hi = prism_extent(shape, axis)
            if hi - lo < support + dx:
                raise ctx.error(path + ("shape",), f"is {hi - lo:g} m long along {'xyz'[axis]}: it must be at "
                                                   f"least the kernel support plus one spacing ({support + dx:g} m) "
                                                   f"so that the fluid never sees its truncated end")
            if isinstance(shape, Box) and (np.any(shape.lo < lo_d - 1e-12) or np.any(shape.hi > hi_d + 1e-12)):
                raise ctx.error(path + ("shape",), "must lie inside the domain box")
            given = [k for k in ("flow_rate", "velocity") if blk[k] is not None]
            if len(given) != 1:
                raise ctx.error(path + ("flow_rate",), "give exactly one of flow_rate and velocity")
            for k in given + ["pressure"]:
                if blk[k] is None:
                    continue
                try:
                    val = scalar(blk[k], cfg)
                except (ValueError, NameError, TypeError, ZeroDivisionError) as e:
                    raise ctx.error(path + (k,), str(e)) from None
                if k != "pressure" and not val >= 0.0:
                    raise ctx.error(path + (k,), f"must be >= 0 (the sign is the direction's), got {val:g}")
            if sec == "inflow":
                if blk["phase"] not in phases:
                    raise ctx.error(path + ("phase",), f"unknown phase '{blk['phase']}'; defined: {', '.join(phases)}")
            else:
                for p in blk["phases"]:
                    if p not in phases:
                        raise ctx.error(path + ("phases",), f"unknown phase '{p}'; defined: {', '.join(phases)}")
    if len(cfg.get("inflow") or []) > 100 or len(cfg.get("outflow") or []) > 100:
        raise ctx.error(("inflow",), "at most 100 inflows and 100 outlets")
