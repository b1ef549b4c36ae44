"""Snapshots and XDMF on whatever rank count the test runs (1, 2, 3).

    mpirun -n 2 python -m pytest --with-mpi tests/mpi/test_io_snapshot.py -q

Every rank reads the files back itself (serial h5py, small data), so an
assertion fails on all ranks alike instead of leaving some in a collective.
"""
from __future__ import annotations

import os
import shutil
import tempfile
import xml.etree.ElementTree as ET

import h5py
import numpy as np
import pytest
from mpi4py import MPI

import psph
from psph.io import (
    OutputError,
    SnapshotSeries,
    rank_file_name,
    read_snapshot,
    snapshot_pieces,
    write_snapshot,
)
from psph.io.xdmf import number_type
from psph.parallel.comm import Comm
from psph.state import CORE_FIELDS, FieldSpec, Particles

pytestmark = pytest.mark.mpi

EXTRA = (FieldSpec("C", np.dtype(np.float64), 0, "", "colour"),
         FieldSpec("tau", np.dtype(np.float32), 3, "Pa", "three float32 components"))
SNAP_FIELDS = ["gid", "x", "v", "rho", "p", "C", "kind", "tau"]
HAVE_MPIO = bool(h5py.get_config().mpi)
LAYOUTS = [pytest.param("mpio", marks=pytest.mark.skipif(not HAVE_MPIO, reason="h5py without MPI")), "split"]


# ------------------------------------------------------------------ helpers
def world() -> Comm:
    return Comm(MPI.COMM_WORLD)


@pytest.fixture
def shared_dir():
    comm = MPI.COMM_WORLD
    d = tempfile.mkdtemp(prefix="psph_io_") if comm.rank == 0 else None
    d = comm.bcast(d, root=0)
    yield d
    comm.Barrier()
    if comm.rank == 0:
        shutil.rmtree(d, ignore_errors=True)


def expected(gid: np.ndarray, dim: int) -> dict:
    """Field values as a function of the global id (so any rank can check)."""
    g = gid.astype(np.float64)
    k = np.arange(dim)
    return {
        "gid": gid,
        "x": g[:, None] * 1e-3 + 0.1 * k[None, :],
        "v": np.sin(g[:, None] + k[None, :]),
        "m": 1e-3 * (1 + gid % 7),
        "rho": 1000.0 + 0.25 * g,
        "p": 1.5 * g - 3.0,
        "kind": (gid % 2).astype(np.int8),
        "phase": (gid % 3).astype(np.int8),
        "C": np.cos(g),
        "tau": (g[:, None] * np.array([1.0, 2.0, 3.0]) + 0.1).astype(np.float32),
    }


def counts_for(size: int, zero_rank: int | None = None, base: int = 23) -> list[int]:
    c = [base + 5 * r for r in range(size)]
    if zero_rank is not None:
        c[zero_rank] = 0
    return c


def make_particles(comm: Comm, counts: list[int], dim: int = 2) -> Particles:
    """Rank r owns counts[r] particles; gids are non-contiguous and stored in
    reverse order; a few ghosts (gid -1) follow and must never be written."""
    n = counts[comm.rank]
    off = sum(counts[: comm.rank])
    gid = (3 * (off + np.arange(n)) + 1)[::-1].astype(np.int64)
    p = Particles(dim, capacity=4, fields=CORE_FIELDS + EXTRA)
    p.add_real(expected(gid, dim), n)
    ghost = expected(np.full(4, -1, dtype=np.int64), dim)
    p.append_ghosts(ghost, 4)
    return p


def all_gids(counts) -> np.ndarray:
    return (3 * np.arange(sum(counts)) + 1).astype(np.int64)


def check_read_back(data: dict, counts, dim: int, fields=SNAP_FIELDS):
    gids = all_gids(counts)
    assert sorted(data) == sorted(fields)
    assert data["gid"].shape == (gids.size,)
    assert np.array_equal(np.sort(data["gid"]), gids), "gid set differs from the written set"
    order = np.argsort(data["gid"])
    exp = expected(gids, dim)
    for nm in fields:
        got = data[nm][order]
        assert got.dtype == exp[nm].dtype, nm
        assert got.shape == exp[nm].shape, nm
        assert np.array_equal(got, exp[nm]), f"field {nm} differs"


