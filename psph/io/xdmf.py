"""XDMF (v2) descriptions of snapshot series, so ParaView/VisIt open them.

One temporal collection of ``Polyvertex`` grids (one vertex cell per particle),
the geometry from the ``x`` dataset:

* 3D: ``GeometryType="XYZ"`` over ``x`` (N x 3);
* 2D: ``GeometryType="XY"`` over ``x`` (N x 2); readers set z = 0;
* 1D: ``GeometryType="X_Y"``, X from ``x`` and Y a ``Function`` ``0 * $0``.

Attributes (every other field; ``x`` is the geometry):

* shape (N,) or (N, 1): ``Scalar``;
* (N, 3): ``Vector``;
* (N, 2), i.e. vectors of a 2D run: ``Vector`` with ``Dimensions="N 2"``.
  ParaView's "XDMF Reader" (vtkXdmfReader, Xdmf2) pads such a vector to three
  components (z = 0) and marks it as the active vectors, so Glyph and
  Stream Tracer work; its "Xdmf3 Reader" loads it as a 2-component array
  (colouring by magnitude or component works).  An ``XdmfFunction`` JOIN is
  not used: Xdmf2 interlaces the joined arrays while Xdmf3 concatenates them,
  so the same file would give different vectors in the two readers.
* (N, 6): ``Tensor6``; (N, 9): ``Tensor``; other widths: ``Matrix``.

The XDMF file is tiny; one rank writes it, atomically (temporary file +
rename), after every snapshot.
"""
from __future__ import annotations

import logging
import os
from pathlib import Path
from typing import NamedTuple
from xml.sax.saxutils import escape, quoteattr

import numpy as np

log = logging.getLogger("psph.io")


class XdmfEntry(NamedTuple):
    """One snapshot in a series.

    filename: the .h5 file, relative to the folder of the .xdmf file.
    fields: {name: ncomp} or {name: (ncomp, dtype)}; ncomp 0 for a dataset of
        shape (N,), k for (N, k).  Without a dtype, it is looked up in the .h5
        file if that exists, else float64 is assumed (int64 for ``gid``).
    """

    time: float
    filename: str
    n_total: int
    dim: int
    fields: dict


_NUMBER_TYPES = {
    ("f", 4): ("Float", 4),
    ("f", 8): ("Float", 8),
    ("i", 1): ("Char", 1),
    ("u", 1): ("UChar", 1),
    ("b", 1): ("UChar", 1),
    ("i", 2): ("Int", 2),
    ("u", 2): ("UInt", 2),
    ("i", 4): ("Int", 4),
    ("u", 4): ("UInt", 4),
    ("i", 8): ("Int", 8),
    ("u", 8): ("UInt", 8),
}


def number_type(dtype) -> tuple[str, int]:
    dt = np.dtype(dtype)
    try:
        return _NUMBER_TYPES[(dt.kind, dt.itemsize)]
    except KeyError:
        raise ValueError(f"dtype {dt} has no XDMF NumberType") from None


def _field_desc(entry: XdmfEntry, name: str, base_dir: str):
    """-> (ncomp, dtype) for one field of an entry."""
    val = entry.fields[name]
    if isinstance(val, (tuple, list)):
        ncomp, dtype = int(val[0]), np.dtype(val[1])
        return ncomp, dtype
    ncomp = int(val)
    dtype = None
    h5 = os.path.join(base_dir, entry.filename)
    if os.path.exists(h5):
        try:
            import h5py

            with h5py.File(h5, "r") as f:
                if name in f:
                    dtype = f[name].dtype
        except OSError:
            dtype = None
    if dtype is None:
        dtype = np.dtype(np.int64 if name == "gid" else np.float64)
    return ncomp, np.dtype(dtype)


def _dims(n: int, ncomp: int) -> str:
    return f"{n}" if ncomp == 0 else f"{n} {ncomp}"


def _data_item(filename: str, name: str, n: int, ncomp: int, dtype, indent: str) -> str:
    nt, prec = number_type(dtype)
    ref = escape(f"{filename}:/{name}")
    return (f'{indent}<DataItem Dimensions="{_dims(n, ncomp)}" NumberType="{nt}" '
            f'Precision="{prec}" Format="HDF">{ref}</DataItem>\n')


def _attribute_type(ncomp: int) -> str:
    if ncomp in (0, 1):
        return "Scalar"
    if ncomp in (2, 3):
        return "Vector"
    if ncomp == 6:
        return "Tensor6"
    if ncomp == 9:
        return "Tensor"
    return "Matrix"


