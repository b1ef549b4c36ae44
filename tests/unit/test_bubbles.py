"""Bubble diagnostics (psph/diagnostics/bubbles.py) on synthetic particle sets:
components, volumes, perimeters and surface areas against the geometry, and
detachment events and the bubbling frequency on a synthetic sequence."""
from __future__ import annotations

import copy
import csv
import math

import numpy as np
import pytest
from mpi4py import MPI

from psph.config import ConfigError, validate
from psph.diagnostics.bubbles import (Detachment, DetachmentTracker, connected_components, equivalent_diameter,
                                      measure, references)
from psph.geometry import Box, lattice

DX = 1.0e-4
H = 1.3 * DX


def disc(center, radius, dx=DX, dim=2):
    lo = np.asarray(center) - radius - dx
    hi = np.asarray(center) + radius + dx
    # the lattice of the whole picture, so that discs share one lattice
    pts = lattice(np.zeros(dim), np.full(dim, 0.02), dx)
    pts = pts[np.all((pts >= lo) & (pts <= hi), axis=1)]
    return pts[((pts - np.asarray(center)) ** 2).sum(axis=1) <= radius ** 2]


def components(x, gid=None, orifice=None, min_particles=1):
    vol = np.full(x.shape[0], DX ** x.shape[1])
    labels = connected_components(x, 1.5 * DX)
    att = orifice.contains(x) if orifice is not None else None
    gid = np.arange(x.shape[0]) if gid is None else gid
    return labels, measure(x, vol, np.zeros_like(x), gid, labels, DX, H, vertical=-1, attached_mask=att,
                           min_particles=min_particles)


def test_two_separated_discs_are_two_components_with_their_areas():
    r1, r2 = 2.0e-3, 1.2e-3
    a, b = disc([0.004, 0.004], r1), disc([0.009, 0.006], r2)
    x = np.concatenate([a, b])
    labels, comps = components(x)
    assert labels.max() + 1 == 2
    assert np.array_equal(np.unique(labels[: len(a)]), [0]) and np.array_equal(np.unique(labels[len(a):]), [1])
    comps.sort(key=lambda c: -c.volume)
    for c, r, pts in zip(comps, (r1, r2), (a, b)):
        assert c.n == len(pts)
        assert math.isclose(c.volume, len(pts) * DX ** 2, rel_tol=1e-12)
        assert math.isclose(c.volume, math.pi * r * r, rel_tol=0.03)  # lattice disc against the circle
        assert math.isclose(c.d_eq, 2 * r, rel_tol=0.015)
        # perimeter of the circle of the same area (the lattice's own boundary is that circle's, to O(dx))
        assert math.isclose(c.area, 2 * math.sqrt(math.pi * c.volume), rel_tol=0.03)
        assert np.allclose(c.centroid, pts.mean(axis=0), atol=1e-12)


def test_linking_length():
    line = np.zeros((20, 2))
    line[:, 0] = np.arange(20) * 1.4 * DX
    assert connected_components(line, 1.5 * DX).max() == 0
    line[10:, 0] += 0.2 * DX  # one gap of 1.6 dx
    lab = connected_components(line, 1.5 * DX)
    assert lab.max() == 1 and np.all(lab[:10] == 0) and np.all(lab[10:] == 1)
    assert connected_components(np.zeros((0, 2)), DX).size == 0


def test_sphere_volume_and_surface_area_in_3d():
    dx = 2.0e-4
    pts = lattice(np.zeros(3), np.full(3, 0.006), dx)
    R = 2.0e-3
    x = pts[((pts - 0.003) ** 2).sum(axis=1) <= R * R]
    labels = connected_components(x, 1.5 * dx)
    (c,) = measure(x, np.full(len(x), dx ** 3), None, np.arange(len(x)), labels, dx, 1.3 * dx)
    assert math.isclose(c.volume, 4 / 3 * math.pi * R ** 3, rel_tol=0.03)
    assert math.isclose(c.d_eq, 2 * R, rel_tol=0.01)
    assert math.isclose(c.area, math.pi ** (1 / 3) * (6 * c.volume) ** (2 / 3), rel_tol=0.04)


