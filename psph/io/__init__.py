"""Output: snapshots (parallel HDF5 + XDMF) and checkpoints (write/verify/read).

Only this package and psph.parallel import mpi4py.  Every function that takes
`comm` accepts a psph.parallel.comm.Comm or an mpi4py communicator and is
collective over it unless said otherwise.  See docs/output.md for the layouts.
"""
from .checkpoint import (
    CheckpointError,
    checkpoint_info,
    checkpoint_name,
    find_latest_checkpoint,
    list_checkpoints,
    read_checkpoint,
    verify_checkpoint,
    write_checkpoint,
)
from .snapshot import (
    OutputError,
    check_writable,
    mpio_available,
    rank_file_name,
    read_snapshot,
    snapshot_info,
    snapshot_pieces,
    write_snapshot,
)
from .xdmf import SnapshotSeries, XdmfEntry, write_xdmf, xdmf_text

__all__ = [
    "CheckpointError", "OutputError", "SnapshotSeries", "XdmfEntry",
    "check_writable", "checkpoint_info", "checkpoint_name", "find_latest_checkpoint",
    "list_checkpoints", "mpio_available", "rank_file_name", "read_checkpoint",
    "read_snapshot", "snapshot_info", "snapshot_pieces", "verify_checkpoint",
    "write_checkpoint", "write_snapshot", "write_xdmf", "xdmf_text",
]
