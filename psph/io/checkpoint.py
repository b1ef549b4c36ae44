"""Checkpoints: the full particle state plus the caller's metadata, written so
that a restart on any rank count can verify what it reads.

File ``<dir>/ckpt_<step:09d>.h5`` (written as ``.h5.tmp``, renamed when whole)::

    /particles/<field>        every array of Particles, real rows only, global
                              order = rank 0's rows, then rank 1's, ...
                              attrs: dtype, ncomp (-1 = one per dimension), unit, doc
    /_ckpt/local_start        (writer_ranks,) int64   first global row of each writer
    /_ckpt/local_count        (writer_ranks,) int64   rows of each writer
    /_ckpt/unit_start         (n_units,) int64        checksum units: blocks of at most
    /_ckpt/unit_count         (n_units,) int64        crc_block_rows rows, never
    /_ckpt/unit_writer        (n_units,) int64        spanning two writers
    /_ckpt/crc                (n_units, n_fields) uint32  zlib.crc32 of the unit's bytes
    /_ckpt/meta_json          (nbytes,) uint8         UTF-8 JSON of `meta`
    file attrs: psph_format="psph-checkpoint", psph_format_version, psph_version,
                step, dim, n_total, writer_ranks, crc_block_rows,
                fields_json (names, dtypes, ncomp, units, docs in order),
                complete=1 (written last: the commit marker)

Readers split the rows into contiguous chunks at unit boundaries, balanced by
count, so every reader can verify the checksums of the rows it read whatever
the writer's rank count was.
"""
from __future__ import annotations

import json
import logging
import os
import re
import zlib
from pathlib import Path

import h5py
import numpy as np
from mpi4py import MPI

from .. import __version__
from ..state import FieldSpec, Particles
from .snapshot import (
    OutputError,
    _consensus,
    _mpi,
    check_writable,
    fsync_dir,
    fsync_file,
    mpio_available,
    to_json,
    write_rows,
)

log = logging.getLogger("psph.io")

CHECKPOINT_FORMAT = "psph-checkpoint"
CHECKPOINT_FORMAT_VERSION = 1
CRC_BLOCK_ROWS = 1 << 16
_NAME_RE = re.compile(r"^ckpt_(\d{9,})\.h5$")


class CheckpointError(ValueError):
    """A checkpoint is missing, damaged or fails its checksums."""


def checkpoint_name(step: int) -> str:
    return f"ckpt_{int(step):09d}.h5"


def list_checkpoints(directory) -> list[tuple[int, str]]:
    """(step, path) of the finished checkpoint files in `directory`, oldest
    first (by step).  ``.tmp`` files are not listed."""
    d = Path(directory)
    if not d.is_dir():
        return []
    out = []
    for p in d.iterdir():
        m = _NAME_RE.match(p.name)
        if m and p.is_file():
            out.append((int(m.group(1)), str(p)))
    out.sort()
    return out


def _crc(arr: np.ndarray) -> int:
    a = np.ascontiguousarray(arr)
    return zlib.crc32(a.view(np.uint8).reshape(-1) if a.size else b"") & 0xFFFFFFFF


def _units(n: int, block: int) -> list[tuple[int, int]]:
    """(local start, count) blocks covering n rows."""
    return [(s, min(block, n - s)) for s in range(0, n, block)]


