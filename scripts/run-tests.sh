#!/usr/bin/env bash
# Serial tests, then the MPI tests under `mpirun -n 2` (pytest-mpi).
# Fails if either run fails or collects no test (pytest exit code 5).
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
bash scripts/bootstrap.sh || exit 1
py="${PSPH_VENV:-$here/.venv}/bin/python"
export NUMBA_NUM_THREADS=1 PYTHONUNBUFFERED=1
what="${1:-all}"
rc=0
if [[ "$what" == all || "$what" == serial ]]; then
  echo "=== serial tests ==="
  # Two workers (pytest-xdist) on the 2-core machines: a module or class stays on one
  # worker (loadscope), so a module fixture that runs a case once is not run twice.
  # The scopes go out in collection order, which tests/conftest.py sorts longest first
  # (--no-loadscope-reorder: xdist's own reorder, most tests first, left the two ~8 min
  # filament tests for the end).  PSPH_TEST_WORKERS=0 runs in this process.
  workers="${PSPH_TEST_WORKERS:-2}"
  par=()
  if [[ "$workers" != 0 ]] && "$py" -c 'import xdist' 2>/dev/null; then
    par=(-n "$workers" --dist loadscope)
    help="$("$py" -m pytest --help 2>/dev/null)"  # (not a pipe into grep -q: pipefail)
    [[ "$help" == *--no-loadscope-reorder* ]] && par+=(--no-loadscope-reorder)
  fi
  timeout 2400 "$py" -m pytest -q -p no:cacheprovider ${par[@]+"${par[@]}"} --durations=15 tests/unit tests/validation
  s=$?
  [[ $s -eq 5 ]] && echo "serial run collected no tests" >&2
  [[ $s -ne 0 ]] && rc=1
fi
if [[ "$what" == all || "$what" == mpi ]]; then
  echo "=== MPI tests (mpirun -n 2) ==="
  # a failure on one rank can leave the other waiting in a collective: bound it
  timeout 900 mpirun -n 2 "$py" -m pytest -q -p no:cacheprovider --with-mpi tests/mpi
  m=$?
  [[ $m -eq 5 ]] && echo "MPI run collected no tests" >&2
  [[ $m -ne 0 ]] && rc=1
fi
exit $rc
