"""The filament case's breakup measure (psph/validate/hard_cases.py)."""
import numpy as np

from psph.validate.hard_cases import _components


def test_component_sizes_periodic_and_strays():
    dx = 0.1
    g = np.stack(np.meshgrid(*[np.arange(4)] * 3, indexing="ij"), -1).reshape(-1, 3) * dx  # 64 particles
    box = (np.zeros(3), np.full(3, 3.0))
    a = g + 0.2
    b = g + np.array([0.2, 0.2, 1.5])  # a second piece, 1 length away along z
    stray = np.array([[2.0, 2.0, 2.0]])
    sizes = np.sort(_components(np.concatenate([a, b, stray]), dx, box, (True, True, True)))
    assert sizes.tolist() == [1, 64, 64]
    # across the periodic face: a piece at the top joins one at the bottom
    top = g + np.array([0.2, 0.2, 3.0 - 0.35])
    bottom = g + np.array([0.2, 0.2, 0.0])
    assert np.sort(_components(np.concatenate([top, bottom]), dx, box, (True, True, True))).tolist() == [128]
    assert np.sort(_components(np.concatenate([top, bottom]), dx, box, (True, True, False))).tolist() == [64, 64]
    assert _components(np.zeros((0, 3)), dx, box, (True, True, True)).size == 0


def test_breakup_rule():
    from psph.validate.hard_cases import _breakup_samples

    r = np.array([0.09, 0.05, 0.02, 0.0, 0.0, 0.0])
    one = np.ones(6, int)
    assert _breakup_samples(one, r)[0] == 3          # empty neck slab, twice in a row
    blip = np.array([0.09, 0.0, 0.08, 0.07, 0.06, 0.05])
    assert _breakup_samples(one, blip).size == 0     # one empty sample is noise
    pieces = np.array([1, 2, 1, 2, 2, 2])
    assert _breakup_samples(pieces, np.full(6, 0.05))[0] == 3
    assert _breakup_samples(one, np.full(6, 0.05)).size == 0


def test_a_diffuse_thread_pinched_in_C_is_broken_though_its_labels_remain():
    """The DI thread is C > 0: a neck emptied of C by the Cahn-Hilliard flux has
    radius 0 (broken, by the rule above, once seen twice), while the particles
    carrying the liquid's label still fill it."""
    from psph.validate.hard_cases import _breakup_samples, _thread_measures

    dx = 0.1
    lo, hi = np.zeros(3), np.array([1.0, 1.0, 2.0])
    g = np.stack(np.meshgrid(*[np.arange(n) * dx + dx / 2 for n in (10, 10, 20)], indexing="ij"), -1).reshape(-1, 3)
    r = np.hypot(g[:, 0] - 0.5, g[:, 1] - 0.5)
    thread = r < 0.3
    C = np.where(thread, 1.0, -1.0)
    C[thread & (np.abs(g[:, 2] - 1.0) < 0.15)] = -0.2  # the pinched neck: C < 0 across it
    per = (True, True, True)
    neck_c, pieces_c, _ = _thread_measures(g, C > 0, dx, lo, hi, per)
    neck_l, pieces_l, _ = _thread_measures(g, thread, dx, lo, hi, per)
    assert neck_c == 0.0 and pieces_c == 1  # one wavelength: joined across z = 0 / L
    assert neck_l == np.sqrt((thread & (np.abs(g[:, 2] - 1.0) < dx)).sum() * dx * dx / (2 * np.pi)) > 0.2
    assert _breakup_samples(np.array([1, 1]), np.array([neck_c, neck_c]))[0] == 0
    assert _breakup_samples(np.array([1, 1]), np.array([neck_l, neck_l])).size == 0


def test_neck_radius_of_a_lattice_cylinder_for_either_parity_of_the_length():
    """A straight cylinder on the start lattice has the same neck radius whether the
    box holds an even or an odd number of spacings along z (at N = 10 the case's
    length is 45 dx: a slab |z - L/2| < dx then held one plane, giving the radius
    1/sqrt(2) too small)."""
    from psph.validate.hard_cases import _thread_measures

    dx, R = 0.02, 0.1  # the case's spacing and R0 at N = 10 (L = 45 dx) and a 44 dx box
    per = (True, True, True)
    radii = []
    for nz in (44, 45):
        lo, hi = np.zeros(3), np.array([20 * dx, 20 * dx, nz * dx])
        g = np.stack(np.meshgrid(*[np.arange(n) * dx + dx / 2 for n in (20, 20, nz)], indexing="ij"), -1).reshape(-1, 3)
        thread = np.hypot(g[:, 0] - 10 * dx, g[:, 1] - 10 * dx) < R
        per_plane = int((thread & (np.abs(g[:, 2] - g[0, 2]) < 1e-9)).sum())
        radii.append(_thread_measures(g, thread, dx, lo, hi, per)[0])
        assert np.isclose(radii[-1], np.sqrt(per_plane * dx * dx / np.pi), rtol=1e-12)
    assert abs(radii[0] / R - 1) < 0.05 and np.isclose(radii[0], radii[1], rtol=1e-12)


