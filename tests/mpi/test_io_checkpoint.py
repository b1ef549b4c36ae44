"""Checkpoints on whatever rank count the test runs (1, 2, 3).

    mpirun -n 2 python -m pytest --with-mpi tests/mpi/test_io_checkpoint.py -q

Written with the full communicator, read back with the full communicator,
with comm.Split halves and with COMM_SELF (different reader counts); written
on one rank and read on all.  Read-back chunks are allgathered so every rank
checks the same union (no rank left waiting in a collective).
"""
from __future__ import annotations

import logging
import os
import shutil
import tempfile

import h5py
import numpy as np
import pytest
from mpi4py import MPI

from psph.io import (
    CheckpointError,
    OutputError,
    checkpoint_info,
    find_latest_checkpoint,
    list_checkpoints,
    read_checkpoint,
    verify_checkpoint,
    write_checkpoint,
)
from psph.parallel.comm import Comm
from psph.state import CORE_FIELDS, VECTOR, FieldSpec, Particles

pytestmark = pytest.mark.mpi

EXTRA = (FieldSpec("C", np.dtype(np.float64), 0, "", "colour"),
         FieldSpec("phi", np.dtype(np.float32), 0, "J/kg", "chemical potential, float32"),
         FieldSpec("tau", np.dtype(np.float64), 3, "Pa", "three components"),
         FieldSpec("a", np.dtype(np.float64), VECTOR, "m/s^2", "acceleration"),
         FieldSpec("flag", np.dtype(np.uint16), 0, "", "uint16"))
FIELDS = CORE_FIELDS + EXTRA


def world() -> Comm:
    return Comm(MPI.COMM_WORLD)


@pytest.fixture
def shared_dir():
    comm = MPI.COMM_WORLD
    d = tempfile.mkdtemp(prefix="psph_ckpt_") if comm.rank == 0 else None
    d = comm.bcast(d, root=0)
    yield d
    comm.Barrier()
    if comm.rank == 0:
        shutil.rmtree(d, ignore_errors=True)


def make_particles(rank: int, counts, dim: int = 2, seed: int = 0) -> Particles:
    """Random values (bit patterns matter, not physics); gids unique over ranks."""
    n = counts[rank]
    off = sum(counts[:rank])
    rng = np.random.default_rng(1000 * seed + rank)
    p = Particles(dim, capacity=4, fields=FIELDS)
    data = {}
    for nm, spec in p.specs.items():
        shape = p.arrays[nm].shape[1:]
        if spec.dtype.kind == "f":
            data[nm] = rng.standard_normal((n,) + shape).astype(spec.dtype)
        else:
            data[nm] = rng.integers(0, 100, (n,) + shape).astype(spec.dtype)
    data["gid"] = (7 * (off + np.arange(n)) + 5)[rng.permutation(n)].astype(np.int64)
    if n:
        data["rho"][0] = np.nextafter(1000.0, 2000.0)  # last-bit exactness
        data["p"][-1] = -0.0
    p.add_real(data, n)
    p.append_ghosts({"gid": np.full(3, -1, np.int64)}, 3)  # ghosts are never written
    return p


def counts_for(size: int, base: int = 17):
    return [base + 4 * r for r in range(size)]


def gather_rows(mpi, particles: Particles) -> dict:
    """All ranks' real rows, concatenated (test sizes only)."""
    out = {}
    for nm in particles.arrays:
        parts = mpi.allgather(particles.real(nm).copy())
        out[nm] = np.concatenate(parts)
    return out


def written_rows(counts, dim, seed=0) -> dict:
    ps = [make_particles(r, counts, dim, seed) for r in range(len(counts))]
    return {nm: np.concatenate([p.real(nm) for p in ps]) for nm in ps[0].arrays}


def assert_same_set(got: dict, want: dict):
    assert sorted(got) == sorted(want)
    assert np.array_equal(np.sort(got["gid"]), np.sort(want["gid"])), "gid sets differ"
    assert len(np.unique(got["gid"])) == len(got["gid"]), "duplicate gids"
    og, ow = np.argsort(got["gid"]), np.argsort(want["gid"])
    for nm in want:
        a, b = got[nm][og], want[nm][ow]
        assert a.dtype == b.dtype and a.shape == b.shape, nm
        assert a.tobytes() == b.tobytes(), f"field {nm} not bit-identical"


