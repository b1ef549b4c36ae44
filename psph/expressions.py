"""Safe arithmetic expressions in configs: initial velocity or pressure fields.

An expression is a string such as ``"-U*cos(2*pi*x)*sin(2*pi*y)"`` evaluated
with numpy on arrays of particle coordinates ``x, y, z``.  Only arithmetic,
numbers, the coordinate names, the scene's ``params`` and a whitelist of numpy
functions are allowed (the AST is checked before anything is evaluated).
"""
from __future__ import annotations

import ast

import numpy as np

FUNCTIONS = {
    name: getattr(np, name)
    for name in ("sin", "cos", "tan", "exp", "log", "sqrt", "abs", "tanh", "arctan2",
                 "arcsin", "arccos", "arctan", "sinh", "cosh", "minimum", "maximum",
                 "where", "sign", "hypot")
}
CONSTANTS = {"pi": np.pi, "e": np.e}
COORDS = ("x", "y", "z", "r")

_ALLOWED = (ast.Expression, ast.BinOp, ast.UnaryOp, ast.Constant, ast.Name, ast.Load,
            ast.Call, ast.Add, ast.Sub, ast.Mult, ast.Div, ast.Pow, ast.Mod, ast.USub,
            ast.UAdd, ast.Compare, ast.Lt, ast.Gt, ast.LtE, ast.GtE, ast.FloorDiv)


def compile_expression(text: str, params: dict | None = None):
    """Parse and check; returns a code object. Raises ValueError with a reason."""
    try:
        tree = ast.parse(text, mode="eval")
    except SyntaxError as e:
        raise ValueError(f"cannot parse expression {text!r}: {e.msg}") from None
    known = set(FUNCTIONS) | set(CONSTANTS) | set(COORDS) | set(params or {})
    for node in ast.walk(tree):
        if not isinstance(node, _ALLOWED):
            raise ValueError(f"expression {text!r}: {type(node).__name__} is not allowed")
        if isinstance(node, ast.Call) and not (isinstance(node.func, ast.Name) and node.func.id in FUNCTIONS):
            raise ValueError(f"expression {text!r}: only these functions are allowed: {', '.join(FUNCTIONS)}")
        if isinstance(node, ast.Name) and params is not None and node.id not in known:
            raise ValueError(f"expression {text!r}: unknown name '{node.id}' "
                             f"(coordinates x, y, z, r; constants pi, e; or a key of 'params')")
        if isinstance(node, ast.Constant) and not isinstance(node.value, (int, float)):
            raise ValueError(f"expression {text!r}: only numeric constants are allowed")
    return compile(tree, "<expr>", "eval")


def evaluate(value, pos: np.ndarray, params: dict | None = None) -> np.ndarray:
    """A number or expression evaluated at positions (n, dim) -> (n,) float64."""
    n = pos.shape[0]
    if isinstance(value, (int, float)):
        return np.full(n, float(value))
    code = compile_expression(value, params or {})
    env = dict(FUNCTIONS)
    env.update(CONSTANTS)
    env.update(params or {})
    for a, name in enumerate(("x", "y", "z")[: pos.shape[1]]):
        env[name] = pos[:, a]
    for name in ("x", "y", "z")[pos.shape[1]:]:
        env[name] = np.zeros(n)
    env["r"] = np.sqrt((pos ** 2).sum(axis=1))
    out = eval(code, {"__builtins__": {}}, env)  # noqa: S307 - AST checked above
    return np.broadcast_to(np.asarray(out, dtype=np.float64), (n,)).copy()