# -------------------------------------------------------------------- tests
@pytest.mark.parametrize("layout", LAYOUTS)
@pytest.mark.parametrize("dim", [2, 3])
def test_snapshot_round_trip(shared_dir, layout, dim):
    comm = world()
    counts = counts_for(comm.size)
    p = make_particles(comm, counts, dim)
    path = os.path.join(shared_dir, f"snap_{dim}.h5")
    cfg = {"scene": "drop", "dx": 1e-4, "phases": [{"rho": 1000.0}, {"rho": 1.2}]}
    attrs = {"time": 0.125, "step": 40, "nranks": comm.size, "psph_version": psph.__version__,
             "config": cfg, "config_yaml": "scene: drop\ndx: 1.0e-4\n", "tags": ["a", "b"],
             "lo": [0.0, 0.5], "restart": False}
    write_snapshot(comm, path, p, SNAP_FIELDS, attrs, layout=layout)

    data, got = read_snapshot(path)
    check_read_back(data, counts, dim)
    assert got["time"] == 0.125 and got["step"] == 40 and got["nranks"] == comm.size
    assert got["psph_version"] == psph.__version__
    assert got["config"] == cfg  # dict stored as JSON, decoded on read
    assert got["config_yaml"].startswith("scene: drop")
    assert got["tags"] == ["a", "b"] and got["lo"] == [0.0, 0.5] and got["restart"] is False
    assert got["n_total"] == sum(counts) and got["dim"] == dim
    assert got["writer_ranks"] == comm.size and got["layout"] == layout
    assert got["fields"] == SNAP_FIELDS
    with h5py.File(path, "r") as f:
        units = {nm: f[nm].attrs["unit"] for nm in SNAP_FIELDS}
        assert all(f[nm].is_virtual == (layout == "split") for nm in SNAP_FIELDS)
    assert units["x"] == "m" and units["v"] == "m/s" and units["rho"] == "kg/m^3"
    assert units["p"] == "Pa" and units["tau"] == "Pa" and units["gid"] == "" and units["C"] == ""
    start, count = snapshot_pieces(path)
    assert count.tolist() == counts
    assert start.tolist() == np.concatenate([[0], np.cumsum(counts)[:-1]]).tolist()
    # each piece holds exactly its rank's rows, in its order
    s, c = int(start[comm.rank]), int(count[comm.rank])
    assert np.array_equal(data["gid"][s : s + c], p.real("gid"))
    pieces = [rank_file_name(path, r) for r in range(comm.size)]
    assert all(os.path.exists(q) for q in pieces) == (layout == "split")
    assert not os.path.exists(path + ".tmp")


def test_env_forces_fallback_layout(shared_dir, monkeypatch):
    monkeypatch.setenv("PSPH_NO_MPIO", "1")
    comm = world()
    counts = counts_for(comm.size)
    p = make_particles(comm, counts, 2)
    path = os.path.join(shared_dir, "snap_env.h5")
    write_snapshot(comm, path, p, SNAP_FIELDS, {"time": 1.0})
    data, attrs = read_snapshot(path)
    assert attrs["layout"] == "split"
    check_read_back(data, counts, 2)
    comm.barrier()
    # same names and shapes as the parallel layout
    if HAVE_MPIO:
        monkeypatch.delenv("PSPH_NO_MPIO")
        path2 = os.path.join(shared_dir, "snap_mpio.h5")
        write_snapshot(comm, path2, p, SNAP_FIELDS, {"time": 1.0})
        data2, attrs2 = read_snapshot(path2)
        assert attrs2["layout"] == "mpio"
        assert {k: (v.shape, v.dtype) for k, v in data.items()} == {k: (v.shape, v.dtype) for k, v in data2.items()}
        assert all(np.array_equal(data[k], data2[k]) for k in data)


@pytest.mark.parametrize("layout", LAYOUTS)
def test_rank_with_zero_particles(shared_dir, layout):
    comm = world()
    counts = counts_for(comm.size, zero_rank=comm.size - 1)
    p = make_particles(comm, counts, 3)
    path = os.path.join(shared_dir, "snap_zero.h5")
    write_snapshot(comm, path, p, SNAP_FIELDS, {"time": 0.0}, layout=layout)
    data, attrs = read_snapshot(path)
    check_read_back(data, counts, 3)
    assert snapshot_pieces(path)[1].tolist() == counts


@pytest.mark.parametrize("layout", LAYOUTS)
def test_no_particles_anywhere(shared_dir, layout):
    comm = world()
    counts = [0] * comm.size
    p = make_particles(comm, counts, 2)
    path = os.path.join(shared_dir, "snap_empty.h5")
    write_snapshot(comm, path, p, SNAP_FIELDS, {"time": 0.0}, layout=layout)
    data, attrs = read_snapshot(path)
    assert attrs["n_total"] == 0
    assert data["x"].shape == (0, 2) and data["gid"].shape == (0,)