META = {
    "t": 0.1 + 0.2, "dt": 1.2345678901234567e-7, "step": 123, "tiny": 5e-324, "neg_zero": -0.0,
    "integrator": {"name": "pc", "dt_prev": 3.3e-5, "limits": ["cfl", "visc"]},
    "id_counter": 2**62 + 17,
    "rng": np.random.default_rng(42).bit_generator.state,  # holds 128-bit ints
    "decomposition": {"axis": 0, "bounds": [0.0, 0.3333333333333333, 1.0]},
    "schedule": {"next_output": 0.5, "every": 0.05}, "config_hash": "abc123", "empty": {}, "none": None,
}


# -------------------------------------------------------------------- tests
@pytest.mark.parametrize("dim", [2, 3])
def test_round_trip_bit_exact(shared_dir, dim):
    comm = world()
    counts = counts_for(comm.size)
    p = make_particles(comm.rank, counts, dim)
    path = write_checkpoint(comm, shared_dir, 123, p, META, crc_block_rows=6)
    assert path == os.path.join(shared_dir, "ckpt_000000123.h5") and os.path.exists(path)
    ok, reason = verify_checkpoint(path)
    assert ok, reason
    q, meta = read_checkpoint(comm, path)
    assert meta == META
    assert q.dim == dim and q.n_ghost == 0
    assert {nm: (s.dtype, s.ncomp, s.unit, s.doc) for nm, s in q.specs.items()} == \
           {nm: (s.dtype, s.ncomp, s.unit, s.doc) for nm, s in p.specs.items()}
    assert list(q.arrays) == list(p.arrays)
    # same rank count: each rank gets back exactly its own rows, in order
    assert q.n_real == p.n_real
    for nm in p.arrays:
        assert q.real(nm).tobytes() == p.real(nm).tobytes(), nm
    assert_same_set(gather_rows(comm.mpi, q), written_rows(counts, dim))
    info = checkpoint_info(path)
    assert info["writer_ranks"] == comm.size and info["n_total"] == sum(counts) and info["step"] == 123


def test_read_on_other_rank_counts(shared_dir):
    comm = world()
    mpi = comm.mpi
    counts = counts_for(comm.size, base=13)
    p = make_particles(comm.rank, counts, 2, seed=1)
    want = written_rows(counts, 2, seed=1)
    path = write_checkpoint(comm, shared_dir, 7, p, {"t": 1.0}, crc_block_rows=4)

    # halves of the communicator, each reading the whole checkpoint
    color = comm.rank % 2
    sub = mpi.Split(color, comm.rank)
    q, meta = read_checkpoint(sub, path)
    assert meta == {"t": 1.0}
    assert_same_set(gather_rows(sub, q), want)
    sizes = sub.allgather(q.n_real)
    assert max(sizes) - min(sizes) <= 4  # balanced to within one checksum unit
    sub.Free()

    # one reader holds everything
    err = None
    if comm.rank == 0:
        try:
            q1, _ = read_checkpoint(MPI.COMM_SELF, path)
            assert_same_set({nm: q1.real(nm) for nm in q1.arrays}, want)
        except Exception as e:  # report on every rank, not only here
            err = repr(e)
    err = mpi.bcast(err, root=0)
    assert err is None, err

    # written by one rank, read by all of them
    if comm.rank == 0:
        single = Particles(2, fields=FIELDS)
        single.add_real(want, len(want["gid"]))
        write_checkpoint(MPI.COMM_SELF, os.path.join(shared_dir, "one"), 8, single, {"t": 2.0},
                         crc_block_rows=5)
    comm.barrier()
    assert checkpoint_info(os.path.join(shared_dir, "one", "ckpt_000000008.h5"))["writer_ranks"] == 1
    q2, meta2 = read_checkpoint(comm, os.path.join(shared_dir, "one", "ckpt_000000008.h5"))
    assert meta2 == {"t": 2.0}
    assert_same_set(gather_rows(mpi, q2), want)
    sizes = mpi.allgather(q2.n_real)
    assert max(sizes) - min(sizes) <= 5


