"""Diffuse interface (interface.model: diffuse, Cahn-Hilliard DI-SPH) at CI size.

Full sweeps (both models side by side) are in docs/validation.md; here coarse
runs check the physics that must hold at any resolution: the equilibrium
profile and surface tension of the Cahn-Hilliard coefficients, the Laplace
jump of a drop, conservation (momentum, sum of C, phase masses), the time-step
limit, the wetting condition, and that nothing of the model exists when off.
"""
import copy
import math

import numpy as np
import pytest

from psph.config import ConfigError, validate
from psph.integrate import time_step
from psph.model import build_model
from psph.parallel.comm import Comm
from psph.physics import diffuse
from psph.simulation import Simulation
from psph.validate.cases import CASES, run_case

# The numerics of the two-phase cases in sessions 1-15 (cubic spline, h = 1.5 dx, c0 = 20,
# eps = h), with which the N = 16 figures quoted in these tests were measured.
# (and the uncorrected Korteweg stress and pure bulks: interface.tension_calibration and
# equilibrium_start came in session 18)
CUBIC = {"kernel": "cubic_spline", "h_factor": 1.5, "sound_speed": 20.0, "width": 1.5, "tension_calibration": 0,
         "equilibrium_start": 0}


@pytest.fixture(scope="module")
def comm():
    from mpi4py import MPI

    return Comm(MPI.COMM_SELF)


def _drop_raw(N=12, **opts):
    return CASES["static_drop"].build(N, {"model": "diffuse", "end": 0.01, **opts})


# ----------------------------------------------------------------------------- equilibrium profile
def _slab_sim(comm, width_dx=2.0, N=16, laplacian="brookshaw"):
    """Periodic 2D box with a liquid slab |x - 0.5| < 0.25: two flat interfaces."""
    dx = 1.0 / (4 * N)
    raw = {
        "dim": 2, "domain": {"lo": [0.0, 0.0], "hi": [1.0, 8 * dx], "periodic": [True, True]},
        "resolution": {"dx": dx, "h_factor": 1.5},
        "phases": {"gas": {"rho0": 1.0, "mu": 0.05}, "liq": {"rho0": 1.0, "mu": 0.05}},
        "eos": {"sound_speed": 20.0},
        "interface": {"model": "diffuse", "sigma": 1.0, "liquid": "liq", "width": width_dx * dx,
                      "laplacian": laplacian, "relax_time": 40.0},
        "fluid": [{"shape": {"box": {"lo": [0.25, -1.0], "hi": [0.75, 2.0]}}, "phase": "liq"},
                  {"shape": {"all": True}, "phase": "gas"}],
        "time": {"end": 1.0},
    }
    return Simulation(validate(raw), comm)


@pytest.mark.parametrize("laplacian", ["brookshaw", "second_derivative"])
def test_relaxed_profile_is_the_tanh_of_the_coefficients(comm, laplacian):
    """The Cahn-Hilliard equilibrium of a flat interface is C = tanh(s / (sqrt 2 eps)):
    after the initial relaxation the particles' C follows it, and the excess stress
    kappa int |grad C|^2 ds equals sigma (the coefficients' definition)."""
    sim = _slab_sim(comm, laplacian=laplacian)
    P, m = sim.P, sim.model
    x = P.real("x")[:, 0]
    C = P.real("C")
    s = np.minimum(x - 0.25, 0.75 - x)  # signed distance into the liquid, nearest interface
    exact = np.tanh(s / (math.sqrt(2.0) * m.eps))
    err = float(np.abs(C - exact).max())
    # measured at eps = 2 dx, h = 1.5 dx: max |C - tanh| = 0.018 (brookshaw; 0.029 at
    # eps = 1.5 dx); 0.137 (second_derivative, whose kernel Laplacian W'' + W'/r changes
    # sign: the discrete equilibrium overshoots to |C| = 1.12; 0.18 at eps = 1.5 dx).
    # The second-derivative figure amplifies round-off: a ~2e-16 change in W'/r
    # (session 17, reverted to the bit) gave 0.212, so that relaxation has presumably not settled.
    assert err < (0.03 if laplacian == "brookshaw" else 0.2), err
    # sum of C conserved by the relaxation (it only redistributes C)
    n_liq = int((P.real("phase") == m.liquid).sum())
    assert C.sum() == pytest.approx(2 * n_liq - C.size, abs=1e-9)
    # surface tension carried by the profile: kappa sum |grad C|^2 dx over one column,
    # per interface, with the exact profile's gradient (the discrete one is smoothed by
    # the kernel; that shortfall is what the Laplace-law tests measure).
    col = np.abs(P.real("x")[:, 1] - P.real("x")[0, 1]) < 1e-12
    g = (1.0 - exact[col] ** 2) / (math.sqrt(2.0) * m.eps)
    sigma_exact = m.kappa * float((g ** 2).sum()) * m.dx / 2.0
    assert sigma_exact == pytest.approx(m.sigma, rel=0.02)


