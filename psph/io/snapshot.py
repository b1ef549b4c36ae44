"""Snapshots: the real particles of every rank in one HDF5 file.

Parallel layout (h5py built with MPI, the default)
    one file ``path``, written collectively with the ``mpio`` driver; each rank
    writes its rows ``[local_start, local_start + local_count)`` of every
    dataset.  Offsets come from an exclusive scan of the counts, the global
    count from an allreduce.  Nothing is gathered to rank 0.

Fallback layout (h5py without MPI, ``PSPH_NO_MPIO=1`` or ``layout="split"``)
    one file per rank, ``<stem>.rank00001.h5`` beside ``path``, and a master
    file at ``path`` whose datasets are HDF5 virtual datasets
    (``h5py.VirtualLayout``) over the rank files.  Readers see the same
    dataset names, shapes, dtypes and attributes as in the parallel layout.

Both layouts write to ``<name>.tmp`` and rename when complete, so a reader (or
a restarted run) never sees a half-written snapshot under its final name.

This module also holds the small helpers that :mod:`psph.io.checkpoint` shares
(communicator coercion, the writability check, attribute encoding, collective
row writes).
"""
from __future__ import annotations

import json
import logging
import os
import uuid
from pathlib import Path

import h5py
import numpy as np
from mpi4py import MPI

log = logging.getLogger("psph.io")

SNAPSHOT_FORMAT = "psph-snapshot"
SNAPSHOT_FORMAT_VERSION = 1
LAYOUT_GROUP = "_layout"  # holds local_start / local_count (one row per writer rank)


class OutputError(OSError):
    """An output folder or file cannot be written (raised on every rank)."""


# --------------------------------------------------------------------------- comm
def _mpi(comm):
    """The mpi4py communicator behind `comm` (psph Comm, mpi4py comm or None)."""
    if comm is None:
        return MPI.COMM_WORLD
    return getattr(comm, "mpi", comm)


def mpio_available() -> bool:
    """True when h5py has the mpio driver and PSPH_NO_MPIO is not set."""
    if os.environ.get("PSPH_NO_MPIO", "").strip() not in ("", "0"):
        return False
    return bool(h5py.get_config().mpi)


def _resolve_layout(layout: str | None) -> str:
    if layout in (None, "auto"):
        return "mpio" if mpio_available() else "split"
    if layout == "mpio":
        if not h5py.get_config().mpi:
            raise ValueError("layout='mpio' needs h5py built with MPI (h5py.get_config().mpi is False)")
        return "mpio"
    if layout == "split":
        return "split"
    raise ValueError(f"layout must be 'auto', 'mpio' or 'split', got {layout!r}")


def _consensus(mpi, err: BaseException | None, what: str, exc_type=OutputError):
    """Raise on every rank if any rank failed; the first failing rank's message."""
    if err is None:
        msg = None
    elif isinstance(err, exc_type):
        msg = str(err)
    else:
        msg = f"{type(err).__name__}: {err}"
    msgs = mpi.allgather(msg)
    bad = [(r, m) for r, m in enumerate(msgs) if m is not None]
    if bad:
        r, m = bad[0]
        raise exc_type(f"{what} failed on rank {r}: {m}") from err


def check_writable(comm, directory, create: bool = True) -> None:
    """Rank 0 checks that `directory` is (or can be made) a writable folder and
    broadcasts the verdict, so every rank raises the same OutputError before any
    collective open.  A probe file is created and removed (os.access is not
    trusted: as root it says yes to anything)."""
    mpi = _mpi(comm)
    msg = None
    if mpi.Get_rank() == 0:
        d = Path(directory)
        try:
            if create:
                d.mkdir(parents=True, exist_ok=True)
            if not d.is_dir():
                raise NotADirectoryError(f"not a directory: {d}")
            probe = d / f".psph_write_probe_{os.getpid()}_{uuid.uuid4().hex[:8]}"
            fd = os.open(probe, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
            os.close(fd)
            os.unlink(probe)
        except OSError as e:
            msg = f"output folder {str(d)!r} is not writable: {e.strerror or e}"
            if e.filename and str(e.filename) != str(d):
                msg += f" ({e.filename})"
        except Exception as e:  # pragma: no cover - defensive
            msg = f"output folder {str(d)!r} is not writable: {e}"
    msg = mpi.bcast(msg, root=0)
    if msg is not None:
        raise OutputError(msg)


def fsync_dir(directory) -> None:
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def fsync_file(path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


# --------------------------------------------------------------------- attributes
JSON_ATTRS = "_json_attrs"  # names of file attributes stored as JSON strings


def _json_default(o):
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, Path):
        return str(o)
    if isinstance(o, (set, frozenset, tuple)):
        return list(o)
    raise TypeError(f"{type(o).__name__} is not JSON serialisable")


def to_json(obj) -> str:
    return json.dumps(obj, default=_json_default, sort_keys=True)


def _encode_attr(value):
    """-> (value to store, stored_as_json)."""
    if isinstance(value, (bool, np.bool_)):
        return np.bool_(value), False
    if isinstance(value, (int, float, str, np.integer, np.floating)):
        return value, False
    if isinstance(value, np.ndarray) and value.dtype.kind in "biuf":
        return value, False
    if isinstance(value, (list, tuple)) and value:
        if all(isinstance(v, str) for v in value):
            return np.array(value, dtype=h5py.string_dtype()), False
        if all(isinstance(v, (int, np.integer)) and not isinstance(v, (bool, np.bool_)) for v in value):
            return np.asarray(value, dtype=np.int64), False
        if all(isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, (bool, np.bool_))
               for v in value):
            return np.asarray(value, dtype=np.float64), False
    # dicts, None, empty or mixed lists, anything else JSON-able
    return to_json(value), True


