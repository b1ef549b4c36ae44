r"""Bubble diagnostics: connected gas components, their size and shape, and the
detachment of bubbles from an orifice (``diagnostics.bubbles`` in the config).

The pure functions work on plain arrays (tests use synthetic particle sets):

* :func:`connected_components` -- particles closer than ``link`` belong to one
  component (single linkage: fixed-radius pairs from the project's cell-list
  search, then a union-find by hooking and pointer jumping in numpy);
* :func:`measure` -- per component: particle count, volume V = sum m/rho (2D:
  an area per unit depth), centroid and mean velocity (volume-weighted),
  surface area S (2D: the perimeter), equivalent diameter
  d_eq = sqrt(4 V / pi) (2D) or (6 V / pi)^(1/3) (3D), extent along the
  vertical axis, and the foot radius of a component standing on the orifice
  (below).  S is the coarea integral of a smoothed indicator: phi(x) =
  sum_j V_j W(x - x_j) on a grid (spacing dx/2 in 2D, dx in 3D; Wendland C2,
  smoothing length h), S = int |grad phi| dV / phi_in, with phi_in ~ 1 the
  value inside.  By the coarea formula that is the mean area of the level
  sets of phi, which for a profile symmetric about the interface is the area
  of the interface itself (to O((h/R)^2)); the level set phi = 1/2 sits on
  the lattice "surface" half a spacing outside the outer particles;
  the foot radius is the equivalent radius of the component's cross-section
  in the layer one spacing thick on the orifice region's base (3D:
  sqrt(V_layer / (dx pi)); 2D: the half-width V_layer / (2 dx)), the radius
  of the bubble's contact with the plate: a bubble held at the orifice's rim
  has the orifice's radius, and Tate's balance with the foot's diameter
  instead of the orifice's is the volume the foot can hold;
* :class:`DetachmentTracker` -- between two samples, a component that is not
  attached to the orifice and whose particles (by global id) were mostly in
  the attached component at the previous sample has just detached, if it
  holds at least ``min_detached_fraction`` of that component's particles
  and at least ``min_detached_volume``
  (smaller pieces are gas shed by the interface, counted, not bubbles): the event
  records the time, volume, area and equivalent diameter; successive events
  give the bubbling period and frequency.  A component made mostly of the gas
  of one of the last three detached bubbles is that bubble separating again
  after a thread of gas rejoined it to the orifice's gas (counted as a
  re-separation, not as a new bubble).

:class:`BubbleMonitor` is the run-time glue (run.py): every ``every`` seconds
of simulated time it gathers the gas particles in ``region`` (inflow buffer
and outlet zone particles excluded) to rank 0 through the Comm wrapper (the
gas of the bubbles is a small subset of a run; never the whole state), writes
``bubbles.csv`` (one row per sample), ``bubble_components.csv`` (one row per
component and sample) and ``detachments.csv`` (one row per event), and plots
``bubbles.png``, a picture of the gas at each detachment
(``bubble_detach_NNN.png``, drawn at the sample that confirms the
detachment, ``min_separation_time`` after it) and at the last sample (``bubble_last.png``;
3D: a slice through the attached bubble, the side projection and the top
view) when matplotlib is available.  At the end of a run
:meth:`BubbleMonitor.finish` logs the summary (first detached volume and
the sample interval of its detachment, frequency, or the attached bubble's
last volume; each reference with its growth time V/Q and the ratio to it)
and writes it to ``bubble_summary.txt``.
"""
from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..geometry import Box, Cylinder, Sphere
from ..kernels.neighbours import build_neighbour_list
from .. import log


# --------------------------------------------------------------------------- components
def connected_components(x: np.ndarray, link: float) -> np.ndarray:
    """Labels 0..k-1 of the single-linkage components of the points x (n, dim):
    i and j are in one component when a chain of points closer than `link`
    (strictly) joins them.  Labels are ordered by each component's smallest index."""
    x = np.ascontiguousarray(x, dtype=np.float64)
    n = x.shape[0]
    if n == 0:
        return np.zeros(0, dtype=np.int64)
    offsets, nbr = build_neighbour_list(x, n, n, link)
    rows = np.repeat(np.arange(n, dtype=np.int64), np.diff(offsets))
    cols = nbr.astype(np.int64)
    parent = np.arange(n, dtype=np.int64)
    while True:
        pu, pv = parent[rows], parent[cols]
        diff = pu != pv
        if not diff.any():
            break
        hi = np.maximum(pu[diff], pv[diff])
        lo = np.minimum(pu[diff], pv[diff])
        np.minimum.at(parent, hi, lo)  # hook roots onto smaller roots (parent[i] <= i: no cycles)
        while True:  # pointer jumping: every node points at its root
            pp = parent[parent]
            if np.array_equal(pp, parent):
                break
            parent = pp
    _, labels = np.unique(parent, return_inverse=True)
    return labels.astype(np.int64)


def _wendland(r: np.ndarray, h: float, dim: int) -> np.ndarray:
    q = r / h
    t = np.clip(1.0 - 0.5 * q, 0.0, None)
    sig = 7.0 / (4.0 * math.pi * h * h) if dim == 2 else 21.0 / (16.0 * math.pi * h ** 3)
    return sig * t ** 4 * (2.0 * q + 1.0)


