"""The csf curvature form's zero net force (interface.zero_net_force, psph/physics/csf.py (5z)).

The curvature form is a body force, sigma kappa_i n_i / rho_i: on a drop placed off the
lattice's symmetry centre the discrete curvature errors leave a net force, and in a
periodic box (nothing else to take momentum) the whole fluid starts to move.  With the
correction the total momentum stays at round-off.
"""
from __future__ import annotations

import numpy as np
import pytest

from psph.config import ConfigError, validate
from psph.parallel.comm import serial
from psph.simulation import Simulation
from psph.validate.cases import CASES

STEPS = 60


def _off_centre_drop(opts: dict) -> dict:
    raw = CASES["static_drop"].build(12, {"end": 1.0, "form": "curvature", **opts})
    # the case's drop sits on the lattice's symmetry centre (0.5, 0.5); move it by a
    # fraction of a spacing in both directions (dx = 1/24)
    circle = {"circle": {"center": [0.5 + 0.013, 0.5 + 0.007], "radius": 0.25}}
    raw["fluid"][0]["shape"] = {"difference": [{"all": True}, circle]}
    raw["fluid"][1]["shape"] = circle
    return raw


def _momentum(opts: dict):
    """max |sum m v| over the components, and M v_rms (the flow's own momentum scale)."""
    sim = Simulation(validate(_off_centre_drop(opts)), serial())
    for _ in range(STEPS):
        sim.advance(1.0)
    P = sim.P
    m, v = P.real("m"), P.real("v")
    mom = (m[:, None] * v).sum(axis=0)
    scale = float(m.sum() * np.sqrt((v ** 2).sum(axis=1).mean()))
    return float(np.abs(mom).max()), scale


def test_off_centre_drop_is_propelled_without_and_not_with_the_correction():
    p_off, scale_off = _momentum({"zero_net_force": "0"})
    p_on, scale_on = _momentum({})  # the default with the curvature form
    assert scale_off > 0.0 and scale_on > 0.0
    # the uncorrected body force moves the box: a share of the flow's own momentum scale
    assert p_off > 1e-3 * scale_off, (p_off, scale_off)
    # corrected: round-off only
    assert p_on < 1e-12 * scale_on, (p_on, scale_on)


def test_zero_net_force_is_refused_with_the_csf_stress_form_and_ignored_by_diffuse():
    raw = CASES["static_drop"].build(12, {"end": 1.0, "form": "stress", "zero_net_force": "1"})
    with pytest.raises(ConfigError, match="zero_net_force"):
        validate(raw)
    # the diffuse model ignores it (as it does colour_smoothing), so that one scene file
    # runs with either model
    raw = CASES["static_drop"].build(12, {"end": 1.0, "model": "diffuse", "zero_net_force": "1"})
    assert validate(raw)["interface"]["zero_net_force"] is False


def test_zero_net_force_defaults_on_with_the_curvature_form_only():
    cur = validate(CASES["static_drop"].build(12, {"end": 1.0, "form": "curvature"}))
    sts = validate(CASES["static_drop"].build(12, {"end": 1.0, "form": "stress"}))
    assert cur["interface"]["zero_net_force"] is True
    assert sts["interface"]["zero_net_force"] is False


def test_zero_net_force_is_hashed_where_it_acts():
    """A checkpoint of an earlier version (no key) restarts where the physics did not change:
    every stress-form run; an uncorrected curvature-form run is refused by the new default
    and restarts with zero_net_force: false."""
    from psph.run import physics_hash

    from .interface_hash import hash_without

    sts = validate(CASES["static_drop"].build(12, {"end": 1.0, "form": "stress"}))
    assert physics_hash(sts) == hash_without(sts, "zero_net_force")
    cur = validate(CASES["static_drop"].build(12, {"end": 1.0, "form": "curvature"}))
    free = validate(CASES["static_drop"].build(12, {"end": 1.0, "form": "curvature", "zero_net_force": "0"}))
    assert physics_hash(cur) != hash_without(cur, "zero_net_force")
    assert physics_hash(free) == hash_without(cur, "zero_net_force")
