"""A validation run stopped with a checkpoint and continued gives the uninterrupted
run's figures to the bit (psph/validate/checkpointing.py): the long 3D cases (an hour or
more at 40 per diameter) can be split over batch jobs or sessions."""
import math

import pytest

from psph.__main__ import main
from psph.parallel.comm import serial
from psph.validate.cases import run_case
from psph.validate.checkpointing import ResumeError


def _same(a, b):
    """Equal numbers, NaN equal to NaN; recursive over dicts and lists."""
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    if isinstance(a, float) and math.isnan(a):
        return isinstance(b, float) and math.isnan(b)
    return a == b


@pytest.mark.parametrize("model", ["csf", "diffuse"])
def test_a_stopped_and_continued_run_is_the_uninterrupted_one(tmp_path, model):
    opts = {"model": model, "end": 0.03}
    straight = run_case("static_drop", 10, serial(), dict(opts))
    ck = {"dir": str(tmp_path / "ck"), "every": None, "max_steps": 9, "walltime": None}
    assert run_case("static_drop", 10, serial(), dict(opts), checkpoint=ck) is None  # stopped early
    first = run_case("static_drop", 10, serial(), dict(opts), checkpoint=ck)  # 9 more steps: still short
    assert first is None
    done = run_case("static_drop", 10, serial(), dict(opts), checkpoint={**ck, "max_steps": None})
    assert done["steps"] == straight["steps"] > 18
    assert done["segments"] == 3 and done["resumed_from"]["step"] == 18
    assert _same(done["metrics"], straight["metrics"])
    assert _same(done["series"], straight["series"])
    # the finished run's checkpoint is there: the same command again reports the same figures
    again = run_case("static_drop", 10, serial(), dict(opts), checkpoint={**ck, "max_steps": None})
    assert _same(again["metrics"], straight["metrics"]) and again["steps"] == straight["steps"]


def test_a_checkpoint_of_another_run_is_refused(tmp_path):
    ck = {"dir": str(tmp_path), "every": None, "max_steps": 3, "walltime": None}
    assert run_case("static_drop", 10, serial(), {"end": 0.03}, checkpoint=ck) is None
    with pytest.raises(ResumeError, match="static_drop at resolution 10"):
        run_case("static_drop", 12, serial(), {"end": 0.03}, checkpoint=ck)
    with pytest.raises(ResumeError, match="another physical setup"):  # another option
        run_case("static_drop", 10, serial(), {"end": 0.03, "nu": 0.1}, checkpoint=ck)
    # a longer end is the same run taken further: accepted
    assert run_case("static_drop", 10, serial(), {"end": 0.04}, checkpoint={**ck, "max_steps": None}) is not None


def test_validate_cli_stops_with_75_and_continues(tmp_path, capsys):
    d = str(tmp_path / "ck")
    args = ["validate", "static_drop", "--resolution", "10", "--opt", "end=0.03", "--checkpoint", d]
    assert main(args + ["--max-steps", "5"]) == 75
    assert "run the same command again to continue" in capsys.readouterr().err
    assert main(args) == 0
    cap = capsys.readouterr()
    assert "continuing from" in cap.err and "static_drop N=10" in cap.out
    # the flags that need a checkpoint, and one run per folder
    assert main(["validate", "static_drop", "--resolution", "10", "--max-steps", "5"]) == 2
    assert "give --checkpoint DIR" in capsys.readouterr().err
    assert main(args + ["--resolution", "12"]) == 2
    assert "one --resolution" in capsys.readouterr().err
    assert main(args + ["--walltime", "soon"]) == 2
    assert "--walltime: cannot read" in capsys.readouterr().err
    assert main(["validate", "static_drop", "--resolution", "12", "--opt", "end=0.03", "--checkpoint", d]) == 2
    assert "use another folder" in capsys.readouterr().err
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert main(["validate", "static_drop", "--resolution", "10", "--checkpoint", str(blocker / "sub")]) == 2
    assert "cannot write there" in capsys.readouterr().err
