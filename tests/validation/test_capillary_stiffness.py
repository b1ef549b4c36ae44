"""The n = 2 stiffness of the discrete capillary force (psph/validate/stiffness.py): the
anisotropic part of the force, which restores a deformed drop, against the sharp
interface's K = 3 pi sigma R (2D) / 64 pi sigma R^2 / 15 (3D), through the same
finite-amplitude measure (stiffness_ratio = K / K_sharp; session 46: sessions 16-45
divided by K_exact, which the exact interface itself gives as 0.9765 / 0.979).

The Laplace tests check only the isotropic part (a round drop's pressure jump); a form that
lost or mis-scaled its n n term would pass them and fail these.  Bounds are the measured
values (docs/validation.md "Stiffness of the capillary force") with room for the lattice's
sampling noise (fit residual ~2-3 % at N = 20), not the 3 % of the oscillating-drop target:
the point is that each form restores the mode with about sigma's stiffness.  That the measure
itself is normalised right is checked on the exact interface (sharp_power), not on a form.
"""
import math

import numpy as np
import pytest

from psph.kernels.smoothing import quintic_w
from psph.validate.stiffness import exact_stiffness, mode2_stiffness, sharp_power


def test_the_exact_stiffness_is_the_surface_energy_of_a_degree_two_deformation():
    # 2D: perimeter of r = R (1 + d cos 2t) at fixed area, numerically: E = sigma L, K = d^2E/dd^2
    R, d = 0.2, 1e-3
    t = np.linspace(0.0, 2 * math.pi, 20001)[:-1]

    def length(d):
        r = R * (1 + d * np.cos(2 * t))
        r = r * math.sqrt(math.pi * R ** 2 / (0.5 * (r ** 2).mean() * 2 * math.pi))  # same area
        rp = np.gradient(r, t[1] - t[0])
        return float(np.sqrt(r ** 2 + rp ** 2).mean() * 2 * math.pi)

    K = (length(d) - 2 * length(0.0) + length(-d)) / d ** 2
    assert K == pytest.approx(exact_stiffness(R, 1.0, 2), rel=1e-3)


@pytest.mark.parametrize("dim", [2, 3])
def test_the_measure_on_the_exact_interface_reduces_to_the_surface_energy_at_small_amplitude(dim):
    # sharp_power's Q = sigma oint (n_x^2 - n_y^2) dS (the rate of area change under u) is an
    # independent route to K: its small-amplitude slope must be exact_stiffness's
    R, d = 0.2, 1e-3
    (qp, mp), (qm, mm) = sharp_power(R, d, dim), sharp_power(R, -d, dim)
    assert mp == pytest.approx(d, rel=1e-3) and mm == pytest.approx(-d, rel=1e-3)
    assert -(qp - qm) / (mp - mm) == pytest.approx(exact_stiffness(R, 1.0, dim), rel=1e-4)
    # at the measure's amplitudes (|d| <= 0.1) Q(d) bends: the straight-line fit of the exact
    # interface is 0.9765 (2D) / 0.979 (3D) of K, the normalisation stiffness_ratio divides by
    r = mode2_stiffness(6 if dim == 2 else 4, {"model": "csf"}, dim=dim, amplitudes=tuple(np.linspace(-0.1, 0.1, 9)))
    assert r["sharp_line"] == pytest.approx(0.9765 if dim == 2 else 0.979, abs=1.5e-3), r["sharp_line"]
    assert r["stiffness_ratio"] == pytest.approx(r["stiffness_ratio_line"] / r["sharp_line"], rel=1e-12)


def test_csf_stress_form_restores_a_2d_deformation_with_about_sigmas_stiffness():
    r = mode2_stiffness(20, {"model": "csf"})
    # measured with the cases' quintic at 1.725 dx and the default smoothed colour
    # (session 46's normalisation): 0.966 (N = 40: 0.980, 80: 0.980); the sharp colour 0.957
    # at N = 40 (sessions 16-45 reported these 2.4 % lower, against K_exact)
    assert 0.90 < r["stiffness_ratio"] < 1.03, r


