"""Shape numbers (center, radius, lo, hi) given as expressions of params: one param
resizes a scene's geometry (configs/bubble.yaml's orifice: `--set params.D=0.001`)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from psph.config import ConfigError, load, load_text
from psph.geometry import build_shape

ROOT = Path(__file__).resolve().parents[2]

BASE = """
dim: 2
params: {a: 0.25, L: 1.0, c: "L/2"}
domain: {lo: [0.0, 0.0], hi: [1.0, 1.0], periodic: [true, true]}
resolution: {dx: 0.05}
phases: {water: {rho0: 1.0, mu: 0.01}}
eos: {sound_speed: 10.0}
fluid:
  - shape: {union: [{circle: {center: [c, "c - 0.1"], radius: "a/2"}},
                    {box: {lo: [0.0, 0.0], hi: ["L", "a"]}},
                    {where: "0.01 - (x - 0.9)**2 - (y - 0.9)**2"}]}
    phase: water
time: {end: 0.01}
"""


def test_shape_expressions_become_numbers():
    cfg = load_text(BASE)
    circle, box, where = cfg["fluid"][0]["shape"]["union"]
    assert circle["circle"]["center"] == [0.5, 0.4] and circle["circle"]["radius"] == 0.125
    assert box["box"]["hi"] == [1.0, 0.25]
    # a where body is an expression of the coordinates: left for the shape to evaluate per point
    assert where["where"] == "0.01 - (x - 0.9)**2 - (y - 0.9)**2"
    shape = build_shape(cfg["fluid"][0]["shape"], 2)
    pts = np.array([[0.5, 0.4], [0.5, 0.3], [0.5, 0.26], [0.9, 0.95], [0.9, 0.5]])
    assert shape.contains(pts).tolist() == [True, True, False, True, False]


@pytest.mark.parametrize("radius, words", [('"b/2"', "b"), ('"x/2"', "coordinate"), ('"a/0"', "cannot evaluate")])
def test_bad_shape_expression_names_the_key(radius, words):
    text = BASE.replace('radius: "a/2"', f"radius: {radius}")
    with pytest.raises(ConfigError) as e:
        load_text(text, source="scene.yaml")
    msg = str(e.value)
    assert "fluid[0].shape.union[0].circle.radius" in msg and words in msg


def test_bubble_orifice_follows_D():
    """The shipped bubble scene: the bore, the inflow buffer and the monitor's orifice are D/2
    (D = 2 mm as shipped; D = 1 mm with --set params.D=0.001)."""
    for D, overrides in ((0.002, []), (0.001, ["params.D=0.001"])):
        cfg = load(ROOT / "configs/bubble.yaml", overrides=overrides)
        bore = cfg["walls"][0]["shape"]["difference"][1]["cylinder"]["radius"]
        inflow = cfg["inflow"][0]["shape"]["cylinder"]["radius"]
        monitor = cfg["diagnostics"]["bubbles"]["orifice"]["cylinder"]["radius"]
        assert bore == inflow == D / 2
        assert monitor == pytest.approx(D / 2 + 2.5e-4, rel=1e-12)
