"""scripts/pinned_bubble_limit.py: the largest static bubble an orifice holds, from the
Young-Laplace profile, checked where the answer is known in closed form."""
from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("pinned_bubble_limit", ROOT / "scripts" / "pinned_bubble_limit.py")
pbl = importlib.util.module_from_spec(spec)
spec.loader.exec_module(pbl)


def test_without_gravity_the_pinned_bubble_is_a_sphere_cut_by_the_plate():
    """At b << l_c gravity is a correction of order (b / l_c)^2: the profile's neck
    crossing must give the volume of the sphere of radius b above the plane that cuts
    it in a circle of radius r, below its equator."""
    b, r = 0.02, 0.012
    vol, height = pbl.pinned_family(np.array([b]), r)[0, :, 0]
    cap = b - math.sqrt(b * b - r * r)                     # the part below the plate
    sphere_above = 4 / 3 * math.pi * b ** 3 - math.pi * cap ** 2 * (3 * b - cap) / 3
    assert vol == pytest.approx(sphere_above, rel=2e-3)
    assert height == pytest.approx(2 * b - cap, rel=2e-3)


def test_a_small_orifice_holds_tates_volume():
    """Tate's balance 2 pi r sigma / (drho g) is the limit r / l_c -> 0, approached
    from below; at the scene's r / l_c = 0.37 the static bubble is well below it."""
    sigma, drho, g = 0.072, 999.0, 9.81
    lc = math.sqrt(sigma / (drho * g))
    ratios = []
    for r_o in (0.3 * lc, 0.01 * lc):
        v = pbl.max_pinned_volume(r_o, sigma, drho, g)[0]
        ratios.append(v / (2 * math.pi * r_o * sigma / (drho * g)))
    assert ratios[0] < ratios[1] < 1.0
    assert ratios[1] > 0.94                         # within 6 % at r = 0.01 l_c
    assert ratios[0] < 0.85


@pytest.mark.parametrize("argv", [["0"], ["1e-3", "--sigma=-0.072"]])
def test_bad_input_is_refused(capsys, argv):
    with pytest.raises(SystemExit) as e:
        pbl.main(argv)
    assert e.value.code == 2
    assert "must be positive" in capsys.readouterr().err


def test_static_shape_finds_the_sphere_of_a_given_volume_and_none_above_v_max():
    """At r << l_c the static bubble of a volume is the sphere cut by the plate at the
    rim: static_shape must return that sphere's radius and height; past V_max, None."""
    sigma, drho, g = 0.072, 999.0, 9.81
    lc = math.sqrt(sigma / (drho * g))
    r_o, b = 0.01 * lc, 0.02 * lc
    cap = b - math.sqrt(b * b - r_o * r_o)
    vol = 4 / 3 * math.pi * b ** 3 - math.pi * cap ** 2 * (3 * b - cap) / 3
    apex, height = pbl.static_shape(r_o, vol, sigma, drho, g)
    assert apex == pytest.approx(b, rel=3e-3)
    assert height == pytest.approx(2 * b - cap, rel=3e-3)
    v_max = pbl.max_pinned_volume(r_o, sigma, drho, g)[0]
    assert pbl.static_shape(r_o, 1.01 * v_max, sigma, drho, g) is None
