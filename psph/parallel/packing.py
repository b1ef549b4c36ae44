"""Raw-byte packing of particle fields for MPI messages.

Halo exchange and migration send several fields of the same particles at once.
Instead of one message per field (latency) or pickled dicts (copies, Python
objects), the fields of a particle are laid side by side in one row of a
uint8 buffer of shape (count, bytes_per_particle).  Both ends compute the same
layout from the field registry, so the buffer needs no header.  Row order is
particle order, which lets migration sort arrivals by reinterpreting one
column block (the gid) without unpacking the rest.
"""
from __future__ import annotations

import numpy as np


def layout(particles, names) -> tuple[list[tuple[str, int, int]], int]:
    """[(name, offset, nbytes)] for `names` in that order, and bytes per particle."""
    out = []
    off = 0
    for name in names:
        arr = particles.arrays[name]
        nb = arr.itemsize * (int(np.prod(arr.shape[1:])) if arr.ndim > 1 else 1)
        out.append((name, off, nb))
        off += nb
    return out, off


def signature(particles, names) -> str:
    """Text that differs when two ranks' field layouts differ (name, dtype, shape)."""
    parts = []
    for name in names:
        arr = particles.arrays[name]
        parts.append(f"{name}:{arr.dtype.str}:{arr.shape[1:]}")
    return ";".join(parts)


def pack(particles, names, idx: np.ndarray, shift_axis: int = -1, shift: float = 0.0) -> np.ndarray:
    """Rows of `names` for particles `idx`; `shift` is added to x[:, shift_axis]
    of the copies (periodic images), never to the source arrays."""
    lay, bpp = layout(particles, names)
    count = int(idx.size)
    buf = np.empty((count, bpp), dtype=np.uint8)
    for name, off, nb in lay:
        vals = particles.arrays[name][idx]  # fancy indexing: a contiguous copy
        if name == "x" and shift != 0.0:
            vals[:, shift_axis] += shift
        buf[:, off : off + nb] = vals.view(np.uint8).reshape(count, nb)
    return buf


def unpack(particles, names, buf: np.ndarray, start: int) -> None:
    """Write rows of `buf` into slots [start, start + len(buf)) of the arrays
    (which must already exist: reserve / append first)."""
    lay, bpp = layout(particles, names)
    count = int(buf.shape[0])
    if buf.shape[1] != bpp:
        raise ValueError(f"packed rows have {buf.shape[1]} bytes, layout needs {bpp}")
    for name, off, nb in lay:
        dest = particles.arrays[name][start : start + count]
        # a slice along the leading axis of a C-contiguous array is contiguous,
        # so this byte view writes through to the particle array
        dest.view(np.uint8).reshape(count, nb)[...] = buf[:, off : off + nb]


def column(buf: np.ndarray, particles, names, name: str) -> np.ndarray:
    """Values of one field straight from packed rows (a copy)."""
    lay, _ = layout(particles, names)
    for nm, off, nb in lay:
        if nm == name:
            arr = particles.arrays[name]
            raw = np.ascontiguousarray(buf[:, off : off + nb])
            return raw.view(arr.dtype).reshape((buf.shape[0],) + arr.shape[1:])
    raise KeyError(name)