def test_rayleigh_growth_rate_against_the_published_values():
    """Rayleigh (1879): an inviscid thread in vacuum grows fastest at kR = 0.697 with
    omega = 0.3433 sqrt(sigma / (rho R^3)); the Bessel functions against tabulated values."""
    import math

    from psph.validate.hard_cases import _bessel_i, _bessel_k, rayleigh_growth_rate

    # Abramowitz & Stegun, Table 9.8 (x = 1): I0 1.266066, I1 0.565159, K0 0.421024, K1 0.601907
    for f, nu, ref in ((_bessel_i, 0, 1.2660659), (_bessel_i, 1, 0.5651591), (_bessel_k, 0, 0.4210244), (_bessel_k, 1, 0.6019072)):
        assert abs(f(nu, 1.0) - ref) < 1e-7
    ks = np.linspace(0.5, 0.9, 401)
    rates = [rayleigh_growth_rate(k, density_ratio=0.0) for k in ks]
    i = int(np.argmax(rates))
    assert abs(ks[i] - 0.697) < 2e-3 and abs(rates[i] - 0.3433) < 1e-4
    assert rayleigh_growth_rate(1.2) == 0.0  # stable: wavelength shorter than the circumference
    # an outer fluid of the same density slows the mode; a wall around it slows it further
    x = 2 * math.pi / 9
    free, walled = rayleigh_growth_rate(x), rayleigh_growth_rate(x, outer_radius=2.0)
    assert walled < free < rayleigh_growth_rate(x, density_ratio=0.0)
    assert abs(rayleigh_growth_rate(x, outer_radius=1e3) - free) < 1e-9


def test_mode_amplitude_of_a_lattice_thread_and_the_growth_fit():
    from psph.validate.hard_cases import _mode_amplitude, fit_growth_rate

    dx, R0, eps = 0.005, 0.1, 0.1
    L, side = 0.9, 0.4
    axes = [np.arange(int(round(a / dx))) * dx + dx / 2 for a in (side, side, L)]
    g = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)
    r = np.hypot(g[:, 0] - side / 2, g[:, 1] - side / 2)
    inside = r < R0 * (1 + eps * np.cos(2 * np.pi * g[:, 2] / L))
    vol = np.full(g.shape[0], dx ** 3)
    assert abs(_mode_amplitude(g[:, 2], vol, inside.astype(float), L, R0) / eps - 1) < 0.02
    # a straight thread has no mode; a fraction 1/2 everywhere neither
    straight = (r < R0).astype(float)
    assert abs(_mode_amplitude(g[:, 2], vol, straight, L, R0)) < 1e-3
    assert abs(_mode_amplitude(g[:, 2], vol, np.full(g.shape[0], 0.5), L, R0)) < 1e-12
    # the fit: a thread at rest, eps = eps0 cosh(w t), sampled up to eps 0.3
    w = 9.5
    t = np.linspace(0.0, 0.3, 61)
    got, n = fit_growth_rate(t, 0.1 * np.cosh(w * t), 0.3)
    assert n == int((0.1 * np.cosh(w * t) <= 0.3).sum()) and abs(got / w - 1) < 2e-3
    # with an initial velocity too (A != B), and a little noise
    rng = np.random.default_rng(1)
    e = 0.07 * np.exp(w * t) + 0.03 * np.exp(-w * t) + 1e-4 * rng.standard_normal(t.size)
    got, _ = fit_growth_rate(t, e, 0.3)
    assert abs(got / w - 1) < 0.02
    assert np.isnan(fit_growth_rate(t[:3], e[:3], 0.3)[0])