@pytest.mark.parametrize("kernel,h_factor,dim,width,laplacian", [
    ("quintic_spline", 1.725, 2, 1.5, "brookshaw"),
    ("quintic_spline", 1.8, 3, 1.0, "brookshaw"),
    ("cubic_spline", 1.5, 2, 1.5, "second_derivative"),
])
def test_planar_equilibrium_is_the_discrete_equilibrium_of_the_particle_operators(kernel, h_factor, dim, width,
                                                                                   laplacian):
    """diffuse.planar_equilibrium solves the flat interface on 1D stencils summed from
    the lattice; put its profile on a real particle lattice (neighbour list, kernel pass,
    colour_derivatives, chemical_potential: the code of a step) and it must be their
    equilibrium (phi = 0) and carry the tension it reports, kappa sum |grad C|^2 dx over
    one row of particles across the interface.  Its tension is above that of the plain
    SPH gradient of the exact tanh (the discrete equilibrium is steeper) and, with the
    Brookshaw Laplacian, below sigma (the gradient smooths); the cubic spline's kernel
    Laplacian changes sign and its equilibrium overshoots (|C| > 1): 1.036 there."""
    from psph.kernels.neighbours import build_neighbour_list
    from psph.kernels.smoothing import get_kernel, pair_wf_into

    kid = get_kernel(kernel).kid
    form = diffuse.laplacian_id(laplacian)
    dx = 0.01
    h, eps = h_factor * dx, width * dx
    X, C1, ratio = diffuse.planar_equilibrium(kid, dim, h, dx, eps, form)
    assert 0.7 < ratio < (1.0 if laplacian == "brookshaw" else 1.05), ratio
    # particles: the planes X (normal x) times a (2k + 1)^(dim - 1) patch across them,
    # wide enough that the centre row's support is whole
    k = int(math.ceil(2.0 * h_factor)) + 1
    ax = np.arange(-k, k + 1)
    grids = np.meshgrid(X, *([ax] * (dim - 1)), indexing="ij")
    pts = np.ascontiguousarray(np.stack([g.ravel() for g in grids], axis=1) * dx)
    C = np.repeat(C1, ax.size ** (dim - 1))
    n = pts.shape[0]
    offsets, nbr = build_neighbour_list(pts, n, n, 2.0 * h)
    w, f = np.empty(nbr.size), np.empty(nbr.size)
    pair_wf_into(kid, dim, h, pts, offsets, nbr, n, w, f)
    kind = np.zeros(n, np.int8)
    vol = np.full(n, dx ** dim)
    lap, grad, phi = np.empty(n), np.empty((n, 3)), np.empty(n)
    diffuse.colour_derivatives(n, offsets, nbr, f, pts, kind, C, vol, kid, h, dim, form, lap, grad)
    kappa, beta = diffuse.coefficients(1.0, eps)
    diffuse.chemical_potential(n, kind, C, lap, beta, kappa, phi)
    centre = np.all(np.abs(pts[:, 1:]) < 1e-12, axis=1)
    assert np.abs(phi[centre]).max() < 1e-8 * beta
    sigma_row = kappa * float((grad[centre, 0] ** 2).sum()) * dx
    assert sigma_row == pytest.approx(ratio, rel=1e-9)
    # above the exact tanh's plain SPH gradient
    Ct = np.repeat(np.tanh(X / (math.sqrt(2.0) * width)), ax.size ** (dim - 1))
    diffuse.colour_derivatives(n, offsets, nbr, f, pts, kind, Ct, vol, kid, h, dim, form, lap, grad)
    assert kappa * float((grad[centre, 0] ** 2).sum()) * dx < ratio


def test_tension_calibration_scales_the_korteweg_stress_and_is_hashed(comm):
    """interface.tension_calibration (default on): the stress form's kappa is scaled by
    sigma / sigma_h (logged in the model summary); off, or with the potential form, the
    scale is 1; the physics hash changes only where it acts."""
    from psph.run import physics_hash

    raw = _drop_raw()
    on = build_model(validate(copy.deepcopy(raw)))
    ratio = diffuse.planar_tension_ratio(on.kid, on.dim, on.h, on.dx, on.eps, on.laplacian)
    assert on.tension_scale == pytest.approx(1.0 / ratio) and on.tension_scale > 1.0
    assert "Korteweg stress x" in on.summary()
    off_raw = copy.deepcopy(raw)
    off_raw["interface"]["tension_calibration"] = False
    assert build_model(validate(copy.deepcopy(off_raw))).tension_scale == 1.0
    pot = copy.deepcopy(raw)
    pot["interface"]["form"] = "potential"
    assert build_model(validate(copy.deepcopy(pot))).tension_scale == 1.0
    assert physics_hash(validate(copy.deepcopy(raw))) != physics_hash(validate(copy.deepcopy(off_raw)))
    # where it does not act, the key leaves the hash as it was (earlier checkpoints restart)
    pot_off = copy.deepcopy(pot)
    pot_off["interface"]["tension_calibration"] = False
    assert physics_hash(validate(copy.deepcopy(pot))) == physics_hash(validate(pot_off))


def test_coefficients_from_sigma_and_width():
    kappa, beta = diffuse.coefficients(0.072, 1e-4)
    assert math.sqrt(kappa / beta) == pytest.approx(1e-4)
    assert 2 * math.sqrt(2) / 3 * math.sqrt(kappa * beta) == pytest.approx(0.072)


