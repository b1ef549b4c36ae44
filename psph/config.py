"""YAML scene configuration: schema, loading, overrides, validation.

The schema is data (`SCHEMA` in psph/schema.py): every key has a type, a unit,
a default (or is required) and a one-line doc.  `docs/config_reference.yaml`
is generated from it (`python -m psph check --reference`), so the reference
cannot drift from the code.

Errors are `ConfigError`: one message naming the key path and, where the YAML
parser knows it, the file and line.  The CLI turns it into exit code 2 before
anything is written.
"""
from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml


class ConfigError(ValueError):
    """A bad configuration value; `key` is the dotted path of the culprit."""

    def __init__(self, key: str, message: str, where: str | None = None):
        self.key = key
        self.where = where
        loc = f" ({where})" if where else ""
        super().__init__(f"config key '{key}'{loc}: {message}")


REQUIRED = object()


@dataclass
class Key:
    """One leaf of the schema."""

    type: str  # float, int, bool, str, choice, vector, list, shape, any
    default: Any = REQUIRED
    unit: str = "-"
    doc: str = ""
    min: float | None = None  # inclusive lower bound
    gt: float | None = None  # exclusive lower bound
    max: float | None = None
    choices: tuple | None = None
    nullable: bool = False
    item: "Key | None" = None  # for list
    length: str | int | None = None  # vector length: int or "dim"
    per: tuple | None = None  # choice: may also be a mapping from these names to a choice

    @property
    def required(self) -> bool:
        return self.default is REQUIRED


@dataclass
class Section:
    """A mapping of fixed keys."""

    keys: dict
    doc: str = ""
    optional: bool = True  # may be omitted entirely (then all defaults)


@dataclass
class MapOf:
    """A mapping from user-chosen names to sections (e.g. phases)."""

    value: Section
    doc: str = ""
    min_items: int = 0
    default: Any = field(default_factory=dict)


@dataclass
class ListOf:
    """A list of sections (e.g. fluid blocks)."""

    value: Section
    doc: str = ""
    min_items: int = 0
    default: Any = field(default_factory=list)


# --------------------------------------------------------------------------- YAML
class _LineLoader(yaml.SafeLoader):
    """SafeLoader that remembers the line of every mapping key."""


def _compose_lines(text: str) -> dict[tuple, int]:
    """Map key paths (tuples of str/int) to 1-based line numbers."""
    lines: dict[tuple, int] = {}
    try:
        node = yaml.compose(text, Loader=_LineLoader)
    except yaml.YAMLError:
        return lines

    def walk(n, path):
        if isinstance(n, yaml.MappingNode):
            for k, v in n.value:
                p = path + (k.value,)
                lines[p] = k.start_mark.line + 1
                walk(v, p)
        elif isinstance(n, yaml.SequenceNode):
            for i, v in enumerate(n.value):
                p = path + (i,)
                lines[p] = v.start_mark.line + 1
                walk(v, p)

    if node is not None:
        walk(node, ())
    return lines


def _dotted(path: tuple) -> str:
    out = ""
    for p in path:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out


class _Ctx:
    def __init__(self, source: str | None, lines: dict):
        self.source = source
        self.lines = lines

    def where(self, path: tuple) -> str | None:
        # The line of the key, or of its nearest ancestor the parser saw.
        p = tuple(path)
        while p:
            if p in self.lines:
                return f"{self.source or '<config>'}:{self.lines[p]}"
            p = p[:-1]
        return self.source

    def error(self, path: tuple, msg: str) -> ConfigError:
        return ConfigError(_dotted(path), msg, self.where(path))


# --------------------------------------------------------------------------- checks
def _num(ctx, path, v, kind):
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        # Allow YAML's '1e-3' strings that PyYAML reads as str (YAML 1.1 quirk).
        if isinstance(v, str):
            try:
                v = float(v) if kind == "float" else int(v)
            except ValueError:
                v = _param_expression(ctx, path, v)  # an expression of params, e.g. "mu*G*a/Ca"
        else:
            raise ctx.error(path, f"expected a number, got {type(v).__name__} {v!r}")
    if kind == "int":
        if isinstance(v, float):
            if not v.is_integer():
                raise ctx.error(path, f"expected an integer, got {v!r}")
            v = int(v)
        return int(v)
    v = float(v)
    if not math.isfinite(v):
        raise ctx.error(path, f"must be finite, got {v!r}")
    return v


