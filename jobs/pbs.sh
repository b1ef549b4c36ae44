#!/usr/bin/env bash
#PBS -N psph
#PBS -l select=1:ncpus=32:mpiprocs=32
#PBS -l walltime=04:00:00
#PBS -j oe
# Long psph runs on PBS Pro / Torque that checkpoint and resubmit themselves:
#   qsub jobs/pbs.sh                                   (configs/bubble_hires.yaml)
#   qsub -v PSPH_CONFIG=configs/<scene>.yaml jobs/pbs.sh  (any other scene)
#   qsub -v PSPH_VALIDATE="static_drop_3d --resolution 40 --model diffuse" jobs/pbs.sh  (a validation case)
# PBS sends SIGTERM at the limit (too late to checkpoint), so psph gets a
# wall-time budget 5 minutes short of the requested walltime.
cd "${PBS_O_WORKDIR:-$PWD}"
export PSPH_CONFIG="${PSPH_CONFIG:-configs/bubble_hires.yaml}"
nranks=$(wc -l < "${PBS_NODEFILE:-/dev/null}" 2>/dev/null || echo 0)
[[ "$nranks" -gt 0 ]] || nranks=${PSPH_NRANKS:-2}
export PSPH_LAUNCH="${PSPH_LAUNCH:-mpiexec -n $nranks}"
export PSPH_WALLTIME="${PSPH_WALLTIME:-3h55m}"
# (a validation job's next one finds its arguments in PSPH_OUT/validate.args: @OUT@ is
# the output folder, filled in by common.sh)
export PSPH_SUBMIT="${PSPH_SUBMIT:-qsub -v PSPH_CONFIG=$PSPH_CONFIG,PSPH_OUT=@OUT@,PSPH_VENV=${PSPH_VENV:-.venv} jobs/pbs.sh}"
source jobs/common.sh
