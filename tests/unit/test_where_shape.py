"""The `where` shape: an expression of the coordinates, inside where > 0."""
import numpy as np
import pytest

from psph.geometry import ShapeError, build_shape


def test_where_shape_matches_the_expression():
    s = build_shape({"where": "0.1 * (1 + 0.2 * cos(2 * pi * z / 0.9)) - sqrt((x - 0.2)**2 + (y - 0.2)**2)"}, 3)
    pts = np.array([[0.2, 0.2 + 0.115, 0.0],    # inside at the bulge (R = 0.12)
                    [0.2, 0.2 + 0.115, 0.45],   # outside at the neck (R = 0.08)
                    [0.2, 0.2 + 0.07, 0.45]])   # inside at the neck
    assert s.contains(pts).tolist() == [True, False, True]
    box = build_shape({"difference": [{"all": True}, {"where": "0.5 - r"}]}, 2)
    assert box.contains(np.array([[0.1, 0.1], [0.6, 0.0]])).tolist() == [False, True]


@pytest.mark.parametrize("bad, msg", [({"where": 3}, "expression string"),
                                      ({"where": "x + foo"}, "foo"),
                                      ({"where": "__import__('os')"}, "not allowed|only these")])
def test_where_shape_errors_name_the_key(bad, msg):
    with pytest.raises(ShapeError, match=msg) as e:
        build_shape(bad, 3, "fluid.0.shape")
    assert e.value.path == "fluid.0.shape.where"
