"""Bad input: every kind gives exit code 2, a message naming the key, and writes nothing."""
import textwrap
from pathlib import Path

import pytest

from psph.__main__ import main

ROOT = Path(__file__).resolve().parents[2]

GOOD = textwrap.dedent("""\
    name: tiny
    dim: 2
    domain:
      lo: [0.0, 0.0]
      hi: [2.0e-4, 1.0e-3]
      periodic: [true, false]
    resolution:
      dx: 2.5e-5
      h_factor: 1.3
    phases:
      water: {rho0: 1000.0, mu: 1.0e-3}
    eos:
      velocity_scale: 2.5e-5
    body_force: [2.0e-4, 0.0]
    fluid:
      - shape: {all: true}
        phase: water
    walls:
      - faces: [y-, y+]
    time:
      end: 0.01
    """)


def _write(tmp_path, text):
    p = tmp_path / "bad.yaml"
    p.write_text(text)
    return p


# (description, replacement of a GOOD line (old, new) or a full text, key named in the message)
CASES = [
    ("unknown top-level key", ("name: tiny", "name: tiny\nphasse: 1"), "phasse"),
    ("unknown nested key", ("  velocity_scale: 2.5e-5", "  velocity_scale: 2.5e-5\n  gama: 7"), "eos.gama"),
    ("wrong type", ("  dx: 2.5e-5", "  dx: fine"), "resolution.dx"),
    ("missing required value", ("  end: 0.01", "  start: 0.0"), "time.end"),
    ("negative viscosity", ("mu: 1.0e-3", "mu: -1.0e-3"), "phases.water.mu"),
    ("negative density", ("rho0: 1000.0", "rho0: -1000.0"), "phases.water.rho0"),
    ("zero spacing", ("  dx: 2.5e-5", "  dx: 0"), "resolution.dx"),
    ("spacing larger than the domain", ("  dx: 2.5e-5", "  dx: 0.01"), "resolution.dx"),
    ("end time before start", ("  end: 0.01", "  start: 1.0\n  end: 0.01"), "time.end"),
    ("unknown phase", ("    phase: water", "    phase: oil"), "fluid[0].phase"),
    ("wall on a periodic face", ("  - faces: [y-, y+]", "  - faces: [x-]"), "walls[0].faces"),
    ("bad choice", ("  h_factor: 1.3", "  h_factor: 1.3\n  kernel: gaussian"), "resolution.kernel"),
    ("vector of wrong length", ("  lo: [0.0, 0.0]", "  lo: [0.0, 0.0, 0.0]"), "domain.lo"),
    ("unsafe expression", ("    phase: water", "    phase: water\n    velocity: ['__import__(\"os\")', 0]"),
     "fluid[0].velocity[0]"),
    ("negative smoothing factor", ("  h_factor: 1.3", "  h_factor: -1.3"), "resolution.h_factor"),
    ("bad shape", ("  - shape: {all: true}", "  - shape: {sphere: {center: [0, 0]}}"), "fluid[0].shape.sphere.radius"),
    ("non-whole periodic length", ("  hi: [2.0e-4, 1.0e-3]", "  hi: [2.1e-4, 1.0e-3]"), "resolution.dx"),
    ("walled length not whole spacings", ("  hi: [2.0e-4, 1.0e-3]", "  hi: [2.0e-4, 1.01e-3]"), "walls[0].faces"),
    ("missing sound speed", ("  velocity_scale: 2.5e-5", "  gamma: 7"), "eos.sound_speed"),
]