def _grid_xml(entry: XdmfEntry, base_dir: str) -> str:
    n, dim, fn = int(entry.n_total), int(entry.dim), entry.filename
    if "x" not in entry.fields:
        raise ValueError(f"XDMF entry {fn!r} has no 'x' field for the geometry")
    name = Path(fn).name
    if name.endswith(".h5"):
        name = name[:-3]
    i1, i2, i3 = " " * 8, " " * 10, " " * 12
    out = [f'      <Grid Name={quoteattr(name)} GridType="Uniform">\n',
           f'{i1}<Time Value="{float(entry.time)!r}"/>\n',
           f'{i1}<Topology TopologyType="Polyvertex" NumberOfElements="{n}" NodesPerElement="1"/>\n']
    xn, xdt = _field_desc(entry, "x", base_dir)
    if dim == 3:
        out.append(f'{i1}<Geometry GeometryType="XYZ">\n')
        out.append(_data_item(fn, "x", n, xn, xdt, i2))
    elif dim == 2:
        out.append(f'{i1}<Geometry GeometryType="XY">\n')
        out.append(_data_item(fn, "x", n, xn, xdt, i2))
    elif dim == 1:
        out.append(f'{i1}<Geometry GeometryType="X_Y">\n')
        out.append(_data_item(fn, "x", n, xn, xdt, i2))
        out.append(f'{i2}<DataItem ItemType="Function" Function="0 * $0" Dimensions="{_dims(n, xn)}">\n')
        out.append(_data_item(fn, "x", n, xn, xdt, i3))
        out.append(f"{i2}</DataItem>\n")
    else:
        raise ValueError(f"dim must be 1, 2 or 3, got {dim}")
    out.append(f"{i1}</Geometry>\n")
    for fld in entry.fields:
        if fld == "x":
            continue
        ncomp, dtype = _field_desc(entry, fld, base_dir)
        out.append(f'{i1}<Attribute Name={quoteattr(fld)} AttributeType="{_attribute_type(ncomp)}" '
                   f'Center="Node">\n')
        out.append(_data_item(fn, fld, n, ncomp, dtype, i2))
        out.append(f"{i1}</Attribute>\n")
    out.append("      </Grid>\n")
    return "".join(out)


def xdmf_text(entries, base_dir: str = ".", name: str = "particles") -> str:
    """The XDMF document for `entries` (XdmfEntry or equivalent tuples).
    Entries with no particles are left out (readers reject empty grids)."""
    entries = [e if isinstance(e, XdmfEntry) else XdmfEntry(*e) for e in entries]
    out = ['<?xml version="1.0" ?>\n',
           '<!DOCTYPE Xdmf SYSTEM "Xdmf.dtd" []>\n',
           '<Xdmf Version="2.0">\n',
           '  <Domain>\n',
           f'    <Grid Name={quoteattr(name)} GridType="Collection" CollectionType="Temporal">\n']
    for e in entries:
        if int(e.n_total) <= 0:
            log.debug("XDMF: snapshot %s has no particles, left out of the series", e.filename)
            continue
        out.append(_grid_xml(e, base_dir))
    out.append("    </Grid>\n  </Domain>\n</Xdmf>\n")
    return "".join(out)


def write_xdmf(path, entries, name: str = "particles") -> None:
    """Write the XDMF file `path` for `entries` (serial: call on one rank).

    entries: iterable of XdmfEntry or (time, h5 filename relative to the xdmf
    file, n_total, dim, {field: ncomp or (ncomp, dtype)}).  Written to a
    temporary file in the same folder, then renamed over `path`."""
    path = os.fspath(path)
    base_dir = os.path.dirname(os.path.abspath(path))
    text = xdmf_text(entries, base_dir, name=name)
    tmp = f"{path}.tmp{os.getpid()}"
    try:
        with open(tmp, "w", encoding="utf-8") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