# ----------------------------------------------------------------------- write
def write_checkpoint(comm, directory, step: int, particles, meta: dict, keep: int = 3,
                     crc_block_rows: int = CRC_BLOCK_ROWS) -> str:
    """Collectively write every field of `particles` (real rows) and `meta`
    (a JSON-able dict) to ``directory/ckpt_<step:09d>.h5``; return its path.

    Written to ``.h5.tmp`` (mpio collective, or one rank after the other when
    h5py has no MPI), closed, then renamed by rank 0 after a barrier; the file
    and the folder are fsync'ed; then all but the newest `keep` checkpoints (by
    step) and stale ``ckpt_*.h5.tmp`` files are deleted (keep <= 0 keeps all).
    Raises OutputError on every rank if the folder cannot be written; existing
    checkpoints are left alone then."""
    mpi = _mpi(comm)
    rank, size = mpi.Get_rank(), mpi.Get_size()
    directory = os.fspath(directory)
    block = int(crc_block_rows)
    if block < 1:
        raise ValueError("crc_block_rows must be >= 1")
    check_writable(mpi, directory)

    final = os.path.join(directory, checkpoint_name(step))
    tmp = final + ".tmp"
    names = list(particles.arrays)
    nf = len(names)
    n_local = int(particles.n_real)
    start = mpi.exscan(n_local, op=MPI.SUM)
    start = 0 if (rank == 0 or start is None) else int(start)
    n_total = int(mpi.allreduce(n_local, op=MPI.SUM))

    units = _units(n_local, block)
    u_local = len(units)
    u_start = mpi.exscan(u_local, op=MPI.SUM)
    u_start = 0 if (rank == 0 or u_start is None) else int(u_start)
    n_units = int(mpi.allreduce(u_local, op=MPI.SUM))
    crc = np.zeros((u_local, nf), dtype=np.uint32)
    for j, nm in enumerate(names):
        a = particles.arrays[nm][:n_local]
        for i, (s, c) in enumerate(units):
            crc[i, j] = _crc(a[s : s + c])
    ustart = np.asarray([start + s for s, _ in units], dtype=np.int64)
    ucount = np.asarray([c for _, c in units], dtype=np.int64)
    uwriter = np.full(u_local, rank, dtype=np.int64)

    specs = []
    for nm in names:
        sp = particles.specs[nm]
        specs.append({"name": nm, "dtype": np.dtype(sp.dtype).str, "ncomp": int(sp.ncomp),
                      "unit": sp.unit, "doc": sp.doc})
    # rank 0's meta is the one stored (they should all agree anyway)
    meta_bytes = None
    err = None
    if rank == 0:
        try:
            meta_bytes = np.frombuffer(to_json(meta).encode("utf-8"), dtype=np.uint8)
        except (TypeError, ValueError) as e:
            err = e
    _consensus(mpi, err, "encoding checkpoint meta as JSON", exc_type=ValueError)
    n_meta = int(mpi.bcast(0 if meta_bytes is None else meta_bytes.size, root=0))
    if rank != 0:
        meta_bytes = np.zeros(0, dtype=np.uint8)

    attrs = {
        "psph_format": CHECKPOINT_FORMAT,
        "psph_format_version": CHECKPOINT_FORMAT_VERSION,
        "psph_version": __version__,
        "step": int(step),
        "dim": int(particles.dim),
        "n_total": n_total,
        "writer_ranks": size,
        "crc_block_rows": block,
        "fields_json": json.dumps(specs),
    }

    def create(f):
        g = f.create_group("particles")
        for nm in names:
            a = particles.arrays[nm]
            d = g.create_dataset(nm, shape=(n_total,) + a.shape[1:], dtype=a.dtype)
            sp = particles.specs[nm]
            d.attrs["unit"] = sp.unit
            d.attrs["ncomp"] = int(sp.ncomp)
        h = f.create_group("_ckpt")
        h.create_dataset("local_start", shape=(size,), dtype=np.int64)
        h.create_dataset("local_count", shape=(size,), dtype=np.int64)
        h.create_dataset("unit_start", shape=(n_units,), dtype=np.int64)
        h.create_dataset("unit_count", shape=(n_units,), dtype=np.int64)
        h.create_dataset("unit_writer", shape=(n_units,), dtype=np.int64)
        h.create_dataset("crc", shape=(n_units, nf), dtype=np.uint32)
        h.create_dataset("meta_json", shape=(n_meta,), dtype=np.uint8)

    def fill(f, collective):
        g, h = f["particles"], f["_ckpt"]
        for nm in names:
            if n_total:
                write_rows(g[nm], start, particles.arrays[nm][:n_local], collective)
        write_rows(h["local_start"], rank, np.asarray([start], np.int64), collective)
        write_rows(h["local_count"], rank, np.asarray([n_local], np.int64), collective)
        if n_units:
            write_rows(h["unit_start"], u_start, ustart, collective)
            write_rows(h["unit_count"], u_start, ucount, collective)
            write_rows(h["unit_writer"], u_start, uwriter, collective)
            write_rows(h["crc"], u_start, crc, collective)
        if n_meta:
            write_rows(h["meta_json"], 0, meta_bytes, collective)

    err = None
    if mpio_available():
        try:
            with h5py.File(tmp, "w", driver="mpio", comm=mpi) as f:
                create(f)
                fill(f, collective=True)
                for k, v in attrs.items():
                    f.attrs[k] = v
                f.flush()
                f.attrs["complete"] = np.int64(1)  # commit marker, after all data
        except Exception as e:
            err = e
        _consensus(mpi, err, f"writing checkpoint {tmp}")
    else:
        # Serial HDF5: rank 0 creates the file, then each rank in turn writes its rows.
        if rank == 0:
            try:
                with h5py.File(tmp, "w") as f:
                    create(f)
                    fill(f, collective=False)
            except Exception as e:
                err = e
        _consensus(mpi, err, f"creating checkpoint {tmp}")
        for r in range(1, size):
            if rank == r:
                try:
                    with h5py.File(tmp, "r+") as f:
                        fill(f, collective=False)
                except Exception as e:
                    err = e
            mpi.Barrier()
        _consensus(mpi, err, f"writing checkpoint {tmp}")
        if rank == 0:
            try:
                with h5py.File(tmp, "r+") as f:
                    for k, v in attrs.items():
                        f.attrs[k] = v
                    f.flush()
                    f.attrs["complete"] = np.int64(1)
            except Exception as e:
                err = e
        _consensus(mpi, err, f"finishing checkpoint {tmp}")

    mpi.Barrier()
    err = None
    if rank == 0:
        try:
            fsync_file(tmp)
            os.replace(tmp, final)
            fsync_dir(directory)
        except OSError as e:
            err = e
        if err is None:
            _prune(directory, keep, final)
    _consensus(mpi, err, f"renaming checkpoint {tmp} -> {final}")
    return final


