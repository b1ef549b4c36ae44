#!/usr/bin/env bash
# Regenerate the validation figures of docs/validation.md:
# each case at its default resolutions, JSON into docs/data/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/bootstrap.sh
py=.venv/bin/python
mkdir -p docs/data
export NUMBA_NUM_THREADS=1
$py -m psph validate poiseuille --opt end=1.0 --opt h_factor=2.0 --json docs/data/poiseuille.json
$py -m psph validate poiseuille --opt end=1.0 --opt h_factor=1.3 --json docs/data/poiseuille_h1.3.json
$py -m psph validate poiseuille --opt end=1.0 --opt h_factor=1.3 --opt kernel=cubic_spline --json docs/data/poiseuille_cubic.json
$py -m psph validate couette --opt end=1.0 --opt h_factor=2.0 --json docs/data/couette.json
$py -m psph validate taylor_green --json docs/data/taylor_green.json
$py -m psph validate hydrostatic --resolution 10 --resolution 20 --resolution 40 --json docs/data/hydrostatic.json
$py -m psph validate static_drop --json docs/data/static_drop.json
$py -m psph validate static_drop --resolution 40 --opt form=curvature --json docs/data/static_drop_curvature.json
$py -m psph validate square_drop --resolution 12 --resolution 24 --json docs/data/square_drop.json
