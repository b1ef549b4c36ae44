#!/usr/bin/env bash
# Create (once) benchmarks/.pysph-venv with PySPH from PyPI, for the side-by-side
# comparison in benchmarks/compare.py.  PySPH is NOT a dependency of psph: it lives
# in its own virtualenv.  Idempotent: a second call checks the import and returns.
#
#   bash benchmarks/pysph_env.sh            # create / check; prints the python path
#   bash benchmarks/pysph_env.sh --force    # remove and rebuild the venv
#
# About 3.5 minutes the first time (PySPH and cyarray compile Cython extensions).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
venv="$here/.pysph-venv"
py="$venv/bin/python"
log="$here/.pysph-venv.log"

if [[ "${1:-}" == "--force" ]]; then
    rm -rf "$venv"
fi

check() {
    "$py" - <<'EOF' 2>/dev/null
import pysph, compyle, cyarray, numpy
from pysph.base.kernels import WendlandQuintic
from pysph.sph.scheme import WCSPHScheme
print(pysph.__version__)
EOF
}

if [[ -x "$py" ]] && ver="$(check)"; then
    echo "pysph_env: PySPH $ver ready in $venv" >&2
    echo "$py"
    exit 0
fi

fail() {
    echo "pysph_env: FAILED: $1" >&2
    echo "pysph_env: full log: $log (last lines below)" >&2
    tail -n 25 "$log" >&2 || true
    exit 1
}

: > "$log"
if [[ ! -x "$py" ]]; then
    echo "pysph_env: creating $venv" >&2
    python3 -m venv "$venv" >>"$log" 2>&1 || fail "python3 -m venv $venv (is python3-venv installed?)"
fi
echo "pysph_env: installing numpy, cython<3.1, mako, cyarray, compyle, pysph from PyPI (a few minutes)" >&2
# pip may print a harmless "WARNING: Location 'file:///opt/pypi-more/...' is ignored".
"$py" -m pip install --upgrade pip setuptools wheel >>"$log" 2>&1 \
    || fail "pip could not upgrade itself: is PyPI reachable?"
"$py" -m pip install numpy "cython<3.1" mako cyarray compyle >>"$log" 2>&1 \
    || fail "pip install numpy cython<3.1 mako cyarray compyle (PyPI unreachable or a build failed)"
"$py" -m pip install pysph >>"$log" 2>&1 \
    || fail "pip install pysph (PyPI unreachable or the Cython build failed)"
ver="$(check)" || fail "PySPH installed but 'import pysph' fails"
echo "pysph_env: PySPH $ver ready in $venv" >&2
echo "$py"