def test_min_particles_drops_small_components():
    x = np.concatenate([disc([0.004, 0.004], 1e-3), np.array([[0.015, 0.015], [0.01, 0.0155]])])
    _, comps = components(x, min_particles=3)
    assert len(comps) == 1


def test_detachment_events_and_frequency_on_a_synthetic_sequence():
    """A bubble grows at the orifice, pinches off (its upper part rises, the lower part
    stays), the next one grows from the remainder and pinches off too: two events, the
    detached volumes, and the period between them.  Particles keep their ids as they move."""
    orifice = Box(np.array([0.0085, 0.0]), np.array([0.0115, 0.0003]))
    next_id = [0]

    def new_ids(n):
        out = np.arange(next_id[0], next_id[0] + n)
        next_id[0] += n
        return out

    def grow(x, gid, center, radius):
        """The bubble (x, gid) grown into a disc: old particles kept, new ones added."""
        d = disc(center, radius)
        key = {tuple(np.floor(p / DX).astype(int)) for p in x}
        add = np.array([p for p in d if tuple(np.floor(p / DX).astype(int)) not in key]).reshape(-1, 2)
        return np.concatenate([x, add]), np.concatenate([gid, new_ids(len(add))])

    def pinch(x, gid, cut, lift):
        """Split at height `cut`: the upper part rises by `lift`, the lower stays."""
        up = x[:, 1] >= cut
        low = x[:, 1] < cut - 1.5 * DX
        return (x[up] + [0.0, lift], gid[up]), (x[low], gid[low])

    tracker = DetachmentTracker()
    events = []

    def sample(t, *bubbles):
        x = np.concatenate([b[0] for b in bubbles])
        gid = np.concatenate([b[1] for b in bubbles])
        _, comps = components(x, gid=gid, orifice=orifice)
        assert sum(c.attached for c in comps) == 1  # the part at the orifice is attached in every frame
        events.extend(tracker.update(t, comps))

    a = (disc((0.010, 0.0010), 1.0e-3), None)
    a = (a[0], new_ids(len(a[0])))
    sample(0.001, a)
    a = grow(*a, (0.010, 0.0018), 1.8e-3)
    sample(0.002, a)
    d1, a = pinch(*a, 0.0006, 5e-4)
    sample(0.003, d1, a)
    d1 = (d1[0] + [0.0, 2e-3], d1[1])
    a = grow(*a, (0.010, 0.0012), 1.2e-3)
    sample(0.004, d1, a)
    d2, a = pinch(*a, 0.0006, 5e-4)
    d1 = (d1[0] + [0.0, 2e-3], d1[1])
    sample(0.005, d1, d2, a)
    sample(0.006, (d1[0] + [0.0, 1e-3], d1[1]), (d2[0] + [0.0, 1e-3], d2[1]), a)

    assert [e.t for e in events] == [0.003, 0.005]
    first, second = events
    assert first.n == len(d1[0]) and math.isclose(first.volume, len(d1[0]) * DX ** 2)
    assert second.n == len(d2[0]) and math.isclose(second.volume, len(d2[0]) * DX ** 2)
    assert math.isclose(first.d_eq, equivalent_diameter(first.volume, 2))
    assert first.t_prev == 0.002 and math.isnan(first.period)
    assert math.isclose(second.period, 0.002)
    assert math.isclose(tracker.frequency(), 1 / 0.002)
    assert math.isclose(first.centroid[1], d1[0][:, 1].mean() - 4e-3, rel_tol=1e-9)
    # the tracker state survives a checkpoint (JSON round trip)
    import json

    again = DetachmentTracker()
    again.load_state(json.loads(json.dumps(tracker.state_dict())))
    assert [e.t for e in again.events] == [0.003, 0.005]
    assert np.array_equal(again.prev_attached, tracker.prev_attached)


