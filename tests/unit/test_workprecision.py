"""`python -m psph workprecision` (issue 8): a --quick sweep of one tiny case, the
table writer and the plots on synthetic data, the command-line errors."""
import json
import math

import pytest

from psph import workprecision as wp
from psph.__main__ import main

try:
    import matplotlib  # noqa: F401

    HAVE_MPL = True
except ImportError:  # pragma: no cover
    HAVE_MPL = False

RUN_KEYS = {"case", "model", "resolution", "particles", "steps", "wall_time_s", "stepping_time_s", "cpu_time_s",
            "particle_steps_per_s", "error_metric", "error", "metrics", "options"}


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    out = tmp_path_factory.mktemp("wp")
    assert main(["workprecision", "--quick", "--cases", "poiseuille", "--out", str(out)]) == 0
    return out, json.loads((out / "data" / "workprecision.json").read_text())


def test_quick_json(quick):
    out, data = quick
    assert data["quick"] is True and data["cases"] == ["poiseuille"]
    assert {"generated_utc", "machine", "specs", "runs", "command", "total_wall_s"} <= set(data)
    assert "commit" in data["machine"] and "load_average" in data["machine"]
    runs = data["runs"]
    assert [r["resolution"] for r in runs] == list(wp.SPECS["poiseuille"]["quick_resolutions"])
    for r in runs:
        assert RUN_KEYS <= set(r), RUN_KEYS - set(r)
        assert "failed" not in r
        assert r["model"] is None and r["error_metric"] == "l2_error"
        assert r["particles"] > 0 and r["steps"] > 0
        for k in ("wall_time_s", "stepping_time_s", "cpu_time_s", "particle_steps_per_s"):
            assert math.isfinite(r[k]) and r[k] > 0, (k, r[k])
        assert r["stepping_time_s"] <= r["wall_time_s"]
        assert math.isfinite(r["error"]) and r["error"] > 0
        assert r["error"] == r["metrics"]["l2_error"]
    md = (out / "performance.md").read_text()
    assert "## poiseuille" in md and "python -m psph workprecision --quick" in md
    assert "shared 2-core" in md and "comparable only within one run" in md


@pytest.mark.skipif(not HAVE_MPL, reason="matplotlib missing")
def test_quick_png(quick):
    out, _ = quick
    png = out / "performance_poiseuille.png"
    assert png.exists() and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "(performance_poiseuille.png)" in (out / "performance.md").read_text()


def _synthetic():
    def run(case, model, N, t, err, **metrics):
        return {"case": case, "model": model, "model_label": wp.MODEL_LABELS[model], "resolution": N,
                "particles": 4 * N * N, "steps": 50 * N, "wall_time_s": t, "stepping_time_s": 0.9 * t, "cpu_time_s": 0.8 * t,
                "particle_steps_per_s": 4 * N * N * 50 * N / (0.9 * t), "error_metric": wp.SPECS[case]["metric"],
                "error": err, "metrics": {wp.SPECS[case]["metric"]: err, **metrics}, "options": {}}

    nan = float("nan")
    runs = [run("oscillating_drop", "csf", 10, 1.0, 0.08, period=0.35, n_zero_crossings=2),
            run("oscillating_drop", "csf", 20, 8.0, 0.02, period=0.33, n_zero_crossings=3),
            run("oscillating_drop", "diffuse", 10, 1.2, nan, period=nan, n_zero_crossings=0),
            run("oscillating_drop", "diffuse", 20, 9.0, nan, period=nan, n_zero_crossings=1),
            run("poiseuille", None, 10, 0.3, 0.04),
            run("poiseuille", None, 20, 1.5, 0.01)]
    runs.append({"case": "poiseuille", "model": None, "resolution": 40, "error_metric": "l2_error",
                 "error": nan, "wall_time_s": 2.0, "failed": "SimulationError: unstable"})
    return {"generated_utc": "2026-01-01 00:00 UTC", "finished_utc": "2026-01-01 00:01 UTC", "total_wall_s": 60.0,
            "quick": False, "cases": ["oscillating_drop", "poiseuille"],
            "machine": {"commit_short": "abc1234", "commit_subject": "test", "cpus": 2, "load_average": [1.0, 1.0, 1.0],
                        "uncommitted_psph_files": ["psph/physics/diffuse.py"]},
            "specs": {c: wp._spec_record(c) for c in ("oscillating_drop", "poiseuille")},
            "runs": runs, "command": "python -m psph workprecision"}


def test_table_writer_synthetic():
    data = _synthetic()
    t = wp.table_markdown(data, "oscillating_drop")
    rows = [ln for ln in t.splitlines() if ln.startswith("| CSF") or ln.startswith("| DI")]
    assert len(rows) == 4
    assert "| CSF (basic SPH) | 10 | 400 | 500 | 1 | 0.9 | 0.8 |" in t and "8.00 %" in t and "2.00 %" in t
    di = [ln for ln in rows if ln.startswith("| DI")]
    assert all("—" in ln and "no period" in ln for ln in di)  # NaN shown as missing, not as a number
    assert "nan" not in t.lower()
    s = "\n".join(wp.summary_lines(data, "oscillating_drop"))
    assert "CSF (basic SPH): lowest error 2.00 % at N = 20" in s and "10→20: 2.00" in s
    assert "DI-SPH: the metric is not defined at any resolution" in s
    # slope of log(err) against log(t): log(0.25) / log(8) = -2/3
    assert math.isclose(wp.work_slope([r for r in data["runs"] if r["model"] == "csf"]), -2.0 / 3.0)
    p = wp.table_markdown(data, "poiseuille")
    assert "run failed: SimulationError" in p and p.count("| WCSPH (single phase) |") == 3
    md = wp.render_markdown(data, {"poiseuille": "performance_poiseuille.png"})
    assert "commit `abc1234`" in md and "`psph/physics/diffuse.py`" in md
    assert "![poiseuille: error against wall time](performance_poiseuille.png)" in md
    assert md.index("## oscillating_drop") < md.index("## poiseuille")


def test_replot_synthetic(tmp_path):
    data = _synthetic()
    (tmp_path / "data").mkdir()
    (tmp_path / "data" / "workprecision.json").write_text(json.dumps(data))
    assert main(["workprecision", "--replot", "--out", str(tmp_path)]) == 0
    md = (tmp_path / "performance.md").read_text()
    assert "## oscillating_drop" in md and "no period" in md
    if HAVE_MPL:
        assert (tmp_path / "performance_oscillating_drop.png").stat().st_size > 1000


def test_bad_arguments(tmp_path, capsys):
    assert main(["workprecision", "--cases", "nope", "--out", str(tmp_path)]) == 2
    assert main(["workprecision", "--resolutions", "0,10", "--out", str(tmp_path)]) == 2
    assert main(["workprecision", "--models", "sph", "--out", str(tmp_path)]) == 2
    assert main(["workprecision", "--replot", "--out", str(tmp_path / "missing")]) == 2
    err = capsys.readouterr().err
    assert "unknown case" in err and "--resolutions" in err and "--models" in err
