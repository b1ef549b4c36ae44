"""Ghost (halo) particles: MPI neighbours' particles and periodic images.

`Halo.build` fills the ghost section of a Particles object with every particle
(or periodic image) that lies within `radius` of this rank's local box, axis by
axis.  On axis a it looks at ALL particles present so far -- real ones and the
ghosts created on earlier axes -- so that images across edges and corners
arrive as ghosts of ghosts without any diagonal neighbour.  Per axis there are
two phases:

    up:   particles with x_a >= hi_face - radius  -> upper neighbour,
          ghosts received from the lower neighbour;
    down: particles with x_a <  lo_face + radius  -> lower neighbour,
          ghosts received from the upper neighbour.

Both phases select from the particles present at the start of the axis (a
ghost just received from below must not be sent back down).  Keeping the two
phases apart is what makes P = 2 on a periodic axis work: both neighbours are
the same rank, but the "up" and "down" messages are separate exchanges.

Neighbours: on the decomposed axis (P > 1) rank r +- 1, wrapping if the axis
is periodic; on any other axis, and on the decomposed one when P = 1, the
neighbour is this rank itself, and only if that axis is periodic.  Self
exchanges are local copies.  An image that crosses a periodic boundary has
x_a shifted by -+L.

The exchanges are recorded (the "plan"), so `refresh` can resend chosen fields
of the same source slots into the same ghost slots without any selection or
count exchange.  The replay follows the build order, so ghosts of ghosts get
the values their (just refreshed) sources carry.

Correctness needs every slab at least `radius` wide (checked at
construction) and every particle within radius - (what it moved since the last
migration) of its slab; the caller passes radius = support + skin.  Positions
slightly outside the slab are fine and are not asserted against: the solver
keeps a plan over several steps and migrates only when it rebuilds
(psph/solver.py), so particles stray up to skin/2 out of their slab (and out
of the periodic box: the shifts of a plan stay those of its build).
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from mpi4py import MPI

from psph.domain import Domain
from psph.parallel import packing
from psph.parallel.decomposition import DecompositionError, SlabDecomposition

NO_PEER = MPI.PROC_NULL
_TAG_COUNT = 7100
_TAG_DATA = 7200


@dataclass
class Exchange:
    """One recorded exchange of the plan (one axis, one direction)."""

    axis: int
    direction: int  # +1: "up" (send to upper neighbour), -1: "down"
    send_peer: int  # rank, NO_PEER, or this rank (self exchange)
    recv_peer: int
    send_idx: np.ndarray  # source slots, into the arrays as they were at build
    shift: float  # added to x[:, axis] of the copies sent
    recv_start: int  # first ghost slot filled by this exchange
    n_recv: int
    local: bool  # self exchange: a copy, no MPI

    @property
    def n_send(self) -> int:
        return int(self.send_idx.size)


class Halo:
    """Builds and refreshes the ghost section for one rank.

    Collective: every rank of `comm` must call build/refresh the same number
    of times with the same field names.
    """

    def __init__(self, comm, domain: Domain, decomp: SlabDecomposition, radius: float):
        if decomp.nparts != comm.size:
            raise DecompositionError(
                f"decomposition has {decomp.nparts} slabs but the communicator has {comm.size} ranks"
            )
        a = decomp.axis
        if not (decomp.bounds[0] == domain.lo[a] and decomp.bounds[-1] == domain.hi[a]):
            raise DecompositionError(
                f"slab bounds [{decomp.bounds[0]}, {decomp.bounds[-1]}] do not span the domain "
                f"[{domain.lo[a]}, {domain.hi[a]}] along axis {a}"
            )
        radius = float(radius)
        if not radius > 0.0:
            raise ValueError(f"halo radius must be positive, got {radius}")
        decomp.check(radius, periodic=bool(domain.periodic[decomp.axis]))
        for a in range(domain.dim):
            if a != decomp.axis and domain.periodic[a] and domain.length[a] < radius:
                raise DecompositionError(
                    f"periodic axis {a} has length {domain.length[a]:.6g}, shorter than the halo "
                    f"radius {radius:.6g}: one image per side would not cover the interaction range"
                )
        self.comm = comm
        self.domain = domain
        self.decomp = decomp
        self.radius = radius
        self.plan: list[Exchange] = []
        self._n_real = -1
        self._n = -1
        self.reset_counters()

    def set_decomposition(self, decomp: SlabDecomposition) -> None:
        """Switch to a new decomposition (after rebalancing), with the same
        checks as the constructor; the plan is dropped (build() next)."""
        Halo(self.comm, self.domain, decomp, self.radius)  # validates, raises alike on all ranks
        self.decomp = decomp
        self.plan = []
        self._n_real = self._n = -1

    # ---------------------------------------------------------------- counters
    def reset_counters(self) -> None:
        """n_sent / bytes_sent count particles and bytes sent to OTHER ranks
        (self copies are in n_copied); seconds is wall time in build/refresh."""
        self.n_sent = 0
        self.bytes_sent = 0
        self.n_copied = 0
        self.seconds = 0.0

    # ---------------------------------------------------------------- geometry
    def local_box(self) -> tuple[np.ndarray, np.ndarray]:
        """This rank's box: its slab on the decomposed axis, the domain elsewhere."""
        lo = np.asarray(self.domain.lo, dtype=np.float64).copy()
        hi = np.asarray(self.domain.hi, dtype=np.float64).copy()
        a = self.decomp.axis
        lo[a], hi[a] = self.decomp.slab(self.comm.rank)
        return lo, hi

    def _neighbours(self, axis: int) -> tuple[int, float, int, float]:
        """(upper peer, shift of what goes up, lower peer, shift of what goes down)."""
        r, P = self.comm.rank, self.comm.size
        periodic = bool(self.domain.periodic[axis])
        L = float(self.domain.length[axis])
        if axis == self.decomp.axis and P > 1:
            up, s_up = (r + 1, 0.0) if r < P - 1 else ((0, -L) if periodic else (NO_PEER, 0.0))
            dn, s_dn = (r - 1, 0.0) if r > 0 else ((P - 1, L) if periodic else (NO_PEER, 0.0))
            return up, s_up, dn, s_dn
        if periodic:
            return r, -L, r, L
        return NO_PEER, 0.0, NO_PEER, 0.0

    # ------------------------------------------------------------------- build
    def build(self, particles) -> None:
        """Drop all ghosts and recreate them, recording the plan."""
        t0 = time.perf_counter()
        if particles.dim != self.domain.dim:
            raise ValueError(f"particles are {particles.dim}-D, domain is {self.domain.dim}-D")
        particles.clear_ghosts()
        self.plan = []
        names = particles.field_names()
        lo, hi = self.local_box()
        for axis in range(self.domain.dim):
            up, s_up, dn, s_dn = self._neighbours(axis)
            xa = particles.arrays["x"][: particles.n, axis]
            idx_up = np.flatnonzero(xa >= hi[axis] - self.radius) if up != NO_PEER else _EMPTY
            idx_dn = np.flatnonzero(xa < lo[axis] + self.radius) if dn != NO_PEER else _EMPTY
            # both phases select before either appends: ghosts arriving now
            # must not be sent back along the same axis
            self._build_exchange(particles, names, axis, +1, up, dn, idx_up, s_up)
            self._build_exchange(particles, names, axis, -1, dn, up, idx_dn, s_dn)
        self._n_real, self._n = particles.n_real, particles.n
        self.seconds += time.perf_counter() - t0

    def _build_exchange(self, particles, names, axis, direction, send_peer, recv_peer, idx, shift):
        local = send_peer == self.comm.rank
        if local:
            n_recv = idx.size
        else:
            n_recv = self._exchange_count(idx.size, send_peer, recv_peer, axis, direction)
        ex = Exchange(axis, direction, send_peer, recv_peer, idx, shift, particles.n, n_recv, local)
        self.plan.append(ex)
        self._run(particles, names, ex, append=True)

    def _exchange_count(self, n_send, send_peer, recv_peer, axis, direction) -> int:
        sbuf = np.array([n_send], dtype=np.int64)
        rbuf = np.zeros(1, dtype=np.int64)
        tag = _TAG_COUNT + 2 * axis + (direction > 0)
        self.comm.mpi.Sendrecv(
            [sbuf, MPI.INT64_T], dest=send_peer, sendtag=tag,
            recvbuf=[rbuf, MPI.INT64_T], source=recv_peer, recvtag=tag,
        )
        return int(rbuf[0])

    # ----------------------------------------------------------------- refresh
    def refresh(self, particles, names) -> None:
        """Resend fields `names` of the recorded sources into the same ghost
        slots ('x' gets the periodic shift again).  Valid until the next
        build, migrate, or any change of n_real / n."""
        t0 = time.perf_counter()
        if particles.n_real != self._n_real or particles.n != self._n:
            raise RuntimeError(
                f"halo plan is stale (built for n_real={self._n_real}, n={self._n}; now "
                f"n_real={particles.n_real}, n={particles.n}): call build() after particles change"
            )
        names = list(names)
        for name in names:
            if not particles.has(name):
                raise KeyError(f"refresh of unknown field {name!r}")
        if names:
            for ex in self.plan:
                self._run(particles, names, ex, append=False)
        self.seconds += time.perf_counter() - t0

    # -------------------------------------------------------------- transport
    def _run(self, particles, names, ex: Exchange, append: bool) -> None:
        """Send ex.send_idx's fields `names`, write what arrives at ex.recv_start."""
        sbuf = packing.pack(particles, names, ex.send_idx, ex.axis, ex.shift)
        if ex.local:
            rbuf = sbuf
            self.n_copied += ex.n_send
        else:
            rbuf = np.empty((ex.n_recv, sbuf.shape[1]), dtype=np.uint8)
            tag = _TAG_DATA + 2 * ex.axis + (ex.direction > 0)
            self.comm.mpi.Sendrecv(
                [sbuf, MPI.BYTE], dest=ex.send_peer, sendtag=tag,
                recvbuf=[rbuf, MPI.BYTE], source=ex.recv_peer, recvtag=tag,
            )
            if ex.send_peer != NO_PEER:
                self.n_sent += ex.n_send
                self.bytes_sent += sbuf.nbytes
        if append:
            particles.append_ghosts({}, ex.n_recv)
        packing.unpack(particles, names, rbuf, ex.recv_start)

    # ------------------------------------------------------------------- info
    def plan_summary(self) -> list[dict]:
        """The plan without index arrays, in ghost-slot order (for logs/tests)."""
        return [
            {
                "axis": ex.axis, "direction": ex.direction, "send_peer": ex.send_peer,
                "recv_peer": ex.recv_peer, "n_send": ex.n_send, "n_recv": ex.n_recv,
                "shift": ex.shift, "recv_start": ex.recv_start, "local": ex.local,
            }
            for ex in self.plan
        ]


_EMPTY = np.zeros(0, dtype=np.int64)
