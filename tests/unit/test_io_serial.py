"""psph.io on one process (no mpirun): attribute encoding, XDMF text, the
fallback layout's missing-piece check, checkpoint chunking, serial round trips."""
from __future__ import annotations

import os
import xml.etree.ElementTree as ET

import h5py
import numpy as np
import pytest
from mpi4py import MPI

from psph.io import (
    CheckpointError,
    OutputError,
    XdmfEntry,
    check_writable,
    find_latest_checkpoint,
    mpio_available,
    rank_file_name,
    read_checkpoint,
    read_snapshot,
    verify_checkpoint,
    write_checkpoint,
    write_snapshot,
    write_xdmf,
    xdmf_text,
)
from psph.io.checkpoint import _assign_units, _units
from psph.io.snapshot import read_attrs, write_attrs
from psph.io.xdmf import number_type
from psph.state import CORE_FIELDS, FieldSpec, Particles

SELF = MPI.COMM_SELF


def particles(n: int, dim: int = 2) -> Particles:
    p = Particles(dim, fields=CORE_FIELDS + (FieldSpec("C", np.dtype(np.float64), 0),))
    gid = np.arange(n, dtype=np.int64)[::-1]
    p.add_real({"gid": gid, "x": np.outer(gid, np.ones(dim)) * 0.01, "v": np.ones((n, dim)),
                "rho": 1000.0 + gid, "C": np.cos(gid)}, n)
    return p


def test_attr_round_trip(tmp_path):
    attrs = {"time": 0.1 + 0.2, "step": 7, "name": "drop", "flag": True, "ints": [1, 2, 3],
             "floats": [0.5, 1.0], "names": ["a", "bb"], "cfg": {"a": {"b": [1, None]}},
             "none": None, "empty": [], "mixed": [1, "a"], "arr": np.arange(3.0)}
    with h5py.File(tmp_path / "a.h5", "w") as f:
        write_attrs(f, attrs)
    with h5py.File(tmp_path / "a.h5", "r") as f:
        got = read_attrs(f)
    want = dict(attrs, arr=[0.0, 1.0, 2.0])
    assert got == want
    assert isinstance(got["step"], int) and got["flag"] is True


def test_rank_file_name():
    assert rank_file_name("run/snap_000010.h5", 1) == "run/snap_000010.rank00001.h5"
    assert rank_file_name("snap", 12) == "snap.rank00012.h5"


def test_mpio_env_switch(monkeypatch):
    monkeypatch.setenv("PSPH_NO_MPIO", "1")
    assert mpio_available() is False
    monkeypatch.setenv("PSPH_NO_MPIO", "0")
    assert mpio_available() == bool(h5py.get_config().mpi)


def test_number_types():
    assert number_type(np.float64) == ("Float", 8)
    assert number_type(np.float32) == ("Float", 4)
    assert number_type(np.int64) == ("Int", 8)
    assert number_type(np.int8) == ("Char", 1)
    assert number_type(np.uint16) == ("UInt", 2)
    with pytest.raises(ValueError):
        number_type(np.complex128)


@pytest.mark.parametrize("dim,geom", [(1, "X_Y"), (2, "XY"), (3, "XYZ")])
def test_xdmf_text_geometry_and_attributes(dim, geom):
    fields = {"gid": (0, "<i8"), "x": (dim, "<f8"), "v": (dim, "<f8"), "rho": (0, "<f8"),
              "kind": (0, "|i1"), "tau": (6, "<f4")}
    entries = [XdmfEntry(0.0, "s0.h5", 10, dim, fields), (0.5, "s1.h5", 10, dim, fields),
               XdmfEntry(1.0, "s_empty.h5", 0, dim, fields)]
    root = ET.fromstring(xdmf_text(entries))
    grids = root.findall("Domain/Grid/Grid")
    assert len(grids) == 2  # the empty snapshot is left out
    g = grids[1]
    assert g.find("Time").get("Value") == "0.5"
    assert g.find("Geometry").get("GeometryType") == geom
    attrs = {a.get("Name"): a for a in g.findall("Attribute")}
    assert set(attrs) == {"gid", "v", "rho", "kind", "tau"}  # x is the geometry
    assert attrs["v"].get("AttributeType") == ("Scalar" if dim == 1 else "Vector")
    assert attrs["tau"].get("AttributeType") == "Tensor6"
    it = attrs["kind"].find("DataItem")
    assert (it.get("NumberType"), it.get("Precision"), it.text) == ("Char", "1", "s1.h5:/kind")
    assert attrs["v"].find("DataItem").get("Dimensions") == f"10 {dim}"


def test_write_xdmf_is_atomic_and_reads_dtypes_from_file(tmp_path):
    p = particles(5)
    write_snapshot(SELF, tmp_path / "s.h5", p, ["x", "gid", "kind"], {"time": 0.0})
    write_xdmf(tmp_path / "p.xdmf", [(0.0, "s.h5", 5, 2, {"x": 2, "gid": 0, "kind": 0})])
    assert sorted(os.listdir(tmp_path)) == ["p.xdmf", "s.h5"]
    root = ET.parse(tmp_path / "p.xdmf").getroot()
    items = {a.get("Name"): a.find("DataItem") for a in root.iter("Attribute")}
    assert items["kind"].get("NumberType") == "Char" and items["gid"].get("NumberType") == "Int"