def _prune(directory, keep: int, just_written: str) -> None:
    if keep is None or keep <= 0:
        return
    ckpts = list_checkpoints(directory)
    for _, p in ckpts[:-keep]:
        if os.path.abspath(p) == os.path.abspath(just_written):
            continue
        try:
            os.unlink(p)
        except OSError as e:
            log.warning("could not delete old checkpoint %s: %s", p, e)
    for p in Path(directory).glob("ckpt_*.h5.tmp"):
        try:
            p.unlink()
            log.info("deleted stale partial checkpoint %s", p)
        except OSError:
            pass
    fsync_dir(directory)


# ---------------------------------------------------------------------- header
def _read_header(f, path: str) -> dict:
    """Structural checks; -> header dict.  Raises CheckpointError."""
    a = f.attrs
    if a.get("psph_format") != CHECKPOINT_FORMAT:
        raise CheckpointError(f"{path}: not a psph checkpoint (psph_format={a.get('psph_format')!r})")
    if int(a.get("complete", 0)) != 1:
        raise CheckpointError(f"{path}: incomplete checkpoint (no 'complete' marker)")
    try:
        version = int(a["psph_format_version"])
        specs = json.loads(a["fields_json"])
        n_total = int(a["n_total"])
        dim = int(a["dim"])
        h = f["_ckpt"]
        g = f["particles"]
        ustart = h["unit_start"][()]
        ucount = h["unit_count"][()]
        uwriter = h["unit_writer"][()]
        crc = h["crc"][()]
        meta = json.loads(h["meta_json"][()].tobytes().decode("utf-8"))
        local_start = h["local_start"][()]
        local_count = h["local_count"][()]
    except CheckpointError:
        raise
    except Exception as e:
        raise CheckpointError(f"{path}: damaged checkpoint header: {type(e).__name__}: {e}") from e
    if version > CHECKPOINT_FORMAT_VERSION:
        raise CheckpointError(f"{path}: format version {version} is newer than this psph reads "
                              f"({CHECKPOINT_FORMAT_VERSION})")
    names = [s["name"] for s in specs]
    if crc.shape != (ustart.size, len(names)) or ucount.shape != ustart.shape:
        raise CheckpointError(f"{path}: checksum table has shape {crc.shape}, "
                              f"expected ({ustart.size}, {len(names)})")
    # units must tile [0, n_total) in order
    ends = ustart + ucount
    if ustart.size:
        if ustart[0] != 0 or ends[-1] != n_total or np.any(ustart[1:] != ends[:-1]) or np.any(ucount <= 0):
            raise CheckpointError(f"{path}: checksum units do not tile rows [0, {n_total})")
    elif n_total:
        raise CheckpointError(f"{path}: no checksum units for {n_total} rows")
    if int(local_count.sum()) != n_total:
        raise CheckpointError(f"{path}: writer counts sum to {int(local_count.sum())}, not {n_total}")
    for s in specs:
        nm = s["name"]
        if nm not in g:
            raise CheckpointError(f"{path}: field {nm!r} missing")
        d = g[nm]
        dt = np.dtype(s["dtype"])
        tail = () if s["ncomp"] == 0 else (dim if s["ncomp"] == -1 else int(s["ncomp"]),)
        if d.shape != (n_total,) + tail or d.dtype != dt:
            raise CheckpointError(f"{path}: field {nm!r} has shape {d.shape} dtype {d.dtype}, "
                                  f"expected {(n_total,) + tail} {dt}")
    return {
        "path": path, "specs": specs, "names": names, "n_total": n_total, "dim": dim,
        "step": int(a["step"]), "writer_ranks": int(a["writer_ranks"]), "meta": meta,
        "unit_start": ustart, "unit_count": ucount, "unit_writer": uwriter, "crc": crc,
        "local_start": local_start, "local_count": local_count,
    }


