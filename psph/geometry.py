"""Geometry primitives for scene building, and lattice fill.

A shape is built from a config mapping with exactly one of the keys
``box``, ``sphere`` (a circle in 2D), ``cylinder``, ``union``, ``difference``,
``intersection`` or ``all``.  Every shape answers ``contains(points) -> bool``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


class Shape:
    def contains(self, pts: np.ndarray) -> np.ndarray:  # pragma: no cover - interface
        raise NotImplementedError


@dataclass
class All(Shape):
    def contains(self, pts):
        return np.ones(pts.shape[0], dtype=bool)


@dataclass
class Box(Shape):
    lo: np.ndarray
    hi: np.ndarray

    def contains(self, pts):
        return np.all((pts >= self.lo) & (pts <= self.hi), axis=1)


@dataclass
class Sphere(Shape):
    center: np.ndarray
    radius: float

    def contains(self, pts):
        return ((pts - self.center) ** 2).sum(axis=1) <= self.radius ** 2


@dataclass
class Cylinder(Shape):
    """Axis-aligned cylinder (3D) of `radius` around `center`, along `axis`,
    between `lo` and `hi` along that axis. In 2D it is the strip |x_a - c_a| <= r
    across the other axis, which is rarely what one wants: use a box."""

    center: np.ndarray
    radius: float
    axis: int
    lo: float
    hi: float

    def contains(self, pts):
        d = pts - self.center
        d[:, self.axis] = 0.0
        inside = (d ** 2).sum(axis=1) <= self.radius ** 2
        a = pts[:, self.axis]
        return inside & (a >= self.lo) & (a <= self.hi)


@dataclass
class Union(Shape):
    parts: list

    def contains(self, pts):
        out = np.zeros(pts.shape[0], dtype=bool)
        for s in self.parts:
            out |= s.contains(pts)
        return out


@dataclass
class Intersection(Shape):
    parts: list

    def contains(self, pts):
        out = np.ones(pts.shape[0], dtype=bool)
        for s in self.parts:
            out &= s.contains(pts)
        return out


@dataclass
class Difference(Shape):
    """The first shape minus all the others."""

    parts: list

    def contains(self, pts):
        out = self.parts[0].contains(pts)
        for s in self.parts[1:]:
            out &= ~s.contains(pts)
        return out


class Where(Shape):
    """The points where an expression of the coordinates (x, y, z, r; numbers and
    the whitelisted functions of psph.expressions, no params) is > 0: a perturbed
    interface, e.g. R0 (1 + 0.1 cos(2 pi z / L)) - sqrt(x^2 + y^2) for a wavy thread."""

    def __init__(self, text: str):
        from .expressions import compile_expression

        compile_expression(text, {})  # ValueError now, not at the first use
        self.text = text

    def contains(self, pts):
        from .expressions import evaluate

        return evaluate(self.text, np.asarray(pts, float)) > 0.0


SHAPE_KEYS = ("box", "sphere", "circle", "cylinder", "where", "union", "difference", "intersection", "all")


class ShapeError(ValueError):
    def __init__(self, path: str, msg: str):
        self.path = path
        super().__init__(msg)


def _vec(path, spec, key, dim):
    if key not in spec:
        raise ShapeError(f"{path}.{key}", f"is required")
    v = spec[key]
    if not isinstance(v, (list, tuple)) or len(v) != dim or not all(
        isinstance(c, (int, float)) and not isinstance(c, bool) for c in v
    ):
        raise ShapeError(f"{path}.{key}", f"expected a list of {dim} numbers, got {v!r}")
    return np.asarray(v, dtype=float)


def _pos(path, spec, key):
    v = spec.get(key)
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not v > 0:
        raise ShapeError(f"{path}.{key}", f"must be a number > 0, got {v!r}")
    return float(v)


def _only(path, spec, allowed):
    for k in spec:
        if k not in allowed:
            raise ShapeError(f"{path}.{k}", f"unknown key; valid keys: {', '.join(allowed)}")


def build_shape(spec, dim: int, path: str = "shape") -> Shape:
    """Shape from its config mapping; raises ShapeError naming the key path."""
    if not isinstance(spec, dict) or len(spec) != 1:
        raise ShapeError(path, f"a shape is a mapping with exactly one of {', '.join(SHAPE_KEYS)}; got {spec!r}")
    (kind, body), = spec.items()
    p = f"{path}.{kind}"
    if kind == "all":
        return All()
    if kind in ("union", "difference", "intersection"):
        if not isinstance(body, list) or len(body) < (2 if kind == "difference" else 1):
            raise ShapeError(p, "expected a list of shapes")
        parts = [build_shape(s, dim, f"{p}[{i}]") for i, s in enumerate(body)]
        return {"union": Union, "difference": Difference, "intersection": Intersection}[kind](parts)
    if kind == "where":
        if not isinstance(body, str):
            raise ShapeError(p, f"expected an expression string of x, y, z (inside where > 0), got {body!r}")
        try:
            return Where(body)
        except ValueError as e:
            raise ShapeError(p, str(e)) from None
    if not isinstance(body, dict):
        raise ShapeError(p, f"expected a mapping, got {body!r}")
    if kind == "box":
        _only(p, body, ("lo", "hi"))
        lo, hi = _vec(p, body, "lo", dim), _vec(p, body, "hi", dim)
        if np.any(hi <= lo):
            raise ShapeError(p, f"hi {hi.tolist()} must exceed lo {lo.tolist()} on every axis")
        return Box(lo, hi)
    if kind in ("sphere", "circle"):
        _only(p, body, ("center", "radius"))
        return Sphere(_vec(p, body, "center", dim), _pos(p, body, "radius"))
    if kind == "cylinder":
        _only(p, body, ("center", "radius", "axis", "lo", "hi"))
        axis = body.get("axis", dim - 1)
        if axis not in range(dim):
            raise ShapeError(f"{p}.axis", f"must be an axis index 0..{dim - 1}, got {axis!r}")
        c = _vec(p, body, "center", dim)
        lo = body.get("lo", -np.inf)
        hi = body.get("hi", np.inf)
        return Cylinder(c, _pos(p, body, "radius"), int(axis), float(lo), float(hi))
    raise ShapeError(path, f"unknown shape '{kind}'; valid: {', '.join(SHAPE_KEYS)}")


def lattice(lo, hi, dx: float) -> np.ndarray:
    """Cell-centred Cartesian lattice points lo + (i + 1/2) dx inside [lo, hi]."""
    lo = np.asarray(lo, float)
    hi = np.asarray(hi, float)
    n = np.maximum(np.round((hi - lo) / dx).astype(np.int64), 0)
    axes = [lo[a] + (np.arange(n[a]) + 0.5) * dx for a in range(lo.size)]
    grids = np.meshgrid(*axes, indexing="ij")
    return np.stack([g.ravel() for g in grids], axis=1)
