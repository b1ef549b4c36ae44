"""A validation run checkpointed on 2 ranks continues on 2 ranks to the uninterrupted
run's figures bit for bit, and on 1 rank to round-off (psph/validate/checkpointing.py)."""
from __future__ import annotations

import math

import pytest
from mpi4py import MPI

from psph.parallel.comm import Comm
from psph.validate.cases import run_case

pytestmark = pytest.mark.mpi
OPTS = {"model": "diffuse", "end": 0.03}


def test_checkpointed_validation_continues_on_the_same_and_on_another_rank_count(tmp_path):
    world = Comm(MPI.COMM_WORLD)
    assert world.size >= 2
    folder = world.bcast(str(tmp_path / "ck"))  # (rank 0's: one folder for all ranks)
    straight = run_case("static_drop", 10, world, dict(OPTS))
    ck = {"dir": folder, "every": None, "max_steps": 9, "walltime": None}
    assert run_case("static_drop", 10, world, dict(OPTS), checkpoint=ck) is None
    world.barrier()
    # on one rank (each rank alone reads the 2-rank checkpoint; nothing is written: max_steps 1
    # would write, so the serial continuation runs to the end without a checkpoint folder of its own)
    import shutil

    own = str(tmp_path / f"own{world.rank}")
    shutil.copytree(folder, own)
    alone = run_case("static_drop", 10, Comm(MPI.COMM_SELF), dict(OPTS),
                     checkpoint={**ck, "dir": own, "max_steps": None})
    world.barrier()
    done = run_case("static_drop", 10, world, dict(OPTS), checkpoint={**ck, "max_steps": None})
    assert done["steps"] == straight["steps"] and done["resumed_from"]["step"] == 9
    for k, v in straight["metrics"].items():  # same rank count: bit for bit
        assert done["metrics"][k] == v or (isinstance(v, float) and math.isnan(v) and math.isnan(done["metrics"][k])), k
    assert done["series"] == straight["series"]
    # the 1-rank run did continue the 2-rank checkpoint (not a fresh start that agrees anyway)
    assert alone["resumed_from"]["step"] == 9 and alone["segments"] == 2 and alone["ranks"] == 1
    assert alone["steps"] == straight["steps"]
    for k in ("laplace_error", "pressure_jump", "R_model"):
        assert alone["metrics"][k] == pytest.approx(straight["metrics"][k], rel=1e-9, abs=1e-12), k
