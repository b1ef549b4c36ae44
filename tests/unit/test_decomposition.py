"""Slab decomposition without MPI traffic (COMM_SELF where a comm is needed)."""
from __future__ import annotations

import json

import numpy as np
import pytest
from mpi4py import MPI

from psph.domain import Domain
from psph.parallel.comm import Comm
from psph.parallel.decomposition import DecompositionError, SlabDecomposition, imbalance
from psph.parallel.halo import Halo

SELF = Comm(MPI.COMM_SELF)


def test_uniform_picks_longest_axis_and_exact_ends():
    d = Domain((0.0, -1.0, 0.0), (1.0, 2.0, 0.5), (False, True, False))
    s = SlabDecomposition.uniform(d, 3)
    assert s.axis == 1
    assert s.bounds[0] == -1.0 and s.bounds[-1] == 2.0
    assert np.allclose(s.widths(), 1.0)


def test_owner_edges():
    d = Domain((0.0, 0.0), (4.0, 1.0), (False, False))
    s = SlabDecomposition.uniform(d, 4)
    x = np.array([-0.5, 0.0, 0.999, 1.0, 2.5, 3.999, 4.0, 7.0])
    assert s.owner(x).tolist() == [0, 0, 0, 1, 2, 3, 3, 3]
    assert s.owner(np.zeros(0)).shape == (0,)


def test_thin_slab_error_names_slab_width_and_radius():
    tiny = Domain((0.0, 0.0), (0.1, 0.05), (True, True))
    s = SlabDecomposition.uniform(tiny, 8)
    with pytest.raises(DecompositionError) as err:
        s.check(0.05)
    msg = str(err.value)
    assert "too small for 8 ranks" in msg and "0.05" in msg and "0.1" in msg
    # enough total length, but one slab thinner than the radius
    s = SlabDecomposition(0, [0.0, 0.2, 0.25, 1.0])
    with pytest.raises(DecompositionError, match=r"slab 1 \[0.2, 0.25\) .* width 0.05.*radius 0.1"):
        s.check(0.1)
    s.check(0.04)  # fine
    assert issubclass(DecompositionError, ValueError)


def test_halo_refuses_thin_decomposition_without_mpi_traffic():
    tiny = Domain((0.0, 0.0), (0.1, 0.05), (True, True))
    with pytest.raises(DecompositionError):  # 1 rank, periodic axis shorter than the radius
        Halo(SELF, tiny, SlabDecomposition.uniform(tiny, 1), 0.2)
    with pytest.raises(DecompositionError, match="8 slabs"):  # slab count != rank count
        Halo(SELF, tiny, SlabDecomposition.uniform(tiny, 8), 0.01)
    with pytest.raises(DecompositionError, match="periodic axis 1"):
        Halo(SELF, tiny, SlabDecomposition.uniform(tiny, 1), 0.08)
    with pytest.raises(DecompositionError, match="do not span the domain"):
        Halo(SELF, tiny, SlabDecomposition(0, [0.0, 0.09]), 0.01)


def test_single_rank_nonperiodic_needs_no_width():
    d = Domain((0.0,), (0.01,), (False,))
    SlabDecomposition.uniform(d, 1).check(1.0, periodic=False)
    with pytest.raises(DecompositionError):
        SlabDecomposition.uniform(d, 1).check(1.0, periodic=True)


def test_bad_bounds():
    with pytest.raises(DecompositionError, match="strictly increasing"):
        SlabDecomposition(0, [0.0, 0.5, 0.5, 1.0])
    with pytest.raises(DecompositionError):
        SlabDecomposition(0, [0.0])


def test_dict_round_trip_is_json():
    s = SlabDecomposition(1, [0.0, 0.3, 1.0 / 3.0 + 0.5, 2.0])
    t = SlabDecomposition.from_dict(json.loads(json.dumps(s.to_dict())))
    assert t == s and t.bounds.tolist() == s.bounds.tolist()


@pytest.mark.parametrize("weighted", [False, True])
def test_balanced_quantiles(weighted):
    """With nparts=4 on one rank: each slab holds a quarter of the load, up to
    the content of the two bins its faces fall in."""
    d = Domain((0.0, 0.0), (10.0, 1.0), (True, False))
    rng = np.random.default_rng(0)
    x = rng.exponential(2.0, 60000)
    x = x[x < 10.0]
    w = 1.0 + (x > 3.0) * 5.0 if weighted else np.ones_like(x)
    s = SlabDecomposition.balanced(SELF, d, x, weights=w if weighted else None, nparts=4)
    nb = 256 * 4
    hist = np.bincount((x / 10.0 * nb).astype(int), weights=w, minlength=nb)
    loads = np.bincount(s.owner(x), weights=w, minlength=4)
    assert np.all(np.abs(loads - w.sum() / 4) <= 2 * hist.max())
    assert 2 * hist.max() < 0.05 * w.sum() / 4  # the bound is tight enough to mean something
    # in-bin interpolation does much better than that bound in practice
    assert np.abs(loads / (w.sum() / 4) - 1).max() < 0.005


def test_balanced_min_width_and_empty():
    d = Domain((0.0, 0.0), (1.0, 1.0), (False, False))
    s = SlabDecomposition.balanced(SELF, d, np.full(1000, 0.5), nparts=4, min_width=0.2)
    assert np.all(s.widths() >= 0.2 - 1e-12)
    s.check(0.2)  # exactly min_width wide passes (rounding is padded)
    e = SlabDecomposition.balanced(SELF, d, np.zeros(0), nparts=5)
    assert e == SlabDecomposition.uniform(d, 5, axis=0)
    with pytest.raises(DecompositionError, match="too small"):
        SlabDecomposition.balanced(SELF, d, np.zeros(0), nparts=5, min_width=0.3)


def test_imbalance_one_rank():
    assert imbalance(SELF, 17) == 1.0
    assert imbalance(SELF, 0) == 1.0


def test_halo_set_decomposition_validates_and_drops_plan():
    from psph.state import Particles

    d = Domain((0.0, 0.0), (1.0, 1.0), (True, True))
    halo = Halo(SELF, d, SlabDecomposition.uniform(d, 1), 0.1)
    p = Particles(2)
    p.add_real({"gid": np.arange(3), "x": np.array([[0.05, 0.5], [0.5, 0.5], [0.95, 0.95]])}, 3)
    halo.build(p)
    assert p.n_ghost == 4  # particle 0: +x image; particle 2: -x, -y and the corner
    with pytest.raises(DecompositionError):
        halo.set_decomposition(SlabDecomposition.uniform(d, 2))
    halo.set_decomposition(SlabDecomposition(1, [0.0, 1.0]))
    with pytest.raises(RuntimeError, match="stale"):
        halo.refresh(p, ["v"])
    halo.build(p)
    assert p.n_ghost == 4
