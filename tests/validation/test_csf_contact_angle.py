"""The csf contact angle on a wall (interface.contact_angle, psph/physics/csf.py (1w), (3m)):
a 2D cap of the second phase (10 dx in radius, started as a half-disc, 90 degrees) on a flat
wall, both phases at the water's density and viscosity, no gravity
(scripts/sessile_bubble2d.yaml), settles at the set angle through the liquid.

docs/validation.md "Session 49": from 60 to 150 degrees both forms settle within 5-14
degrees of the set angle at this resolution (at 30 neither does: the cap's foot is 3.6 dx
wide); without the key the walls are neutral and the cap stays near 90.  The CI size: two
angles either side of 90 with each form, to t = 60 ms (~10 s each), the angle read from
the phases' labels (scripts/contact_angle_2d.py) and averaged over 40-60 ms.
"""
from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from psph.__main__ import main

ROOT = Path(__file__).resolve().parents[2]
_spec = importlib.util.spec_from_file_location("contact_angle_2d", ROOT / "scripts" / "contact_angle_2d.py")
contact_angle_2d = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(contact_angle_2d)

TOLERANCE = 15.0  # degrees: docs/validation.md's 5-14 at 10 dx, 60-150 degrees


def _settled_angle(tmp_path, form, theta):
    out = tmp_path / f"{form}_{theta}"
    args = [str(ROOT / "scripts" / "sessile_bubble2d.yaml"), "--out", str(out),
            "--set", "interface.model=csf", "--set", f"interface.form={form}",
            "--set", "phases.air.rho0=1000.0", "--set", "phases.air.mu=1.0e-3",
            "--set", f"interface.contact_angle={theta}", "--set", "resolution.dx=2.5e-4",
            "--set", "eos.background_pressure=300.0", "--set", "time.end=0.06",
            "--set", "output.snapshot_every=0.01", "--set", "output.fields=[gid,x,v,kind,phase,C]"]
    if form == "curvature":
        args += ["--set", "interface.zero_net_force=false"]  # (a contact line takes a net force)
    assert main(args) == 0
    rows = contact_angle_2d.measure(str(out))
    late = [r["angle_labels"] for r in rows if r["t"] >= 0.04 - 1e-9]
    assert len(late) == 3 and np.all(np.isfinite(late))
    return float(np.mean(late))


@pytest.mark.parametrize("form", ["stress", "curvature"])
def test_a_cap_on_a_wall_settles_at_the_set_angle(tmp_path, form):
    wet = _settled_angle(tmp_path, form, 60.0)
    dry = _settled_angle(tmp_path, form, 120.0)
    assert abs(wet - 60.0) < TOLERANCE, wet
    assert abs(dry - 120.0) < TOLERANCE, dry
