"""The two-width curvature of the csf curvature form (interface.curvature_widths,
psph/physics/csf.py (5w)): sigma (a kappa1 n1 - b kappa2 n2), each term the one-width
force at its own smoothing length, a = h2^2 / (h2^2 - h1^2), b = a - 1.

Its point is physical (the 3D n = 2 stiffness, tests/validation/test_capillary_stiffness.py);
these tests check that it is what it claims to be: the weighted sum of two one-width forces,
on a list that keeps only the interface's rows, refused where it does not act, and hashed for
restarts only where it acts.
"""
from __future__ import annotations

import numpy as np
import pytest

from psph.config import ConfigError, validate
from psph.kernels.neighbours import build_neighbour_list
from psph.kernels.smoothing import pair_wf_into, w as kernel_w
from psph.physics import csf
from psph.run import physics_hash
from psph.validate.cases import CASES
from psph.validate.stiffness import _capillary_acceleration

from .interface_hash import hash_without

H1, H2 = 1.5, 2.2
A = H2 ** 2 / (H2 ** 2 - H1 ** 2)


# the sharp colour (3D); one Shepard pass, whose rows reach a support further (2D: a box wide
# enough that some rows stay empty)
@pytest.mark.parametrize("dim, N, smoothing", [(3, 10, 0), (2, 20, 1)])
def test_the_two_width_force_is_the_weighted_sum_of_two_one_width_forces(dim, N, smoothing):
    """The solver's force (on the compressed interface rows) against the two one-width forces
    computed here on the full list of the same particles (same volumes and densities): the
    mode-2 measure's drop, amplitude 0.1, at rest on the periodic lattice, where only the
    capillary force acts."""
    sim, fl, a = _capillary_acceleration(N, 0.1, {"model": "csf", "form": "curvature",
                                                   "colour_smoothing": str(smoothing), "zero_net_force": "0",
                                                   "curvature_widths": f"{H1},{H2}"}, dim, 0.25,
                                         0.8 if dim == 3 else 1.0)
    S, P, m = sim.solver, sim.P, sim.model
    Ar, n = P.arrays, P.n_real
    off, nbr = build_neighbour_list(Ar["x"], n, P.n, 2.0 * H2 * m.dx * 1.01)  # all rows, walls and bulk too
    assert (np.diff(S.offsets_c) == 0).sum() > 100  # (the solver's list keeps only the interface's rows)
    ref = np.zeros((n, dim))
    for hf, coef in ((H1, A), (H2, 1.0 - A)):
        h = hf * m.dx
        w, f = np.empty(nbr.shape[0]), np.empty(nbr.shape[0])
        pair_wf_into(m.kid, dim, h, Ar["x"], off, nbr, n, w, f)
        colour = Ar["C"]
        if smoothing:
            tmp = np.empty(n)
            csf.smooth_colour(n, off, nbr, w, Ar["kind"], Ar["vol"], colour, float(kernel_w(m.kid, 0.0, h, dim)), tmp)
            Ar["cc"][:n] = tmp
            S.halo.refresh(P, ["cc"])
            colour = Ar["cc"]
        csf.colour_gradient(n, off, nbr, f, Ar["x"], Ar["kind"], colour, Ar["rho"], Ar["vol"], dim, Ar["cn"])
        S.halo.refresh(P, ["cn"])
        csf.curvature_force(n, off, nbr, f, Ar["x"], Ar["kind"], Ar["rho"], Ar["vol"], Ar["cn"], m.sigma * coef,
                            csf.NORMAL_EPS / h, dim, ref, np.zeros(n), True)
    scale = float(np.abs(ref[fl]).max())
    assert scale > 0.0
    assert np.abs(a[fl] - ref[fl]).max() < 1e-10 * scale


