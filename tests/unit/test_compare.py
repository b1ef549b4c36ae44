"""`python -m psph compare`: both interface models on one scene, one report."""
from __future__ import annotations

import csv
import json

import pytest

from psph.__main__ import main

CFG = "configs/shear_drop2d.yaml"


def test_compare_writes_a_side_by_side_report(tmp_path):
    out = tmp_path / "cmp"
    rc = main(["compare", CFG, "--max-steps", "4", "--out", str(out), "--set", "diagnostics.drop.every=1e-9"])
    assert rc == 0
    rep = json.loads((out / "report.json").read_text())
    assert [r["model"] for r in rep["runs"]] == ["csf", "diffuse"]
    assert all(r["status"] == "completed" and r["steps"] == 4 for r in rep["runs"])
    # the table's values are the runs' own summaries (not recomputed differently)
    row = next(r for r in rep["table"] if r["quantity"].startswith("drop deformation"))
    for m in ("csf", "diffuse"):
        s = json.loads((out / m / "drop_summary.json").read_text())
        assert row["values"][m] == pytest.approx(s["D_late_mean"])
        # the late window's extremes bracket its mean and are values of the series itself
        lo = next(r for r in rep["table"] if r["quantity"] == "drop deformation D (late minimum)")["values"][m]
        hi = next(r for r in rep["table"] if r["quantity"] == "drop deformation D (late maximum)")["values"][m]
        assert lo <= s["D_late_mean"] <= hi
        D = [float(r["D"]) for r in csv.DictReader(open(out / m / "drops.csv"))]
        assert lo in D and hi in D
        assert (out / m / "drops.csv").exists() and (out / m / "particles.xdmf").exists()
    md = (out / "report.md").read_text()
    assert "| csf | completed |" in md and "| diffuse | completed |" in md
    assert "drop deformation D" in md
    assert (out / "compare_drop.png").stat().st_size > 1000


def test_compare_model_overrides_apply_to_one_model_only(tmp_path):
    out = tmp_path / "cmp"
    rc = main(["compare", CFG, "--max-steps", "1", "--out", str(out), "--models", "diffuse",
               "--set-diffuse", "interface.contact_angle=60", "--set-csf", "no.such.key=1"])
    assert rc == 0  # the csf override is not applied: csf is not run
    assert "contact_angle: 60" in (out / "diffuse" / "config.resolved.yaml").read_text()
    assert not (out / "csf").exists()


def test_compare_bad_input_runs_nothing(tmp_path, capsys):
    out = tmp_path / "cmp"
    assert main(["compare", CFG, "--models", "csf,sharp", "--out", str(out)]) == 2
    assert "unknown model(s) sharp" in capsys.readouterr().err
    # a wrong key for the second model is found before the first model runs
    assert main(["compare", CFG, "--out", str(out), "--set-diffuse", "interface.widht=1"]) == 2
    assert "widht" in capsys.readouterr().err
    assert not (out / "csf" / "drops.csv").exists()


def test_compare_bubble_scene_table(tmp_path):
    """The bubble rows: a short run has no detachment; the table says so with the
    references of the scene (2D: the quasi-static area) and no invented numbers."""
    out = tmp_path / "cmp"
    rc = main(["compare", "configs/bubble2d.yaml", "--models", "csf", "--max-steps", "3", "--out", str(out),
               "--set", "diagnostics.bubbles.every=1e-9"])
    assert rc == 0
    rep = json.loads((out / "report.json").read_text())
    q = {r["quantity"]: r for r in rep["table"]}
    assert q["detachments"]["values"]["csf"] == 0
    first = next(r for name, r in q.items() if name.startswith("first detached volume"))
    s = json.loads((out / "csf" / "bubble_summary.json").read_text())
    assert first["reference"] == pytest.approx(next(iter(s["references"].values())))
    assert first["values"]["csf"] != first["values"]["csf"]  # NaN: nothing detached
    assert (out / "compare_bubbles.png").exists()


def test_compare_falls_back_to_the_stress_form_for_a_model_without_the_scenes_form(tmp_path):
    """bubble.yaml's diffuse `potential` form is not a CSF form: the CSF run takes the
    stress form (both models have it) instead of failing; the diffuse run keeps its own."""
    out = tmp_path / "cmp"
    rc = main(["compare", CFG, "--max-steps", "1", "--out", str(out), "--set", "interface.model=diffuse",
               "--set", "interface.form=potential"])
    assert rc == 0
    assert "form: stress" in (out / "csf" / "config.resolved.yaml").read_text()
    assert "form: potential" in (out / "diffuse" / "config.resolved.yaml").read_text()
