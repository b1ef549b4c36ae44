"""Only psph/parallel and psph/io may import mpi4py (DESIGN.md §1): the
physics, kernels and integrator must run without knowing about MPI."""
from __future__ import annotations

import ast
from pathlib import Path

import psph

ROOT = Path(psph.__file__).resolve().parent
ALLOWED = ("parallel", "io")


def imports_mpi4py(tree: ast.AST) -> list[int]:
    lines = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            if any(a.name == "mpi4py" or a.name.startswith("mpi4py.") for a in node.names):
                lines.append(node.lineno)
        elif isinstance(node, ast.ImportFrom):
            mod = node.module or ""
            if node.level == 0 and (mod == "mpi4py" or mod.startswith("mpi4py.")):
                lines.append(node.lineno)
    return lines


def test_detector_sees_both_forms():
    src = "import os\nimport mpi4py\nfrom mpi4py import MPI\ndef f():\n    import mpi4py.MPI as M\n"
    assert imports_mpi4py(ast.parse(src)) == [2, 3, 5]
    assert imports_mpi4py(ast.parse("import mpi4pyx\nfrom .mpi4py import x\n")) == []


def test_only_parallel_and_io_import_mpi4py():
    files = sorted(ROOT.rglob("*.py"))
    assert files, f"no sources found under {ROOT}"
    offenders = []
    for f in files:
        rel = f.relative_to(ROOT)
        if rel.parts[0] in ALLOWED and len(rel.parts) > 1:
            continue
        lines = imports_mpi4py(ast.parse(f.read_text(), filename=str(f)))
        offenders += [f"psph/{rel.as_posix()}:{ln}" for ln in lines]
    assert not offenders, f"mpi4py imported outside psph/parallel and psph/io: {offenders}"
    # the rule is not vacuous: the parallel package does import it
    assert imports_mpi4py(ast.parse((ROOT / "parallel" / "comm.py").read_text()))