def smoothed_indicator(x: np.ndarray, vol: np.ndarray, h: float, spacing: float):
    """phi = sum_j V_j W(g - x_j) on a regular grid around the points.
    Returns (phi, grid lower corner, spacing)."""
    dim = x.shape[1]
    pad = 2.0 * h + 2.0 * spacing
    lo = x.min(axis=0) - pad
    hi = x.max(axis=0) + pad
    shape = tuple(int(np.ceil((hi[a] - lo[a]) / spacing)) + 1 for a in range(dim))
    phi = np.zeros(shape)
    base = np.floor((x - lo) / spacing).astype(np.int64)
    reach = int(np.ceil(2.0 * h / spacing)) + 1
    offs = np.arange(-reach, reach + 1)
    grids = np.meshgrid(*([offs] * dim), indexing="ij")
    stencil = np.stack([g.ravel() for g in grids], axis=1)
    flat = np.ravel_multi_index
    for s in stencil:
        idx = base + s
        d = lo + idx * spacing - x
        r = np.sqrt((d * d).sum(axis=1))
        w = _wendland(r, h, dim)
        keep = w > 0.0
        if keep.any():
            np.add.at(phi.reshape(-1), flat(tuple(idx[keep].T), shape), vol[keep] * w[keep])
    return phi, lo, spacing


def surface_area(x: np.ndarray, vol: np.ndarray, h: float, spacing: float) -> float:
    """Interface area (2D: perimeter) of one component: int |grad phi| dV / phi_in."""
    if x.shape[0] == 0:
        return 0.0
    phi, _, g = smoothed_indicator(x, vol, h, spacing)
    grads = np.gradient(phi, g)
    if phi.ndim == 1:
        grads = [grads]
    gn = np.sqrt(sum(gr * gr for gr in grads))
    inside = phi[phi > 0.5 * phi.max()]
    phi_in = float(np.median(inside)) if inside.size else 1.0
    phi_in = min(max(phi_in, 0.5), 1.5)
    return float(gn.sum() * g ** phi.ndim / phi_in)


def equivalent_diameter(volume: float, dim: int) -> float:
    return math.sqrt(4.0 * volume / math.pi) if dim == 2 else (6.0 * volume / math.pi) ** (1.0 / 3.0)


@dataclass
class Component:
    label: int
    n: int
    volume: float
    area: float
    d_eq: float
    centroid: np.ndarray
    velocity: np.ndarray
    height: float  # extent along the vertical axis
    attached: bool
    gids: np.ndarray = field(repr=False)
    foot_radius: float = float("nan")  # cross-section radius on the orifice's base (module docstring)


def foot_radius(xv: np.ndarray, vol: np.ndarray, base: float, dx: float, dim: int) -> float:
    """Equivalent radius of the layer base <= xv < base + dx (xv: the vertical
    coordinates of one component's particles, vol their volumes)."""
    V = float(vol[(xv >= base) & (xv < base + dx)].sum())
    return math.sqrt(V / (dx * math.pi)) if dim == 3 else 0.5 * V / dx


def measure(x, vol, v, gid, labels, dx: float, h: float, vertical: int = -1, attached_mask=None,
            min_particles: int = 1, area: bool = True, foot_base: float | None = None) -> list[Component]:
    """Components from labelled particles; `attached_mask` flags particles inside
    the orifice region (a component holding one of them is attached); with
    `foot_base` (the orifice region's lower bound along the vertical) the
    attached ones get their foot radius."""
    dim = x.shape[1]
    vertical = vertical % dim
    spacing = 0.5 * dx if dim == 2 else dx
    out = []
    if labels.size == 0:
        return out
    order = np.argsort(labels, kind="stable")
    bounds = np.flatnonzero(np.diff(labels[order])) + 1
    for grp in np.split(order, bounds):
        if grp.size < min_particles:
            continue
        V = vol[grp]
        Vt = float(V.sum())
        c = (x[grp] * V[:, None]).sum(axis=0) / Vt
        u = (v[grp] * V[:, None]).sum(axis=0) / Vt if v is not None else np.zeros(dim)
        att = bool(attached_mask[grp].any()) if attached_mask is not None else False
        S = surface_area(x[grp], V, h, spacing) if area else float("nan")
        foot = (foot_radius(x[grp, vertical], V, foot_base, dx, dim) if att and foot_base is not None
                else float("nan"))
        out.append(Component(label=int(labels[grp[0]]), n=int(grp.size), volume=Vt, area=S,
                             d_eq=equivalent_diameter(Vt, dim), centroid=c, velocity=u,
                             height=float(np.ptp(x[grp, vertical])) + dx, attached=att,
                             gids=np.sort(gid[grp]) if gid is not None else np.zeros(0, np.int64),
                             foot_radius=foot))
    # the attached bubble first, then the others from the bottom up
    out.sort(key=lambda b: (not b.attached, b.centroid[vertical]))
    return out


# --------------------------------------------------------------------------- detachment
@dataclass
class Detachment:
    index: int
    t: float  # the sample at which the bubble was first seen detached
    t_prev: float  # the sample before (the detachment happened in between)
    volume: float
    area: float
    d_eq: float
    centroid: np.ndarray
    n: int
    period: float  # since the previous detachment (nan for the first)
    foot_radius: float = float("nan")  # of the attached bubble at the sample before
    foot_growth: float = float("nan")  # its median over the samples since the previous event (the growth)


