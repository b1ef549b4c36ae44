"""Rank-aware logging and progress display.

Every line carries a ``rank/size`` prefix.  Ranks > 0 log warnings only,
unless PSPH_LOG_ALL_RANKS=1 (or --verbose-ranks).  Rank 0 shows progress: a
live one-line bar when stderr is a terminal, periodic plain lines otherwise
(batch logs).
"""
from __future__ import annotations

import logging
import os
import sys
import time

_CONFIGURED = False


def setup(rank: int, size: int, level=logging.INFO, all_ranks: bool | None = None) -> logging.Logger:
    global _CONFIGURED
    if all_ranks is None:
        all_ranks = os.environ.get("PSPH_LOG_ALL_RANKS", "0") == "1"
    root = logging.getLogger("psph")
    for h in list(root.handlers):
        root.removeHandler(h)
    handler = logging.StreamHandler(sys.stderr)
    width = len(str(size - 1))
    handler.setFormatter(logging.Formatter(f"[{rank:>{width}}/{size}] %(levelname)s %(message)s"
                                           if rank or size > 1 else "%(levelname)s %(message)s"))
    root.addHandler(handler)
    root.setLevel(level if (rank == 0 or all_ranks) else logging.WARNING)
    root.propagate = False
    _CONFIGURED = True
    return root


def get(name: str = "psph") -> logging.Logger:
    return logging.getLogger(name if name.startswith("psph") else f"psph.{name}")


def _fmt_time(s: float) -> str:
    if not (s == s) or s == float("inf"):
        return "?"
    s = int(s)
    h, r = divmod(s, 3600)
    m, s = divmod(r, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m}:{s:02d}"


class Progress:
    """Progress of a run on rank 0: step, t, dt, ETA, particle-steps per second."""

    def __init__(self, rank: int, t_start: float, t_end: float, n_particles: int,
                 every_steps: int = 0, every_seconds: float = 10.0, stream=None):
        self.active = rank == 0
        self.stream = stream or sys.stderr
        self.live = self.active and hasattr(self.stream, "isatty") and self.stream.isatty() \
            and os.environ.get("PSPH_NO_BAR", "0") != "1"
        self.t_start, self.t_end = t_start, t_end
        self.n = n_particles
        self.every_steps = every_steps
        self.every_seconds = every_seconds
        self.wall0 = time.perf_counter()
        self.last_print = -1e30
        self.steps_done = 0
        self.log = get("psph.run")

    def update(self, step: int, t: float, dt: float, limit: str, n_particles: int | None = None) -> None:
        if not self.active:
            return
        self.steps_done += 1
        if n_particles is not None:
            self.n = n_particles
        now = time.perf_counter()
        el = now - self.wall0
        frac = (t - self.t_start) / (self.t_end - self.t_start) if self.t_end > self.t_start else 1.0
        eta = el * (1 - frac) / frac if frac > 0 else float("inf")
        pps = self.n * self.steps_done / el if el > 0 else 0.0
        due = (self.every_steps and step % self.every_steps == 0) or (now - self.last_print >= self.every_seconds)
        if self.live:
            if now - self.last_print >= 0.2:
                width = 30
                k = int(width * min(max(frac, 0), 1))
                self.stream.write(f"\r[{'#' * k}{'.' * (width - k)}] {100 * frac:5.1f}% step {step} "
                                  f"t {t:.4e} dt {dt:.2e} ({limit}) ETA {_fmt_time(eta)} "
                                  f"{pps:.3g} p-steps/s   ")
                self.stream.flush()
                self.last_print = now
        elif due:
            self.log.info(f"step {step} t {t:.6e} dt {dt:.3e} ({limit}) {100 * frac:.1f}% "
                          f"ETA {_fmt_time(eta)} {pps:.3g} particle-steps/s")
            self.last_print = now

    def close(self) -> None:
        if self.live:
            self.stream.write("\n")
            self.stream.flush()