def write_attrs(obj, attrs: dict) -> None:
    """Store `attrs` on an h5py object (str/int/float/bool/list as such, the rest
    as JSON strings, listed in the `_json_attrs` attribute)."""
    json_names = []
    for key, value in attrs.items():
        key = str(key)
        stored, is_json = _encode_attr(value)
        obj.attrs[key] = stored
        if is_json:
            json_names.append(key)
    if json_names:
        obj.attrs[JSON_ATTRS] = to_json(sorted(json_names))


def _decode_value(v):
    if isinstance(v, bytes):
        return v.decode("utf-8")
    if isinstance(v, np.ndarray):
        if v.dtype.kind == "O" or v.dtype.kind == "S":
            return [x.decode("utf-8") if isinstance(x, bytes) else x for x in v.tolist()]
        return v.tolist()
    if isinstance(v, np.generic):
        return v.item()
    return v


def read_attrs(obj) -> dict:
    """Inverse of write_attrs: JSON-encoded attributes come back decoded, arrays
    as lists, numpy scalars as Python scalars."""
    out = {k: _decode_value(v) for k, v in obj.attrs.items()}
    names = out.pop(JSON_ATTRS, None)
    if names:
        for k in json.loads(names):
            if k in out:
                out[k] = json.loads(out[k])
    return out


# ------------------------------------------------------------ collective row I/O
def write_rows(dset, start: int, arr: np.ndarray, collective: bool) -> None:
    """Write rows [start, start + len(arr)) of `dset`.

    Uses the low-level API so that a rank with nothing to write still takes
    part in a collective write (h5py's high-level __setitem__ skips empty
    selections, which hangs collective I/O: h5py issue #965)."""
    n = int(arr.shape[0])
    rest = tuple(dset.shape[1:])
    if n == 0 and not collective:
        return
    fspace = dset.id.get_space()
    if n:
        fspace.select_hyperslab((start,) + (0,) * len(rest), (n,) + rest)
        mspace = h5py.h5s.create_simple((n,) + rest)
        buf = np.ascontiguousarray(arr, dtype=dset.dtype)
    else:
        fspace.select_none()
        mspace = h5py.h5s.create_simple((1,) + rest)
        mspace.select_none()
        buf = np.zeros((1,) + rest, dtype=dset.dtype)
    if collective:
        dxpl = h5py.h5p.create(h5py.h5p.DATASET_XFER)
        dxpl.set_dxpl_mpio(h5py.h5fd.MPIO_COLLECTIVE)
        dset.id.write(mspace, fspace, buf, dxpl=dxpl)
    else:
        dset.id.write(mspace, fspace, buf)


def _field_rows(particles, name: str) -> np.ndarray:
    if name not in particles.arrays:
        raise KeyError(f"snapshot field {name!r} is not a field of these particles "
                       f"(have: {', '.join(particles.arrays)})")
    return particles.arrays[name][: particles.n_real]


def _field_meta(particles, name: str) -> dict:
    spec = particles.specs[name]
    return {"unit": spec.unit, "doc": spec.doc}


# ------------------------------------------------------------------ file names
def rank_file_name(path, rank: int) -> str:
    """`run/snap_000010.h5` -> `run/snap_000010.rank00001.h5` (fallback layout)."""
    p = Path(path)
    stem = p.name[:-3] if p.name.endswith(".h5") else p.name
    return str(p.with_name(f"{stem}.rank{rank:05d}.h5"))


def _tmp_name(path) -> str:
    return str(path) + ".tmp"


