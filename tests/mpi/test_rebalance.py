"""Load balancing inside a running simulation (run under mpirun -n 2)."""
import numpy as np
import pytest

from psph.config import load
from psph.parallel.comm import world
from psph.parallel.decomposition import SlabDecomposition, imbalance
from psph.simulation import Simulation


@pytest.mark.mpi(min_size=2)
def test_rebalance_restores_balance_and_keeps_ids(root, caplog):
    comm = world()
    cfg = load(root / "configs" / "dam_break.yaml", ["resolution.dx=0.01"])
    sim = Simulation(cfg, comm)
    ids0 = np.sort(np.concatenate(comm.allgather(sim.P.real("gid").copy())))
    # Skew the decomposition: the worst-balanced of a few valid slab layouts.
    ax = sim.decomp.axis
    lo, hi = sim.domain.lo[ax], sim.domain.hi[ax]
    P = comm.size
    best, worst = None, 0.0
    for frac in np.linspace(0.1, 0.9, 17):
        b = np.linspace(lo, lo + frac * (hi - lo), P + 1)
        b[-1] = hi
        d = SlabDecomposition(ax, b)
        try:
            d.check(sim.radius, periodic=False)
        except ValueError:
            continue
        own = d.owner(sim.P.real("x")[:, ax])
        counts = comm.sum_array(np.bincount(own, minlength=P).astype(np.int64))
        imb = counts.max() / counts.mean()
        if imb > worst:
            best, worst = d, imb
    sim.decomp = best
    sim.solver.set_decomposition(sim.decomp)
    sim._migrate(comm, sim.P, sim.domain, sim.decomp)
    before = imbalance(comm, sim.P.n_real)
    assert before > 1.3
    with caplog.at_level("INFO", logger="psph.sim"):
        assert sim.rebalance()
    after = imbalance(comm, sim.P.n_real)
    assert after < 1.1 < before
    ids1 = np.sort(np.concatenate(comm.allgather(sim.P.real("gid").copy())))
    assert np.array_equal(ids0, ids1)
    for _ in range(5):
        sim.advance(1.0)
    ids2 = np.sort(np.concatenate(comm.allgather(sim.P.real("gid").copy())))
    assert np.array_equal(ids0, ids2)
    if comm.rank == 0:
        assert any("rebalanced at step" in r.message and "->" in r.message for r in caplog.records)