def test_foot_radius_of_a_hemisphere_and_a_bubble_on_a_wide_foot():
    """The foot radius is the equivalent radius of the attached bubble's layer on the
    orifice region's base: a hemisphere standing on the plate (z >= 0) has its own
    radius there, whatever the orifice's; a detached component has none."""
    dx = 1.0e-4
    pts = lattice(np.zeros(3), np.full(3, 0.006), dx)
    c = np.array([0.003, 0.003, 0.0])
    for R in (1.0e-3, 2.0e-3):
        hemi = pts[(((pts - c) ** 2).sum(axis=1) <= R * R) & (pts[:, 2] >= 0.0)]
        above = hemi + [0.0, 0.0, 3 * R]  # the same hemisphere, lifted off the plate
        x = np.concatenate([hemi, above])
        labels = connected_components(x, 1.5 * dx)
        orifice_box = Box(np.array([0.0025, 0.0025, 0.0]), np.array([0.0035, 0.0035, 5e-4]))
        comps = measure(x, np.full(len(x), dx ** 3), None, np.arange(len(x)), labels, dx, 1.3 * dx,
                        vertical=2, attached_mask=orifice_box.contains(x), area=False, foot_base=0.0)
        att = [k for k in comps if k.attached]
        det = [k for k in comps if not k.attached]
        assert len(att) == 1 and len(det) == 1
        assert math.isclose(att[0].foot_radius, R, rel_tol=0.03)
        assert math.isnan(det[0].foot_radius)
    # 2D: the half-width of the layer
    d = disc((0.005, 0.0), 1.2e-3)
    d = d[d[:, 1] >= 0.0]
    labels = connected_components(d, 1.5 * DX)
    (k,) = measure(d, np.full(len(d), DX ** 2), None, np.arange(len(d)), labels, DX, H,
                   attached_mask=np.ones(len(d), bool), area=False, foot_base=0.0)
    assert math.isclose(k.foot_radius, 1.2e-3, rel_tol=0.05)


def test_a_detachment_records_the_foot_before_it():
    orifice = Box(np.array([0.0085, 0.0]), np.array([0.0115, 0.0003]))
    bubble = disc((0.010, 0.0012), 1.5e-3)  # cut by the plate y = 0: a foot of ~0.9 mm half-width
    bubble = bubble[bubble[:, 1] >= 0.0]
    gid = np.arange(len(bubble))
    tracker = DetachmentTracker()

    def comps_of(x, g):
        labels = connected_components(x, 1.5 * DX)
        return measure(x, np.full(len(x), DX ** 2), None, g, labels, DX, H, attached_mask=orifice.contains(x),
                       area=False, foot_base=0.0)

    first = comps_of(bubble, gid)
    assert tracker.update(0.001, first) == []
    foot = first[0].foot_radius
    assert math.isclose(foot, math.sqrt(1.5 ** 2 - 1.15 ** 2) * 1e-3, abs_tol=DX)
    up = bubble[:, 1] >= 0.0010
    low = bubble[:, 1] < 0.0010 - 1.5 * DX
    x = np.concatenate([bubble[up] + [0.0, 1e-3], bubble[low]])
    (ev,) = tracker.update(0.002, comps_of(x, np.concatenate([gid[up], gid[low]])))
    assert ev.foot_radius == foot
    assert ev.foot_growth == foot  # the median of the one sample of growth
    assert tracker.growth_feet == [tracker.prev_foot]  # a new growth begins with the remainder's foot
    import json

    again = DetachmentTracker()
    again.load_state(json.loads(json.dumps(tracker.state_dict())))
    assert again.events[0].foot_radius == foot


def bubble_on_orifice():
    """A 2D bubble standing on the orifice box (cut by the plate y = 0), its ids, and the
    masks of its upper part (y >= 1.2 mm) and of what stays below a gap of 1.5 spacings."""
    orifice = Box(np.array([0.0085, 0.0]), np.array([0.0115, 0.0003]))
    bubble = disc((0.010, 0.0016), 1.5e-3)
    bubble = bubble[bubble[:, 1] >= 0.0]
    up = bubble[:, 1] >= 0.0012
    low = bubble[:, 1] < 0.0012 - 1.5 * DX
    return orifice, bubble, np.arange(len(bubble)), up, low