class DetachmentTracker:
    """Detachment events from a sequence of component sets (see the module docstring)."""

    KEEP_RELEASED = 3  # detached bubbles remembered for the re-separation test

    def __init__(self, min_fraction: float = 0.0, min_volume: float = 0.0, hold: float = 0.0):
        # A piece that leaves the attached bubble counts as a detached bubble
        # only if it carries at least min_fraction of the attached bubble's
        # particles at the previous sample: single gas particles and small
        # clusters shed by the noisy gas of a 1000:1 interface are not
        # bubbles (they are counted in `shed`).
        self.min_fraction = float(min_fraction)
        # ... and at least min_volume: at a low flow rate the start-up ramp pinches off a
        # bubble of a few mm^3 while the attached gas is still small (session 9, Q = 50 cm^3/min)
        self.min_volume = float(min_volume)
        self.shed = 0
        self.prev_attached = np.zeros(0, dtype=np.int64)
        self.prev_detached: list[np.ndarray] = []
        self.prev_t = float("nan")
        self.prev_foot = float("nan")
        self.growth_feet: list[float] = []  # the attached bubble's foot radius at each sample since the last event
        self.events: list[Detachment] = []
        # The gas of the last few detached bubbles (global ids): a bubble that
        # a thread of gas joins to the orifice's gas again after its pinch-off
        # and that separates once more is the same bubble, not a new one (the
        # 3D scene's first bubble did that three times within 2 ms, session 9).
        self.released: list[np.ndarray] = []
        self.reseparated = 0
        # (t, volume) of each re-separation: the volume that finally leaves, with the
        # gas it took along from the orifice while it was joined again
        self.reseparation_log: list[tuple[float, float]] = []
        # A detachment is confirmed once the piece has stayed apart from the
        # orifice's gas for `hold` seconds; one that rejoins it sooner was a
        # flicker of the contact at the orifice (the neck's gas lost contact for
        # one sample while the next inflow layer arrived: 0.25-0.5 ms with the
        # potential form, session 9), not a pinch-off.
        self.hold = float(hold)
        self.pending: list[tuple[Detachment, np.ndarray]] = []
        self.flickers = 0

    def _confirm(self, ev: Detachment, gids: np.ndarray, new: list) -> None:
        ev.index = len(self.events)
        ev.period = ev.t - self.events[-1].t if self.events else float("nan")
        self.events.append(ev)
        new.append(ev)
        self.released = (self.released + [np.sort(gids)])[-self.KEEP_RELEASED:]

    def update(self, t: float, comps: list[Component]) -> list[Detachment]:
        new = []
        prev_foot = self.prev_foot
        att_now = [c.gids for c in comps if c.attached]
        att_now = np.unique(np.concatenate(att_now)) if att_now else np.zeros(0, dtype=np.int64)
        still = []
        for ev, gids in self.pending:
            if int(np.isin(gids, att_now, assume_unique=True).sum()) > 0.5 * gids.size:
                self.flickers += 1  # back at the orifice before the hold: not a pinch-off
            elif t - ev.t >= self.hold:
                self._confirm(ev, gids, new)
            else:
                still.append((ev, gids))
        self.pending = still
        for c in comps:
            if c.attached or c.gids.size == 0:
                continue
            from_att = int(np.isin(c.gids, self.prev_attached, assume_unique=True).sum())
            from_det = max((int(np.isin(c.gids, d, assume_unique=True).sum()) for d in self.prev_detached),
                           default=0)
            if from_att > 0.5 * c.gids.size and from_att > from_det:
                if c.gids.size < self.min_fraction * self.prev_attached.size or c.volume < self.min_volume:
                    self.shed += 1
                    continue
                if any(int(np.isin(c.gids, r, assume_unique=True).sum()) > 0.5 * c.gids.size
                       for r in self.released):
                    self.reseparated += 1
                    self.reseparation_log.append((float(t), float(c.volume)))
                    continue
                if any(int(np.isin(c.gids, g, assume_unique=True).sum()) > 0.5 * c.gids.size
                       for _, g in self.pending):
                    continue  # the pending piece itself
                ev = Detachment(index=-1, t=t, t_prev=self.prev_t, volume=c.volume, area=c.area,
                                d_eq=c.d_eq, centroid=c.centroid.copy(), n=c.n, period=float("nan"),
                                foot_radius=prev_foot,
                                foot_growth=float(np.median(self.growth_feet)) if self.growth_feet else float("nan"))
                if self.hold > 0.0:
                    self.pending.append((ev, np.sort(c.gids)))
                else:
                    self._confirm(ev, c.gids, new)
        att = [c.gids for c in comps if c.attached]
        if new:
            self.growth_feet = []
        self.prev_foot = next((c.foot_radius for c in comps if c.attached), float("nan"))
        if self.prev_foot == self.prev_foot and self.prev_foot > 0:
            self.growth_feet.append(self.prev_foot)
        self.prev_attached = np.unique(np.concatenate(att)) if att else np.zeros(0, dtype=np.int64)
        self.prev_detached = [c.gids for c in comps if not c.attached]
        self.prev_t = t
        return new

    def frequency(self) -> float:
        """1 / mean period of successive detachments (nan with fewer than two)."""
        if len(self.events) < 2:
            return float("nan")
        return 1.0 / float(np.mean(np.diff([e.t for e in self.events])))

    # checkpoint state (JSON-able)
    def state_dict(self) -> dict:
        return {"prev_attached": self.prev_attached.tolist(), "prev_detached": [d.tolist() for d in self.prev_detached],
                "prev_t": self.prev_t, "shed": self.shed, "prev_foot": self.prev_foot,
                "growth_feet": list(self.growth_feet), "flickers": self.flickers,
                "pending": [{"event": _event_dict(e), "gids": g.tolist()} for e, g in self.pending],
                "released": [r.tolist() for r in self.released], "reseparated": self.reseparated,
                "reseparation_log": [list(r) for r in self.reseparation_log],
                "events": [_event_dict(e) for e in self.events]}

    def load_state(self, d: dict) -> None:
        self.prev_attached = np.asarray(d["prev_attached"], dtype=np.int64)
        self.prev_detached = [np.asarray(a, dtype=np.int64) for a in d["prev_detached"]]
        self.prev_t = float(d["prev_t"])
        self.shed = int(d.get("shed", 0))
        self.prev_foot = float(d.get("prev_foot", float("nan")))
        self.growth_feet = [float(v) for v in d.get("growth_feet", [])]
        self.released = [np.asarray(r, dtype=np.int64) for r in d.get("released", [])]
        self.reseparated = int(d.get("reseparated", 0))
        self.reseparation_log = [(float(t), float(v)) for t, v in d.get("reseparation_log", [])]
        self.events = [_event(e) for e in d["events"]]
        self.flickers = int(d.get("flickers", 0))
        self.pending = [(_event(p["event"]), np.asarray(p["gids"], dtype=np.int64)) for p in d.get("pending", [])]


