"""The csf curvature form's discrete curvature (interface.curvature_divergence,
psph/physics/csf.py (4t) against Adami et al.'s (4)).

The unit normal's gradient on a circle is tangential only, and the curvature's sum runs
over the thin layer of particles with a reliable normal, whose separations lie mostly
along the interface.  Adami's reproducing divergence (4) assumes an isotropic
neighbourhood and so reads the curvature high; (4t) divides by the separations'
tangential part and is exact for a circle or sphere however thin the layer.
"""
from __future__ import annotations

import numpy as np
import pytest

from psph.config import validate
from psph.physics import csf
from psph.validate.cases import CASES
from psph.validate.lattice_curvature import mean_curvature


def _mean_curvature(case: str, N: int, opts: dict, tangential: bool) -> float:
    """kappa R averaged over the interface (psph/validate/lattice_curvature.py)."""
    return mean_curvature(case, N, opts, tangential)


@pytest.mark.parametrize("colour", ["0", "1"])  # the sharp colour; the cases' one Shepard pass
def test_tangential_divergence_reads_a_circle_right_where_adami_reads_it_high(colour):
    """Over three resolutions: the circle's lattice staircase leaves (4t) within +-1.6 % at
    16-60 per diameter (docs/validation.md, session 46), scattered about 1 with N; (4) is
    biased high at every N, by 2.5-4.3 % (smoothed colour) and 6.7-9 % (sharp)."""
    opts = {"colour_smoothing": colour}
    tang = np.array([_mean_curvature("static_drop", N, opts, True) for N in (16, 20, 24)]) - 1.0
    adami = np.array([_mean_curvature("static_drop", N, opts, False) for N in (16, 20, 24)]) - 1.0
    assert np.abs(tang).max() < 0.02, tang
    assert abs(tang.mean()) < 0.01, tang  # no bias beyond the staircase's scatter
    assert adami.min() > 0.02, adami


def test_tangential_divergence_reads_a_sphere_right():
    tang = _mean_curvature("static_drop_3d", 12, {"colour_smoothing": "0"}, True)
    adami = _mean_curvature("static_drop_3d", 12, {"colour_smoothing": "0"}, False)
    assert abs(tang / 2.0 - 1.0) < 0.015, tang  # kappa = 2 / R
    assert adami / 2.0 - 1.0 > 0.02, adami


def test_curvature_divergence_is_hashed_where_it_acts():
    """A checkpoint of an earlier version (no key) restarts where the physics did not change:
    every stress-form run; a curvature-form run (Adami's divergence) is refused by the new
    default and restarts with curvature_divergence: adami."""
    from psph.run import physics_hash

    from .interface_hash import hash_without

    sts = validate(CASES["static_drop"].build(12, {"end": 1.0, "form": "stress"}))
    assert physics_hash(sts) == hash_without(sts, "curvature_divergence")
    cur = validate(CASES["static_drop"].build(12, {"end": 1.0, "form": "curvature"}))
    assert cur["interface"]["curvature_divergence"] == "tangential"
    adami = validate(CASES["static_drop"].build(12, {"end": 1.0, "form": "curvature",
                                                     "curvature_divergence": "adami"}))
    assert physics_hash(cur) != hash_without(cur, "curvature_divergence")
    assert physics_hash(adami) == hash_without(cur, "curvature_divergence")


def test_neighbours_along_the_normal_fall_back_to_adamis_divergence():
    """(4t)'s tangential sum vanishes where every neighbour lies along i's normal (a tip, a
    neck); its denominator is then held at the isotropic share (d - 1)/d of the full sum,
    where (4t) equals (4): a finite curvature, Adami's, not a spike."""
    x = np.array([[0.0, 0.0], [1.0, 0.0], [-1.0, 0.0]])
    cn = np.array([[10.0, 0.0], [10.0, 3.0], [10.0, -1.0]])  # normals along x, tilted apart
    offsets = np.array([0, 2, 2, 2])
    nbr = np.array([1, 2])
    f = np.array([-0.5, -0.5])  # grad_i W_ij = F_ij x_ij, F < 0
    kind = np.zeros(3, dtype=np.int64)
    rho, vol = np.ones(3), np.ones(3)
    out = {}
    for tangential in (True, False):
        kappa, acc = np.zeros(3), np.zeros((3, 2))
        csf.curvature_force(1, offsets, nbr, f, x, kind, rho, vol, cn, 1.0, 0.01, 2, acc, kappa, tangential)
        out[tangential] = kappa[0]
    assert np.isfinite(out[True]) and out[False] != 0.0
    assert out[True] == pytest.approx(out[False], rel=1e-12)