# ----------------------------------------------------------------------- write
def write_snapshot(comm, path, particles, fields: list[str], attrs: dict | None = None,
                   layout: str | None = None) -> None:
    """Collectively write the real particles' `fields` to the snapshot `path`.

    comm: psph Comm or mpi4py communicator (all its ranks must call).
    fields: field names (each a dataset of shape (N,) or (N, ncomp)); each
        dataset gets the attributes ``unit`` and ``doc`` from particles.specs.
    attrs: file attributes (time, step, config, ...); str/int/float/bool/lists
        are stored as such, dicts and other JSON-able values as JSON strings.
        Store the simulation time under ``time`` so SnapshotSeries can rebuild
        a series from the files.
    layout: None/'auto' (mpio when available, unless PSPH_NO_MPIO=1), 'mpio',
        or 'split' (one file per rank + virtual-dataset master).

    Raises OutputError (on every rank) if the folder cannot be written; an
    existing file at `path` is replaced only once the new one is complete.
    """
    mpi = _mpi(comm)
    rank, size = mpi.Get_rank(), mpi.Get_size()
    layout = _resolve_layout(layout)
    path = os.fspath(path)
    fields = list(dict.fromkeys(fields))  # keep order, drop duplicates
    if "x" not in fields:
        log.debug("snapshot %s has no 'x' field: XDMF needs it for the geometry", path)
    # Every rank must agree on the field list, else collective calls diverge.
    err = None
    try:
        for nm in fields:
            _field_rows(particles, nm)
    except KeyError as e:
        err = e
    _consensus(mpi, err, f"writing snapshot {path}", exc_type=ValueError)
    check_writable(mpi, os.path.dirname(os.path.abspath(path)))

    n_local = int(particles.n_real)
    start = mpi.exscan(n_local, op=MPI.SUM)
    start = 0 if (rank == 0 or start is None) else int(start)
    n_total = int(mpi.allreduce(n_local, op=MPI.SUM))
    counts = np.asarray(mpi.allgather(n_local), dtype=np.int64)  # one int per rank
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]]).astype(np.int64)

    file_attrs = mpi.bcast(dict(attrs or {}), root=0)  # identical on every rank
    own = {
        "psph_format": SNAPSHOT_FORMAT,
        "psph_format_version": SNAPSHOT_FORMAT_VERSION,
        "n_total": n_total,
        "dim": int(particles.dim),
        "writer_ranks": size,
        "layout": layout,
        "fields": fields,
    }
    file_attrs.update(own)

    if layout == "mpio":
        _write_mpio(mpi, path, particles, fields, file_attrs, start, n_total, starts, counts)
    else:
        _write_split(mpi, path, particles, fields, file_attrs, start, n_total, starts, counts)


def _write_mpio(mpi, path, particles, fields, file_attrs, start, n_total, starts, counts):
    rank, size = mpi.Get_rank(), mpi.Get_size()
    tmp = _tmp_name(path)
    err = None
    try:
        with h5py.File(tmp, "w", driver="mpio", comm=mpi) as f:
            for nm in fields:
                a = _field_rows(particles, nm)
                d = f.create_dataset(nm, shape=(n_total,) + a.shape[1:], dtype=a.dtype)
                for k, v in _field_meta(particles, nm).items():
                    d.attrs[k] = v
                if n_total:
                    write_rows(d, start, a, collective=True)
            g = f.create_group(LAYOUT_GROUP)
            ds = g.create_dataset("local_start", shape=(size,), dtype=np.int64)
            dc = g.create_dataset("local_count", shape=(size,), dtype=np.int64)
            write_rows(ds, rank, starts[rank : rank + 1], collective=True)
            write_rows(dc, rank, counts[rank : rank + 1], collective=True)
            write_attrs(f, file_attrs)
    except Exception as e:  # a failure here may be collective already; best effort
        err = e
    _consensus(mpi, err, f"writing snapshot {path}")
    mpi.Barrier()
    err = None
    if rank == 0:
        try:
            os.replace(tmp, path)
            fsync_dir(os.path.dirname(os.path.abspath(path)))
        except OSError as e:
            err = e
    _consensus(mpi, err, f"renaming snapshot {tmp}")


