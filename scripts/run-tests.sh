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
  timeout 2400 "$py" -m pytest -q -p no:cacheprovider tests/unit tests/validation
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