# ------------------------------------------------------------------- series
class SnapshotSeries:
    """The snapshots of a run, kept as XDMF entries; the .xdmf file is
    rewritten (on rank 0) after each snapshot.

        series = SnapshotSeries(comm, "run/particles.xdmf")
        series.write(comm, "run/snap_000010.h5", particles, fields, attrs)

    On restart, rebuild it from the snapshot files already in the folder,
    dropping the ones written after the restart time (they will be written
    again by the restarted run):

        series = SnapshotSeries.from_directory(comm, "run/particles.xdmf", t_max=t)
    """

    def __init__(self, comm, xdmf_path, entries=(), name: str = "particles"):
        from .snapshot import _mpi

        self.mpi = _mpi(comm)
        self.path = os.fspath(xdmf_path)
        self.base_dir = os.path.dirname(os.path.abspath(self.path))
        self.name = name
        self.entries: list[XdmfEntry] = [e if isinstance(e, XdmfEntry) else XdmfEntry(*e) for e in entries]
        self._sort()

    def _sort(self):
        self.entries.sort(key=lambda e: (float(e.time), e.filename))

    def _rel(self, h5_path) -> str:
        p = os.fspath(h5_path)
        if os.path.isabs(p) or os.path.dirname(p):
            p = os.path.relpath(os.path.abspath(p), self.base_dir)
        return p.replace(os.sep, "/")

    def add(self, time: float, h5_path, n_total: int, dim: int, fields: dict, rewrite: bool = True) -> None:
        """Add (or replace, same file name) an entry; rank 0 rewrites the .xdmf.
        Call on every rank with the same arguments (no communication)."""
        fn = self._rel(h5_path)
        self.entries = [e for e in self.entries if e.filename != fn]
        self.entries.append(XdmfEntry(float(time), fn, int(n_total), int(dim), dict(fields)))
        self._sort()
        if rewrite:
            self.rewrite()

    def rewrite(self) -> None:
        """Rank 0 writes the .xdmf; the outcome is broadcast (OutputError on
        every rank if it failed)."""
        from .snapshot import OutputError

        err = None
        if self.mpi.Get_rank() == 0:
            try:
                write_xdmf(self.path, self.entries, name=self.name)
            except Exception as e:
                err = f"writing {self.path!r} failed: {type(e).__name__}: {e}"
        err = self.mpi.bcast(err, root=0)
        if err:
            raise OutputError(err)

    def truncate(self, t_max: float, rewrite: bool = True) -> None:
        """Drop entries whose time is past t_max."""
        self.entries = [e for e in self.entries if float(e.time) <= t_max]
        if rewrite:
            self.rewrite()

    def write(self, comm, h5_path, particles, fields, attrs: dict, layout=None) -> None:
        """Collective: write_snapshot(...) and add it to the series.
        attrs must hold the simulation time under 'time'."""
        from .snapshot import _mpi, write_snapshot

        if "time" not in attrs:
            raise ValueError("SnapshotSeries.write needs attrs['time']")
        write_snapshot(comm, h5_path, particles, fields, attrs, layout=layout)
        n_total = int(_mpi(comm).allreduce(int(particles.n_real)))
        desc = {}
        for nm in dict.fromkeys(fields):
            a = particles.arrays[nm]
            desc[nm] = (0 if a.ndim == 1 else int(a.shape[1]), a.dtype.str)
        self.add(float(attrs["time"]), h5_path, n_total, particles.dim, desc)

    @classmethod
    def from_directory(cls, comm, xdmf_path, directory=None, t_max: float | None = None,
                       pattern: str = "*.h5", name: str = "particles", rewrite: bool = True):
        """Rebuild a series from the psph snapshot files in `directory` (default:
        the folder of the .xdmf).  Files that are not psph snapshots (checkpoints,
        per-rank pieces, damaged files) are skipped; entries with time > t_max
        are dropped.  Rank 0 scans and broadcasts; collective."""
        from .snapshot import _mpi, snapshot_info

        mpi = _mpi(comm)
        xdmf_path = os.fspath(xdmf_path)
        directory = os.path.dirname(os.path.abspath(xdmf_path)) if directory is None else os.fspath(directory)
        found = None
        if mpi.Get_rank() == 0:
            found = []
            for p in sorted(Path(directory).glob(pattern)):
                if ".rank" in p.name or not p.is_file():
                    continue
                try:
                    info = snapshot_info(p)
                except (OSError, ValueError, KeyError) as e:
                    log.debug("series: skipping %s (%s)", p, e)
                    continue
                if info["time"] is None:
                    log.warning("series: snapshot %s has no 'time' attribute, skipped", p)
                    continue
                if t_max is not None and info["time"] > t_max:
                    continue
                fields = {nm: (0 if not tail else int(tail[0]), dt) for nm, (tail, dt) in info["fields"].items()}
                found.append((str(p), info["time"], info["n_total"], info["dim"], fields))
        found = mpi.bcast(found, root=0)
        series = cls(mpi, xdmf_path, name=name)
        for p, t, n, dim, fields in found:
            series.add(t, p, n, dim, fields, rewrite=False)
        if rewrite:
            series.rewrite()
        return series