def _write_split(mpi, path, particles, fields, file_attrs, start, n_total, starts, counts):
    rank, size = mpi.Get_rank(), mpi.Get_size()
    my_file = rank_file_name(path, rank)
    err = None
    shapes = {}
    try:
        with h5py.File(_tmp_name(my_file), "w") as f:
            for nm in fields:
                a = _field_rows(particles, nm)
                shapes[nm] = (a.shape[1:], a.dtype)
                d = f.create_dataset(nm, data=a)
                for k, v in _field_meta(particles, nm).items():
                    d.attrs[k] = v
            f.attrs["psph_format"] = SNAPSHOT_FORMAT + "-piece"
            f.attrs["rank"] = rank
            f.attrs["local_start"] = start
            f.attrs["local_count"] = int(particles.n_real)
            f.attrs["n_total"] = n_total
    except Exception as e:
        err = e
    _consensus(mpi, err, f"writing snapshot piece {my_file}")
    err = None
    try:
        os.replace(_tmp_name(my_file), my_file)
    except OSError as e:
        err = e
    _consensus(mpi, err, f"renaming snapshot piece {my_file}")
    mpi.Barrier()
    err = None
    if rank == 0:
        tmp = _tmp_name(path)
        try:
            with h5py.File(tmp, "w") as f:
                for nm in fields:
                    rest, dtype = shapes[nm]
                    shape = (n_total,) + tuple(rest)
                    if n_total == 0:
                        d = f.create_dataset(nm, shape=shape, dtype=dtype)
                    else:
                        lay = h5py.VirtualLayout(shape=shape, dtype=dtype)
                        for r in range(size):
                            c = int(counts[r])
                            if c == 0:
                                continue
                            s = int(starts[r])
                            src = os.path.basename(rank_file_name(path, r))
                            lay[s : s + c] = h5py.VirtualSource(src, nm, shape=(c,) + tuple(rest))
                        d = f.create_virtual_dataset(nm, lay)
                    for k, v in _field_meta(particles, nm).items():
                        d.attrs[k] = v
                g = f.create_group(LAYOUT_GROUP)
                g.create_dataset("local_start", data=starts)
                g.create_dataset("local_count", data=counts)
                g.attrs["pieces"] = [os.path.basename(rank_file_name(path, r)) for r in range(size)]
                write_attrs(f, file_attrs)
            os.replace(tmp, path)
            fsync_dir(os.path.dirname(os.path.abspath(path)))
        except Exception as e:
            err = e
    _consensus(mpi, err, f"writing snapshot master {path}")


# ------------------------------------------------------------------------ read
def read_snapshot(path, fields: list[str] | None = None):
    """Serial read of a snapshot (either layout): -> (data, attrs).

    data maps each top-level dataset name (or just `fields`) to its full
    array in file order (rank 0's rows first; nothing is sorted); attrs are the
    decoded file attributes.  Raises FileNotFoundError if the file or, for the
    fallback layout, one of its piece files is missing."""
    path = os.fspath(path)
    if not os.path.exists(path):
        raise FileNotFoundError(f"snapshot {path!r} not found")
    base = os.path.dirname(os.path.abspath(path))
    data = {}
    with h5py.File(path, "r") as f:
        attrs = read_attrs(f)
        names = [k for k, v in f.items() if isinstance(v, h5py.Dataset)]
        if fields is not None:
            missing = [nm for nm in fields if nm not in names]
            if missing:
                raise KeyError(f"snapshot {path!r} has no dataset(s) {missing}")
            names = list(fields)
        for nm in names:
            d = f[nm]
            if d.is_virtual:
                for src in d.virtual_sources():
                    fn = src.file_name
                    if fn != "." and not os.path.exists(os.path.join(base, fn)):
                        raise FileNotFoundError(
                            f"snapshot {path!r}: piece file {fn!r} of dataset {nm!r} is missing")
            data[nm] = d[()]
    return data, attrs


def snapshot_pieces(path) -> tuple[np.ndarray, np.ndarray]:
    """(local_start, local_count) of every writer rank of a snapshot."""
    with h5py.File(os.fspath(path), "r") as f:
        g = f[LAYOUT_GROUP]
        return g["local_start"][()], g["local_count"][()]


def snapshot_info(path) -> dict:
    """Cheap metadata for XDMF/series: time, n_total, dim and {field: (shape tail,
    dtype str)} of a snapshot file."""
    with h5py.File(os.fspath(path), "r") as f:
        a = read_attrs(f)
        if a.get("psph_format") != SNAPSHOT_FORMAT:
            raise ValueError(f"{path!r} is not a psph snapshot")
        fields = {}
        for nm in a.get("fields", []):
            d = f[nm]
            fields[nm] = (tuple(int(s) for s in d.shape[1:]), d.dtype.str)
        t = a.get("time", a.get("t"))
        return {
            "time": None if t is None else float(t),
            "step": a.get("step"),
            "n_total": int(a["n_total"]),
            "dim": int(a["dim"]),
            "fields": fields,
        }