def test_a_bubble_rejoined_by_a_thread_and_separating_again_is_not_a_new_bubble():
    """After its pinch-off a bubble can be joined to the orifice's gas again by a thread
    of single gas particles (single linkage), then separate once more: the same bubble,
    counted once.  The next bubble, made of new gas, is a new event."""
    orifice, bubble, gid, up, low = bubble_on_orifice()
    top, top_id = bubble[up] + [0.0, 1.0e-3], gid[up]
    base, base_id = bubble[low], gid[low]
    thread = np.array([[0.010, y] for y in np.arange(0.0012 - 1.5 * DX, 0.0022 + 0.5 * DX, DX)])
    thread_id = 10_000 + np.arange(len(thread))
    tracker = DetachmentTracker(min_fraction=0.2)

    def sample(t, parts):
        x = np.concatenate([p[0] for p in parts])
        g = np.concatenate([p[1] for p in parts])
        _, comps = components(x, gid=g, orifice=orifice)
        return tracker.update(t, comps)

    assert sample(0.001, [(bubble, gid)]) == []
    (first,) = sample(0.002, [(top, top_id), (base, base_id)])
    joined = sample(0.003, [(top, top_id), (base, base_id), (thread, thread_id)])  # one component again
    assert joined == [] and len(tracker.events) == 1
    assert sample(0.004, [(top + [0.0, 5e-4], top_id), (base, base_id)]) == []  # separates again
    assert len(tracker.events) == 1 and tracker.reseparated == 1
    # the volume that leaves the second time is recorded (what finally rises away)
    (t_again, v_again), = tracker.reseparation_log
    _, comps_again = components(np.concatenate([top + [0.0, 5e-4], base]), gid=np.concatenate([top_id, base_id]),
                                orifice=orifice)
    assert t_again == 0.004 and v_again == pytest.approx(max(c.volume for c in comps_again if not c.attached))
    # a new bubble of fresh gas grows and leaves: the second event
    fresh = disc((0.010, 0.0016), 1.5e-3)
    fresh = fresh[fresh[:, 1] >= 0.0]
    fresh_id = 20_000 + np.arange(len(fresh))
    far = (top + [0.0, 6e-3], top_id)
    assert sample(0.005, [far, (fresh, fresh_id)]) == []
    f_up = fresh[:, 1] >= 0.0012
    f_low = fresh[:, 1] < 0.0012 - 1.5 * DX
    (second,) = sample(0.006, [far, (fresh[f_up] + [0.0, 1e-3], fresh_id[f_up]), (fresh[f_low], fresh_id[f_low])])
    assert second.index == 1 and math.isclose(second.period, 0.004)
    import json

    again = DetachmentTracker()
    again.load_state(json.loads(json.dumps(tracker.state_dict())))
    assert again.reseparated == 1 and [len(r) for r in again.released] == [len(r) for r in tracker.released]
    assert again.reseparation_log == tracker.reseparation_log


