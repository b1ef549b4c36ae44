"""scripts/shear_drop_confinement.py: the window means and the (a/H)^3 fit, on synthetic runs
whose D follows a known D_inf (1 + k (a/H)^3)."""
from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("shear_drop_confinement", ROOT / "scripts" / "shear_drop_confinement.py")
sdc = importlib.util.module_from_spec(spec)
spec.loader.exec_module(sdc)

D_INF, K = 0.12, 2.5


def _run(tmp_path, HR, N=10, model="csf", t_end=3.0, form="stress", kernel="cubic_spline", divergence=None):
    run = tmp_path / f"H{HR}_N{N}_{model}_{form}_{kernel}_{divergence}"
    run.mkdir()
    itf = {"model": model, "form": form, **({"curvature_divergence": divergence} if divergence else {})}
    p = {"Ca": 0.1, "Re": 0.1, "lam": 1.0, "N": N, "LR": 6.0, "WR": 4.0, "hf": 1.5, "a": 1.0, "G": 1.0,
         "H": float(HR), "HR": HR, "D_taylor": 0.109375, "theta_taylor": 38.73}
    (run / "config.resolved.yaml").write_text(yaml.safe_dump({"params": p, "interface": itf,
                                                                      "resolution": {"kernel": kernel}}))
    t = np.arange(0.0, t_end + 1e-9, 0.02)
    D = D_INF * (1 + K / HR ** 3) * (1 - np.exp(-3 * t)) * (1 + 0.01 * np.sin(7 * t))  # a rise, a wobble
    lines = ["step,t,D,angle"] + [f"{i},{float(ti)!r},{float(di)!r},{40.0 - float(ti)!r}" for i, (ti, di) in enumerate(zip(t, D))]
    (run / "drops.csv").write_text("\n".join(lines) + "\n")
    return run, t, D


def test_fit_recovers_the_unbounded_D_and_the_coefficient(tmp_path, capsys):
    runs = [_run(tmp_path, HR) for HR in (3, 4, 5)]
    out = tmp_path / "fit.json"
    assert sdc.main([str(r[0]) for r in runs] + ["--window", "2.0", "3.0", "--json", str(out)]) == 0
    res = json.loads(out.read_text())
    for (run, t, D), row in zip(runs, sorted(res["runs"], key=lambda r: -r["aH"])):
        sel = (t >= 2.0 - 1e-9) & (t <= 3.0 + 1e-9)
        assert row["D"] == pytest.approx(D[sel].mean(), rel=1e-12)
    # the rise's tail and the wobble are the same factor on every gap: the fit is the law's
    assert res["fit"]["k"] == pytest.approx(K, rel=1e-9)
    t, D = runs[0][1], runs[0][2]
    sel = (t >= 2.0 - 1e-9) & (t <= 3.0 + 1e-9)
    assert res["fit"]["D_inf"] == pytest.approx(D[sel].mean() / (1 + K / 27), rel=1e-9)
    assert res["fit"]["max_abs_residual"] < 1e-12
    assert "D_inf" in capsys.readouterr().out


def test_runs_that_differ_in_more_than_the_gap_are_refused(tmp_path, capsys):
    a, _, _ = _run(tmp_path, 3)
    b, _, _ = _run(tmp_path, 5, N=12)
    assert sdc.main([str(a), str(b)]) == 2
    assert "differs" in capsys.readouterr().err


@pytest.mark.parametrize("other", [{"form": "curvature"}, {"kernel": "quintic_spline"}])
def test_runs_with_other_numerics_are_refused(tmp_path, capsys, other):
    # the wall factor k is the numerics' too (session 44): a fit across forms or kernels mixes two laws
    a, _, _ = _run(tmp_path, 3)
    b, _, _ = _run(tmp_path, 5, **other)
    assert sdc.main([str(a), str(b)]) == 2
    assert "differs" in capsys.readouterr().err


def test_curvature_form_runs_with_other_divergences_are_refused(tmp_path, capsys):
    # session 46's tangential divergence against a run of an earlier version (no key: Adami's)
    a, _, _ = _run(tmp_path, 3, form="curvature", divergence="tangential")
    b, _, _ = _run(tmp_path, 5, form="curvature")
    assert sdc.main([str(a), str(b)]) == 2
    assert "differs" in capsys.readouterr().err
    c, _, _ = _run(tmp_path, 5, form="curvature", divergence="tangential")
    assert sdc.main([str(a), str(c)]) == 0


def test_a_window_beyond_the_run_is_an_error(tmp_path):
    a, _, _ = _run(tmp_path, 3, t_end=1.0)
    with pytest.raises(SystemExit, match="fewer than 3"):
        sdc.main([str(a), "--window", "1.5", "2.5"])


def test_a_folder_that_is_not_a_run_is_an_error(tmp_path):
    with pytest.raises(SystemExit, match="no config.resolved.yaml"):
        sdc.main([str(tmp_path)])


def test_a_drops_csv_without_the_columns_is_an_error(tmp_path):
    a, _, _ = _run(tmp_path, 3)
    (a / "drops.csv").write_text("step,t\n0,0.0\n")
    with pytest.raises(SystemExit, match="no column D, angle"):
        sdc.main([str(a)])
