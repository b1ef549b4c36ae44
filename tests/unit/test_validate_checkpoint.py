"""A validation run stopped with a checkpoint and continued gives the uninterrupted
run's figures to the bit (psph/validate/checkpointing.py): the long 3D cases (an hour or
more at 40 per diameter) can be split over batch jobs or sessions."""
import math
from pathlib import Path

import pytest

from psph.__main__ import main
from psph.parallel.comm import serial
from psph.validate.cases import run_case
from psph.validate.checkpointing import ResumeError

ROOT = Path(__file__).resolve().parents[2]


def _same(a, b):
    """Equal numbers, NaN equal to NaN; recursive over dicts and lists."""
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    if isinstance(a, float) and math.isnan(a):
        return isinstance(b, float) and math.isnan(b)
    return a == b


@pytest.mark.parametrize("model, stop, end", [("csf", 9, 0.03), ("diffuse", 9, 0.03), ("csf", 20, 0.07)])
def test_a_stopped_and_continued_run_is_the_uninterrupted_one(tmp_path, model, stop, end):
    # stop = 20: the stops fall on the case's sampling steps (observe_every 20), where a
    # continuation could take a sample twice or lose one
    opts = {"model": model, "end": end}
    straight = run_case("static_drop", 10, serial(), dict(opts))
    assert straight["steps"] > 2 * stop
    ck = {"dir": str(tmp_path / "ck"), "every": None, "max_steps": stop, "walltime": None}
    assert run_case("static_drop", 10, serial(), dict(opts), checkpoint=ck) is None  # stopped early
    first = run_case("static_drop", 10, serial(), dict(opts), checkpoint=ck)  # 9 more steps: still short
    assert first is None
    done = run_case("static_drop", 10, serial(), dict(opts), checkpoint={**ck, "max_steps": None})
    assert done["steps"] == straight["steps"]
    assert done["segments"] == 3 and done["resumed_from"]["step"] == 2 * stop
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


def test_writing_every_step_and_stopping_on_the_last_one_change_nothing(tmp_path):
    opts = {"end": 0.03}
    straight = run_case("static_drop", 10, serial(), dict(opts))
    ck = {"dir": str(tmp_path / "a"), "every": 1e-9, "max_steps": None, "walltime": None}  # a write every step
    every = run_case("static_drop", 10, serial(), dict(opts), checkpoint=ck)
    assert _same(every["metrics"], straight["metrics"]) and _same(every["series"], straight["series"])
    # a stop asked for on the step that reaches the end is the end: figures, not exit 75
    last = run_case("static_drop", 10, serial(), dict(opts),
                    checkpoint={**ck, "dir": str(tmp_path / "b"), "every": None, "max_steps": straight["steps"]})
    assert last is not None and _same(last["metrics"], straight["metrics"])


def test_damaged_foreign_or_finished_checkpoints_are_refused_not_overwritten(tmp_path):
    from psph.config import load as load_config
    from psph.run import Runner

    ck = {"dir": str(tmp_path / "ck"), "every": None, "max_steps": 4, "walltime": None}
    assert run_case("static_drop", 10, serial(), {"end": 0.03}, checkpoint=ck) is None
    # a run that went past the end now asked for: refused (it would be measured at its own t)
    assert run_case("static_drop", 10, serial(), {"end": 0.03}, checkpoint={**ck, "max_steps": None})
    with pytest.raises(ResumeError, match="past the end"):
        run_case("static_drop", 10, serial(), {"end": 0.001}, checkpoint={**ck, "max_steps": None})
    # every checkpoint damaged: refused, and the files stay
    for f in (tmp_path / "ck").glob("ckpt_*.h5"):
        f.write_bytes(b"not hdf5")
    with pytest.raises(ResumeError, match="verifies"):
        run_case("static_drop", 10, serial(), {"end": 0.03}, checkpoint=ck)
    assert all(f.read_bytes() == b"not hdf5" for f in (tmp_path / "ck").glob("ckpt_*.h5"))
    # a scene run's checkpoints
    scene = Runner(load_config(str(ROOT / "configs" / "poiseuille.yaml"), []), serial(),
                   out_dir=str(tmp_path / "scene"), max_steps=2)
    assert scene.run() == 0
    with pytest.raises(ResumeError, match="not a validation checkpoint"):
        run_case("static_drop", 10, serial(), {"end": 0.03},
                 checkpoint={**ck, "dir": str(tmp_path / "scene" / "checkpoints")})


def test_validate_cli_refuses_a_checkpoint_folder_that_is_a_file(tmp_path, capsys):
    f = tmp_path / "ck"
    f.write_text("x")
    assert main(["validate", "static_drop", "--resolution", "10", "--checkpoint", str(f)]) == 2
    assert "cannot write there" in capsys.readouterr().err


def test_schedule_stops_before_the_walltime_and_writes_when_due():
    import time

    from psph.validate.checkpointing import Schedule

    s = Schedule(serial(), every=None, max_steps=None, walltime=60.0)
    assert s.after_step() == (False, False)  # 60 s budget, 30 s margin: not yet
    s = Schedule(serial(), every=None, max_steps=None, walltime=30.2)
    time.sleep(0.3)
    assert s.after_step() == (True, True) and s.reason == "walltime"  # stop, with a write
    s = Schedule(serial(), every=0.05, max_steps=3, walltime=None)
    assert s.after_step() == (False, False)
    time.sleep(0.06)
    assert s.after_step() == (True, False)  # a periodic write, no stop
    assert s.after_step() == (True, True) and s.reason == "max-steps"
