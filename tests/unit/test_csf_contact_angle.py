"""The csf contact angle (interface.contact_angle on the csf model, psph/physics/csf.py (1w)):
the normal of the fluid particles next to a wall turned to the set angle, measured through
colour 1, its magnitude kept; nothing changes away from walls or without the key; hashed for
restarts only where it acts.  What it does to a gas cap on a wall: tests/validation
(test_csf_contact_angle.py) and docs/validation.md, session 49."""
from __future__ import annotations

import math

import numpy as np
import pytest

from psph.config import validate
from psph.kernels.neighbours import build_neighbour_list
from psph.kernels.smoothing import get_kernel, pair_wf_into
from psph.physics import csf
from psph.run import physics_hash

H = 1.3  # (Wendland C2 at 1.3 dx, the bubble scenes' kernel; support 2.6 dx)


def _wall_and_vertical_interface(liquid_left=True, linear=False):
    """2D lattice, dx = 1: fluid rows y = 0.5 .. 9.5 over x in (-10, 10), three wall rows below
    y = 0; colour 1 on x < 0 (or x > 0), or with linear the field c = 0.5 - 0.1 x (its
    gradient -0.1 x^, towards the same side).  Returns the arrays and the list with its
    gradients."""
    xs = np.arange(-10, 10) + 0.5
    fluid = np.array([(x, y + 0.5) for y in range(10) for x in xs])
    wall = np.array([(x, -(y + 0.5)) for y in range(3) for x in xs])
    x = np.ascontiguousarray(np.vstack([fluid, wall]))
    n = len(fluid)
    kind = np.r_[np.zeros(n, np.int64), np.ones(len(wall), np.int64)]
    C = np.where((x[:, 0] < 0) == liquid_left, 1.0, 0.0)
    if linear:
        C = 0.5 - 0.1 * x[:, 0]
    C[n:] = 0.0
    vol, rho = np.ones(len(x)), np.ones(len(x))
    kid = get_kernel("wendland_c2").kid
    off, nbr = build_neighbour_list(x, len(x), len(x), 2.0 * H * 1.001)
    w, f = np.empty(len(nbr)), np.empty(len(nbr))
    pair_wf_into(kid, 2, H, x, off, nbr, len(x), w, f)
    cn = np.zeros((len(x), 2))
    csf.colour_gradient(n, off, nbr, f, x, kind, C, rho, vol, 2, cn)
    return x, n, kind, vol, off, nbr, f, cn


@pytest.mark.parametrize("theta", [30.0, 90.0, 120.0])
def test_the_normals_next_to_the_wall_take_the_angle_and_the_untruncated_magnitude(theta):
    """A linear colour field, whose gradient the truncated support next to the wall
    underestimates: the turned normal has its exact magnitude (M^-1 n: first-order
    consistent), the set angle, and the particles out of the wall's reach keep theirs."""
    x, n, kind, vol, off, nbr, f, cn = _wall_and_vertical_interface(linear=True)
    before = cn.copy()
    th = math.radians(theta)
    count = csf.contact_angle_normals(n, off, nbr, f, x, kind, vol, cn, math.cos(th), math.sin(th),
                                      csf.NORMAL_EPS / H, 2)
    inner = np.abs(x[:n, 0]) < 7.0  # (the lattice's ends, not periodic here, truncate it too)
    near = x[:n, 1] + 0.5 < 2.0 * H  # (a wall particle within the support: the rows y = 0.5, 1.5)
    assert count == near.sum() > 0
    mag0 = np.linalg.norm(before[:n], axis=1)
    mag1 = np.linalg.norm(cn[:n], axis=1)
    first = np.abs(x[:n, 1] - 0.5) < 1e-9
    assert mag0[first & inner].max() < 0.09  # (the first row's truncated gradient: 24 % short)
    np.testing.assert_allclose(mag1[near & inner], 0.1, rtol=1e-10)
    sel = near & inner
    u = cn[:n][sel] / mag1[sel, None]
    # through colour 1 (the side the gradient points to, -x): along the wall towards -x by
    # sin theta and into the wall (-y, against the wall's normal +y) by cos theta
    np.testing.assert_allclose(u[:, 0], -math.sin(th), atol=1e-12)
    np.testing.assert_allclose(u[:, 1], -math.cos(th), atol=1e-12)
    assert np.array_equal(cn[:n][~near], before[:n][~near])  # out of the wall's reach: untouched