def test_a_separation_shorter_than_the_hold_is_a_flicker_not_a_detachment():
    """min_separation_time: gas that loses contact with the orifice for one sample and is
    joined again (the neck at the orifice, session 9) is a flicker; a piece that stays
    apart for the hold is a detachment, dated at its first separate sample."""
    orifice, bubble, gid, up, low = bubble_on_orifice()
    split = (np.concatenate([bubble[up] + [0.0, 1.0e-3], bubble[low]]), np.concatenate([gid[up], gid[low]]))
    joined = (bubble, gid)
    far = (np.concatenate([bubble[up] + [0.0, 3.0e-3], bubble[low]]), np.concatenate([gid[up], gid[low]]))

    def run(tracker, frames):
        got = []
        for k, (x, g) in enumerate(frames):
            got += tracker.update(0.001 * (k + 1), components(x, gid=g, orifice=orifice)[1])
        return got

    flicker = DetachmentTracker(min_fraction=0.2, hold=0.002)
    assert run(flicker, [joined, split, joined, joined]) == [] and flicker.flickers == 1
    assert len(run(DetachmentTracker(min_fraction=0.2), [joined, split, joined])) == 1  # no hold: counted
    held = DetachmentTracker(min_fraction=0.2, hold=0.002)
    events = run(held, [joined, split, far, far])
    assert len(events) == 1 and events[0].t == 0.002 and held.flickers == 0 and events[0].index == 0
    import json

    again = DetachmentTracker(hold=0.002)
    pend = DetachmentTracker(min_fraction=0.2, hold=0.002)
    run(pend, [joined, split])
    again.load_state(json.loads(json.dumps(pend.state_dict())))
    assert len(again.pending) == 1 and again.pending[0][0].t == 0.002



def test_the_summary_names_a_separation_still_inside_the_hold(tmp_path):
    """A run that ends while a piece is apart for less than min_separation_time says so
    in its summary instead of dropping it silently."""
    from psph.parallel.comm import Comm
    from psph.run import Runner

    cfg = validate(blob_scene(tmp_path))
    r = Runner(cfg, Comm(MPI.COMM_SELF), max_steps=1)
    assert r.run() == 0
    mon = r.bubbles
    assert not any("not yet counted" in ln for ln in mon.summary_lines())
    mon.tracker.hold = 1.0e-3
    mon.tracker.pending = [(Detachment(index=-1, t=0.0123, t_prev=0.0122, volume=7.0e-8, area=0.0, d_eq=0.0,
                                       centroid=np.zeros(2), n=10, period=float("nan")), np.arange(10))]
    lines = mon.summary_lines()
    assert any("separated at t = 0.0123 s" in ln and "not yet counted" in ln for ln in lines)


def test_a_detached_piece_under_the_volume_bound_is_shed():
    """min_detached_volume: a piece holding enough of a small attached bubble's particles
    but under the bound (the start-up pinch-off at a low flow rate) is shed."""
    orifice, bubble, gid, up, low = bubble_on_orifice()
    split = np.concatenate([bubble[up] + [0.0, 1.0e-3], bubble[low]])
    g2 = np.concatenate([gid[up], gid[low]])
    v_piece = up.sum() * DX ** 2
    for bound, n_events in ((0.0, 1), (0.99 * v_piece, 1), (1.01 * v_piece, 0)):
        tracker = DetachmentTracker(min_fraction=0.2, min_volume=bound)
        tracker.update(0.001, components(bubble, gid=gid, orifice=orifice)[1])
        events = tracker.update(0.002, components(split, gid=g2, orifice=orifice)[1])
        assert len(events) == n_events and tracker.shed == 1 - n_events


def test_a_small_piece_shed_by_the_bubble_is_not_a_detachment():
    """Gas particles that leave the attached bubble as a small cluster (the noisy gas
    of a 1000:1 interface sheds such pieces) are counted as shed, not as a detached
    bubble; a piece holding more than min_fraction of the bubble is a detachment."""
    orifice = Box(np.array([0.0085, 0.0]), np.array([0.0115, 0.0003]))
    bubble = disc((0.010, 0.0016), 1.5e-3)
    gid = np.arange(len(bubble))
    far = np.array([0.003, 0.0016])
    # three particles of the bubble's rim moved away from it
    rim = np.argsort(-bubble[:, 0])[:3]
    shed = bubble.copy()
    shed[rim] = far + np.array([[0.0, 0.0], [DX, 0.0], [0.0, DX]])
    tracker = DetachmentTracker(min_fraction=0.2)
    _, c0 = components(bubble, gid=gid, orifice=orifice)
    assert tracker.update(0.001, c0) == []
    _, c1 = components(shed, gid=gid, orifice=orifice)
    assert len(c1) == 2
    assert tracker.update(0.002, c1) == [] and tracker.shed == 1
    # the old rule (no minimum) would have called those three particles a bubble
    assert len(DetachmentTracker().update(0.002, c1)) == 0  # fresh tracker: nothing attached before
    legacy = DetachmentTracker()
    legacy.update(0.001, c0)
    assert [e.n for e in legacy.update(0.002, c1)] == [3]
    # the upper half of the bubble leaving is a detachment under the same rule
    up = bubble[:, 1] >= 0.0016
    split = bubble.copy()
    split[up] += [0.0, 1.0e-3]
    again = DetachmentTracker(min_fraction=0.2)
    again.update(0.001, c0)
    _, c2 = components(split, gid=gid, orifice=orifice)
    ev = again.update(0.002, c2)
    assert [e.n for e in ev] == [int(up.sum())] and again.shed == 0
    # the shed count survives a checkpoint (JSON round trip)
    import json

    back = DetachmentTracker(0.2)
    back.load_state(json.loads(json.dumps(tracker.state_dict())))
    assert back.shed == 1 and back.events == []