def test_zero_particle_rank_and_empty_checkpoint(shared_dir):
    comm = world()
    counts = counts_for(comm.size)
    counts[0] = 0
    p = make_particles(comm.rank, counts, 2)
    path = write_checkpoint(comm, shared_dir, 1, p, {"t": 0.0}, crc_block_rows=8)
    assert verify_checkpoint(path)[0]
    q, _ = read_checkpoint(comm, path)
    assert_same_set(gather_rows(comm.mpi, q), written_rows(counts, 2))

    empty = make_particles(comm.rank, [0] * comm.size, 3)
    path = write_checkpoint(comm, shared_dir, 2, empty, {"t": 0.0})
    ok, reason = verify_checkpoint(path)
    assert ok, reason
    q, _ = read_checkpoint(comm, path)
    assert q.n_real == 0 and q.dim == 3


def test_damaged_newest_falls_back(shared_dir, caplog):
    comm = world()
    counts = counts_for(comm.size, base=200)
    paths = []
    for step in (10, 20, 30):
        p = make_particles(comm.rank, counts, 2, seed=step)
        paths.append(write_checkpoint(comm, shared_dir, step, p, {"step": step}, keep=5))
    # a leftover partial file, as a SIGKILL during a write would leave it
    if comm.rank == 0:
        with open(os.path.join(shared_dir, "ckpt_000000040.h5.tmp"), "wb") as fh:
            fh.write(b"\x89HDF\r\n\x1a\n" + b"\0" * 100)
        size = os.path.getsize(paths[2])
        with open(paths[2], "r+b") as fh:
            fh.truncate(size // 2)
    comm.barrier()
    ok, reason = verify_checkpoint(paths[2])
    assert not ok and "ckpt_000000030" in reason
    assert verify_checkpoint(paths[1]) == (True, "ok")
    with caplog.at_level(logging.WARNING, logger="psph.io"):
        latest = find_latest_checkpoint(comm, shared_dir)
    assert latest == paths[1]
    warned = any("ckpt_000000030" in r.getMessage() for r in caplog.records)
    with pytest.raises(CheckpointError, match="ckpt_000000030"):
        read_checkpoint(comm, paths[2])
    q, meta = read_checkpoint(comm, latest)
    assert meta == {"step": 20}
    assert warned or comm.rank != 0  # rank 0 decides and logs (checked last: no collective after it)


def test_corrupted_bytes_detected_by_checksum(shared_dir):
    comm = world()
    counts = counts_for(comm.size, base=50)
    for step in (1, 2):
        p = make_particles(comm.rank, counts, 2, seed=step)
        write_checkpoint(comm, shared_dir, step, p, {"step": step}, crc_block_rows=16)
    newest = os.path.join(shared_dir, "ckpt_000000002.h5")
    if comm.rank == 0:
        with h5py.File(newest, "r") as f:
            d = f["particles/rho"]
            offset = d.id.get_offset() + d.dtype.itemsize * (d.shape[0] - 3)  # a row near the end
        with open(newest, "r+b") as fh:
            fh.seek(offset)
            b = fh.read(1)
            fh.seek(offset)
            fh.write(bytes([b[0] ^ 0x40]))
    comm.barrier()
    ok, reason = verify_checkpoint(newest)
    assert not ok and "checksum mismatch" in reason and "'rho'" in reason
    assert verify_checkpoint(newest, deep=False)[0]  # structure alone looks fine
    with pytest.raises(CheckpointError, match="checksum mismatch"):
        read_checkpoint(comm, newest)
    assert find_latest_checkpoint(comm, shared_dir) == os.path.join(shared_dir, "ckpt_000000001.h5")


def test_incomplete_and_missing(shared_dir):
    comm = world()
    p = make_particles(comm.rank, counts_for(comm.size), 2)
    path = write_checkpoint(comm, shared_dir, 5, p, {})
    if comm.rank == 0:
        with h5py.File(path, "r+") as f:
            del f.attrs["complete"]
    comm.barrier()
    ok, reason = verify_checkpoint(path)
    assert not ok and "incomplete" in reason
    assert find_latest_checkpoint(comm, shared_dir) is None
    missing = os.path.join(shared_dir, "ckpt_000000099.h5")
    assert verify_checkpoint(missing)[0] is False
    with pytest.raises(CheckpointError, match="not found"):
        read_checkpoint(comm, missing)
    assert find_latest_checkpoint(comm, os.path.join(shared_dir, "no_such_dir")) is None
    # a file that is not HDF5 at all
    junk = os.path.join(shared_dir, "ckpt_000000100.h5")
    if comm.rank == 0:
        with open(junk, "wb") as fh:
            fh.write(b"garbage" * 10)
    comm.barrier()
    assert verify_checkpoint(junk)[0] is False
    with pytest.raises(CheckpointError, match="cannot open"):
        read_checkpoint(comm, junk)


def test_keep_last_k(shared_dir):
    comm = world()
    p = make_particles(comm.rank, counts_for(comm.size), 2)
    if comm.rank == 0:  # stale partial file from a killed run
        open(os.path.join(shared_dir, "ckpt_000000001.h5.tmp"), "wb").close()
    comm.barrier()
    for step in range(0, 40, 10):
        write_checkpoint(comm, shared_dir, step, p, {"step": step}, keep=2)
    comm.barrier()
    assert [s for s, _ in list_checkpoints(shared_dir)] == [20, 30]
    assert sorted(os.listdir(shared_dir)) == ["ckpt_000000020.h5", "ckpt_000000030.h5"]
    # Every rank must have listed the folder before rank 0 starts the next write
    # (its write probe and .tmp file would otherwise show up in a slower rank's listing).
    comm.barrier()
    write_checkpoint(comm, shared_dir, 40, p, {"step": 40}, keep=3)
    comm.barrier()
    assert [s for s, _ in list_checkpoints(shared_dir)] == [20, 30, 40]
    comm.barrier()
    # rewriting a step replaces it
    write_checkpoint(comm, shared_dir, 40, p, {"step": 40, "again": True}, keep=3)
    assert [s for s, _ in list_checkpoints(shared_dir)] == [20, 30, 40]
    assert read_checkpoint(comm, os.path.join(shared_dir, "ckpt_000000040.h5"))[1]["again"] is True


def test_unwritable_folder(shared_dir):
    comm = world()
    p = make_particles(comm.rank, counts_for(comm.size), 2)
    good = write_checkpoint(comm, shared_dir, 1, p, {"ok": 1})
    blocker = os.path.join(shared_dir, "plain_file")
    if comm.rank == 0:
        with open(blocker, "w") as fh:
            fh.write("x")
    comm.barrier()
    bad = os.path.join(blocker, "ckpts")
    with pytest.raises(OutputError, match="plain_file"):
        write_checkpoint(comm, bad, 2, p, {})
    assert verify_checkpoint(good) == (True, "ok")  # nothing destroyed
    assert [s for s, _ in list_checkpoints(shared_dir)] == [1]
    # meta that is not JSON-able: a clear error on every rank, nothing written
    with pytest.raises(ValueError, match="JSON"):
        write_checkpoint(comm, shared_dir, 3, p, {"bad": object()})
    comm.barrier()
    assert [s for s, _ in list_checkpoints(shared_dir)] == [1]
    if os.geteuid() != 0:
        ro = os.path.join(shared_dir, "ro")
        if comm.rank == 0:
            os.mkdir(ro)
            os.chmod(ro, 0o500)
        comm.barrier()
        try:
            with pytest.raises(OutputError, match="ro"):
                write_checkpoint(comm, ro, 2, p, {})
        finally:
            comm.barrier()
            if comm.rank == 0:
                os.chmod(ro, 0o700)


def test_fallback_without_mpio(shared_dir, monkeypatch):
    """h5py without MPI: ranks write one after the other into the same format."""
    monkeypatch.setenv("PSPH_NO_MPIO", "1")
    comm = world()
    counts = counts_for(comm.size)
    p = make_particles(comm.rank, counts, 3, seed=4)
    path = write_checkpoint(comm, shared_dir, 9, p, META, crc_block_rows=7)
    assert verify_checkpoint(path) == (True, "ok")
    monkeypatch.delenv("PSPH_NO_MPIO")
    q, meta = read_checkpoint(comm, path)
    assert meta == META
    assert_same_set(gather_rows(comm.mpi, q), written_rows(counts, 3, seed=4))
