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
