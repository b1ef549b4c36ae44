"""interface.form as a mapping from interface.model to form: one scene file runs with
either model (e.g. {csf: curvature, diffuse: stress}; tested on configs/shear_drop.yaml,
whose own form is the single string `stress`)."""
from pathlib import Path

import pytest

from psph.config import ConfigError, load

ROOT = Path(__file__).resolve().parents[2]
SHEAR = ROOT / "configs" / "shear_drop.yaml"


@pytest.mark.parametrize("model,form", [("csf", "curvature"), ("diffuse", "stress")])
def test_each_model_takes_its_own_entry(model, form):
    cfg = load(SHEAR, [f"interface.model={model}", "interface.form={csf: curvature, diffuse: stress}"])
    assert cfg["interface"]["form"] == form  # the resolved config holds the string in use


def test_a_model_the_mapping_omits_takes_the_stress_form():
    cfg = load(SHEAR, ["interface.model=diffuse", "interface.form={csf: curvature}"])
    assert cfg["interface"]["form"] == "stress"


def test_a_string_still_sets_the_form_of_whichever_model_runs():
    cfg = load(SHEAR, ["interface.form=stress"])
    assert cfg["interface"]["form"] == "stress"
    cfg = load(SHEAR, ["interface.model=diffuse", "interface.form=potential"])
    assert cfg["interface"]["form"] == "potential"


@pytest.mark.parametrize("form,key,words", [
    ("{csf: curvature, vof: stress}", "interface.form.vof", "is not one of csf, diffuse"),
    ("{csf: bent}", "interface.form.csf", "must be one of"),
    ("{diffuse: curvature}", "interface.form", "'curvature' is not a form of interface.model 'diffuse'"),
    ("{}", "interface.form", "an empty mapping"),
])
def test_a_bad_mapping_names_the_entry(form, key, words):
    with pytest.raises(ConfigError) as e:
        load(SHEAR, ["interface.model=diffuse", f"interface.form={form}"])
    assert key in str(e.value) and words in str(e.value)


def test_compare_keeps_a_per_model_form_and_falls_back_from_a_single_one():
    from psph.compare import _form_fits

    per_model = ["interface.form={csf: curvature, diffuse: potential}", "interface.model=diffuse"]
    assert _form_fits(SHEAR, per_model)  # the mapping's diffuse entry stands
    assert not _form_fits(SHEAR, ["interface.form=curvature", "interface.model=diffuse"])  # -> stress