@pytest.mark.parametrize("form", [0, 1])
@pytest.mark.parametrize("dim", [2, 3])
def test_sph_laplacians_of_a_quadratic_on_a_lattice(form, dim):
    """lap |x|^2 = 2 d at a lattice particle, both SPH Laplacians, within their lattice
    moment error.  Measured (cubic spline) lap / 2d: brookshaw 0.995 (2D) / 1.001 (3D) at
    h = 1.5 dx; second_derivative 0.889 / 0.888 at h = 1.5 dx (1.113 / 1.173 at 1.3 dx),
    1.003 / 1.019 at h = 2 dx: the kernel Laplacian needs a wider kernel."""
    from psph.kernels.neighbours import build_neighbour_list
    from psph.kernels.smoothing import pair_wf

    dx = 0.1
    h = 0.15 if form == 0 else 0.2
    k = 5
    ax = (np.arange(-k, k + 1)) * dx
    pts = np.stack(np.meshgrid(*([ax] * dim), indexing="ij"), axis=-1).reshape(-1, dim)
    i0 = int(np.argmin((pts ** 2).sum(axis=1)))
    pts = np.ascontiguousarray(np.concatenate([pts[i0:i0 + 1], np.delete(pts, i0, axis=0)]))
    offsets, nbr = build_neighbour_list(pts, 1, pts.shape[0], 2 * h)
    w, f = pair_wf(0, dim, h, pts, offsets, nbr, 1)
    C = (pts ** 2).sum(axis=1)
    vol = np.full(pts.shape[0], dx ** dim)
    kind = np.zeros(pts.shape[0], np.int8)
    lap = np.empty(1)
    grad = np.empty((1, dim))
    diffuse.colour_derivatives(1, offsets, nbr, f, pts, kind, C, vol, 0, h, dim, form, lap, grad)
    assert lap[0] == pytest.approx(2 * dim, rel=0.02 if form == 0 else 0.03)
    assert np.abs(grad[0]).max() < 1e-12  # symmetric stencil about the origin


def test_wall_colour_wetting_condition():
    """Eq. (5): a wall takes the fluid's mean colour plus the Jacqmin gradient over its distance."""
    x = np.array([[0.0, 0.0], [0.0, 0.1]])  # wall at the origin, one fluid particle above it
    kind = np.array([1, 0], np.int8)
    offsets = np.array([0, 1, 1])
    nbr = np.array([1])
    w = np.array([1.0])
    eps = 0.05
    for theta, expect in ((90.0, 0.3), (60.0, 0.3 + 0.1 * 0.5 * (1 - 0.09) / (math.sqrt(2) * eps))):
        C = np.array([0.0, 0.3])
        diffuse.wall_colour(1, offsets, nbr, w, x, kind, C, math.cos(math.radians(theta)), eps, 2, C)
        assert C[0] == pytest.approx(expect)
        assert C[1] == 0.3


@pytest.mark.parametrize("dim", [2, 3])
def test_stress_force_of_a_uniform_stress_vanishes_at_a_wall(dim):
    """A linear colour field continued into a wall (as the wetting colour continues the
    profile) has a uniform grad C, hence a uniform Korteweg stress: no capillary force on a
    fluid particle next to the wall.  The walls must take part in the stress sum with their
    own stress; without them the one-sided sum left a force ~ Pi / h that pushed the
    interface against the wetting condition (a gas bubble on a wall set at 30 degrees
    through the liquid stayed at 83; 49 and relaxing with the walls in: docs/validation.md)."""
    from psph.kernels.neighbours import build_neighbour_list
    from psph.kernels.smoothing import KERNELS, pair_wf
    from psph.physics import csf

    kid = list(KERNELS).index("wendland_c2")
    dx, h = 0.1, 0.13
    ax = (np.arange(-7, 8) + 0.5) * dx
    pts = np.stack(np.meshgrid(*([ax] * dim), indexing="ij"), axis=-1).reshape(-1, dim)
    q0 = np.zeros(dim)
    q0[-1] = 0.5 * dx  # the query: first fluid row above the wall face at 0
    i0 = int(np.argmin(((pts - q0) ** 2).sum(axis=1)))
    pts = np.ascontiguousarray(np.concatenate([pts[i0:i0 + 1], np.delete(pts, i0, axis=0)]))
    n = pts.shape[0]
    kind = (pts[:, -1] < 0.0).astype(np.int8)  # walls below the face
    offsets, nbr = build_neighbour_list(pts, n, n, 2 * h)
    w, f = pair_wf(kid, dim, h, pts, offsets, nbr, n)
    grad = np.array([0.5, -0.2, 0.3][:dim])
    C = 0.1 + pts @ grad
    vol = np.full(n, dx ** dim)
    gC = np.zeros((n, dim))
    diffuse.colour_derivatives(n, offsets, nbr, f, pts, kind, C, vol, kid, h, dim, 0, np.empty(n), gC)
    near = nbr[offsets[0]:offsets[1]]
    assert kind[0] == 0 and kind[near].any()  # a fluid particle with walls in its support
    assert np.abs(gC[near] - gC[0]).max() < 1e-12 * np.abs(gC[0]).max()  # walls included: uniform grad C
    q = np.zeros((n, 3, 3))
    zeros = np.zeros(n)
    a_one = np.zeros((1, dim))  # walls left out of the stress (CSF's convention): a one-sided sum
    csf.volume_stress(n, kind, vol, gC, 1.0, dim, q, False)
    diffuse.force_and_transport(1, offsets, nbr, f, pts, kind, vol.copy(), q, C, zeros, np.ones(n), vol, kid, h,
                                dim, 0, True, 0.0, a_one, np.empty(1))
    a = np.zeros((1, dim))
    csf.volume_stress(n, kind, vol, gC, 1.0, dim, q, False, True)
    diffuse.force_and_transport(1, offsets, nbr, f, pts, kind, vol.copy(), q, C, zeros, np.ones(n), vol, kid, h,
                                dim, 0, True, 0.0, a, np.empty(1))
    scale = float(np.abs(a_one).max())
    assert scale > 1e-3  # the one-sided sum is far from zero
    assert np.abs(a).max() < 1e-9 * scale, (a, a_one)
    # interface.wall_stress: mirror (the fluid particle's own stress for its wall
    # neighbours'): no force either, and the walls' stress is not read (noise there changes
    # nothing), while the default's sum does read it
    q_noise = q.copy()
    q_noise[kind == 1] = np.random.default_rng(3).normal(size=(int(kind.sum()), 3, 3))
    a_mirror = np.zeros((1, dim))
    diffuse.force_and_transport(1, offsets, nbr, f, pts, kind, vol.copy(), q_noise, C, zeros, np.ones(n), vol, kid,
                                h, dim, 0, True, 0.0, a_mirror, np.empty(1), True)
    assert np.abs(a_mirror).max() < 1e-9 * scale, a_mirror
    a_noise = np.zeros((1, dim))
    diffuse.force_and_transport(1, offsets, nbr, f, pts, kind, vol.copy(), q_noise, C, zeros, np.ones(n), vol, kid,
                                h, dim, 0, True, 0.0, a_noise, np.empty(1))
    assert np.abs(a_noise).max() > 1e-3 * scale