def test_the_angle_is_measured_through_colour_1_whichever_side_it_is_on():
    x, n, kind, vol, off, nbr, f, cn = _wall_and_vertical_interface(liquid_left=False)
    th = math.radians(30.0)
    csf.contact_angle_normals(n, off, nbr, f, x, kind, vol, cn, math.cos(th), math.sin(th), csf.NORMAL_EPS / H, 2)
    u = cn[:n][(np.linalg.norm(cn[:n], axis=1) > 0) & (x[:n, 1] < 1.0)]
    u /= np.linalg.norm(u, axis=1)[:, None]
    np.testing.assert_allclose(u[:, 0], math.sin(th), atol=1e-12)  # towards colour 1 at +x
    np.testing.assert_allclose(u[:, 1], -math.cos(th), atol=1e-12)


def test_a_normal_along_the_walls_is_left_as_it_is():
    """A film parallel to the wall (colour 1 below y = 2): no direction along the wall to turn to."""
    x, n, kind, vol, off, nbr, f, cn = _wall_and_vertical_interface()
    C = np.where(x[:, 1] < 2.0, 1.0, 0.0)
    C[n:] = 0.0
    cn[:] = 0.0
    csf.colour_gradient(n, off, nbr, f, x, kind, C, np.ones(len(x)), vol, 2, cn)
    before = cn.copy()
    csf.contact_angle_normals(n, off, nbr, f, x, kind, vol, cn, 0.5, math.sqrt(0.75), csf.NORMAL_EPS / H, 2)
    mid = np.abs(x[:, 0]) < 6.0  # (the lattice's ends, not periodic here, tilt the film's normal)
    assert (np.linalg.norm(before[mid], axis=1) > 0).sum() > 0
    assert np.array_equal(cn[mid], before[mid])


def _resolved(model: str, angle, **itf):
    raw = {"dim": 2, "domain": {"lo": [0, 0], "hi": [1, 1], "periodic": [True, True]}, "time": {"end": 0.1},
           "eos": {"sound_speed": 10.0},
           "resolution": {"dx": 0.05}, "phases": {"a": {"rho0": 1.0, "mu": 0.1}, "b": {"rho0": 1.0, "mu": 0.1}},
           "interface": {"model": model, "sigma": 1.0, "liquid": "a"},
           "fluid": [{"shape": {"all": True}, "phase": "b"}]}
    if angle is not None:
        raw["interface"]["contact_angle"] = angle
    raw["interface"].update(itf)
    return validate(raw)


def test_the_key_is_hashed_only_where_it_acts():
    # diffuse reads null as the earlier default 90: the same physics, the same hash
    assert physics_hash(_resolved("diffuse", None)) == physics_hash(_resolved("diffuse", 90.0))
    assert physics_hash(_resolved("diffuse", None)) != physics_hash(_resolved("diffuse", 60.0))
    # csf: null is the earlier behaviour (no condition); any angle, 90 too, now acts
    csf_null = physics_hash(_resolved("csf", None))
    assert csf_null != physics_hash(_resolved("csf", 90.0))
    assert physics_hash(_resolved("csf", 90.0)) != physics_hash(_resolved("csf", 60.0))


def test_a_contact_angle_turns_the_zero_net_force_off_unless_asked():
    """A contact line takes a net force from the wall (csf (5z)): with an angle set, the
    curvature form's zero net force defaults to off; without one it stays on."""
    def resolved(angle, **itf):
        cfg = _resolved("csf", angle, form="curvature", **itf)
        return cfg["interface"]["zero_net_force"]

    assert resolved(None) is True
    assert resolved(60.0) is False
    assert resolved(60.0, zero_net_force=True) is True  # (asked for: kept)


def test_the_two_width_curvature_is_refused_with_a_contact_angle():
    """Its interface rows keep no wall neighbour, so (1w) would silently not act."""
    from psph.config import ConfigError

    with pytest.raises(ConfigError, match="interface.curvature_widths"):
        _resolved("csf", 60.0, form="curvature", curvature_widths=[1.5, 2.2])