def _event_dict(e: Detachment) -> dict:
    return {"index": e.index, "t": e.t, "t_prev": e.t_prev, "volume": e.volume, "area": e.area, "d_eq": e.d_eq,
            "centroid": e.centroid.tolist(), "n": e.n, "period": e.period, "foot_radius": e.foot_radius,
            "foot_growth": e.foot_growth}


def _event(d: dict) -> Detachment:
    return Detachment(**{**d, "centroid": np.asarray(d["centroid"], float)})


# --------------------------------------------------------------------------- references
def references(dim: int, flow_rate: float | None, orifice_diameter: float | None, sigma: float,
               drho: float, g: float) -> dict:
    """Detached-volume estimates to print beside the measurement (VALIDATION.md).
    3D: Davidson & Schueler V = 1.378 Q^(6/5) g^(-3/5); Tate V = pi d_o sigma / (drho g).
    2D (per unit depth): the quasi-static balance of buoyancy drho g A against the
    two contact lines' pull 2 sigma, A = 2 sigma / (drho g) (independent of the slot width)."""
    out = {}
    if g <= 0 or drho <= 0:
        return out
    if dim == 3:
        if flow_rate:
            out["Davidson-Schueler volume"] = 1.378 * flow_rate ** 1.2 * g ** -0.6
        if orifice_diameter and sigma > 0:
            out["Tate volume"] = math.pi * orifice_diameter * sigma / (drho * g)
    elif sigma > 0:
        out["2D quasi-static area"] = 2.0 * sigma / (drho * g)
    return out


# --------------------------------------------------------------------------- config
def check_config(cfg: dict, ctx) -> None:
    """Cross-key checks of diagnostics.bubbles (called by schema.physical_checks)."""
    from ..geometry import ShapeError, build_shape

    b = cfg["diagnostics"]["bubbles"]
    if not b["enabled"]:
        return
    path = ("diagnostics", "bubbles")
    phases = list(cfg["phases"])
    if b["phase"] is None:
        liq = cfg["interface"].get("liquid")
        others = [p for p in phases if p != liq]
        if liq is None or len(others) != 1:
            raise ctx.error(path + ("phase",), "name the gas phase (it cannot be inferred from interface.liquid)")
        b["phase"] = others[0]
    elif b["phase"] not in phases:
        raise ctx.error(path + ("phase",), f"unknown phase '{b['phase']}'; defined: {', '.join(phases)}")
    for k in ("region", "orifice"):
        if b[k] is not None:
            try:
                build_shape(b[k], cfg["dim"], k)
            except ShapeError as e:
                raise ctx.error(path + tuple(e.path.split(".")), str(e)) from None
    if b["every"] is None:
        b["every"] = cfg["output"]["snapshot_every"] / 10.0


# --------------------------------------------------------------------------- run-time monitor
COMPONENT_COLS = ["step", "t", "label", "attached", "n", "volume", "area", "d_eq"]
DETACH_COLS = ["index", "t", "t_prev_sample", "volume", "area", "d_eq", "n", "period", "frequency", "foot_radius",
               "foot_radius_growth"]


class TimedSampler:
    """Mixin of the run-time monitors: `maybe_sample(sim)` calls `self.sample(sim)`
    whenever the simulated time reaches `self.next_t`, then moves `next_t` on by
    `self.every` past the current time (collective: every rank calls it)."""

    def maybe_sample(self, sim) -> None:
        if sim.t >= self.next_t * (1 - 1e-12):
            self.sample(sim)
            while self.next_t <= sim.t * (1 + 1e-12):
                self.next_t += self.every