def test_wall_stress_mirror_acts_on_the_diffuse_stress_form_only_and_is_hashed():
    """interface.wall_stress (session 32): mirror sets the model's flag for the diffuse
    stress form only; the physics hash changes only where it acts (earlier checkpoints,
    written before the key, restart with the default)."""
    from psph.run import physics_hash

    raw = _drop_raw()
    mir = copy.deepcopy(raw)
    mir["interface"]["wall_stress"] = "mirror"
    assert build_model(validate(copy.deepcopy(mir))).wall_stress_mirror
    assert "wall_stress mirror" in build_model(validate(copy.deepcopy(mir))).summary()
    assert "wall_stress" not in build_model(validate(copy.deepcopy(raw))).summary()
    assert not build_model(validate(copy.deepcopy(raw))).wall_stress_mirror
    assert physics_hash(validate(copy.deepcopy(raw))) != physics_hash(validate(copy.deepcopy(mir)))
    wall = copy.deepcopy(raw)
    wall["interface"]["wall_stress"] = "wall"
    assert physics_hash(validate(copy.deepcopy(raw))) == physics_hash(validate(wall))
    pot, pot_mir = copy.deepcopy(raw), copy.deepcopy(mir)
    pot["interface"]["form"] = pot_mir["interface"]["form"] = "potential"
    assert not build_model(validate(copy.deepcopy(pot_mir))).wall_stress_mirror
    assert physics_hash(validate(pot)) == physics_hash(validate(pot_mir))
    bad = copy.deepcopy(raw)
    bad["interface"]["wall_stress"] = "mirrored"
    with pytest.raises(ConfigError, match="wall_stress"):
        validate(bad)


def test_potential_force_vanishes_for_uniform_phi():
    """-C grad phi with uniform phi: no force, and no Cahn-Hilliard flux either."""
    x = np.array([[0.0, 0.0], [0.1, 0.0], [0.0, 0.1]])
    offsets = np.array([0, 2, 2, 2])
    nbr = np.array([1, 2])
    f = np.array([-3.0, -3.0])
    a = np.zeros((3, 2))
    dC = np.ones(3)
    q = np.zeros((0, 3, 3))
    diffuse.force_and_transport(1, offsets, nbr, f, x, np.zeros(3, np.int8), np.ones(3), q,
                                np.array([0.5, 0.2, -0.3]), np.full(3, 2.7), np.ones(3), np.full(3, 0.01),
                                0, 0.15, 2, 0, False, 1.0, a, dC)
    assert np.all(a == 0.0) and dC[0] == 0.0
    # and a gradient of phi does push: -C grad phi points down the gradient for C > 0
    phi = np.array([0.0, 1.0, 0.0])
    diffuse.force_and_transport(1, offsets, nbr, f, x, np.zeros(3, np.int8), np.ones(3), q,
                                np.array([0.5, 0.2, -0.3]), phi, np.ones(3), np.full(3, 0.01),
                                0, 0.15, 2, 0, False, 1.0, a, dC)
    assert a[0, 0] < 0.0 and a[0, 1] == 0.0 and dC[0] > 0.0


# ----------------------------------------------------------------------------- drop at CI size
@pytest.fixture(scope="module")
def drop(comm):
    # (the numerics of sessions 1-15, which the figures below were measured with: these
    # tests pin the model at N = 16; the cases' quintic defaults are in docs/validation.md)
    return run_case("static_drop", 16, comm, {"model": "diffuse", "end": 0.5, **CUBIC})


def test_static_drop_laplace_jump_diffuse(drop):
    m = drop["metrics"]
    assert drop["model"] == "wcsph+diffuse-stress"
    # measured at N = 16, t = 0.5, eps = h = 1.5 dx: laplace_error 0.038, spurious_ca
    # 8.1e-3, radius_error 0.045 (C = 0), |sum m v| 1.4e-16, sum C drift 1.9e-16
    # (mobility_rule capillary, sub-cycled: 0.021, 8.4e-3, 0.046)
    assert m["laplace_error"] < 0.05, m
    assert m["pressure_jump"] > 0
    assert m["spurious_ca"] < 1e-2, m
    assert m["radius_error"] < 0.06, m
    # Against the model's own drop (C > 0): the Cahn-Hilliard drop gives colour to the
    # ambient until both bulk values carry the Gibbs-Thomson shift sigma / (4 beta R)
    # (0.044 here), so it is smaller than the labelled one (measured R_model 0.2449
    # against R_e 0.2543 and laplace_error_own_radius 0.0006 at N = 16, t = 0.5)
    assert m["R_model"] < m["R_equivalent"] - 0.005, m
    assert m["laplace_error_own_radius"] < 0.05, m