def _check_units(f, hdr: dict, unit_ids) -> None:
    """Recompute the checksums of `unit_ids`; raise CheckpointError on mismatch."""
    g = f["particles"]
    for j, nm in enumerate(hdr["names"]):
        d = g[nm]
        for u in unit_ids:
            s, c = int(hdr["unit_start"][u]), int(hdr["unit_count"][u])
            try:
                got = _crc(d[s : s + c])
            except Exception as e:
                raise CheckpointError(f"{hdr['path']}: cannot read field {nm!r} rows [{s}, {s + c}): "
                                      f"{type(e).__name__}: {e}") from e
            if got != int(hdr["crc"][u, j]):
                raise CheckpointError(
                    f"{hdr['path']}: checksum mismatch in field {nm!r}, rows [{s}, {s + c}) "
                    f"(written by rank {int(hdr['unit_writer'][u])})")


def _open(path: str):
    if not os.path.exists(path):
        raise CheckpointError(f"checkpoint {path!r} not found")
    try:
        return h5py.File(path, "r")
    except Exception as e:
        raise CheckpointError(f"{path}: cannot open as HDF5 (truncated or damaged?): {e}") from e


def checkpoint_info(path) -> dict:
    """Header of a checkpoint (step, dim, n_total, writer_ranks, specs, meta,
    unit tables) after the structural checks; no checksums.  Serial."""
    path = os.fspath(path)
    with _open(path) as f:
        return _read_header(f, path)


def verify_checkpoint(path, deep: bool = True) -> tuple[bool, str]:
    """Serial check of a checkpoint: -> (ok, reason).  deep=True also reads all
    rows and compares every checksum (reads the whole file)."""
    path = os.fspath(path)
    try:
        with _open(path) as f:
            hdr = _read_header(f, path)
            if deep:
                _check_units(f, hdr, range(hdr["unit_start"].size))
    except CheckpointError as e:
        return False, str(e)
    except Exception as e:  # anything else h5py may raise on a damaged file
        return False, f"{path}: {type(e).__name__}: {e}"
    return True, "ok"