def test_references():
    ref = references(3, 1.667e-6, 2e-3, 0.072, 999.0, 9.81)
    assert math.isclose(ref["Davidson-Schueler volume"], 40.8e-9, rel_tol=0.01)  # VALIDATION.md: 40.8 mm^3
    assert math.isclose(ref["Tate volume"], 46.1e-9, rel_tol=0.02)
    assert math.isclose(references(2, None, None, 0.072, 999.0, 9.81)["2D quasi-static area"], 14.7e-6,
                        rel_tol=0.01)


# ----------------------------------------------------------------------------- the run-time monitor
def blob_scene(tmp_path) -> dict:
    return {
        "name": "blob", "dim": 2,
        "domain": {"lo": [0.0, 0.0], "hi": [0.004, 0.004], "periodic": [True, True]},
        "resolution": {"dx": 1.0e-4},
        "phases": {"water": {"rho0": 1000.0, "mu": 1e-3}, "air": {"rho0": 1.0, "mu": 1.8e-5}},
        "eos": {"sound_speed": 2.0, "background_pressure": 100.0},
        "interface": {"model": "csf", "sigma": 0.072, "liquid": "water"},
        "fluid": [{"shape": {"difference": [{"all": True}, {"circle": {"center": [0.002, 0.002], "radius": 8e-4}},
                                            {"circle": {"center": [0.0007, 0.0007], "radius": 4e-4}}]},
                   "phase": "water"},
                  {"shape": {"all": True}, "phase": "air"}],
        "diagnostics": {"bubbles": {"enabled": True, "orifice": {"box": {"lo": [0.0017, 0.0017],
                                                                          "hi": [0.0023, 0.0023]}},
                                    "every": 1e-9}},  # below dt: every step
        "time": {"end": 1.0},
        "output": {"dir": str(tmp_path / "out")},
    }


def test_monitor_writes_csv_and_plots(tmp_path):
    from psph.parallel.comm import Comm
    from psph.run import Runner

    cfg = validate(blob_scene(tmp_path))
    assert cfg["diagnostics"]["bubbles"]["phase"] == "air"  # the phase that is not interface.liquid
    r = Runner(cfg, Comm(MPI.COMM_SELF), max_steps=3)
    assert r.run() == 0
    out = tmp_path / "out"
    rows = list(csv.DictReader(open(out / "bubbles.csv")))
    assert len(rows) == 4  # t = 0 and after each of the 3 steps
    first = rows[0]
    assert int(first["n_components"]) == 2 and int(first["attached"]) == 1
    pts = lattice(np.zeros(2), np.full(2, 0.004), 1e-4)
    n_disc = int((((pts - 0.002) ** 2).sum(axis=1) <= 8e-4 ** 2).sum())
    assert int(first["attached_n"]) == n_disc
    assert math.isclose(float(first["attached_volume"]), n_disc * 1e-8, rel_tol=1e-9)  # m / rho0 at t = 0
    assert math.isclose(float(first["attached_volume"]), math.pi * 8e-4 ** 2, rel_tol=0.05)
    comps = list(csv.DictReader(open(out / "bubble_components.csv")))
    assert len(comps) == 8 and {c["attached"] for c in comps} == {"0", "1"}
    assert (out / "bubbles.png").exists() and (out / "bubble_last.png").exists()
    assert not (out / "detachments.csv").exists()  # nothing detached
    # the foot: the attached disc's layer on the orifice box's base (y in [1.7, 1.8) mm,
    # lattice row y = 1.75 mm: the chord of the r = 0.8 mm disc 0.25 mm below its centre)
    assert math.isclose(float(first["attached_foot_radius"]), math.sqrt(0.8 ** 2 - 0.25 ** 2) * 1e-3, abs_tol=1e-4)
    # the summary's foot: the median over the samples
    med = float(np.median([float(r["attached_foot_radius"]) for r in rows]))
    summary = (out / "bubble_summary.txt").read_text()
    assert f"foot of the attached bubble while the bubble grows (median so far): radius {med * 1e3:.3g} mm" in summary