def test_static_drop_laplace_law_with_a_two_spacing_profile():
    """The Laplace law of the DI drop on its own radius with eps = 2 dx and p_b = 0.5 sigma/h
    (docs/validation.md, "Session 12"): the kernel-smoothed gradient of a profile ~h wide
    carries less than sigma, and the background pressure's share of the interface's
    stress grows with p_b; both fall with this choice.  Measured to t = 1 (late-half mean of
    dp R_model / sigma - 1): 0.6 % at N = 20, 0.4 % at 30, 0.2 % at 40 (the target: 2 % at 40).
    This is the case's t = 1, not a steady state: at N = 40 the jump drifts on and settles 5 %
    low by t = 3 at the case's nu = 0.05 (within 0.1 % at nu = 0.2)."""
    from mpi4py import MPI

    # (the uncorrected stress and pure bulks of sessions 12-17: the drop below is
    # test_static_drop_diffuse_with_the_defaults)
    r = run_case("static_drop", 20, Comm(MPI.COMM_SELF),
                 {"model": "diffuse", "width": 2.0, "pb_factor": 0.5, "tension_calibration": 0,
                  "equilibrium_start": 0})
    m = r["metrics"]
    assert abs(m["interface_width"] - 2.0 * 0.5 / 20) < 1e-12, m
    assert m["laplace_error_own_radius"] < 0.02, m
    # the drop (C > 0) has given colour to the ambient (Gibbs-Thomson shift, larger at eps = 2 dx)
    assert m["R_model"] < m["R_equivalent"], m
    assert m["spurious_ca"] < 5e-3, m
    assert m["colour_sum_drift"] < 1e-10, m


def test_static_drop_diffuse_with_the_defaults():
    """The DI drop with the case's defaults (quintic 1.725 dx, eps = 1.5 dx, the Korteweg
    stress calibrated to the discrete tension, the bulk colour started at the interface's
    equilibrium), against the same drop with pure +-1 bulks: started pure, the drop gives
    colour to the ambient and shrinks (measured R_model 0.2410 against R_e 0.2507 at
    N = 20, t = 1); started at equilibrium it keeps its size (0.2504) and the jump meets the
    Laplace law on the labelled radius (measured laplace_error 0.021; 0.069 pure, with the
    calibrated stress).  The shift is the Gibbs-Thomson value sigma / (4 beta R) =
    0.2357 eps / R (0.0354; measured 0.0343)."""
    from mpi4py import MPI

    comm1 = Comm(MPI.COMM_SELF)
    eq = run_case("static_drop", 20, comm1, {"model": "diffuse"})
    pure = run_case("static_drop", 20, comm1, {"model": "diffuse", "equilibrium_start": 0})
    me, mp = eq["metrics"], pure["metrics"]
    Re = me["R_equivalent"]
    assert abs(me["R_model"] - Re) < 0.005 * Re, me
    assert mp["R_model"] < Re - 0.02 * Re, mp
    assert me["laplace_error"] < 0.03, me
    assert me["laplace_error_own_radius"] < 0.03, me
    assert mp["laplace_error"] > 2 * me["laplace_error"], (mp, me)
    assert me["colour_sum_drift"] < 1e-10, me
    assert me["spurious_ca"] < 1e-3, me


def test_equilibrium_start_shift_is_the_gibbs_thomson_value(comm):
    """interface.equilibrium_start: after the frozen relaxation of a drop of radius R the
    bulk colour is shifted by phi_0 / (2 beta), which for a circle is sigma / (4 beta R)
    (the Gibbs-Thomson chemical potential sigma / (2 R) over f''(+-1) = 2 beta); the sum
    of C then grows by that shift times the particle count."""
    raw = CASES["static_drop"].build(20, {"model": "diffuse", "end": 0.01})
    sim = Simulation(validate(raw), comm)
    m = sim.model
    R = 0.25
    expect = m.sigma / (4.0 * m.beta * R)
    assert sim.solver.relax_shift == pytest.approx(expect, rel=0.1)
    n_liq = int((sim.P.real("phase") == m.liquid).sum())
    n = sim.P.n_real
    assert float(sim.P.real("C").sum()) == pytest.approx(2 * n_liq - n + sim.solver.relax_shift * n, rel=1e-9)
    raw["interface"]["equilibrium_start"] = False
    assert Simulation(validate(raw), comm).solver.relax_shift == 0.0


def test_mixture_viscosity_takes_the_bulk_shift_off():
    """Eq. 25 with the equilibrium start's shift: the bulks at +-1 + shift get their own
    viscosities (without it the steep harmonic rule gives the water at C = 0.942 of the
    1000:1 bubble 0.39 of its viscosity)."""
    kind = np.zeros(3, np.int8)
    phase = np.zeros(3, np.int64)
    mu = np.empty(3)
    shift = -0.058
    C = np.array([1.0 + shift, -1.0 + shift, shift])
    diffuse.mixture_viscosity(3, kind, phase, C, 1e-3, 1.8e-5, 0, mu, shift)
    assert mu[0] == pytest.approx(1e-3) and mu[1] == pytest.approx(1.8e-5)
    assert mu[2] == pytest.approx(2.0 / (1.0 / 1e-3 + 1.0 / 1.8e-5))
    diffuse.mixture_viscosity(3, kind, phase, C, 1e-3, 1.8e-5, 0, mu)
    assert mu[0] == pytest.approx(0.39e-3, rel=0.02)


