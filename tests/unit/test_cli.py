"""The command line: help, version, check on every shipped config, the generated reference."""
import subprocess
import sys
from pathlib import Path

import pytest

from psph import __version__
from psph.__main__ import main
from psph.config import reference_text

ROOT = Path(__file__).resolve().parents[2]
CONFIGS = sorted((ROOT / "configs").glob("*.yaml"))
# the scene files beside the scripts (released bubbles) are cited in docs/validation.md with
# their commands: they must stay valid as the config schema changes
SCRIPT_SCENES = sorted((ROOT / "scripts").glob("*.yaml"))


def test_configs_exist():
    assert CONFIGS, "configs/ must ship at least one scene"


@pytest.mark.parametrize("cfg", CONFIGS + SCRIPT_SCENES,
                         ids=[c.name for c in CONFIGS] + ["scripts/" + c.name for c in SCRIPT_SCENES])
def test_check_every_shipped_config(cfg, capsys):
    assert main(["check", str(cfg), "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "OK" in out and "particles:" in out and "bound by the" in out


def test_reference_is_current():
    ref = (ROOT / "docs" / "config_reference.yaml").read_text()
    assert ref == reference_text(), "regenerate: python -m psph check --reference > docs/config_reference.yaml"


def test_version_and_help():
    r = subprocess.run([sys.executable, "-m", "psph", "--version"], capture_output=True, text=True)
    assert r.returncode == 0 and __version__ in r.stdout
    for sub in ([], ["check"], ["validate"]):
        r = subprocess.run([sys.executable, "-m", "psph", *sub, "--help"], capture_output=True, text=True)
        assert r.returncode == 0 and "usage" in r.stdout.lower(), r.stderr


def test_check_writes_nothing(tmp_path):
    before = set(Path.cwd().iterdir())
    assert main(["check", str(ROOT / "configs" / "poiseuille.yaml"), "--quiet"]) == 0
    assert set(Path.cwd().iterdir()) == before


def test_validate_refuses_an_option_the_case_does_not_read(capsys):
    # `amplitude` is the oscillating drop's, `width` the diffuse model's: either was silently
    # ignored (as `nu` on the static drop was before it had one), giving a run that looked
    # like the intended one
    assert main(["validate", "static_drop", "--model", "diffuse", "--resolution", "6",
                 "--opt", "amplitude=0.2", "--opt", "end=0.001"]) == 2
    err = capsys.readouterr().err
    assert "option(s) amplitude not used by this case" in err and "width" in err  # names what it reads
    assert main(["validate", "static_drop", "--model", "csf", "--resolution", "6",
                 "--opt", "width=2", "--opt", "end=0.001"]) == 2
    assert "option(s) width not used" in capsys.readouterr().err
    # a value the config refuses is a clear error, not a traceback
    assert main(["validate", "static_drop", "--resolution", "6", "--opt", "nu=-1", "--opt", "end=0.001"]) == 2
    assert "must be >= 0" in capsys.readouterr().err
    # a value that is not a number is named with exit 2, not a ValueError traceback
    assert main(["validate", "bubble_rest", "--resolution", "12", "--opt", "rho_air=abc", "--opt", "steps=2"]) == 2
    err = capsys.readouterr().err
    assert "option value not understood" in err and "'abc'" in err and "rho_air=abc" in err
    # bubble_rest's offset is a fraction of dx: outside [0, 1) it is refused, naming the value
    assert main(["validate", "bubble_rest", "--resolution", "12", "--opt", "offset=1.5", "--opt", "steps=2"]) == 2
    assert "offset = 1.5 must lie in [0, 1)" in capsys.readouterr().err
    # an option the case reads only through its defaults copy (oscillating_drop's nu) is accepted
    assert main(["validate", "oscillating_drop", "--model", "diffuse", "--resolution", "6",
                 "--opt", "nu=0.05", "--opt", "end=0.001"]) == 0


def test_two_phase_references_record_the_viscosity_their_build_runs():
    """The `reference` block a two-phase case writes to --json names the viscosity the
    case runs (the 3D oscillating drop said 0.05 while it ran 0.01 until session 13)."""
    from psph.validate.two_phase import CASES as TWO_PHASE

    for name, case in TWO_PHASE.items():
        cfg = case.build(case.ci_resolution, {})
        phases = list(cfg["phases"].values())
        nus = {p["mu"] / p["rho0"] for p in phases}
        assert len(nus) == 1, name
        assert case.reference["nu"] == pytest.approx(nus.pop()), name


def test_validate_refuses_an_unwritable_json_path_before_running(tmp_path, capsys):
    # the results were written after the last resolution: a 1-hour run with a typo in the
    # folder ended in a traceback and lost its figures
    missing = tmp_path / "no_such_folder" / "out.json"
    assert main(["validate", "poiseuille", "--resolution", "4", "--json", str(missing)]) == 2
    err = capsys.readouterr().err
    assert "--json" in err and "no_such_folder" in err
    assert not missing.parent.exists()


def test_validate_writes_json_after_each_resolution_and_prints_progress(tmp_path, capsys, monkeypatch):
    import json

    import psph.validate.cases as cases

    out = tmp_path / "r.json"
    seen = []
    real = cases.run_case

    def spy(name, N, comm, opts=None, progress=None, checkpoint=None):
        if seen:  # the second resolution starts: the first one's result is already on disk
            assert [r["resolution"] for r in json.loads(out.read_text())] == [4]
        seen.append((N, progress))
        return real(name, N, comm, opts, progress=1e-9, checkpoint=checkpoint)  # a progress line after every step

    monkeypatch.setattr(cases, "run_case", spy)
    assert main(["validate", "couette", "--resolution", "4", "--resolution", "6", "--json", str(out),
                 "--opt", "end=0.002"]) == 0
    assert seen == [(4, 60.0), (6, 60.0)]  # the default: a line a minute
    assert [r["resolution"] for r in json.loads(out.read_text())] == [4, 6]
    err = capsys.readouterr().err
    assert "validate couette N=4: t = " in err and "s left" in err
    assert main(["validate", "couette", "--resolution", "4", "--progress", "-1"]) == 2
    assert "--progress must be >= 0" in capsys.readouterr().err