def _param_expression(ctx, path, text: str) -> float:
    """A numeric key given as an expression of `params` (no coordinates): its value."""
    import ast

    from .expressions import COORDS, CONSTANTS, FUNCTIONS, compile_expression

    params = getattr(ctx, "params", None) or {}
    try:
        code = compile_expression(text, params)
    except ValueError as e:
        raise ctx.error(path, f"expected a number or an expression of params: {e}") from None
    coords = sorted({n.id for n in ast.walk(ast.parse(text, mode="eval"))
                     if isinstance(n, ast.Name) and n.id in COORDS and n.id not in params})
    if coords:
        raise ctx.error(path, f"expression {text!r} uses the coordinate(s) {', '.join(coords)}: only params, "
                              f"numbers and constants are allowed here")
    try:
        val = eval(code, {"__builtins__": {}}, {**FUNCTIONS, **CONSTANTS, **params})  # noqa: S307 - AST checked
        return float(val)
    except (ArithmeticError, TypeError, ValueError) as e:
        raise ctx.error(path, f"cannot evaluate {text!r}: {e}") from None


def _resolve_params(ctx, params):
    """params in order; a string is an expression of the params above it (and numbers)."""
    if not isinstance(params, dict):
        return params
    ctx.params = {}
    for k, v in params.items():
        ctx.params[k] = _param_expression(ctx, ("params", k), v) if isinstance(v, str) else v
    return dict(ctx.params)


def _bounds(ctx, path, key: Key, v):
    if key.gt is not None and not v > key.gt:
        raise ctx.error(path, f"must be > {key.gt:g}, got {v!r}")
    if key.min is not None and not v >= key.min:
        raise ctx.error(path, f"must be >= {key.min:g}, got {v!r}")
    if key.max is not None and not v <= key.max:
        raise ctx.error(path, f"must be <= {key.max:g}, got {v!r}")


def _check_leaf(ctx, path, key: Key, v, dim):
    if v is None:
        if key.nullable:
            return None
        raise ctx.error(path, "must not be empty (null)")
    t = key.type
    if t in ("float", "int"):
        v = _num(ctx, path, v, t)
        _bounds(ctx, path, key, v)
        return v
    if t == "bool":
        if not isinstance(v, bool):
            raise ctx.error(path, f"expected true or false, got {v!r}")
        return v
    if t == "str":
        if not isinstance(v, str):
            raise ctx.error(path, f"expected a string, got {type(v).__name__} {v!r}")
        return v
    if t == "choice":
        if isinstance(v, dict) and key.per:
            # one choice per name (e.g. interface.form per interface.model); the
            # cross-key checks pick the entry in use
            if not v:
                raise ctx.error(path, f"an empty mapping: give one of {', '.join(key.per)} a choice, "
                                      f"or a single choice")
            for name, c in v.items():
                if name not in key.per:
                    raise ctx.error(path + (name,), f"is not one of {', '.join(key.per)}")
                if c not in key.choices:
                    raise ctx.error(path + (name,), f"must be one of {', '.join(map(str, key.choices))}; "
                                                    f"got {c!r}")
            return dict(v)
        if v not in key.choices:
            raise ctx.error(path, f"must be one of {', '.join(map(str, key.choices))}; got {v!r}")
        return v
    if t == "vector":
        n = dim if key.length == "dim" else key.length
        if not isinstance(v, (list, tuple)):
            raise ctx.error(path, f"expected a list of {n} numbers, got {v!r}")
        if n is not None and len(v) != n:
            raise ctx.error(path, f"expected {n} components (dim = {dim}), got {len(v)}")
        out = []
        for i, c in enumerate(v):
            if key.item is not None and key.item.type == "expr":
                out.append(_check_expr(ctx, path + (i,), c))
            elif key.item is not None and key.item.type == "bool":
                out.append(_check_leaf(ctx, path + (i,), key.item, c, dim))
            else:
                c = _num(ctx, path + (i,), c, "float")
                _bounds(ctx, path + (i,), key, c)
                out.append(c)
        return out
    if t == "list":
        if not isinstance(v, (list, tuple)):
            raise ctx.error(path, f"expected a list, got {v!r}")
        return [_check_leaf(ctx, path + (i,), key.item, c, dim) for i, c in enumerate(v)]
    if t == "expr":
        return _check_expr(ctx, path, v)
    if t == "shape":
        return _shape_numbers(ctx, path, v)
    if t == "any":
        return v
    raise AssertionError(f"unknown schema type {t}")


# The numeric entries of a shape; a string there is an expression of params
# ("D/2", "LR*a/2"), so that one param resizes a scene's geometry.
_SHAPE_NUMBERS = ("center", "radius", "lo", "hi")


