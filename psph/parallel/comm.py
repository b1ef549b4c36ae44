"""The one place the physics side gets its communicator from.

`Comm` wraps an mpi4py communicator with the few collectives the rest of the
code needs (so that integrate.py, diagnostics and the CLI never import mpi4py).
"""
from __future__ import annotations

import numpy as np
from mpi4py import MPI


class Comm:
    def __init__(self, mpi_comm=None):
        self.mpi = MPI.COMM_WORLD if mpi_comm is None else mpi_comm
        self.rank = self.mpi.Get_rank()
        self.size = self.mpi.Get_size()

    # scalars -----------------------------------------------------------------
    def sum(self, value):
        return self.mpi.allreduce(value, op=MPI.SUM)

    def max(self, value):
        return self.mpi.allreduce(value, op=MPI.MAX)

    def min(self, value):
        return self.mpi.allreduce(value, op=MPI.MIN)

    def any(self, flag: bool) -> bool:
        return bool(self.mpi.allreduce(bool(flag), op=MPI.LOR))

    def bcast(self, obj, root: int = 0):
        return self.mpi.bcast(obj, root=root)

    def gather(self, obj, root: int = 0):
        return self.mpi.gather(obj, root=root)

    def allgather(self, obj):
        return self.mpi.allgather(obj)

    def exscan_int(self, value: int) -> int:
        """Exclusive prefix sum of an int over ranks (0 on rank 0)."""
        out = self.mpi.exscan(int(value), op=MPI.SUM)
        return 0 if out is None else int(out)

    # arrays ------------------------------------------------------------------
    def sum_array(self, arr: np.ndarray) -> np.ndarray:
        out = np.empty_like(arr)
        self.mpi.Allreduce(np.ascontiguousarray(arr), out, op=MPI.SUM)
        return out

    def barrier(self) -> None:
        self.mpi.Barrier()

    def abort(self, code: int = 1) -> None:
        self.mpi.Abort(code)


_WORLD: Comm | None = None


def world() -> Comm:
    global _WORLD
    if _WORLD is None:
        _WORLD = Comm()
    return _WORLD


def serial() -> Comm:
    """A communicator of this rank alone (MPI.COMM_SELF): serial diagnostics that build
    their own small simulations (psph/validate/stiffness.py) whatever the job's size."""
    return Comm(MPI.COMM_SELF)


def abort_if_parallel(code: int = 1) -> None:
    """After an unexpected error on one rank: abort the whole job (so the
    other ranks do not wait forever in a collective); no-op on one rank."""
    if MPI.COMM_WORLD.Get_size() > 1:
        MPI.COMM_WORLD.Abort(code)