def test_restart_keeps_the_older_columns_of_bubbles_csv(tmp_path):
    """A restart continuing a bubbles.csv written before the foot-radius column went
    on writing the old columns only (one table)."""
    from psph.parallel.comm import Comm
    from psph.run import Runner

    cfg = validate(blob_scene(tmp_path))
    assert Runner(cfg, Comm(MPI.COMM_SELF), max_steps=2).run() == 0
    out = tmp_path / "out"
    path = out / "bubbles.csv"
    rows = list(csv.reader(open(path)))
    assert rows[0][-1] == "attached_foot_radius"
    with open(path, "w", newline="") as fh:  # as an older version wrote it
        csv.writer(fh).writerows([r[:-1] for r in rows])
    cfg2 = copy.deepcopy(cfg)
    r = Runner(cfg2, Comm(MPI.COMM_SELF), max_steps=4, restart="latest")
    assert r.run() == 0
    rows = list(csv.reader(open(path)))
    assert rows[0][-1] == "n_detachments"
    assert len(rows) > 3 and all(len(r) == len(rows[0]) for r in rows)


def test_bubbles_config_errors(tmp_path):
    raw = blob_scene(tmp_path)
    raw["diagnostics"]["bubbles"]["phase"] = "steam"
    with pytest.raises(ConfigError) as e:
        validate(copy.deepcopy(raw))
    assert e.value.key == "diagnostics.bubbles.phase"
    raw["diagnostics"]["bubbles"]["phase"] = None
    raw["diagnostics"]["bubbles"]["region"] = {"box": {"lo": [0, 0]}}
    with pytest.raises(ConfigError) as e:
        validate(raw)
    assert e.value.key.startswith("diagnostics.bubbles.region")


def test_picture_title_keeps_whole_units_and_the_largest_pieces():
    """The gas picture's title: the attached volume and the four largest detached ones, each with
    its whole unit (an even number of "$": a cut inside "$^3$" made matplotlib print the markup)."""
    from psph.diagnostics.bubbles import Component, picture_title

    def comp(volume, attached):
        return Component(label=0, n=1, volume=volume, area=0.0, d_eq=0.0, centroid=np.zeros(3),
                         velocity=np.zeros(3), height=0.0, attached=attached, gids=np.zeros(1, dtype=np.int64))

    comps = [comp(8.93e-9, True)] + [comp(v * 1e-9, False) for v in (0.875, 86.6, 0.388, 0.365, 0.61, 0.616, 1.2)]
    title = picture_title(0.134, comps, 3)
    assert title.count("$") % 2 == 0
    assert "attached 8.93 mm$^3$" in title
    assert "detached 86.6 mm$^3$, 1.2 mm$^3$, 0.875 mm$^3$, 0.616 mm$^3$ and 3 smaller" in title
    assert "0.365" not in title
    assert picture_title(0.01, [comp(4e-6, False)], 2).endswith("detached 4 mm$^2$")