@pytest.mark.parametrize("layout", ["mpio", "split"])
def test_serial_snapshot_round_trip(tmp_path, layout):
    if layout == "mpio" and not h5py.get_config().mpi:
        pytest.skip("h5py without MPI")
    p = particles(12, 3)
    path = tmp_path / "snap.h5"
    write_snapshot(SELF, path, p, ["gid", "x", "rho", "C"], {"time": 2.5, "config": {"a": 1}}, layout=layout)
    data, attrs = read_snapshot(path)
    assert np.array_equal(data["gid"], p.real("gid")) and np.array_equal(data["x"], p.real("x"))
    assert attrs["config"] == {"a": 1} and attrs["layout"] == layout
    assert read_snapshot(path, fields=["rho"])[0].keys() == {"rho"}


def test_missing_piece_is_an_error(tmp_path):
    p = particles(4)
    path = tmp_path / "snap.h5"
    write_snapshot(SELF, path, p, ["gid", "x"], {"time": 0.0}, layout="split")
    os.unlink(rank_file_name(path, 0))
    with pytest.raises(FileNotFoundError, match="rank00000"):
        read_snapshot(path)


def test_check_writable(tmp_path):
    check_writable(SELF, tmp_path / "new" / "deeper")  # created
    assert (tmp_path / "new" / "deeper").is_dir()
    (tmp_path / "file").write_text("x")
    with pytest.raises(OutputError, match="file"):
        check_writable(SELF, tmp_path / "file" / "sub")
    with pytest.raises(OutputError):
        check_writable(SELF, tmp_path / "file")  # a file, not a folder


def test_unit_split_and_reader_assignment():
    assert _units(10, 4) == [(0, 4), (4, 4), (8, 2)]
    assert _units(0, 4) == []
    # 1 writer, 10 units of 10 rows, 3 readers -> contiguous, balanced
    us, uc = np.arange(0, 100, 10), np.full(10, 10)
    owner = _assign_units(us, uc, 100, 3)
    assert np.all(np.diff(owner) >= 0) and set(owner) == {0, 1, 2}
    rows = np.bincount(owner, weights=uc)
    assert rows.max() - rows.min() <= 10
    # more readers than units: some get nothing, none gets a unit twice
    owner = _assign_units(us[:2], uc[:2], 20, 5)
    assert np.all(np.diff(owner) >= 0) and owner.max() <= 4


def test_serial_checkpoint_round_trip_and_fallback(tmp_path):
    p = particles(30, 2)
    meta = {"t": 1.5, "rng": [1, 2, 3], "nested": {"k": "v"}}
    d = tmp_path / "ck"
    a = write_checkpoint(SELF, d, 1, p, meta, crc_block_rows=8)
    b = write_checkpoint(SELF, d, 2, p, meta, crc_block_rows=8)
    assert verify_checkpoint(a) == (True, "ok") and find_latest_checkpoint(SELF, d) == b
    q, m = read_checkpoint(SELF, b)
    assert m == meta
    for nm in p.arrays:
        assert q.real(nm).tobytes() == p.real(nm).tobytes()
    os.truncate(b, os.path.getsize(b) // 2)
    assert verify_checkpoint(b)[0] is False
    assert find_latest_checkpoint(SELF, d) == a
    with pytest.raises(CheckpointError):
        read_checkpoint(SELF, b)


def test_paraview_reader_opens_series(tmp_path):
    """Optional: VTK's vtkXdmfReader (ParaView's "XDMF Reader") opens a 2D
    series with its 2-component vectors.  Skipped when vtk is not installed."""
    xdmf2 = pytest.importorskip("vtkmodules.vtkIOXdmf2")
    from vtkmodules.util.numpy_support import vtk_to_numpy

    from psph.io import SnapshotSeries

    p = particles(6, 2)
    series = SnapshotSeries(SELF, tmp_path / "particles.xdmf")
    for i, t in enumerate([0.0, 0.5]):
        series.write(SELF, tmp_path / f"s{i}.h5", p, ["gid", "x", "v", "rho", "kind"], {"time": t},
                     layout="split" if i else None)
    r = xdmf2.vtkXdmfReader()
    r.SetFileName(str(tmp_path / "particles.xdmf"))
    r.UpdateTimeStep(0.5)
    out = r.GetOutputDataObject(0)
    assert out.GetNumberOfPoints() == 6 and out.GetNumberOfCells() == 6
    v = vtk_to_numpy(out.GetPointData().GetArray("v"))
    assert v.shape == (6, 3) and np.all(v[:, 2] == 0) and np.all(v[:, :2] == 1)
    pts = vtk_to_numpy(out.GetPoints().GetData())
    assert np.allclose(pts[:, :2], p.real("x")) and np.all(pts[:, 2] == 0)