class BubbleMonitor(TimedSampler):
    """Samples the bubbles of a running simulation (see the module docstring).

    Collective: `maybe_sample`, `state_dict` and `finish` are called on every
    rank; rank 0 computes, writes and plots."""

    def __init__(self, cfg: dict, sim, out_dir, restart_state: dict | None = None):
        from ..geometry import build_shape

        b = cfg["diagnostics"]["bubbles"]
        self.cfg = cfg
        self.comm = sim.comm
        self.log = log.get("psph.bubbles")
        m = sim.model
        self.dim = m.dim
        self.dx = m.dx
        self.h = m.h
        self.phase = m.phase_names.index(b["phase"])
        self.region = build_shape(b["region"], self.dim) if b["region"] is not None else None
        self.orifice = build_shape(b["orifice"], self.dim) if b["orifice"] is not None else None
        self.link = b["link"] * m.dx
        self.min_particles = b["min_particles"]
        self.every = b["every"]
        self.plot = b["plot"]
        g = np.asarray(m.body_force, float)
        self.vertical = int(np.argmax(np.abs(g))) if np.any(g) else self.dim - 1
        self.g = float(np.linalg.norm(g))
        self.out = Path(out_dir)
        self.paths = {k: self.out / f"{k}.csv" for k in ("bubbles", "bubble_components", "detachments")}
        self.tracker = DetachmentTracker(b["min_detached_fraction"], b["min_detached_volume"], b["min_separation_time"])
        self.next_t = cfg["time"]["start"]
        self.n_pictures = 0
        axes = "xyz"[: self.dim]
        self.sample_cols = (["step", "t", "n_components", "attached", "attached_n", "attached_volume",
                             "attached_area", "attached_d_eq"] + [f"attached_{a}" for a in axes]
                            + ["attached_height", "n_detached", "detached_volume", "gas_volume", "n_detachments",
                               "attached_foot_radius"])
        self.comp_cols = COMPONENT_COLS + [f"c{a}" for a in axes] + [f"v{a}" for a in axes] + ["height"]
        self.det_cols = DETACH_COLS[:3] + DETACH_COLS[3:7] + [f"c{a}" for a in axes] + DETACH_COLS[7:]
        if restart_state:
            self.next_t = float(restart_state["next_t"])
            self.tracker.load_state(restart_state["tracker"])
            self.n_pictures = int(restart_state.get("n_pictures", 0))
        if self.comm.rank == 0:
            if restart_state is None:
                for p in self.paths.values():
                    p.unlink(missing_ok=True)
                for p in list(self.out.glob("bubble_detach_*.png")) + [self.out / "bubble_last.png"]:
                    p.unlink(missing_ok=True)
            else:
                # rows written after the checkpoint would be written again: drop them
                for p in self.paths.values():
                    _truncate_after(p, sim.t, sim.step)
                self._keep_old_columns()
        # reference values for the summary
        itf = cfg["interface"]
        self.sigma = float(itf.get("sigma") or 0.0)
        rho0 = np.asarray(m.rho0, float)
        self.drho = float(rho0.max() - rho0[self.phase])
        ob = getattr(sim, "open_bc", None)
        self.flow_rate = None
        if ob is not None and ob.inflows:
            self.flow_rate = sum(f.speed * f.pattern.shape[0] * m.dx ** (self.dim - 1) for f in ob.inflows)
        # the orifice diameter of the Tate reference: the inflow buffer's cross-section (the tube that
        # ends in the orifice) where there is one, else the orifice shape's
        self.orifice_diameter = None
        for spec in [f["shape"] for f in cfg.get("inflow") or []][:1] + [b["orifice"]]:
            d = _transverse_size(build_shape(spec, self.dim) if spec is not None else None, self.dim, self.vertical)
            if d is not None:
                self.orifice_diameter = d
                break

        self.foot_base = _vertical_base(self.orifice, self.dim, self.vertical)

    def _keep_old_columns(self) -> None:
        """A restart continuing CSV files begun by an older version, whose headers
        lack the columns added since: go on writing their columns only, so each
        file stays one table."""
        for name, attr in (("bubbles", "sample_cols"), ("detachments", "det_cols")):
            path, cols = self.paths[name], getattr(self, attr)
            if not path.exists():
                continue
            with open(path) as fh:
                head = fh.readline().strip().split(",")
            if head != cols and head == cols[:len(head)]:
                self.log.info(f"{name}.csv has the older columns: {', '.join(cols[len(head):])} not written "
                              f"in this run")
                setattr(self, attr, head)

    # ------------------------------------------------------------------ sampling
    def _local(self, sim):
        P = sim.P
        sel = (P.real("kind") == 0) & (P.real("phase") == self.phase)
        if P.has("zone"):
            sel &= P.real("zone") == 0
        x = P.real("x").copy()
        sim.domain.wrap(x)  # (between neighbour-list builds positions may stray out of the box)
        if self.region is not None:
            sel &= self.region.contains(x)
        idx = np.flatnonzero(sel)
        return (x[idx].copy(), (P.real("m")[idx] / P.real("rho")[idx]), P.real("v")[idx].copy(),
                P.real("gid")[idx].copy())

    def sample(self, sim) -> None:
        parts = self.comm.gather(self._local(sim))
        if self.comm.rank != 0:
            return
        x = np.concatenate([p[0] for p in parts]).reshape(-1, self.dim)
        vol = np.concatenate([p[1] for p in parts])
        v = np.concatenate([p[2] for p in parts]).reshape(-1, self.dim)
        gid = np.concatenate([p[3] for p in parts])
        labels = connected_components(x, self.link)
        att = self.orifice.contains(x) if self.orifice is not None else None
        comps = measure(x, vol, v, gid, labels, self.dx, self.h, self.vertical, att, self.min_particles,
                        foot_base=self.foot_base)
        events = self.tracker.update(sim.t, comps)
        self._write(sim, comps, events)
        self._last = (x, labels, comps, sim.t)
        for ev in events:
            self.log.info(f"bubble {ev.index} detached at t = {ev.t:.6g} s (between samples at {ev.t_prev:.6g} "
                          f"and {ev.t:.6g} s): volume {ev.volume:.4g} m^{self.dim}, d_eq {ev.d_eq * 1e3:.4g} mm"
                          + (f", period {ev.period:.4g} s" if ev.period == ev.period else ""))
            if self.plot:
                self._picture(x, labels, comps, sim.t, f"bubble_detach_{ev.index:03d}.png")

    def _write(self, sim, comps, events) -> None:
        att = next((c for c in comps if c.attached), None)
        det = [c for c in comps if not c.attached]
        row = [sim.step, sim.t, len(comps), int(att is not None)]
        if att is not None:
            row += [att.n, att.volume, att.area, att.d_eq, *att.centroid.tolist(), att.height]
        else:
            row += [0, 0.0, 0.0, 0.0] + [float("nan")] * self.dim + [0.0]
        row += [len(det), sum(c.volume for c in det), sum(c.volume for c in comps), len(self.tracker.events),
                att.foot_radius if att is not None else float("nan")]
        _append(self.paths["bubbles"], self.sample_cols, [row[:len(self.sample_cols)]])
        _append(self.paths["bubble_components"], self.comp_cols,
                [[sim.step, sim.t, k, int(c.attached), c.n, c.volume, c.area, c.d_eq, *c.centroid.tolist(),
                  *c.velocity.tolist(), c.height] for k, c in enumerate(comps)])
        if events:
            _append(self.paths["detachments"], self.det_cols,
                    [[e.index, e.t, e.t_prev, e.volume, e.area, e.d_eq, e.n, *e.centroid.tolist(), e.period,
                      1.0 / e.period if e.period == e.period and e.period > 0 else float("nan"),
                      e.foot_radius, e.foot_growth][:len(self.det_cols)] for e in events])

    # ------------------------------------------------------------------ state and summary
    def state_dict(self) -> dict:
        return {"next_t": self.next_t, "tracker": self.tracker.state_dict(), "n_pictures": self.n_pictures}

    def summary(self) -> dict:
        ev = self.tracker.events
        out = {"detachments": len(ev)}
        if ev:
            out.update(first_t=ev[0].t, first_t_prev=ev[0].t_prev, first_volume=ev[0].volume, first_d_eq=ev[0].d_eq,
                       first_foot_radius=ev[0].foot_radius, first_foot_growth=ev[0].foot_growth,
                       mean_volume=float(np.mean([e.volume for e in ev])),
                       mean_d_eq=float(np.mean([e.d_eq for e in ev])))
        out["frequency"] = self.tracker.frequency()
        out["shed_pieces"] = self.tracker.shed
        out["reseparations"] = self.tracker.reseparated
        out["reseparation_events"] = [{"t": t, "volume": v} for t, v in self.tracker.reseparation_log]
        out["flickers"] = self.tracker.flickers
        # a separation still inside the hold when the run ends: neither a detachment nor a flicker yet
        out["pending_separations"] = [{"t": e.t, "volume": e.volume} for e, _ in self.tracker.pending]
        last = getattr(self, "_last", None)
        if last is not None:
            att = next((c for c in last[2] if c.attached), None)
            out["t_last"] = float(last[3])
            out["attached_volume_last"] = float(att.volume) if att is not None else 0.0
            out["attached_height_last"] = float(att.height) if att is not None else 0.0
            out["attached_foot_radius_last"] = float(att.foot_radius) if att is not None else float("nan")
        gf = self.tracker.growth_feet
        out["attached_foot_growth"] = float(np.median(gf)) if gf else float("nan")
        out["flow_rate"] = self.flow_rate
        out["orifice_diameter"] = self.orifice_diameter
        out["references"] = references(self.dim, self.flow_rate, self.orifice_diameter, self.sigma, self.drho, self.g)
        return out

    def summary_lines(self, s: dict | None = None) -> list[str]:
        """The end-of-run summary: detached volume, detachment time and frequency against the references."""
        s = self.summary() if s is None else s
        unit = "m^2 (per unit depth)" if self.dim == 2 else "m^3"
        mm = "mm^2" if self.dim == 2 else "mm^3"
        scale = 1e6 if self.dim == 2 else 1e9
        Q = s.get("flow_rate")
        if s["detachments"]:
            lines = [f"bubbles: {s['detachments']} detachment(s); first between t = {s['first_t_prev']:.4g} and "
                     f"{s['first_t']:.4g} s, volume {s['first_volume']:.4g} {unit} ({s['first_volume'] * scale:.3g} "
                     f"{mm}), d_eq {s['first_d_eq'] * 1e3:.3g} mm"]
            if s["detachments"] > 1:
                lines.append(f"mean detached volume {s['mean_volume']:.4g} {unit}, d_eq {s['mean_d_eq'] * 1e3:.3g} mm, "
                             f"bubbling frequency {s['frequency']:.4g} Hz")
            else:
                lines.append("bubbling frequency: needs two detachments")
        else:
            lines = ["bubbles: no detachment yet"
                     + (f" (attached bubble {s['attached_volume_last'] * scale:.3g} {mm}, "
                        f"{s['attached_height_last'] * 1e3:.3g} mm tall at t = {s['t_last']:.4g} s)"
                        if "t_last" in s else "")]
        # the foot while the bubble grew (median of the samples), not the neck at the pinch-off
        if s["detachments"]:
            foot, when = s.get("first_foot_growth", float("nan")), "while the first bubble grew (median)"
        else:
            foot, when = s.get("attached_foot_growth", float("nan")), "while the bubble grows (median so far)"
        if foot == foot and foot > 0:
            ln = f"foot of the attached bubble {when}: radius {foot * 1e3:.3g} mm"
            if s.get("orifice_diameter"):
                ln += f" (orifice {0.5 * s['orifice_diameter'] * 1e3:.3g} mm)"
            if self.dim == 3 and self.sigma > 0 and self.drho > 0 and self.g > 0:
                tate = math.pi * 2 * foot * self.sigma / (self.drho * self.g)
                ln += f"; Tate's volume with the foot's diameter {tate * scale:.3g} {mm}"
            lines.append(ln)
        if s.get("shed_pieces"):
            bound = f"fewer than {self.tracker.min_fraction:.2g} of its particles"
            if self.tracker.min_volume > 0:
                bound += f" or under {self.tracker.min_volume * scale:.3g} {mm}"
            lines.append(f"{s['shed_pieces']} small gas piece(s) left the attached bubble ({bound}: not counted "
                         f"as bubbles)")
        if s.get("flickers"):
            lines.append(f"{s['flickers']} time(s) the gas lost contact with the orifice and regained it within "
                         f"{self.tracker.hold * 1e3:.3g} ms (a flicker at the neck, not a pinch-off: not counted)")
        for p in s.get("pending_separations", []):
            lines.append(f"a piece of {p['volume'] * scale:.3g} {mm} separated at t = {p['t']:.4g} s, less than "
                         f"{self.tracker.hold * 1e3:.3g} ms before the end: not yet counted (run longer to know)")
        if s.get("reseparations"):
            lines.append(f"{s['reseparations']} time(s) a detached bubble, rejoined to the orifice's gas by a "
                         f"thread, separated again (the same bubble: not counted again)"
                         + "".join(f"; at t = {r['t']:.4g} s with {r['volume'] * scale:.3g} {mm}"
                                   for r in s.get("reseparation_events", [])))
        if Q:
            lines.append(f"flow rate {Q:.4g} {'m^2/s' if self.dim == 2 else 'm^3/s'} (lattice buffer)"
                         + (f", orifice {s['orifice_diameter'] * 1e3:.3g} mm" if s.get("orifice_diameter") else ""))
        for k, val in s["references"].items():
            ln = f"reference {k}: {val:.4g} {unit} ({val * scale:.3g} {mm}), d_eq {equivalent_diameter(val, self.dim) * 1e3:.3g} mm"
            if Q:
                ln += f", growth time V/Q {val / Q * 1e3:.3g} ms"
            if s["detachments"]:
                ln += f"; first detached / reference = {s['first_volume'] / val:.3g}"
            lines.append(ln)
        return lines

    def finish(self) -> None:
        if self.comm.rank != 0:
            return
        s = self.summary()
        lines = self.summary_lines(s)
        for ln in lines:
            self.log.info(ln)
        (self.out / "bubble_summary.txt").write_text("\n".join(lines) + "\n")
        (self.out / "bubble_summary.json").write_text(json.dumps(s, indent=1, default=float) + "\n")
        if self.plot:
            self.plot_series()
            if getattr(self, "_last", None) is not None:
                x, labels, comps, t = self._last
                self._picture(x, labels, comps, t, "bubble_last.png")

    # ------------------------------------------------------------------ plots
    def plot_series(self) -> Path | None:
        plt = _pyplot(self.log)
        if plt is None or not self.paths["bubbles"].exists():
            return None
        rows = _read(self.paths["bubbles"])
        comps = _read(self.paths["bubble_components"]) if self.paths["bubble_components"].exists() else {}
        det = _read(self.paths["detachments"]) if self.paths["detachments"].exists() else {}
        scale = 1e6 if self.dim == 2 else 1e9
        unit = "mm$^2$" if self.dim == 2 else "mm$^3$"
        fig, ax = plt.subplots(3, 1, figsize=(7, 8), sharex=True)
        t = rows["t"]
        ax[0].plot(t, rows["attached_volume"] * scale, label="attached bubble")
        ax[0].plot(t, rows["detached_volume"] * scale, label="detached bubbles (sum)")
        for k, v in references(self.dim, self.flow_rate, self.orifice_diameter, self.sigma, self.drho,
                               self.g).items():
            ax[0].axhline(v * scale, ls=":", color="k", lw=0.8)
            ax[0].text(t[0] if len(t) else 0, v * scale, " " + k, va="bottom", fontsize=7)
        ax[0].set_ylabel(f"volume [{unit}]")
        ax[0].legend(fontsize=8)
        vert = "xyz"[self.vertical]
        if comps:
            c = comps[f"c{vert}"]
            a = comps["attached"] > 0
            ax[1].scatter(comps["t"][a], c[a] * 1e3, s=3, label="attached")
            ax[1].scatter(comps["t"][~a], c[~a] * 1e3, s=3, label="detached")
            ax[1].legend(fontsize=8)
        ax[1].set_ylabel(f"centroid {vert} [mm]")
        ax[2].plot(t, rows["attached_d_eq"] * 1e3, label="attached d_eq")
        if "attached_foot_radius" in rows:
            ax[2].plot(t, 2e3 * rows["attached_foot_radius"], label="attached foot diameter")
        if det:
            ax[2].plot(det["t"], det["d_eq"] * 1e3, "o", label="detached d_eq")
            for tt in np.atleast_1d(det["t"]):
                for a_ in ax:
                    a_.axvline(tt, color="r", lw=0.6, alpha=0.5)
        ax[2].set_ylabel("d_eq [mm]")
        ax[2].set_xlabel("t [s]")
        ax[2].legend(fontsize=8)
        f = self.summary()["frequency"]
        ax[0].set_title(f"{len(np.atleast_1d(det.get('t', [])))} detachment(s)"
                        + (f", frequency {f:.3g} Hz" if f == f else ""))
        fig.tight_layout()
        path = self.out / "bubbles.png"
        fig.savefig(path, dpi=120)
        plt.close(fig)
        return path

    def _picture(self, x, labels, comps, t, name) -> None:
        """2D: the gas particles coloured by component.  3D: two side views, a slice one spacing thick
        through the attached bubble's axis (or the first component's centroid) and the projection of
        all the gas, beside a top view."""
        plt = _pyplot(self.log)
        if plt is None:
            return
        hor = 0
        colours = dict(c=labels % 10, cmap="tab10", vmin=0, vmax=9)
        if self.dim == 2:
            fig, ax = plt.subplots(figsize=(5, 6))
            axes = [ax]
            ax.scatter(x[:, hor] * 1e3, x[:, self.vertical] * 1e3, s=4, **colours)
        else:
            rest = [a for a in range(3) if a not in (hor, self.vertical)][0]
            c0 = comps[0].centroid[rest] if comps else (float(np.median(x[:, rest])) if x.size else 0.0)
            sel = np.abs(x[:, rest] - c0) <= 0.75 * self.dx
            fig, axes = plt.subplots(1, 3, figsize=(13, 5.2))
            ax = axes[0]
            ax.scatter(x[sel, hor] * 1e3, x[sel, self.vertical] * 1e3, s=14, c=labels[sel] % 10, cmap="tab10",
                       vmin=0, vmax=9)
            ax.set_title(f"slice {'xyz'[rest]} = {c0 * 1e3:.3g} mm (+- 0.75 dx)", fontsize=9)
            order = np.argsort(x[:, rest])[::-1]  # nearer particles drawn last
            axes[1].scatter(x[order, hor] * 1e3, x[order, self.vertical] * 1e3, s=10, alpha=0.35,
                            c=labels[order] % 10, cmap="tab10", vmin=0, vmax=9)
            axes[1].set_title("projection along " + "xyz"[rest], fontsize=9)
            axes[2].scatter(x[:, hor] * 1e3, x[:, rest] * 1e3, s=10, alpha=0.35, **colours)
            axes[2].set_title("top view (projection along " + "xyz"[self.vertical] + ")", fontsize=9)
            axes[2].set_xlabel(f"{'xyz'[hor]} [mm]")
            axes[2].set_ylabel(f"{'xyz'[rest]} [mm]")
            axes[2].set_aspect("equal")
        for a in axes[: 1 if self.dim == 2 else 2]:
            if isinstance(self.orifice, Box):
                lo, hi = np.asarray(self.orifice.lo) * 1e3, np.asarray(self.orifice.hi) * 1e3
                a.add_patch(plt.Rectangle((lo[hor], lo[self.vertical]), hi[hor] - lo[hor],
                                          hi[self.vertical] - lo[self.vertical], fill=False, ec="k", lw=0.8))
            elif isinstance(self.orifice, Cylinder) and self.orifice.axis == self.vertical:
                c, r = self.orifice.center * 1e3, self.orifice.radius * 1e3
                lo = max(self.orifice.lo * 1e3, a.get_ylim()[0])
                hi = min(self.orifice.hi * 1e3, a.get_ylim()[1])
                a.add_patch(plt.Rectangle((c[hor] - r, lo), 2 * r, hi - lo, fill=False, ec="k", lw=0.8))
            a.set_aspect("equal")
            a.set_xlabel(f"{'xyz'[hor]} [mm]")
            a.set_ylabel(f"{'xyz'[self.vertical]} [mm]")
        fig.suptitle(picture_title(t, comps, self.dim), fontsize=10)
        fig.tight_layout()
        fig.savefig(self.out / name, dpi=120)
        plt.close(fig)
        self.n_pictures += 1


