#!/usr/bin/env bash
#SBATCH --job-name=psph
#SBATCH --nodes=1
#SBATCH --ntasks=32
#SBATCH --time=04:00:00
#SBATCH --signal=B:USR1@300
#SBATCH --output=psph-%j.log
# Long psph runs on Slurm that checkpoint and resubmit themselves until done:
#   sbatch jobs/slurm.sh                                   (configs/bubble_hires.yaml)
#   PSPH_CONFIG=configs/<scene>.yaml sbatch jobs/slurm.sh  (any other scene)
#   PSPH_VALIDATE="static_drop_3d --resolution 40 --model diffuse" sbatch jobs/slurm.sh  (a validation case)
# Rank count: --ntasks (a restart may use another count). psph gets a wall-time
# budget 5 minutes short of --time; Slurm also sends USR1 300 s before the end.
cd "${SLURM_SUBMIT_DIR:-$PWD}"
export PSPH_CONFIG="${PSPH_CONFIG:-configs/bubble_hires.yaml}"
export PSPH_LAUNCH="${PSPH_LAUNCH:-srun}"
export PSPH_WALLTIME="${PSPH_WALLTIME:-3h55m}"
export PSPH_SUBMIT="${PSPH_SUBMIT:-sbatch --export=ALL jobs/slurm.sh}"
source jobs/common.sh
