"""interface.mobility_rule contact_line: M = eps^2 / (16 mu_max) (Yue, Zhou & Feng 2010:
a Cahn-Hilliard contact line at its sharp-interface limit needs eps <= 4 sqrt(M mu)),
or the acoustic rule's M where that is larger."""
from pathlib import Path

import pytest

from psph.config import load
from psph.model import build_model

ROOT = Path(__file__).resolve().parents[2]
SESSILE = ROOT / "scripts" / "sessile_bubble2d.yaml"


def _model(*sets):
    return build_model(load(SESSILE, overrides=("interface.mobility=null",) + sets))


def test_contact_line_rule_meets_the_diffusion_length_criterion():
    acoustic = _model()
    cl = _model("interface.mobility_rule=contact_line")
    eps, mu_water = 3.5e-4, 1.0e-3  # the scene's width and its more viscous phase
    assert cl.mobility_auto and cl.eps == pytest.approx(eps)
    assert cl.mobility == pytest.approx(eps ** 2 / (16 * mu_water), rel=1e-12)
    # the diffusion length l_d = sqrt(M mu) is a quarter of the width
    assert (cl.mobility * mu_water) ** 0.5 == pytest.approx(eps / 4, rel=1e-12)
    # here the rule asks for more than the acoustic step allows for free: sub-cycled
    assert cl.mobility > acoustic.mobility and cl.ch_subcycled and not acoustic.ch_subcycled


def test_contact_line_rule_keeps_the_acoustic_mobility_where_that_is_larger():
    # a viscous liquid (mu 1 Pa s): eps^2 / (16 mu) = 7.7e-9 is below the acoustic M
    acoustic = _model("phases.water.mu=1.0")
    cl = _model("phases.water.mu=1.0", "interface.mobility_rule=contact_line")
    assert (3.5e-4) ** 2 / 16 < acoustic.mobility
    assert cl.mobility == pytest.approx(acoustic.mobility, rel=1e-12) and not cl.ch_subcycled
