#!/usr/bin/env bash
# Idempotent environment bootstrap for psph on Debian/Ubuntu.
#
#   1. MPICH + parallel HDF5 from the OS packages (apt), if not already there;
#   2. a virtual environment in .venv (override with PSPH_VENV);
#   3. mpi4py and h5py built from source against that MPI / HDF5
#      (h5py without build isolation: with isolation pip builds an old mpi4py
#      inside the build environment, which was seen taking >20 GB of memory);
#   4. psph itself, editable, with its test extras;
#   5. checks: h5py.get_config().mpi is True and `mpirun -n 2` runs mpi4py.
#
# A stamp file records a finished bootstrap for the current pyproject.toml,
# so a second call returns at once.  PSPH_SKIP_APT=1 skips step 1 (clusters
# with their own MPI/HDF5 modules: see README.md).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="${PSPH_VENV:-$here/.venv}"
py="${PSPH_PYTHON:-python3}"
stamp="$venv/.psph-bootstrap"
log() { printf '[bootstrap] %s\n' "$*" >&2; }
die() { printf '[bootstrap] ERROR: %s\n' "$*" >&2; exit 1; }

want="$(cat "$here/pyproject.toml" "$here/scripts/bootstrap.sh" | sha256sum | cut -c1-16)"
if [[ -f "$stamp" && "$(cat "$stamp")" == "$want" ]]; then
  exit 0
fi

# ---- 1. OS packages ---------------------------------------------------------
have_os_deps() {
  command -v mpicc >/dev/null && command -v mpirun >/dev/null &&
    pkg-config --exists "${HDF5_PKGCONFIG_NAME:-hdf5-mpich}" 2>/dev/null
}
# venv with pip (python3-venv) and the headers mpi4py and h5py compile against (python3-dev)
have_python_build() {
  "$py" -c 'import ensurepip, venv, sysconfig, os, sys; sys.exit(not os.path.isfile(os.path.join(sysconfig.get_paths()["include"], "Python.h")))' 2>/dev/null
}
apt_install() {  # apt_install PKG...: as root or through sudo, quietly
  local sudo=""; [[ $(id -u) -ne 0 ]] && sudo="sudo"
  log "installing $* (apt)"
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -qq && $sudo apt-get install -y -qq "$@" >/dev/null
}
if [[ "${PSPH_SKIP_APT:-0}" != 1 ]] && ! have_os_deps; then
  command -v apt-get >/dev/null || die "mpicc/mpirun or parallel HDF5 not found and no apt-get: install MPI and parallel HDF5 (see README, 'Cluster install')"
  pkgs=(mpich libhdf5-mpich-dev pkg-config)
  have_python_build || pkgs+=(python3-venv python3-dev)
  apt_install "${pkgs[@]}"
elif [[ "${PSPH_SKIP_APT:-0}" != 1 ]] && ! have_python_build && command -v apt-get >/dev/null; then
  apt_install python3-venv python3-dev || log "warning: could not install python3-venv python3-dev"
fi
have_os_deps || die "MPI compiler wrapper or hdf5 pkg-config entry still missing after install"
have_python_build || log "warning: Python's venv/ensurepip or headers (Python.h) not found; the venv or the mpi4py/h5py builds may fail (apt: python3-venv python3-dev)"

# ---- 2. venv ----------------------------------------------------------------
"$py" -c 'import sys; sys.exit(sys.version_info < (3, 10))' || die "Python >= 3.10 required ($py is $("$py" --version))"
if [[ ! -x "$venv/bin/python" ]]; then
  log "creating $venv"
  "$py" -m venv "$venv"
fi
vpy="$venv/bin/python"
pip() { "$vpy" -m pip --disable-pip-version-check -q "$@"; }
pip install --upgrade pip wheel "setuptools>=77"

# ---- 3. numba/numpy first (numba pins the numpy range), then the MPI builds --
pip install numba "cython>=3" pkgconfig
# The two source builds are most of a fresh bootstrap.  They compile Cython wrappers
# around the MPI and HDF5 libraries (which keep their own optimisation): at -O1 without
# debug info they build in about half the time of Python's default -g -O2 (mpi4py 5.1 ->
# 2.4 min, h5py 5.6 -> 2.5 min on the 2-core machine; measured in session 33), and a
# Sendrecv + Allreduce + allreduce round on 2 ranks costs the same (30-34 us against
# 27-34 us; -O0 would cost 42-56 us).  PSPH_BUILD_CFLAGS overrides the flags ("" keeps
# Python's defaults).
build_cflags="${PSPH_BUILD_CFLAGS--O1 -g0}"
if ! "$vpy" -c 'import mpi4py.MPI' 2>/dev/null; then
  log "building mpi4py from source (CFLAGS '$build_cflags'; a few minutes)"
  MPICC="$(command -v mpicc)" CFLAGS="$build_cflags" pip install --no-binary mpi4py --no-cache-dir mpi4py
fi
if ! "$vpy" -c 'import h5py, sys; sys.exit(not h5py.get_config().mpi)' 2>/dev/null; then
  log "building h5py with MPI from source (CFLAGS '$build_cflags'; a few minutes)"
  pip uninstall -y h5py >/dev/null 2>&1 || true
  CC=mpicc CFLAGS="$build_cflags" HDF5_MPI=ON HDF5_PKGCONFIG_NAME="${HDF5_PKGCONFIG_NAME:-hdf5-mpich}" \
    pip install --no-binary h5py --no-build-isolation --no-cache-dir h5py
fi

# ---- 4. psph ----------------------------------------------------------------
log "installing psph (editable) with test extras"
pip install --no-build-isolation -e "$here[test]"

# ---- 5. checks --------------------------------------------------------------
"$vpy" -c 'import h5py, sys; sys.exit(not h5py.get_config().mpi)' ||
  die "h5py was built without MPI (h5py.get_config().mpi is False)"
out="$(mpirun -n 2 "$vpy" -c 'from mpi4py import MPI; c=MPI.COMM_WORLD; print("rank%d-of-%d" % (c.rank, c.allreduce(1)), flush=True)' 2>&1)" ||
  die "mpirun -n 2 failed: $out"
[[ "$out" == *rank0-of-2* && "$out" == *rank1-of-2* ]] || die "mpirun -n 2 did not start two ranks that see each other: $out"
log "ok: MPI $("$vpy" -c 'from mpi4py import MPI; print(MPI.Get_library_version().split(chr(10))[0])'), h5py $("$vpy" -c 'import h5py; print(h5py.__version__)') with MPI"
echo "$want" > "$stamp"