def test_the_bulk_shift_is_checkpointed(comm):
    """The mixture viscosity needs the fresh start's shift after a restart too (no relaxation
    then): it travels in the simulation state of the checkpoints."""
    raw = CASES["static_drop"].build(12, {"model": "diffuse", "end": 0.01})
    sim = Simulation(validate(copy.deepcopy(raw)), comm)
    st = sim.state_dict()
    assert st["colour_shift"] == sim.solver.relax_shift != 0.0
    again = Simulation(validate(copy.deepcopy(raw)), comm, particles=sim.P, state=st)
    assert again.solver.relax_shift == sim.solver.relax_shift


def test_static_drop_diffuse_conserves(drop):
    m = drop["metrics"]
    # Korteweg stress pair form: antisymmetric -> total momentum at round-off
    assert m["momentum_abs_max"] < 1e-12, m
    # Cahn-Hilliard transport with symmetric pair weights: sum of C to round-off
    assert m["colour_sum_drift"] < 1e-10, m
    cs = drop["series"]["colour_sum"]
    assert len(cs) > 10


def test_model_off_allocates_nothing_of_the_diffuse_interface(comm):
    raw = _drop_raw()
    raw["interface"] = {"model": "none"}
    sim = Simulation(validate(raw), comm)
    for f in ("C", "gC", "phi", "cn"):
        assert not sim.P.has(f)
    assert not sim.solver.diffuse
    names = set()
    orig = sim.solver.halo.refresh
    sim.solver.halo.refresh = lambda P, nm: (names.update(nm), orig(P, nm))[1]
    sim.advance(1.0)
    assert names <= {"x", "v", "rho", "p", "vol", "vv"}
    assert "diffuse" not in sim.solver.timers
    assert sim.integrator.last_limit not in ("capillary", "cahn_hilliard")


def test_diffuse_refreshes_exactly_its_fields(comm):
    sim = Simulation(validate(_drop_raw(relax_time=0.0)), comm)
    assert sim.P.has("C") and sim.P.has("gC") and sim.P.has("phi") and not sim.P.has("cn")
    C, ph = sim.P.real("C"), sim.P.real("phase")
    assert np.array_equal(C, np.where(ph == sim.model.liquid, 1.0, -1.0))  # relax_time 0: sharp
    calls = []
    orig = sim.solver.halo.refresh
    sim.solver.halo.refresh = lambda P, names: (calls.append(tuple(names)), orig(P, names))[1]
    sim.advance(1.0)
    assert calls.count(("phi", "gC")) == 2  # predictor and corrector
    assert ("x", "v", "C") in calls  # the corrector's state refresh carries C
    assert "cn" not in {n for c in calls for n in c}
    assert "diffuse" in sim.solver.timers


def _acoustic_mobility(m):
    """The M whose CH limit on the lattice equals the acoustic limit at rest."""
    dt_ac = m.cfl * m.h / m.c_max
    return m.ch_factor * 2.0 / (dt_ac * 4.0 * (m.beta * m.lattice_lambda + m.kappa * m.lattice_lambda ** 2))


def test_auto_mobility_and_scheme(comm):
    """mobility null: mobility_rule acoustic (default) takes the M whose CH limit equals
    the acoustic one (coupled, no extra steps); capillary sets the interface time
    eps^2/(M beta) to the capillary time at the scale eps unless the acoustic M is
    larger; time.cahn_hilliard auto sub-cycles only where M's limit is below the
    acoustic one."""
    m = build_model(validate(_drop_raw()))
    assert m.mobility_auto and not m.ch_subcycled
    assert m.mobility == pytest.approx(_acoustic_mobility(m), rel=1e-9)
    raw = _drop_raw(mobility_rule="capillary")  # equal densities: the capillary rule is larger
    mc = build_model(validate(raw))
    assert mc.mobility_auto and mc.ch_subcycled
    assert mc.interface_time == pytest.approx(math.sqrt(mc.rho_mean * mc.eps ** 3 / mc.sigma), rel=1e-12)
    assert mc.mobility > 5 * _acoustic_mobility(mc)
    raw["time"]["cahn_hilliard"] = "coupled"
    assert not build_model(validate(raw)).ch_subcycled
    raw = _drop_raw()
    raw["interface"]["mobility"] = 2.0 * _acoustic_mobility(m)
    assert build_model(validate(raw)).ch_subcycled  # its limit is below the acoustic one
    # density ratio 1000 (bubble_rest): the acoustic mobility is the larger, coupled
    mb = build_model(validate(CASES["bubble_rest"].build(12, {"model": "diffuse", "mobility_rule": "capillary"})))
    assert mb.mobility_auto and not mb.ch_subcycled
    assert mb.mobility == pytest.approx(_acoustic_mobility(mb), rel=1e-9)


