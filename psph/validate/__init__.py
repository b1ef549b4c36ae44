"""Validation cases behind `python -m psph validate CASE`.

Each case builds its config in code (the same schema as a YAML scene), runs
it through the ordinary Simulation, and compares with an analytical or
published reference (../shared/VALIDATION.md).  Results are dictionaries of
the JSON form documented in docs/validation.md.
"""
from .cases import CASES, run_case  # noqa: F401