def test_the_interface_rows_are_those_that_see_the_other_colour_and_grow_by_one_support_per_pass():
    # 1D chain: colour 1 on x < 2.5, fluid everywhere but the wall at the end; a list of radius 1.1
    C = np.array([1.0, 1.0, 1.0, 0.0, 0.0, 0.0])
    kind = np.array([0, 0, 0, 0, 0, 1])
    offsets = np.array([0, 1, 3, 5, 7, 9, 10])
    nbr = np.array([1, 0, 2, 1, 3, 2, 4, 3, 5, 4])
    keep, grown = np.empty(6), np.empty(6)
    csf.sees_other_colour(6, offsets, nbr, kind, C, keep)
    assert keep.tolist() == [0, 0, 1, 1, 0, 0]
    off, out = csf.interface_rows(6, offsets, nbr, kind, keep)
    rows = [out[off[i]:off[i + 1]].tolist() for i in range(6)]
    assert rows == [[], [], [1, 3], [2, 4], [], []], rows  # the wall dropped from 4's row
    csf.dilate(6, offsets, nbr, kind, keep, grown)  # (a Shepard pass: one support further)
    assert grown.tolist() == [0, 1, 1, 1, 1, 0]  # not the wall


def _cfg(form: str, widths=None, model: str = "csf") -> dict:
    raw = CASES["static_drop"].build(12, {"end": 1.0, "form": form, "model": model})
    if widths is not None:
        raw["interface"]["curvature_widths"] = widths
    return raw


@pytest.mark.parametrize("form, widths, match", [
    ("stress", [1.5, 2.2], "curvature form only"),
    ("curvature", [2.2, 1.5], "h1 < h2"),
    ("curvature", [1.5], "two smoothing lengths"),
    ("curvature", [1.5, -2.2], "curvature_widths"),
    ("curvature", [0.5, 2.2], "h1 >= 1"),  # (support 1 dx: no neighbour inside it)
    ("curvature", [1.5, 40.0], "half the domain"),  # (a support wider than the box)
])
def test_bad_widths_are_refused_by_name(form, widths, match):
    with pytest.raises(ConfigError, match=match) as e:
        validate(_cfg(form, widths))
    assert "curvature_widths" in str(e.value)


def test_the_widths_are_refused_without_an_interface_and_ignored_by_the_diffuse_model():
    raw = _cfg("curvature", [1.5, 2.2])
    raw["interface"]["model"] = "none"
    with pytest.raises(ConfigError, match="curvature_widths"):
        validate(raw)
    from psph.model import build_model

    m = build_model(validate(_cfg("stress", [1.5, 2.2], model="diffuse")))
    assert m.curvature_h == () and m.interface_support == 0.0


def test_the_model_takes_the_weights_and_widens_only_the_halo():
    from psph.model import build_model

    one = build_model(validate(_cfg("curvature")))
    two = build_model(validate(_cfg("curvature", [H1, H2])))
    assert two.curvature_h == pytest.approx((H1 * two.dx, H2 * two.dx), rel=1e-12)
    a, b = two.curvature_weights
    assert a == pytest.approx(A, rel=1e-12) and a + b == pytest.approx(1.0, rel=1e-12)
    assert a * H1 ** 2 + b * H2 ** 2 == pytest.approx(0.0, abs=1e-12)  # the (h/R)^2 terms cancel
    assert two.support == one.support and two.halo_radius > one.halo_radius
    assert two.halo_radius == pytest.approx(2.0 * H2 * two.dx + two.skin, rel=1e-12)  # quintic: support 2h


def test_the_widths_are_hashed_where_they_act():
    """Every earlier checkpoint (no key) restarts; a two-width run is not continued as one width."""
    cur = validate(_cfg("curvature"))
    assert physics_hash(cur) == hash_without(cur, "curvature_widths")
    two = validate(_cfg("curvature", [H1, H2]))
    assert physics_hash(two) != hash_without(two, "curvature_widths")
    assert physics_hash(two) != physics_hash(validate(_cfg("curvature", [H1, 2.0])))