@pytest.mark.parametrize("form", [0, 1])
def test_frozen_particle_weights_give_the_pair_kernels_laplacians(form):
    """The relaxation and the sub-cycled step apply the two Laplacians as sparse products
    with weights computed once (laplacian_weights + weighted_laplacian); they must give
    what the pair kernels evaluate each time (colour_derivatives' lap C, walls with their
    colour; transport's M lap phi, no flux through walls, and its Gershgorin radius), on a
    disordered set with walls, with both Laplacian forms."""
    from psph.kernels.neighbours import build_neighbour_list
    from psph.kernels.smoothing import KERNELS, pair_wf

    rng = np.random.default_rng(7)
    kid = list(KERNELS).index("wendland_c2")
    dim, dx, h = 2, 0.1, 0.13
    ax = (np.arange(-6, 7) + 0.5) * dx
    pts = np.stack(np.meshgrid(ax, ax, indexing="ij"), axis=-1).reshape(-1, dim)
    kind = (pts[:, 1] < -0.3).astype(np.int8)  # three rows of wall at the bottom
    pts = np.ascontiguousarray(pts + np.where(kind[:, None] == 0, rng.uniform(-0.2, 0.2, pts.shape) * dx, 0.0))
    n = pts.shape[0]
    offsets, nbr = build_neighbour_list(pts, n, n, 2.2 * h)  # (a skin: pairs beyond the support)
    w, f = pair_wf(kid, dim, h, pts, offsets, nbr, n)
    C = np.tanh((pts[:, 0] + 0.3 * pts[:, 1]) / 0.15)
    phi = np.sin(3.0 * pts[:, 0]) * np.cos(2.0 * pts[:, 1])
    vol = dx ** dim * rng.uniform(0.9, 1.1, n)
    lap_ref, g = np.empty(n), np.empty((n, dim))
    diffuse.colour_derivatives(n, offsets, nbr, f, pts, kind, C, vol, kid, h, dim, form, lap_ref, g)
    M = 0.7
    dC_ref = np.empty(n)
    lam_ref = diffuse.transport(n, offsets, nbr, f, pts, kind, phi, vol, kid, h, dim, form, M, dC_ref)
    off = np.empty(n + 1, dtype=offsets.dtype)
    jj = np.empty(nbr.shape[0], dtype=nbr.dtype)
    wa, wb = np.empty(nbr.shape[0]), np.empty(nbr.shape[0])
    lam = diffuse.laplacian_weights(n, offsets, nbr, f, pts, kind, vol, kid, h, dim, form, off, jj, wa, wb)
    assert off[n] < nbr.shape[0]  # the skin's pairs are compacted away
    lap, dC = np.empty(n), np.empty(n)
    diffuse.weighted_laplacian(n, off, jj, kind, C, wa, 1.0, lap)
    diffuse.weighted_laplacian(n, off, jj, kind, phi, wb, M, dC)
    fl = kind == 0
    assert np.abs(lap_ref[fl]).max() > 1.0 and np.abs(dC_ref[fl]).max() > 1.0
    assert np.allclose(lap[fl], lap_ref[fl], rtol=0, atol=1e-12 * np.abs(lap_ref[fl]).max())
    assert np.allclose(dC[fl], dC_ref[fl], rtol=0, atol=1e-12 * np.abs(dC_ref[fl]).max())
    assert np.all(dC[~fl] == 0.0) and np.all(lap[~fl] == 0.0)
    assert lam == pytest.approx(lam_ref, rel=1e-12)


def test_cahn_hilliard_time_step_limit(comm):
    raw = _drop_raw()
    raw["time"]["cahn_hilliard"] = "coupled"
    m0 = build_model(validate(raw))
    raw["interface"]["mobility"] = _acoustic_mobility(m0)
    m = build_model(validate(raw))
    # the CH limit on the lattice equals the acoustic limit at rest
    dt, name = time_step(m, 0.0, 0.0)
    dt_ch = diffuse.time_step_limit(m.mobility, m.beta, m.kappa, m.lattice_lambda, m.ch_factor)
    dt_ac = m.cfl * m.h / m.c_max
    assert dt_ch == pytest.approx(dt_ac, rel=1e-9)
    raw["interface"]["mobility"] = 10 * m.mobility
    m2 = build_model(validate(raw))
    dt2, name2 = time_step(m2, 0.0, 0.0)
    assert name2 == "cahn_hilliard" and dt2 == pytest.approx(dt_ac / 10, rel=1e-9)
    # the limit is a stability bound: 20 steps at 10x the auto mobility stay finite and bounded
    sim = Simulation(validate(raw), comm)
    for _ in range(20):
        sim.advance(1.0)
    assert sim.integrator.last_limit == "cahn_hilliard"
    assert np.abs(sim.P.real("C")).max() < 1.2