def test_csf_curvature_form_restores_with_about_sigmas_stiffness_and_adamis_divergence_overshoots():
    # (4t), the default: measured 0.968 (sharp colour; N = 40: 0.978, 80: 0.977); Adami's (4)
    # reads the curvature high in the thin layer (csf.py) and gives 1.038 (N = 40: 1.049)
    r = mode2_stiffness(20, {"model": "csf", "form": "curvature", "colour_smoothing": "0"})
    assert 0.92 < r["stiffness_ratio"] < 1.03, r
    a = mode2_stiffness(20, {"model": "csf", "form": "curvature", "colour_smoothing": "0",
                             "curvature_divergence": "adami"})
    assert a["stiffness_ratio"] > r["stiffness_ratio"] + 0.04, (a, r)


def test_diffuse_stress_form_restores_a_2d_deformation():
    r = mode2_stiffness(20, {"model": "diffuse"})
    assert 0.85 < r["stiffness_ratio"] < 1.02, r  # measured 0.952 (N = 40: 1.021), eps = 1.5 dx


def test_csf_stress_form_restores_a_3d_deformation():
    r = mode2_stiffness(10, {"model": "csf"}, dim=3)
    # measured 0.846 with the default smoothed colour (its band is wide against R at 10 per
    # diameter), 0.902 with the sharp colour; quintic 1.8 dx
    assert 0.83 < r["stiffness_ratio"] < 1.03, r


def test_the_3d_curvature_form_is_softened_by_its_kernel_passes():
    """Each kernel pass over the interface smooths the n = 2 deformation like a Gaussian of the
    kernel's second moment sigma_W^2 = 0.2074 h^2 (quintic, 3D): its amplitude by
    1 - l(l+1) sigma_W^2 / 2R^2 = 1 - 3 sigma_W^2 / R^2.  The curvature form takes two (the colour
    gradient, the normal's divergence), so its deficit grows as h^2 (docs/validation.md,
    Session 47 §1: at N = 12, 6.3 / 14.2 % at 1.5 / 2.2 dx, ratio 2.24 for (2.2/1.5)^2 = 2.15),
    and the colour's Shepard pass costs one more (5.7 points at 1.8 dx; one pass: 5.6)."""
    r = (np.arange(4000) + 0.5) * (2.0 / 4000)  # support 2h, h = 1
    shell = np.array([quintic_w(q, 1.0, 3) for q in r]) * 4 * np.pi * r ** 2 * (2.0 / 4000)
    assert shell.sum() == pytest.approx(1.0, rel=1e-5)
    sigma_w2 = float((shell * r ** 2).sum() / 3)  # per direction, in h^2: 0.2074
    N, R = 12, 6.0  # R in spacings
    sharp = {"model": "csf", "form": "curvature", "colour_smoothing": "0"}
    k15, k18, k22 = (mode2_stiffness(N, {**sharp, "h_factor": hf}, dim=3)["stiffness_ratio"]
                     for hf in ("1.5", "1.8", "2.2"))
    assert (1 - k22) / (1 - k15) == pytest.approx((2.2 / 1.5) ** 2, rel=0.25), (k15, k22)
    smooth = mode2_stiffness(N, {"model": "csf", "form": "curvature"}, dim=3)["stiffness_ratio"]
    one_pass = 3 * sigma_w2 * (1.8 / R) ** 2
    assert k18 - smooth == pytest.approx(one_pass, abs=0.015), (k18, smooth, one_pass)


def test_the_two_width_curvature_cancels_the_kernel_passes_softening_in_3d():
    """interface.curvature_widths (csf (5w)): sigma (a kappa1 n1 - b kappa2 n2) at h1 = 1.5 and
    h2 = 2.2 dx, a = h2^2 / (h2^2 - h1^2), cancels the two passes' (h/R)^2 deficit of the test
    above: at N = 12 the one width's 0.899 (1.8 dx) becomes 1.005 (docs/validation.md, Session
    48 §1), what remains being the lattice's ~2 % scatter between resolutions (N = 10-24:
    0.959-1.011)."""
    sharp = {"model": "csf", "form": "curvature", "colour_smoothing": "0"}
    two = mode2_stiffness(12, {**sharp, "curvature_widths": "1.5,2.2"}, dim=3)["stiffness_ratio"]
    assert abs(two - 1.0) < 0.03, two


