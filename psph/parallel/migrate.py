"""Move real particles to the rank that owns their position.

One function serves three uses: the per-step migration of particles that
crossed a slab face, rebalancing after a new decomposition, and restart on a
different rank count (each rank reads an arbitrary chunk, then migrates).  It
does not assume particles moved by at most one slab: the exchange is a full
Alltoallv.  Global ids are preserved exactly -- every particle is either kept
or sent to exactly one rank.

Order is deterministic: stayers keep their order, arrivals are appended
sorted by gid (so a rerun at the same rank count reproduces the same arrays,
which the bit-for-bit restart relies on).
"""
from __future__ import annotations

import zlib

import numpy as np
from mpi4py import MPI

from psph.domain import Domain
from psph.parallel import packing
from psph.parallel.decomposition import DecompositionError, SlabDecomposition


def migrate(comm, particles, domain: Domain, decomp: SlabDecomposition) -> int:
    """Collective.  Drops ghosts, wraps real positions into the periodic
    domain, and sends every real particle to its owner.  Returns the number
    of particles that left this rank."""
    if decomp.nparts != comm.size:
        raise DecompositionError(
            f"decomposition has {decomp.nparts} slabs but the communicator has {comm.size} ranks"
        )
    particles.clear_ghosts()
    x = particles.real("x")
    domain.wrap(x)
    dest = decomp.owner(x[:, decomp.axis])
    names = particles.field_names()

    leaving = dest != comm.rank
    leave_idx = np.flatnonzero(leaving)
    leave_idx = leave_idx[np.argsort(dest[leave_idx], kind="stable")]
    sendcounts = np.bincount(dest[leave_idx], minlength=comm.size).astype(np.int64)
    recvcounts = _exchange_counts(comm, sendcounts, particles, names)

    sbuf = packing.pack(particles, names, leave_idx)
    rbuf = _alltoallv_rows(comm, sbuf, sendcounts, recvcounts)

    gid = packing.column(rbuf, particles, names, "gid")
    rbuf = rbuf[np.argsort(gid, kind="stable")]
    particles.keep_real(~leaving)
    sl = particles.add_real({}, rbuf.shape[0])
    packing.unpack(particles, names, rbuf, sl.start)
    return int(leave_idx.size)


def _alltoallv_rows(comm, sbuf: np.ndarray, sendcounts, recvcounts) -> np.ndarray:
    """Alltoallv of packed rows; counts are in rows (a contiguous datatype of
    one row keeps them far from the 2^31 limit on element counts)."""
    bpp = sbuf.shape[1]
    rbuf = np.empty((int(recvcounts.sum()), bpp), dtype=np.uint8)
    sdispl = np.concatenate(([0], np.cumsum(sendcounts)[:-1])).astype(np.int64)
    rdispl = np.concatenate(([0], np.cumsum(recvcounts)[:-1])).astype(np.int64)
    row = MPI.BYTE.Create_contiguous(bpp).Commit()
    try:
        comm.mpi.Alltoallv(
            [sbuf, (sendcounts, sdispl), row],
            [rbuf, (recvcounts, rdispl), row],
        )
    finally:
        row.Free()
    return rbuf


def _exchange_counts(comm, sendcounts: np.ndarray, particles, names) -> np.ndarray:
    """Alltoall of the row counts, each tagged with a checksum of the field
    layout.  Packed rows are only meaningful if every rank registered the same
    fields in the same order; riding on the count exchange, the check costs no
    extra collective, and with two different layouts present every rank sees
    a foreign checksum, so all of them raise (no rank is left waiting)."""
    crc = zlib.crc32(packing.signature(particles, names).encode())
    send = np.empty((comm.size, 2), dtype=np.int64)
    send[:, 0] = sendcounts
    send[:, 1] = crc
    recv = np.zeros_like(send)
    comm.mpi.Alltoall([send, MPI.INT64_T], [recv, MPI.INT64_T])
    if np.any(recv[:, 1] != crc):
        bad = np.flatnonzero(recv[:, 1] != crc).tolist()
        raise RuntimeError(
            f"rank {comm.rank}: ranks {bad} have a different particle field layout "
            "(names/dtypes/order); register the same fields in the same order on every rank"
        )
    return recv[:, 0].copy()
