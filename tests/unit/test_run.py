"""A whole run through the CLI: outputs, monitoring, instability detection."""
import csv
import xml.etree.ElementTree as ET

from psph.__main__ import main
from psph.io.snapshot import read_snapshot

from .test_config_errors import GOOD


def _cfg(tmp_path, text=GOOD):
    p = tmp_path / "run.yaml"
    p.write_text(text)
    return p


def test_run_writes_outputs_and_monitors(tmp_path):
    out = tmp_path / "out"
    assert main([str(_cfg(tmp_path)), "--out", str(out), "--max-steps", "30",
                 "--set", "output.snapshot_every=0.002"]) == 0
    assert (out / "config.resolved.yaml").read_text().startswith("name: tiny")
    snaps = sorted(out.glob("snap_*.h5"))
    assert len(snaps) >= 2
    data, attrs = read_snapshot(str(snaps[-1]))
    assert attrs["step"] == 30 and "config" in attrs
    assert data["x"].shape[1] == 2 and len(data["gid"]) == len(set(data["gid"].tolist()))
    ET.parse(out / "particles.xdmf")
    rows = list(csv.DictReader(open(out / "diagnostics.csv")))
    assert len(rows) == len(snaps)
    masses = [float(r["mass"]) for r in rows]
    assert max(masses) - min(masses) <= 1e-12 * masses[0], "fluid mass must be conserved"
    assert float(rows[-1]["kinetic_energy"]) > 0.0
    assert list(out.glob("checkpoints/ckpt_*.h5"))


def test_exploding_velocity_stops_with_step_and_particle(tmp_path, capsys):
    text = GOOD.replace("    phase: water",
                        "    phase: water\n    velocity: ['where(y < 3e-5, 1.0, 0.0)', 0]", 1)
    out = tmp_path / "out"
    code = main([str(_cfg(tmp_path, text)), "--out", str(out), "--max-steps", "20"])
    err = capsys.readouterr().err
    assert code == 3, err
    assert "step 1" in err and "particle gid" in err, err
    # the last good snapshot (the initial one) is kept
    assert (out / "snap_00000.h5").exists()
