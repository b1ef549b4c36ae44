"""scripts/contact_line_force.py: the static force of the diffuse stress form on a contact line
(a straight equilibrium profile meeting a flat wall), for the wall closures of
interface.wall_stress.  Session 37 (docs/validation.md)."""
from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("contact_line_force", ROOT / "scripts" / "contact_line_force.py")
clf = importlib.util.module_from_spec(spec)
spec.loader.exec_module(clf)


@pytest.fixture(scope="module")
def bench():
    return clf.Bench(0.7)


@pytest.mark.parametrize("mode", clf.MODES)
def test_a_neutral_wall_holds_the_line_at_90_degrees_by_symmetry(bench, mode):
    """Set at 90 deg (no wetting) the force is odd about 90 deg: zero there, equal and opposite
    at 60 / 120, and restoring (it drives the water on where the gas has spread, theta > 90)."""
    assert abs(bench.line_force(90.0, 90.0, mode)) < 1e-9
    f60, f120 = bench.line_force(60.0, 90.0, mode), bench.line_force(120.0, 90.0, mode)
    assert f120 > 0.05 and abs(f60 + f120) < 1e-9 * abs(f120)
    # not stronger than Young's sharp sigma (cos 90 - cos 120) = 0.5 (5 % for the lattice): a line
    # force above the sharp limit would be wrong; below it is the diffuse line's known shortfall
    # (0.22-0.35 here, docs/validation.md Session 37), which a better closure may close
    assert f120 <= 0.5 * 1.05


def test_the_mirror_closure_puts_the_static_line_near_the_set_angle(bench):
    """Young: the line's static equilibrium is at the set angle.  With the mirror closure the clean
    profile's equilibrium lies within 10 deg of 30 (22.6 in session 37); the force rises
    monotonically with the actual angle (a restoring force).  The runs settle ~30 deg above the set
    angle all the same: docs/validation.md, Session 37 §2-3."""
    eq = bench.equilibrium(30.0, "mirror")
    assert eq is not None and abs(eq - 30.0) < 10.0, eq
    F = [bench.line_force(a, 30.0, "mirror") for a in (30.0, 60.0, 90.0, 120.0, 150.0)]
    assert all(b > a for a, b in zip(F, F[1:])), F
    # the wetting side: at 150 deg the force must exceed the neutral wall's
    assert F[-1] > bench.line_force(150.0, 90.0, "mirror")


def test_the_equilibrium_search_refuses_a_force_without_a_sign_change(bench):
    """A wetting angle that the force never crosses in 20-160 deg gives None, not an endpoint."""
    assert bench.equilibrium(90.0, "mirror", lo=100.0, hi=150.0) is None
    assert math.isclose(bench.equilibrium(90.0, "wall"), 90.0, abs_tol=0.1)