# ------------------------------------------------------------------------ find
def find_latest_checkpoint(comm, directory, deep: bool = True) -> str | None:
    """Newest checkpoint in `directory` (by step) that verifies, or None.

    Rank 0 lists the files and checks their structure; with deep=True the
    checksums are then recomputed by all ranks, each on a share of the units.
    A damaged candidate is logged (logger 'psph.io', WARNING) and skipped in
    favour of the previous one.  ``.tmp`` files are ignored.  Collective."""
    mpi = _mpi(comm)
    rank, size = mpi.Get_rank(), mpi.Get_size()
    cands = None
    if rank == 0:
        cands = [p for _, p in reversed(list_checkpoints(directory))]
    cands = mpi.bcast(cands, root=0)
    for path in cands:
        res = None
        if rank == 0:
            res = verify_checkpoint(path, deep=False)
        ok, reason = mpi.bcast(res, root=0)
        if ok and deep:
            msg = None
            try:
                with _open(path) as f:
                    hdr = _read_header(f, path)
                    mine = range(rank, hdr["unit_start"].size, size)
                    _check_units(f, hdr, mine)
            except Exception as e:
                msg = str(e)
            msgs = [m for m in mpi.allgather(msg) if m]
            if msgs:
                ok, reason = False, msgs[0]
        if ok:
            return path
        if rank == 0:
            log.warning("skipping damaged checkpoint %s: %s", path, reason)
    return None


# ------------------------------------------------------------------------ read
def _assign_units(ustart: np.ndarray, ucount: np.ndarray, n_total: int, n_readers: int) -> np.ndarray:
    """Reader of each unit: contiguous, balanced by row count (unit midpoints)."""
    if n_total == 0 or ustart.size == 0:
        return np.zeros(ustart.size, dtype=np.int64)
    mid = ustart.astype(np.float64) + 0.5 * ucount
    r = np.floor(mid * n_readers / n_total).astype(np.int64)
    return np.clip(r, 0, n_readers - 1)


def read_checkpoint(comm, path):
    """Collective read: -> (particles, meta).

    Each rank gets a contiguous chunk of the global rows as real particles
    and verifies the checksums of the rows it read.  On the writer's rank
    count, rank r gets exactly the rows rank r wrote, in their order; on any
    other count the chunks are split at checksum-unit boundaries (at most
    crc_block_rows rows, never spanning two writers), balanced by count.  The caller migrates the particles to their owners.  Raises
    CheckpointError on every rank for a missing or damaged file or a checksum
    mismatch."""
    mpi = _mpi(comm)
    rank, size = mpi.Get_rank(), mpi.Get_size()
    path = os.fspath(path)
    hdr, msg = None, None
    if rank == 0:
        try:
            hdr = checkpoint_info(path)
        except CheckpointError as e:
            msg = str(e)
        except Exception as e:
            msg = f"{path}: {type(e).__name__}: {e}"
    hdr, msg = mpi.bcast((hdr, msg), root=0)
    if msg:
        raise CheckpointError(msg)

    if size == hdr["writer_ranks"]:
        # same rank count: every rank gets back exactly the rows it wrote, in
        # order, so a restart continues bit for bit
        owner = np.asarray(hdr["unit_writer"], dtype=np.int64)
    else:
        owner = _assign_units(hdr["unit_start"], hdr["unit_count"], hdr["n_total"], size)
    mine = np.flatnonzero(owner == rank)
    if mine.size:
        r0 = int(hdr["unit_start"][mine[0]])
        r1 = int(hdr["unit_start"][mine[-1]] + hdr["unit_count"][mine[-1]])
    else:
        r0 = r1 = 0
    n = r1 - r0
    specs = [FieldSpec(s["name"], np.dtype(s["dtype"]), int(s["ncomp"]), s.get("unit", ""), s.get("doc", ""))
             for s in hdr["specs"]]
    particles = Particles(hdr["dim"], capacity=max(n, 16), fields=specs)
    err = None
    try:
        with _open(path) as f:
            g = f["particles"]
            for j, s in enumerate(specs):
                a = g[s.name][r0:r1] if n else np.zeros((0,) + particles.arrays[s.name].shape[1:], s.dtype)
                for u in mine:
                    us, uc = int(hdr["unit_start"][u]) - r0, int(hdr["unit_count"][u])
                    if _crc(a[us : us + uc]) != int(hdr["crc"][u, j]):
                        raise CheckpointError(
                            f"{path}: checksum mismatch in field {s.name!r}, rows "
                            f"[{us + r0}, {us + r0 + uc}) (written by rank {int(hdr['unit_writer'][u])})")
                particles.arrays[s.name][:n] = a
    except Exception as e:
        err = e
    _consensus(mpi, err, f"reading checkpoint {path}", exc_type=CheckpointError)
    particles.n_real = particles.n = n
    return particles, hdr["meta"]