def picture_title(t: float, comps, dim: int, largest: int = 4) -> str:
    """The title of a gas picture: time, component count, the attached volume and the `largest`
    detached volumes, whole.  (It once cut the list at 80 characters: a cut inside "$^3$" left an
    odd number of "$", and matplotlib then printed every unit's markup literally.)"""
    scale, mm = (1e6, "mm$^2$") if dim == 2 else (1e9, "mm$^3$")
    att = next((c for c in comps if c.attached), None)
    free = sorted((c.volume for c in comps if not c.attached), reverse=True)
    title = f"gas at t = {t:.4g} s: {len(comps)} component(s)"
    if att is not None:
        title += f", attached {att.volume * scale:.3g} {mm}"
    if free:
        title += "; detached " + ", ".join(f"{v * scale:.3g} {mm}" for v in free[:largest])
        if len(free) > largest:
            title += f" and {len(free) - largest} smaller"
    return title


def _vertical_base(shape, dim: int, vertical: int) -> float | None:
    """Lower bound of the orifice region along the vertical (a box, or a cylinder
    along the vertical): the level of the plate the bubble stands on."""
    if isinstance(shape, Box):
        return float(np.asarray(shape.lo)[vertical])
    if isinstance(shape, Cylinder) and dim == 3 and shape.axis == vertical:
        return float(shape.lo)
    return None


