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


def test_a_second_run_on_a_busy_output_folder_is_refused_and_changes_nothing(tmp_path, capsys):
    """A run holds its output folder (psph/io/lock.py): a second one on the same
    folder -- a restart or an --overwrite started while the first still runs --
    exits 2 naming the holder, and leaves the first run's files as they were."""
    import fcntl
    import hashlib

    cfg = _cfg(tmp_path)
    out = tmp_path / "out"
    assert main([str(cfg), "--out", str(out), "--max-steps", "10"]) == 0

    def digest():
        return {p.name: hashlib.sha256(p.read_bytes()).hexdigest()
                for p in sorted(out.rglob("*")) if p.is_file() and p.name != ".psph.lock"}

    before = digest()
    with open(out / ".psph.lock", "a+") as held:  # another process's run, as the kernel sees it
        fcntl.flock(held.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        held.seek(0)
        held.truncate()
        held.write("pid 4242 on node17, since 2026-12-24 16:38:18\n")
        held.flush()
        capsys.readouterr()
        for extra in (["--restart", "latest", "--max-steps", "20"], ["--overwrite"]):
            code = main([str(cfg), "--out", str(out)] + extra)
            err = capsys.readouterr().err
            assert code == 2, err
            assert "in use by another psph run" in err and "pid 4242 on node17" in err, err
        assert digest() == before
    # released (the holder ended): the restart goes on, and releases the folder itself
    assert main([str(cfg), "--out", str(out), "--restart", "latest", "--max-steps", "20"]) == 0
    assert (out / ".psph.lock").read_text() == "released\n"
    assert main([str(cfg), "--out", str(out), "--restart", "latest", "--max-steps", "25"]) == 0


def test_an_output_folder_whose_lock_cannot_be_taken_is_refused_by_name(tmp_path, capsys):
    """A lock file that cannot be opened (here a folder in its place) is bad input named on
    every rank, not an exception on rank 0 alone (which would leave the others waiting)."""
    out = tmp_path / "out"
    (out / ".psph.lock").mkdir(parents=True)
    code = main([str(_cfg(tmp_path)), "--out", str(out), "--max-steps", "5"])
    err = capsys.readouterr().err
    assert code == 2, err
    assert "cannot open its lock file" in err and str(out) in err, err
    assert not list(out.glob("snap_*.h5"))