def _shape_numbers(ctx, path, v):
    """A shape spec with its numeric entries' param expressions evaluated (the
    geometry itself is checked later, by psph.geometry.build_shape)."""
    if isinstance(v, list):
        return [_shape_numbers(ctx, path + (i,), c) for i, c in enumerate(v)]
    if not isinstance(v, dict):
        return v
    out = {}
    for k, c in v.items():
        if k == "where":  # an expression of the coordinates, evaluated per point
            out[k] = c
        elif k in _SHAPE_NUMBERS and isinstance(c, str):
            out[k] = _param_expression(ctx, path + (k,), c)
        elif k in _SHAPE_NUMBERS and isinstance(c, list):
            out[k] = [_param_expression(ctx, path + (k, i), x) if isinstance(x, str) else x
                      for i, x in enumerate(c)]
        else:
            out[k] = _shape_numbers(ctx, path + (k,), c)
    return out


def _check_expr(ctx, path, v):
    """A number, or a string expression in x, y, z (checked when used)."""
    if isinstance(v, bool):
        raise ctx.error(path, f"expected a number or an expression, got {v!r}")
    if isinstance(v, (int, float)):
        return float(v)
    if isinstance(v, str):
        from .expressions import compile_expression

        try:
            compile_expression(v)
        except ValueError as e:
            raise ctx.error(path, str(e)) from None
        return v
    raise ctx.error(path, f"expected a number or an expression string, got {v!r}")


def _check(ctx, path, spec, v, dim):
    if isinstance(spec, Key):
        return _check_leaf(ctx, path, spec, v, dim)
    if isinstance(spec, Section):
        if v is None:
            v = {}
        if not isinstance(v, dict):
            raise ctx.error(path, f"expected a mapping (key: value), got {v!r}")
        unknown = [k for k in v if k not in spec.keys]
        if unknown:
            k = unknown[0]
            import difflib

            near = difflib.get_close_matches(str(k), list(spec.keys), n=1)
            hint = f"; did you mean '{near[0]}'?" if near else f"; valid keys: {', '.join(spec.keys)}"
            raise ctx.error(path + (k,), f"unknown key{hint}")
        out = {}
        for k, sub in spec.keys.items():
            if k in v:
                out[k] = _check(ctx, path + (k,), sub, v[k], dim)
            elif isinstance(sub, Key):
                if sub.required:
                    raise ctx.error(path + (k,), f"is required ({sub.doc})")
                out[k] = copy.deepcopy(sub.default)
            elif isinstance(sub, Section):
                if not sub.optional:
                    raise ctx.error(path + (k,), f"section is required ({sub.doc})")
                out[k] = _check(ctx, path + (k,), sub, {}, dim)
            else:  # MapOf / ListOf
                if sub.min_items:
                    raise ctx.error(path + (k,), f"is required ({sub.doc})")
                out[k] = copy.deepcopy(sub.default)
        return out
    if isinstance(spec, MapOf):
        if not isinstance(v, dict):
            raise ctx.error(path, f"expected a mapping of names to entries, got {v!r}")
        if len(v) < spec.min_items:
            raise ctx.error(path, f"needs at least {spec.min_items} entr{'y' if spec.min_items == 1 else 'ies'}")
        return {str(k): _check(ctx, path + (k,), spec.value, x, dim) for k, x in v.items()}
    if isinstance(spec, ListOf):
        if not isinstance(v, (list, tuple)):
            raise ctx.error(path, f"expected a list, got {v!r}")
        if len(v) < spec.min_items:
            raise ctx.error(path, f"needs at least {spec.min_items} entr{'y' if spec.min_items == 1 else 'ies'}")
        return [_check(ctx, path + (i,), spec.value, x, dim) for i, x in enumerate(v)]
    raise AssertionError(spec)


# --------------------------------------------------------------------------- overrides
def apply_override(raw: dict, assignment: str) -> None:
    """Apply one `--set a.b.c=value` (value parsed as YAML) to the raw dict."""
    if "=" not in assignment:
        raise ConfigError(assignment, "a --set override must look like key.sub=value", "--set")
    key, value = assignment.split("=", 1)
    key = key.strip()
    if not key:
        raise ConfigError(assignment, "empty key in --set", "--set")
    try:
        parsed = yaml.safe_load(value) if value.strip() else None
    except yaml.YAMLError as e:
        raise ConfigError(key, f"cannot parse value {value!r}: {e}", "--set") from None
    parts = key.split(".")
    node = raw
    for i, p in enumerate(parts[:-1]):
        if isinstance(node, list):
            try:
                node = node[int(p)]
            except (ValueError, IndexError):
                raise ConfigError(key, f"'{p}' is not a valid list index", "--set") from None
            continue
        if p not in node or node[p] is None:
            node[p] = {}
        node = node[p]
        if not isinstance(node, (dict, list)):
            raise ConfigError(".".join(parts[: i + 1]), "is a value, not a section", "--set")
    last = parts[-1]
    if isinstance(node, list):
        try:
            node[int(last)] = parsed
        except (ValueError, IndexError):
            raise ConfigError(key, f"'{last}' is not a valid list index", "--set") from None
    else:
        node[last] = parsed


