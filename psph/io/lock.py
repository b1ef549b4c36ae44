"""One run per output folder: an advisory lock on ``<out>/.psph.lock``.

Two runs writing into one folder destroy each other's output: a second run
started with ``--restart latest`` while the first is still going truncates
drops.csv / bubbles.csv at its restart time, rewrites the snapshots after it
and interleaves checkpoints (session 40 did this by accident).  Rank 0 takes
an exclusive ``flock`` on the lock file for the whole run and writes who holds
it; a second run finds it held and stops with exit code 2 before it writes
anything.

``flock`` is released by the kernel when the process ends, however it ends
(a crash, ``kill -9``, a node lost in a batch job), so a stale lock cannot
block a resubmitted job.  The file itself stays (unlinking a lock file races
with a process that has just opened it); its text is only a hint.  On a file
system without ``flock`` (some Lustre and NFS mounts) the run goes on without
the guard and says so in the log.
"""
from __future__ import annotations

import errno
import logging
import os
import socket
import time
from pathlib import Path

from .snapshot import OutputError, _mpi

log = logging.getLogger("psph.io")

LOCK_NAME = ".psph.lock"
_UNSUPPORTED = {errno.ENOLCK, errno.EINVAL, errno.ENOSYS, getattr(errno, "EOPNOTSUPP", -1),
                getattr(errno, "ENOTSUP", -1)}


class OutputBusy(OutputError):
    """The output folder is held by another run (raised on every rank)."""


class OutputLock:
    """Hold ``folder/.psph.lock`` (rank 0) until :meth:`release`; raises
    :class:`OutputBusy` on every rank if another process holds it."""

    def __init__(self, comm, folder):
        self.mpi = _mpi(comm)
        self.path = Path(folder) / LOCK_NAME
        self.fh = None
        msg = None
        if self.mpi.Get_rank() == 0:
            msg = self._acquire()
        msg = self.mpi.bcast(msg, root=0)
        if msg is not None:
            raise OutputBusy(msg)

    def _acquire(self) -> str | None:
        try:
            import fcntl
        except ImportError:  # pragma: no cover - not POSIX
            return None
        # every failure becomes a message that all ranks raise: an exception on rank 0
        # alone would leave the others waiting in the broadcast
        try:
            fh = open(self.path, "a+")
        except OSError as e:
            return f"output folder {str(self.path.parent)!r}: cannot open its lock file: {e.strerror or e}"
        try:
            fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            fh.seek(0)
            holder = fh.read().strip() or "another process"
            fh.close()
            return (f"output folder {str(self.path.parent)!r} is in use by another psph run ({holder}): "
                    f"let it finish or stop it (SIGTERM writes a checkpoint), then continue with "
                    f"--restart latest; or choose another --out")
        except OSError as e:
            fh.close()
            if e.errno in _UNSUPPORTED:
                log.info(f"{self.path}: the file system has no flock ({e.strerror}); "
                         f"this run does not guard its output folder against a second run")
                return None
            return f"output folder {str(self.path.parent)!r}: cannot lock {self.path.name}: {e.strerror or e}"
        fh.seek(0)
        fh.truncate()
        fh.write(f"pid {os.getpid()} on {socket.gethostname()}, since "
                 f"{time.strftime('%Y-%m-%d %H:%M:%S', time.localtime())}\n")
        fh.flush()
        self.fh = fh
        return None

    def release(self) -> None:
        if self.fh is None:
            return
        try:
            self.fh.seek(0)
            self.fh.truncate()
            self.fh.write("released\n")
            self.fh.flush()
        except OSError:  # pragma: no cover - the folder vanished under the run
            pass
        self.fh.close()  # closing the only descriptor drops the flock
        self.fh = None