@pytest.mark.parametrize("desc,edit,key", CASES, ids=[c[0] for c in CASES])
def test_bad_config_exit_2_names_key(tmp_path, capsys, desc, edit, key):
    old, new = edit
    assert old in GOOD, old
    cfg = _write(tmp_path, GOOD.replace(old, new, 1))
    out = tmp_path / "out"
    code = main([str(cfg), "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2, err
    assert f"'{key}'" in err, err
    assert not out.exists(), "nothing may be written for a bad config"


def test_message_has_line_number(tmp_path, capsys):
    cfg = _write(tmp_path, GOOD.replace("  dx: 2.5e-5", "  dx: -1"))
    assert main(["check", str(cfg)]) == 2
    err = capsys.readouterr().err
    assert "resolution.dx" in err and "bad.yaml:8" in err, err


def test_yaml_syntax_error(tmp_path, capsys):
    cfg = _write(tmp_path, GOOD + "fluid: [unclosed\n")
    assert main([str(cfg), "--out", str(tmp_path / "o")]) == 2
    assert "YAML" in capsys.readouterr().err


def test_set_override_unknown_key(tmp_path, capsys):
    cfg = _write(tmp_path, GOOD)
    assert main([str(cfg), "--out", str(tmp_path / "o"), "--set", "time.ende=1"]) == 2
    assert "'time.ende'" in capsys.readouterr().err


def test_set_override_applies(tmp_path, capsys):
    cfg = _write(tmp_path, GOOD)
    assert main(["check", str(cfg), "--set", "time.end=0.5", "--set", "phases.water.mu=2e-3"]) == 0
    out = capsys.readouterr().out
    assert "end: 0.5" in out and "mu: 0.002" in out


def test_missing_file(tmp_path, capsys):
    assert main([str(tmp_path / "nope.yaml")]) == 2
    assert "not found" in capsys.readouterr().err


def test_unwritable_output_folder(tmp_path, capsys):
    cfg = _write(tmp_path, GOOD)
    blocker = tmp_path / "afile"
    blocker.write_text("keep me")
    assert main([str(cfg), "--out", str(blocker / "sub")]) == 2
    err = capsys.readouterr().err
    assert "afile" in err
    assert blocker.read_text() == "keep me"


def test_missing_restart_file(tmp_path, capsys):
    cfg = _write(tmp_path, GOOD)
    assert main([str(cfg), "--out", str(tmp_path / "o"), "--restart", str(tmp_path / "none.h5")]) == 2
    assert "--restart" in capsys.readouterr().err


def test_corrupt_restart_file(tmp_path, capsys):
    cfg = _write(tmp_path, GOOD)
    bad = tmp_path / "ckpt_000000010.h5"
    bad.write_bytes(b"\x89HDF\r\n\x1a\n" + b"garbage" * 100)
    assert main([str(cfg), "--out", str(tmp_path / "o"), "--restart", str(bad)]) == 2
    assert "--restart" in capsys.readouterr().err


def test_restart_latest_without_checkpoints(tmp_path, capsys):
    cfg = _write(tmp_path, GOOD)
    assert main([str(cfg), "--out", str(tmp_path / "o"), "--restart", "latest"]) == 2
    assert "no valid checkpoint" in capsys.readouterr().err


def test_bad_walltime(tmp_path, capsys):
    cfg = _write(tmp_path, GOOD)
    assert main([str(cfg), "--out", str(tmp_path / "o"), "--walltime", "soon"]) == 2
    assert "--walltime" in capsys.readouterr().err


def test_walltime_forms_the_job_scripts_and_users_write():
    """'3h55m' is the job scripts' default (PSPH_WALLTIME): it was refused until session 20,
    so every batch job with the default budget exited 2 before its first step."""
    from psph.run import InputError, parse_walltime

    for text, sec in [("3600", 3600), ("90m", 5400), ("2h", 7200), ("3h55m", 14100), ("1h30m20s", 5420),
                      ("03:55:00", 14100), ("55:00", 3300), ("1.5h", 5400), ("40s", 40), ("2H", 7200)]:
        assert parse_walltime(text) == sec, text
    for text in ["", "soon", "0", "-5", "nan", "inf", "h", "3h55x", "1::2", "2h30"]:
        with pytest.raises(InputError, match="--walltime"):
            parse_walltime(text)
    default = (ROOT / "jobs" / "slurm.sh").read_text()
    assert 'PSPH_WALLTIME="${PSPH_WALLTIME:-3h55m}"' in default  # (the form tested above)


def test_unknown_output_field(tmp_path, capsys):
    cfg = _write(tmp_path, GOOD + "output:\n  fields: [x, temperature]\n")
    assert main([str(cfg), "--out", str(tmp_path / "o"), "--max-steps", "1"]) == 2
    assert "'output.fields'" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_existing_run_is_not_overwritten(tmp_path, capsys):
    cfg = _write(tmp_path, GOOD)
    out = tmp_path / "o"
    assert main([str(cfg), "--out", str(out), "--max-steps", "2"]) == 0
    first = (out / "snap_00000.h5").read_bytes()
    assert main([str(cfg), "--out", str(out), "--max-steps", "2"]) == 2
    assert "--restart latest" in capsys.readouterr().err
    assert (out / "snap_00000.h5").read_bytes() == first, "earlier output must be kept"
    assert main([str(cfg), "--out", str(out), "--max-steps", "3", "--overwrite"]) == 0
    assert not (out / "checkpoints" / "ckpt_000000002.h5").exists()


def test_a_field_of_another_model_is_refused_by_name(tmp_path, capsys):
    """phi (the diffuse interface's chemical potential) is a known field, but this
    single-phase scene has none: the message names the field and the scene's fields."""
    cfg = _write(tmp_path, GOOD + "output:\n  fields: [x, phi]\n")
    assert main([str(cfg), "--out", str(tmp_path / "o"), "--max-steps", "1"]) == 2
    err = capsys.readouterr().err
    assert "'output.fields'" in err and "phi" in err and "this scene has" in err
    out = tmp_path / "o"  # refused before the first snapshot: no snapshot or checkpoint there
    assert not out.exists() or not any(out.rglob("*.h5"))
