import os
import sys
from pathlib import Path

import pytest

os.environ.setdefault("NUMBA_NUM_THREADS", "1")
ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture
def psph_cmd():
    """The command prefix that runs psph in this interpreter."""
    return [sys.executable, "-m", "psph"]


@pytest.fixture(scope="session")
def root():
    return ROOT


# ---- order of the serial run on two workers ----------------------------------------------
# scripts/run-tests.sh runs tests/unit and tests/validation on two pytest-xdist workers with
# --dist loadscope (a module, or a class, stays on one worker) and --no-loadscope-reorder.
# xdist then hands the scopes out in collection order, a worker taking the next scope when it
# is done.  Its default reorder (most tests first) queued the two filament classes, one test of
# ~8 min each, last, so the run ended with them.  Here the scopes that cost most start first
# (longest processing time first), and the many short scopes fill in around them.  The figures
# are each scope's measured seconds (session 33, cold Numba caches, both workers busy: the
# PSPH_TEST_TIMELINE of a CI-like run, below); they only order the run, nothing asserts them, and a scope
# not listed keeps its collection order after the listed ones.
SCOPE_SECONDS = {
    "tests/validation/test_filament.py::TestCsfFilament": 595,
    "tests/validation/test_filament.py::TestDiffuseFilament": 481,
    "tests/validation/test_hard_cases.py": 419,
    "tests/validation/test_diffuse.py": 179,
    "tests/validation/test_csf.py": 170,
    "tests/validation/test_single_phase.py": 99,
    "tests/unit/test_restart.py": 89,
    "tests/validation/test_artificial_stress.py": 77,
    "tests/unit/test_bubble3d.py": 71,
    "tests/unit/test_rank_independence.py": 47,
    "tests/unit/test_jobs.py": 30,
    "tests/unit/test_inflow.py": 29,
}


def _scope(nodeid: str) -> str:
    return nodeid.rsplit("::", 1)[0]  # as xdist's loadscope groups a test


def pytest_collection_modifyitems(config, items):
    rank = {s: i for i, s in enumerate(sorted(SCOPE_SECONDS, key=lambda s: -SCOPE_SECONDS[s]))}

    def key(item):
        scope = _scope(item.nodeid)
        module = item.nodeid.split("::", 1)[0]
        return rank.get(scope, rank.get(module, len(rank)))

    items.sort(key=key)  # stable: a scope's tests, and the unlisted scopes, keep their order


# PSPH_TEST_TIMELINE=FILE: each test's worker, start and end (s since the epoch) appended to
# FILE (one line per test; the workers append to the same file), to see how a run spreads.
_TIMELINE = os.environ.get("PSPH_TEST_TIMELINE")


def pytest_configure(config):
    if _TIMELINE:  # refuse an unwritable path once, before any test runs (not in every test)
        try:
            open(_TIMELINE, "a").close()
        except OSError as e:
            raise pytest.UsageError(f"PSPH_TEST_TIMELINE={_TIMELINE!r} cannot be written: {e}") from None


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_protocol(item, nextitem):
    import time

    t0 = time.time()
    yield
    if _TIMELINE:
        worker = os.environ.get("PYTEST_XDIST_WORKER", "main")
        with open(_TIMELINE, "a") as f:
            f.write(f"{worker} {t0:.2f} {time.time():.2f} {item.nodeid}\n")