def test_subcycled_cahn_hilliard(comm):
    """time.cahn_hilliard: subcycled.  At 10x the acoustic mobility the hydrodynamic step
    stays at the acoustic limit and C takes the sub-steps the coupled scheme would
    have taken as whole steps; sum C is conserved and C stays bounded.  At the acoustic
    mobility (one sub-step per step) it follows the coupled scheme closely."""
    raw = _drop_raw(relax_time=1.0)
    m = build_model(validate(raw))
    m_ac = _acoustic_mobility(m)
    raw["interface"]["mobility"] = 10 * m_ac
    raw["time"]["cahn_hilliard"] = "subcycled"
    sim = Simulation(validate(raw), comm)
    fl = sim.P.real("kind") == 0
    c0 = float(sim.P.real("C")[fl].sum())
    subs = []
    for _ in range(20):
        sim.advance(1.0)
        subs.append(sim.integrator.last_ch_substeps)
    assert sim.integrator.last_limit != "cahn_hilliard"
    dt_ac = m.cfl * m.h / (m.c_max + float(np.abs(sim.P.real("v")).max()) * 2)
    assert sim.dt > 0.5 * dt_ac
    assert min(subs) >= 10 and max(subs) <= 14, subs  # 10x the acoustic M: ~10 sub-steps (lattice disorder)
    C = sim.P.real("C")[sim.P.real("kind") == 0]
    assert abs(float(C.sum()) - c0) < 1e-10 * max(abs(c0), 1.0)
    assert np.abs(C).max() < 1.2
    # one sub-step per step at the acoustic mobility: close to the coupled scheme
    states = {}
    for mode in ("coupled", "subcycled"):
        r = _drop_raw(relax_time=1.0)
        r["time"]["cahn_hilliard"] = mode
        r["interface"]["mobility"] = m_ac  # (one sub-step per step)
        s = Simulation(validate(r), comm)
        for _ in range(20):
            s.advance(1.0)
        order = np.argsort(s.P.real("gid"))
        states[mode] = (s.P.real("C")[order].copy(), s.P.real("v")[order].copy())
    dC = float(np.abs(states["coupled"][0] - states["subcycled"][0]).max())
    vmax = float(np.abs(states["coupled"][1]).max())
    dv = float(np.abs(states["coupled"][1] - states["subcycled"][1]).max())
    assert dC < 0.02 and dv < 0.1 * vmax, (dC, dv, vmax)


def test_oscillating_drop_diffuse_oscillates(comm):
    """The drop of oscillating_drop (nu = 0.01, started with the n = 2 potential flow)
    with mobility_rule capillary (sub-cycled Cahn-Hilliard steps) oscillates: at
    least three zero crossings of I_xx - I_yy in two Lamb periods and a damped-sinusoid
    fit that describes the signal (the coupled scheme at the acoustic mobility left the
    drop over-damped; full figures at 20 and 40 per diameter in docs/validation.md).
    Measured at N = 16 (eps / R = 0.19): 3 crossings, period +19 % (fit) / +3.8 % (zero
    crossings), damping 8.8 / s, fit residual 0.014; sum C drift 4e-16."""
    r = run_case("oscillating_drop", 16, comm, {"model": "diffuse", "end": 0.65, **CUBIC})
    m = r["metrics"]
    assert m["n_zero_crossings"] >= 3, m
    assert m["fit_residual"] < 0.05, m
    assert 0.0 < m["period_error"] < 0.3, m  # coarse: eps / R = 0.19
    assert m["period_error_zero_crossings"] < 0.1, m
    assert 0.0 < m["damping_rate_fit"] < 12.0, m
    assert m["colour_sum_drift"] < 1e-10, m


@pytest.mark.parametrize("change, key", [
    (lambda r: r["interface"].update(form="curvature"), "interface.form"),
    (lambda r: r["interface"].update(width=1e-6), "interface.width"),
    (lambda r: r["interface"].update(mobility=-1.0), "interface.mobility"),
    (lambda r: r["interface"].update(contact_angle=200.0), "interface.contact_angle"),
    (lambda r: r["interface"].update(laplacian="fourth"), "interface.laplacian"),
])
def test_config_errors(change, key):
    raw = copy.deepcopy(_drop_raw())
    change(raw)
    with pytest.raises(ConfigError) as e:
        validate(raw)
    assert key in str(e.value)


def test_viscous_limit_takes_the_mixture_viscosity_of_each_particle(comm, monkeypatch):
    """Eq. 25 gives each particle a viscosity from its colour, at its own density: at
    1000:1 a gas particle whose colour has moved towards the liquid's (C = 0.5: mu ~ 3.8
    mu_air at rho_air) is more diffusive than either phase, and the viscous time-step limit
    must see it (it took the phases' largest mu / rho0 until session 20)."""
    import psph.integrate as integrate

    sim = Simulation(validate(CASES["bubble_rest"].build(12, {"model": "diffuse"})), comm)
    P, m = sim.P, sim.model
    gas = np.flatnonzero((P.real("kind") == 0) & (P.real("phase") != m.liquid))
    P.real("C")[gas[0]] = 0.5 + sim.solver.relax_shift
    seen = []
    real = integrate.time_step

    def spy(model, vmax, amax, lam=0.0, nu=0.0):
        seen.append(nu)
        return real(model, vmax, amax, lam, nu)

    monkeypatch.setattr(integrate, "time_step", spy)
    sim.advance(1.0)
    mu_l, mu_g = float(m.mu[m.liquid]), float(m.mu[1 - m.liquid])
    mu_mix = 1.0 / (0.75 / mu_l + 0.25 / mu_g)  # Eq. 25 at c = 0.5
    # the first evaluation (the step's dt) sees the particle as set
    rho_g = float(m.rho0[1 - m.liquid])
    assert seen[0] >= 0.95 * mu_mix / rho_g  # (the particle's summation density: ~ rho0 of air)
    assert seen[0] > 3.0 * m.nu_max  # mu_mix / rho_gas ~ 3.8 nu_air
    dt_phases, _ = real(m, 0.0, 0.0)
    big = 1e3 * m.nu_max  # and the limit uses it: a viscosity large enough binds
    dt, name = real(m, 0.0, 0.0, 0.0, big)
    assert name == "viscous" and dt < dt_phases
    assert dt == pytest.approx(m.viscous_factor * m.h ** 2 / big * (0.6 if m.viscous_full_factor > 0 else 1.0))
