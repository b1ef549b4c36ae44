"""The csf curvature form's discrete curvature on a static drop's lattice (a static measure).

`mean_curvature` lays a validation case's drop (static_drop, static_drop_3d: R = 0.25) on its
lattice, takes one step so that the colour gradient n is the solver's own on real and ghost
particles, evaluates psph/physics/csf.py's curvature (Adami et al.'s divergence (4), or the
tangential one (4t)), and returns kappa R averaged over the interface with the weights
V_i |n_i| (each particle's share of the interface's area), over the particles whose normal
is reliable (|n| > NORMAL_EPS / h).  The exact value is d - 1: 1 for a circle, 2 for a sphere.
docs/validation.md, Session 46 §1; scripts/lattice_curvature.py prints the table.
"""
from __future__ import annotations

import numpy as np

from ..config import validate
from ..parallel.comm import serial
from ..physics import csf
from ..simulation import Simulation
from ..solver import pair_wf_into

RADIUS = 0.25  # both static drops' radius (cases.py)


def mean_curvature(case: str, N: int, opts: dict, tangential: bool) -> float:
    """Interface-weighted mean of kappa R on `case`'s lattice at N per diameter."""
    from .cases import CASES  # cases imports the two-phase modules, which import this package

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
    return float((wgt * kappa[rel]).sum() / wgt.sum()) * RADIUS