def test_an_option_the_measure_does_not_read_is_refused():
    with pytest.raises(ValueError, match="widht"):
        mode2_stiffness(8, {"model": "csf", "widht": "2"})


# ---------------------------------------------------------------- the isotropic part, and the smoothed normal
# (the sharp colour of session 16: these tests are about its staircase normals)
QUINTIC = {"model": "csf", "kernel": "quintic_spline", "h_factor": 1.725, "colour_smoothing": "0"}


def test_the_raw_colour_gradient_makes_the_laplace_jump_weak_and_the_smoothed_normal_restores_it():
    # the radial integral of the capillary force across the round lattice drop, against
    # sigma / R: the raw gradient's direction scatters by ~9 degrees on the lattice, and
    # n n carries <cos 2 eps> of the tension (measured 0.962 at N = 40); the kernel average
    # of the layer's gradients gives the stress its direction (measured 0.994)
    from psph.validate.stiffness import laplace_integral

    raw = laplace_integral(40, QUINTIC)["laplace_ratio"]
    smooth = laplace_integral(40, {**QUINTIC, "normal_smoothing": "1"})["laplace_ratio"]
    assert raw < 0.98, raw
    assert abs(smooth - 1.0) < 0.01, smooth


def test_the_smoothed_normal_keeps_the_stress_form_momentum_conserving_and_stiffer():
    from psph.validate import stiffness as st

    sim, fl, a = st._capillary_acceleration(20, 0.05, {**QUINTIC, "normal_smoothing": "1"}, 2, 0.2, 1.0)
    m = sim.P.real("m")[fl]
    assert np.abs((m[:, None] * a[fl]).sum(axis=0)).max() < 1e-12 * np.abs(m[:, None] * a[fl]).sum()
    raw = mode2_stiffness(40, QUINTIC)["stiffness_ratio"]
    smooth = mode2_stiffness(40, {**QUINTIC, "normal_smoothing": "1"})["stiffness_ratio"]
    assert smooth > raw + 0.01, (raw, smooth)  # measured 0.957 -> 0.988


def test_the_disordered_measure_reduces_to_the_lattice_one():
    # jitter > 0 takes the capillary force as a(2 sigma) - a(sigma) at the same positions, so
    # that the pressure forces of a disordered arrangement cancel; at a vanishing jitter it
    # must give the single lattice evaluation's K (the stress form is linear in sigma)
    lattice = mode2_stiffness(20, {"model": "csf"})
    tiny = mode2_stiffness(20, {"model": "csf"}, jitter=1e-9)
    assert tiny["stiffness_ratio"] == pytest.approx(lattice["stiffness_ratio"], rel=1e-6)
    assert tiny["jitter"] == 1e-9 and lattice["jitter"] == 0.0


def test_a_disordered_arrangement_still_restores_the_drop_with_about_sigmas_stiffness():
    # particles 0.2 dx (rms) off the lattice: measured (K / K_exact, session 39) 0.941 / 0.916 /
    # 0.915 for seeds 0-2 (the lattice: 0.943), / 0.9765 for K / K_sharp (seed 1: 0.938); one
    # evaluation with the disorder's pressure forces left in gives K / K_exact = -18.9 with a
    # fit residual of 0.98
    r = mode2_stiffness(20, {"model": "csf"}, jitter=0.2, seed=1)
    assert 0.87 < r["stiffness_ratio"] < 0.99, r


def test_the_jitter_is_refused_where_the_two_evaluations_would_differ():
    with pytest.raises(ValueError, match="csf"):
        mode2_stiffness(20, {"model": "diffuse"}, jitter=0.1)


def test_a_negative_jitter_is_refused_by_name():
    with pytest.raises(ValueError, match="jitter must be a displacement >= 0"):
        mode2_stiffness(20, {"model": "csf"}, jitter=-0.1)