def test_the_offset_start_moves_the_thread_off_the_lattice_and_the_neck_measure_follows():
    """Option offset: the thread's axis and neck off the lattice's symmetry planes (at
    f = 0 the start is mirror-symmetric about x, y and z = L/2 on the lattice); the slab
    of the neck measure and the mode's phase move with it, so the start still reads as
    eps0 > 0 with its thinnest slab at the measured neck."""
    import pytest

    from psph.config import validate
    from psph.model import build_model
    from psph.scene import generate
    from psph.validate.cases import Options
    from psph.validate.hard_cases import (FIL_R0, _filament_build, _filament_offsets, _mode_amplitude,
                                          _thread_measures)

    N = 8
    raw = _filament_build(N, Options({"model": "csf", "offset": "0.3"}))
    cfg = validate(raw, source="test")
    m = build_model(cfg)
    sc = generate(cfg, m)
    x = sc.data["x"][sc.data["kind"] == 0]
    drop = sc.data["phase"][sc.data["kind"] == 0] == m.liquid
    lo, hi = np.asarray(cfg["domain"]["lo"], float), np.asarray(cfg["domain"]["hi"], float)
    dx = m.dx
    sx, sy, sz = _filament_offsets({"offset": 0.3}, dx)
    assert (sx, sy, sz) == pytest.approx((0.3 * dx, 0.1854 * dx, 0.1146 * dx))
    # the axis: the liquid's centroid in x, y
    assert x[drop, 0].mean() - 0.5 * hi[0] == pytest.approx(sx, abs=0.1 * dx)
    assert x[drop, 1].mean() - 0.5 * hi[1] == pytest.approx(sy, abs=0.1 * dx)
    # no mirror symmetry about the box's centre line any more
    assert abs(x[drop, 0].mean() - 0.5 * hi[0]) > 0.15 * dx
    per = (True, True, True)
    neck, pieces, _ = _thread_measures(x, drop, dx, lo, hi, per, sz)
    half_turn = x.copy()  # the thread moved by L/2 along z (periodic): its thick part at the slab
    half_turn[:, 2] = lo[2] + np.mod(x[:, 2] - lo[2] + 0.5 * (hi[2] - lo[2]), hi[2] - lo[2])
    thick = _thread_measures(half_turn, drop, dx, lo, hi, per, sz)[0]
    assert pieces == 1 and 0.8 * FIL_R0 < neck < FIL_R0 < thick < 1.2 * FIL_R0
    vol = np.full(x.shape[0], dx ** 3)
    eps0 = _mode_amplitude(x[:, 2] - lo[2] - sz, vol, drop.astype(float), hi[2] - lo[2], FIL_R0)
    assert 0.05 < eps0 < 0.15  # the shape's 0.1 on the lattice
    with pytest.raises(ValueError, match="offset"):
        _filament_offsets({"offset": 1.5}, dx)


def test_a_thread_cut_beside_a_satellite_is_broken_though_its_neck_slab_is_full():
    """The inviscid thread pinches off a small satellite drop at its neck: the neck slab keeps
    the satellite's particles and the satellite is far below 5 % of the thread, so only the
    largest piece's z-gap (it no longer spans the period) sees the cut.  A one-particle
    chain still joining the thread is no gap, nor are stray particles."""
    from psph.validate.hard_cases import _breakup_samples, _component_labels, _largest_piece_gap, _thread_measures

    dx = 0.1
    lo, hi = np.zeros(3), np.array([1.0, 1.0, 4.0])
    L = hi[2] - lo[2]
    g = np.stack(np.meshgrid(*[np.arange(n) * dx + dx / 2 for n in (10, 10, 40)], indexing="ij"), -1).reshape(-1, 3)
    r = np.hypot(g[:, 0] - 0.5, g[:, 1] - 0.5)
    zc = np.abs(g[:, 2] - 2.0)
    main = (r < 0.35) & (zc > 0.65)                      # the drop, joined across z = 0 / L
    satellite = (r < 0.15) & (zc < 0.25)                 # 16 particles at the neck
    per = (True, True, True)
    cut = main | satellite
    neck, pieces, gap = _thread_measures(g, cut, dx, lo, hi, per)
    assert neck > 0.0 and pieces == 1  # the slab sees the satellite; 16 of ~2,000 is no piece
    assert gap > 1.5 * dx
    assert _breakup_samples(np.array([pieces] * 2), np.array([neck] * 2), np.array([gap] * 2), 1.5 * dx)[0] == 0
    assert _breakup_samples(np.array([pieces] * 2), np.array([neck] * 2)).size == 0  # the former rule missed it
    # joined by a chain of the four particles nearest the axis: spans, not broken
    joined = cut | ((r < 0.08) & (zc <= 0.65))
    assert _thread_measures(g, joined, dx, lo, hi, per)[2] <= 1.5 * dx
    # a stray particle far off does not change the largest piece's gap
    x = np.concatenate([g[joined], [[0.05, 0.05, 2.0]]])
    labels = _component_labels(x, dx, (lo, hi), per)
    assert _largest_piece_gap(x[:, 2], labels, L) <= 1.5 * dx