def _transverse_size(shape, dim: int, vertical: int) -> float | None:
    """Width of a box (smallest extent across the vertical) or diameter of a cylinder along the vertical."""
    if isinstance(shape, Box):
        ext = np.asarray(shape.hi, float) - np.asarray(shape.lo, float)
        return float(min(ext[a] for a in range(dim) if a != vertical))
    if isinstance(shape, (Cylinder, Sphere)):
        return 2.0 * float(shape.radius)
    return None


# --------------------------------------------------------------------------- csv helpers
def _append(path: Path, cols: list, rows: list) -> None:
    new = not path.exists()
    with open(path, "a", newline="") as fh:
        w = csv.writer(fh)
        if new:
            w.writerow(cols)
        for r in rows:
            w.writerow([f"{v:.10g}" if isinstance(v, float) else v for v in r])


def _read(path: Path) -> dict:
    """A CSV as columns of floats (empty file: {})."""
    with open(path) as fh:
        rows = list(csv.reader(fh))
    if len(rows) < 2:
        return {}
    cols = rows[0]
    data = np.array([[float(v) for v in r] for r in rows[1:]], dtype=float).reshape(-1, len(cols))
    return {c: data[:, i] for i, c in enumerate(cols)}


def _truncate_after(path: Path, t: float, step: int | None = None) -> None:
    """Drop the rows of a CSV written after the state being restarted from.

    By the 'step' column where the file has one and the step is given: the
    't' column is written with 10 significant digits (_append), so the row of
    the checkpoint's own step can read up to ~5e-10 relative later than the
    checkpoint's t and a time test alone would drop it.  Otherwise by 't',
    with a tolerance above that rounding."""
    if not path.exists():
        return
    with open(path) as fh:
        rows = list(csv.reader(fh))
    if not rows:
        return
    head = rows[0]
    if step is not None and "step" in head:
        js = head.index("step")
        keep = [head] + [r for r in rows[1:] if int(float(r[js])) <= step]
    else:
        it = head.index("t")
        keep = [head] + [r for r in rows[1:] if float(r[it]) <= t * (1 + 1e-9) + 1e-300]
    with open(path, "w", newline="") as fh:
        csv.writer(fh).writerows(keep)


def _pyplot(logger):
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        logger.warning("matplotlib is not installed: bubble plots skipped (pip install matplotlib; "
                       "the CSV files are written anyway)")
        return None
    return plt
