"""Scene building from YAML alone: lattice fill, shapes, wall layers, solid bodies, slip."""
import numpy as np
import pytest

from psph.config import validate
from psph.geometry import build_shape, lattice
from psph.model import build_model
from psph.parallel.comm import Comm
from psph.scene import generate


def base(**over):
    cfg = {
        "dim": 2,
        "domain": {"lo": [0.0, 0.0], "hi": [1.0, 1.0]},
        "resolution": {"dx": 0.05},
        "phases": {"w": {"rho0": 1000.0, "mu": 1.0}},
        "eos": {"sound_speed": 10.0},
        "fluid": [{"shape": {"all": True}, "phase": "w"}],
        "time": {"end": 1.0},
    }
    cfg.update(over)
    return validate(cfg)


def test_lattice_is_cell_centred():
    p = lattice([0, 0], [1, 0.5], 0.25)
    assert p.shape == (8, 2)
    assert np.allclose(sorted(set(p[:, 0])), [0.125, 0.375, 0.625, 0.875])


def test_shapes_union_difference():
    s = build_shape({"difference": [{"box": {"lo": [0, 0], "hi": [1, 1]}},
                                    {"circle": {"center": [0.5, 0.5], "radius": 0.25}}]}, 2)
    pts = np.array([[0.5, 0.5], [0.1, 0.1], [2, 2]])
    assert s.contains(pts).tolist() == [False, True, False]
    u = build_shape({"union": [{"sphere": {"center": [0, 0, 0], "radius": 1}},
                               {"cylinder": {"center": [3, 0, 0], "radius": 0.5, "axis": 2, "lo": -1, "hi": 1}}]}, 3)
    assert u.contains(np.array([[0.5, 0, 0], [3.2, 0, 0.5], [3.2, 0, 1.5]])).tolist() == [True, True, False]


def test_face_walls_have_enough_layers_and_corners():
    cfg = base(walls=[{"faces": ["x-", "x+", "y-"]}])
    m = build_model(cfg)
    sc = generate(cfg, m)
    nl = int(np.ceil(m.support / m.dx - 1e-9))
    x = sc.data["x"][sc.data["kind"] == 1]
    assert sc.n_fluid == 400
    # three faces of nl layers, plus two bottom corners of nl x nl
    assert sc.n_wall == 2 * 20 * nl + 20 * nl + 2 * nl * nl
    assert x[:, 1].max() < 1.0 and x[:, 1].min() == pytest.approx(-(nl - 0.5) * 0.05)
    assert sc.open_faces == ["y+"]


def test_solid_body_walls_are_a_shell():
    cfg = base(walls=[{"shape": {"circle": {"center": [0.5, 0.5], "radius": 0.3}}}])
    m = build_model(cfg)
    sc = generate(cfg, m)
    xw = sc.data["x"][sc.data["kind"] == 1]
    xf = sc.data["x"][sc.data["kind"] == 0]
    r_w = np.hypot(xw[:, 0] - 0.5, xw[:, 1] - 0.5)
    r_f = np.hypot(xf[:, 0] - 0.5, xf[:, 1] - 0.5)
    nl = int(np.ceil(m.support / m.dx - 1e-9))
    assert r_f.min() > 0.3  # no fluid inside the body
    assert r_w.max() <= 0.3 and r_w.min() > 0.3 - (nl + 1) * 0.05  # only the surface layers
    assert sc.n_wall > 0


def test_initial_velocity_and_pressure_expressions():
    cfg = base(params={"U": 2.0}, fluid=[{"shape": {"all": True}, "phase": "w",
                                          "velocity": ["U*y", 0], "pressure": "100*(1 - y)"}])
    sc = generate(cfg, build_model(cfg))
    x, v = sc.data["x"], sc.data["v"]
    assert np.allclose(v[:, 0], 2.0 * x[:, 1]) and np.all(v[:, 1] == 0)
    assert np.all(np.diff(sc.data["rho"][np.argsort(x[:, 1])]) <= 1e-12)  # denser at the bottom


def test_free_slip_channel_has_plug_flow():
    """Free-slip walls exert no shear: a body force accelerates the fluid uniformly."""
    from psph.simulation import Simulation
    from mpi4py import MPI

    cfg = validate({
        "dim": 2, "domain": {"lo": [0, 0], "hi": [0.4, 1.0], "periodic": [True, False]},
        "resolution": {"dx": 0.05}, "phases": {"w": {"rho0": 1.0, "mu": 0.1}},
        "eos": {"sound_speed": 10.0}, "body_force": [1.0, 0.0],
        "fluid": [{"shape": {"all": True}, "phase": "w"}],
        "walls": [{"faces": ["y-", "y+"], "slip": "free_slip"}], "time": {"end": 0.2}})
    sim = Simulation(cfg, Comm(MPI.COMM_SELF))
    while sim.t < 0.2 - 1e-12:
        sim.advance(0.2)
    u = sim.P.real("v")[sim.P.real("kind") == 0, 0]
    assert np.allclose(u, 0.2, rtol=1e-3), (u.min(), u.max())


def test_lennard_jones_option_runs_and_keeps_particles_inside(tmp_path):
    from psph.simulation import Simulation
    from mpi4py import MPI

    cfg = validate({
        "dim": 2, "domain": {"lo": [0, 0], "hi": [0.5, 0.5]},
        "resolution": {"dx": 0.025}, "phases": {"w": {"rho0": 1000.0, "mu": 1e-3}},
        "eos": {"velocity_scale": 2.0}, "density": {"method": "continuity"},
        "viscosity": {"artificial_alpha": 0.1}, "body_force": [0, -9.81],
        "wall_repulsion": {"enabled": True},
        "fluid": [{"shape": {"box": {"lo": [0, 0], "hi": [0.2, 0.4]}}, "phase": "w"}],
        "walls": [{"faces": ["x-", "x+", "y-"]}], "time": {"end": 0.05}})
    sim = Simulation(cfg, Comm(MPI.COMM_SELF))
    assert sim.model.lj_strength == pytest.approx(15 * 9.81 * 0.025)
    while sim.t < 0.05 - 1e-12:
        sim.advance(0.05)
    x = sim.P.real("x")[sim.P.real("kind") == 0]
    assert x[:, 0].min() > 0 and x[:, 0].max() < 0.5 and x[:, 1].min() > 0
    assert x[:, 0].max() > 0.1875 + 0.01  # the column front (initially 0.1875) has moved out