@pytest.mark.parametrize("layout", LAYOUTS)
def test_xdmf_series_and_restart(shared_dir, layout):
    comm = world()
    counts = counts_for(comm.size)
    p = make_particles(comm, counts, 2)
    xdmf = os.path.join(shared_dir, "particles.xdmf")
    series = SnapshotSeries(comm, xdmf)
    times = [0.0, 0.5, 1.0]
    for i, t in enumerate(times):
        series.write(comm, os.path.join(shared_dir, f"snap_{i:06d}.h5"), p, SNAP_FIELDS,
                     {"time": t, "step": 10 * i}, layout=layout)
    comm.barrier()

    def grids():
        root = ET.parse(xdmf).getroot()
        coll = root.find("Domain/Grid")
        assert coll.get("GridType") == "Collection" and coll.get("CollectionType") == "Temporal"
        return coll.findall("Grid")

    gs = grids()
    assert [float(g.find("Time").get("Value")) for g in gs] == times
    n = sum(counts)
    for g in gs:
        topo = g.find("Topology")
        assert topo.get("TopologyType") == "Polyvertex" and int(topo.get("NumberOfElements")) == n
        geom = g.find("Geometry")
        assert geom.get("GeometryType") == "XY"
        items = [geom.find("DataItem")] + [a.find("DataItem") for a in g.findall("Attribute")]
        names = {a.get("Name"): a.get("AttributeType") for a in g.findall("Attribute")}
        assert names == {"gid": "Scalar", "v": "Vector", "rho": "Scalar", "p": "Scalar", "C": "Scalar",
                         "kind": "Scalar", "tau": "Vector"}
        for it in items:
            fn, ds = it.text.strip().split(":")
            with h5py.File(os.path.join(shared_dir, fn), "r") as f:
                d = f[ds]
                assert [int(s) for s in it.get("Dimensions").split()] == list(d.shape), (fn, ds)
                assert (it.get("NumberType"), int(it.get("Precision"))) == number_type(d.dtype)
                assert d.shape[0] == n
    assert not [q for q in os.listdir(shared_dir) if ".tmp" in q]
    comm.barrier()  # everyone has read the old .xdmf before rank 0 rewrites it

    # restart at t = 0.5: the series is rebuilt from the files, the t = 1 entry dropped
    series2 = SnapshotSeries.from_directory(comm, xdmf, t_max=0.5)
    assert [e.time for e in series2.entries] == [0.0, 0.5]
    assert [float(g.find("Time").get("Value")) for g in grids()] == [0.0, 0.5]
    # the restarted run appends (and overwrites the file of the dropped entry)
    series2.write(comm, os.path.join(shared_dir, "snap_000002.h5"), p, SNAP_FIELDS, {"time": 0.75},
                  layout=layout)
    comm.barrier()
    assert [float(g.find("Time").get("Value")) for g in grids()] == [0.0, 0.5, 0.75]
    assert [e.filename for e in series2.entries] == ["snap_000000.h5", "snap_000001.h5", "snap_000002.h5"]


def test_unwritable_folder_raises_on_all_ranks(shared_dir):
    comm = world()
    counts = counts_for(comm.size)
    p = make_particles(comm, counts, 2)
    blocker = os.path.join(shared_dir, "a_file")
    if comm.rank == 0:
        with open(blocker, "w") as fh:
            fh.write("not a folder")
    comm.barrier()
    bad = os.path.join(blocker, "sub", "snap.h5")
    with pytest.raises(OutputError, match="a_file"):
        write_snapshot(comm, bad, p, SNAP_FIELDS, {"time": 0.0})
    with pytest.raises(OutputError, match="a_file"):
        SnapshotSeries(comm, os.path.join(blocker, "x.xdmf")).write(
            comm, bad, p, SNAP_FIELDS, {"time": 0.0})
    # the blocker is intact and the run can go on writing elsewhere
    with open(blocker) as fh:
        assert fh.read() == "not a folder"
    good = os.path.join(shared_dir, "ok.h5")
    write_snapshot(comm, good, p, SNAP_FIELDS, {"time": 0.0})
    # a failed write (bad field list) leaves the existing file as it was
    before = read_snapshot(good)[0]
    with pytest.raises(ValueError, match="nope"):
        write_snapshot(comm, good, p, SNAP_FIELDS + ["nope"], {"time": 1.0})
    after, attrs = read_snapshot(good)
    assert attrs["time"] == 0.0 and all(np.array_equal(before[k], after[k]) for k in before)


@pytest.mark.skipif(os.geteuid() == 0, reason="root ignores permission bits (the path-under-a-file test covers it)")
def test_read_only_folder_raises(shared_dir):
    comm = world()
    p = make_particles(comm, counts_for(comm.size), 2)
    ro = os.path.join(shared_dir, "ro")
    if comm.rank == 0:
        os.mkdir(ro)
        os.chmod(ro, 0o500)
    comm.barrier()
    try:
        with pytest.raises(OutputError, match="ro"):
            write_snapshot(comm, os.path.join(ro, "s.h5"), p, SNAP_FIELDS, {"time": 0.0})
    finally:
        comm.barrier()
        if comm.rank == 0:
            os.chmod(ro, 0o700)
