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
from psph.parallel.comm import serial
from psph.physics import csf
from psph.simulation import Simulation
from psph.solver import pair_wf_into
from psph.validate.cases import CASES


def _mean_curvature(case: str, N: int, opts: dict, tangential: bool) -> float:
    """kappa R, the curvature averaged over the interface (weights V_i |n_i|, the
    particles' share of its area) times the drop's radius, on the case's lattice after
    one step (the colour gradient n is the solver's own)."""
    sim = Simulation(validate(CASES[case].build(N, {"end": 1.0, "form": "curvature", **opts})), serial())
    sim.advance(sim.t + 1e-9)  # one step: n current on real and ghost particles
    P, S, m = sim.P, sim.solver, sim.model
    S.begin_step(P, rebuild=True)
    A, n = P.arrays, P.n_real
    w, f = np.empty(S.nbr.shape[0]), np.empty(S.nbr.shape[0])
    pair_wf_into(m.kid, m.dim, m.h, A["x"], S.offsets, S.nbr, n, w, f)
    kappa, acc = np.zeros(n), np.zeros((n, m.dim))
    eps_n = csf.NORMAL_EPS / m.h
    csf.curvature_force(n, S.offsets, S.nbr, f, A["x"], A["kind"], A["rho"], A["vol"], A["cn"], 1.0, eps_n,
                        m.dim, acc, kappa, tangential)
    nn = np.sqrt((A["cn"][:n] ** 2).sum(axis=1))
    rel = (A["kind"][:n] == 0) & (nn > eps_n)
    wgt = A["vol"][:n][rel] * nn[rel]
    return float((wgt * kappa[rel]).sum() / wgt.sum()) * 0.25  # both static drops have R = 0.25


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
