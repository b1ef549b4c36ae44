#!/usr/bin/env bash
# Regenerate the two-phase figures of docs/validation.md, both interface models
# side by side: JSON into docs/data/<case>_<model>.json.
# Queue A: 2D drops; queue B: 3D and the hard cases.
#   scripts/validation-sweep-two-phase.sh [A|B|AB]
# (On 2 shared cores queue A takes about 40 minutes, queue B several hours at
# the resolutions below; docs/validation.md says which ones were run.)
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/bootstrap.sh >/dev/null
py=.venv/bin/python
mkdir -p docs/data
export NUMBA_NUM_THREADS=1
v() { local case=$1 model=$2; shift 2; echo "== $case $model $*"; $py -m psph validate "$case" --model "$model" "$@" --json "docs/data/${case}_${model}.json" 2>&1 | grep -v "^INFO\|RuntimeWarning\|ret = "; }
queue=${1:-AB}
if [[ $queue == *A* ]]; then
  for m in diffuse csf; do v static_drop $m --resolution 20 --resolution 40; done
  for m in diffuse csf; do v square_drop $m --resolution 12 --resolution 24; done
  for m in diffuse csf; do v oscillating_drop $m --resolution 20 --resolution 40; done
  for m in diffuse csf; do v viscous_drop $m --resolution 12; done
fi
if [[ $queue == *B* ]]; then
  for m in diffuse csf; do v bubble_rest $m --resolution 20; done
  for m in diffuse csf; do v static_drop_3d $m --resolution 10 --resolution 20; done
  for m in diffuse csf; do v filament $m --resolution 8 --resolution 10; done
  for m in diffuse csf; do v oscillating_drop_3d $m --resolution 10 --resolution 16; done
fi