# --------------------------------------------------------------------------- entry points
def load_text(text: str, source: str | None = None, overrides=()) -> dict:
    try:
        raw = yaml.safe_load(text)
    except yaml.MarkedYAMLError as e:
        line = e.problem_mark.line + 1 if e.problem_mark else "?"
        raise ConfigError("<file>", f"YAML syntax error: {e.problem}", f"{source}:{line}") from None
    except yaml.YAMLError as e:
        raise ConfigError("<file>", f"YAML error: {e}", source) from None
    if raw is None:
        raw = {}
    if not isinstance(raw, dict):
        raise ConfigError("<file>", "the top level must be a mapping of keys", source)
    for o in overrides:
        apply_override(raw, o)
    return validate(raw, source=source, lines=_compose_lines(text))


def load(path: str | Path, overrides=()) -> dict:
    p = Path(path)
    if not p.is_file():
        raise ConfigError("<file>", f"config file not found: {p}")
    return load_text(p.read_text(), source=str(p), overrides=overrides)


def validate(raw: dict, source: str | None = None, lines: dict | None = None) -> dict:
    """Check `raw` against the schema, fill defaults, run the physical checks."""
    from .schema import SCHEMA, physical_checks

    ctx = _Ctx(source, lines or {})
    dim = raw.get("dim")
    if dim not in (1, 2, 3):
        if "dim" not in raw:
            raise ctx.error(("dim",), "is required (2 or 3)")
        raise ctx.error(("dim",), f"must be 2 or 3, got {dim!r}")
    if "params" in raw:  # derived params (strings) become numbers; numeric keys may use them
        raw = {**raw, "params": _resolve_params(ctx, raw["params"])}
    cfg = _check(ctx, (), SCHEMA, raw, dim)
    physical_checks(cfg, ctx)
    return cfg


def dump(cfg: dict) -> str:
    return yaml.safe_dump(cfg, sort_keys=False, default_flow_style=None)


# --------------------------------------------------------------------------- reference
def reference_text() -> str:
    """A SWIFT-style annotated reference of every key (docs/config_reference.yaml)."""
    from .schema import SCHEMA

    out = [
        "# psph configuration reference (generated by `python -m psph check --reference`).",
        "# Every key with its default; [required] keys have no default. Units in brackets.",
        "",
    ]

    def fmt(v):
        if v is REQUIRED:
            return ""
        return yaml.safe_dump(v, default_flow_style=True).strip().removesuffix("...").strip()

    def leaf(name, k: Key, ind):
        req = "[required] " if k.required else ""
        extra = []
        if k.choices:
            extra.append("one of: " + ", ".join(map(str, k.choices)))
        if k.per:
            extra.append("or a mapping from " + " / ".join(k.per) + " to one of them")
        if k.gt is not None:
            extra.append(f"> {k.gt:g}")
        if k.min is not None:
            extra.append(f">= {k.min:g}")
        if k.max is not None:
            extra.append(f"<= {k.max:g}")
        if k.nullable:
            extra.append("may be null")
        e = f" ({'; '.join(extra)})" if extra else ""
        out.append(f"{ind}{name}: {fmt(k.default)}".rstrip() + f"   # {req}[{k.unit}] {k.doc}{e}")

    def section(spec, ind):
        for name, sub in spec.keys.items():
            if isinstance(sub, Key):
                leaf(name, sub, ind)
            elif isinstance(sub, Section):
                out.append(f"{ind}{name}:   # {sub.doc}")
                section(sub, ind + "  ")
            elif isinstance(sub, MapOf):
                out.append(f"{ind}{name}:   # {sub.doc} (a mapping: name -> entry)")
                out.append(f"{ind}  <name>:")
                section(sub.value, ind + "    ")
            elif isinstance(sub, ListOf):
                out.append(f"{ind}{name}:   # {sub.doc} (a list of entries)")
                out.append(f"{ind}  -")
                section(sub.value, ind + "    ")

    section(SCHEMA, "")
    return "\n".join(out) + "\n"
