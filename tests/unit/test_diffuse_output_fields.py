"""A diffuse scene writes its chemical potential phi (Eq. 14-15) to the snapshots when
output.fields names it, so that a user can see in ParaView whether the interface is at
equilibrium (phi uniform) or still diffusing."""
from pathlib import Path

import numpy as np

from psph.__main__ import main
from psph.io.snapshot import read_snapshot

ROOT = Path(__file__).resolve().parents[2]


def test_diffuse_scene_writes_phi(tmp_path):
    out = tmp_path / "o"
    rc = main([str(ROOT / "scripts" / "sessile_bubble2d.yaml"), "--out", str(out), "--max-steps", "2",
               "--set", "output.fields=[x,kind,C,phi]"])
    assert rc == 0
    d, _ = read_snapshot(sorted(out.glob("snap_*.h5"))[-1])
    fl = d["kind"] == 0
    phi, C = d["phi"][fl], d["C"][fl]
    assert np.all(np.isfinite(phi))
    # phi = beta (C^3 - C) - kappa lap C: in the relaxed start it is set by the interface's
    # curvature (Gibbs-Thomson, ~ sigma / R = 29 Pa here), far below the bulk energy's
    # scale beta = 3 sigma / (2 sqrt 2 eps) = 309 Pa (eps = 3.5e-4 m), and not zero
    beta = 3 * 0.072 / (2 * np.sqrt(2) * 3.5e-4)
    assert 0.0 < np.abs(phi).max() < 0.5 * beta
    assert np.abs(phi[np.abs(C) < 0.5]).max() > 0.0
