"""The CSF colour gradient next to a wall (psph/physics/csf.py, interface.wall_colour).

A drop particle within the kernel's reach of a wall, with a film of the other
phase between: with ``wall_colour`` naming the film's phase the wall completes
its support exactly as if the film went on; under the neutral default the wall
is left out and the interface facing the wall looks weaker."""
import copy

import numpy as np
import pytest

from psph.config import ConfigError, load, validate
from psph.geometry import lattice
from psph.kernels.neighbours import build_neighbour_list
from psph.kernels.smoothing import get_kernel, pair_values
from psph.model import build_model
from psph.physics.csf import colour_gradient
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _gradients(as_wall, c_wall):
    """2D lattice (dx 0.1) of a disc of colour 1 (radius 0.35, centre (0, 0.1)) in
    colour 0; the rows y < -0.3 are walls (as_wall) or fluid of colour 0."""
    dx, h = 0.1, 0.15
    x = np.ascontiguousarray(lattice(np.array([-1.0, -0.6]), np.array([1.0, 1.0]), dx))
    n = x.shape[0]
    C = (((x - [0.0, 0.1]) ** 2).sum(axis=1) <= 0.35 ** 2).astype(float)
    kind = np.zeros(n, dtype=np.int64)
    below = x[:, 1] < -0.3
    if as_wall:
        kind[below] = 1
    assert not (C[below] > 0).any()
    rho = np.ones(n)
    vol = np.full(n, dx * dx)
    kinfo = get_kernel("cubic_spline")
    offsets, nbr = build_neighbour_list(x, n, n, kinfo.support * h)
    _, f, _ = pair_values(kinfo.kid, 2, h, x, offsets, nbr, n)
    out = np.zeros((n, 2))
    colour_gradient(n, offsets, nbr, f, x, kind, C, rho, vol, 2, out, c_wall)
    return x, C, below, out


def test_walls_of_the_film_colour_complete_the_support_exactly():
    x, C, below, fluid = _gradients(False, -1.0)
    _, _, _, walls = _gradients(True, 0.0)
    fl = ~below
    assert np.array_equal(walls[fl], fluid[fl])  # the same sums term by term
    assert np.all(walls[below] == 0.0)  # walls carry no normal themselves


def test_neutral_walls_weaken_the_interface_facing_them():
    x, C, below, full = _gradients(False, -1.0)
    _, _, _, neutral = _gradients(True, -1.0)
    # the drop's particles with a wall row within the kernel's support (2h = 0.3)
    dmin = np.sqrt(((x[:, None, :] - x[None, below, :]) ** 2).sum(axis=2)).min(axis=1)
    drop = C == 1.0
    near = drop & (dmin < 0.3 - 1e-9)
    assert near.sum() >= 3
    # the normal points into the drop (+y at its bottom); without the wall's colour it is shorter
    assert np.all(neutral[near, 1] < full[near, 1])
    assert np.array_equal(neutral[drop & ~near], full[drop & ~near])
    # ambient particles see nothing of it: a wall of their own colour adds nothing either way
    amb = (C == 0.0) & ~below
    assert np.array_equal(neutral[amb], full[amb])


def test_wall_colour_config():
    cfg = load(ROOT / "configs" / "poiseuille_drop.yaml", overrides=["interface.wall_colour=matrix"])
    m = build_model(cfg)
    assert m.wall_colour == 0.0 and "walls of colour 0" in m.summary()
    assert build_model(load(ROOT / "configs" / "poiseuille_drop.yaml")).wall_colour < 0
    assert build_model(load(ROOT / "configs" / "poiseuille_drop.yaml",
                            overrides=["interface.wall_colour=drop"])).wall_colour == 1.0
    with pytest.raises(ConfigError, match="interface.wall_colour.*must name one of the phases"):
        load(ROOT / "configs" / "poiseuille_drop.yaml", overrides=["interface.wall_colour=water"])
    with pytest.raises(ConfigError, match="interface.wall_colour.*csf setting"):
        load(ROOT / "configs" / "poiseuille_drop.yaml",
             overrides=["interface.wall_colour=matrix", "interface.model=diffuse"])
