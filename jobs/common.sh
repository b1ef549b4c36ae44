#!/usr/bin/env bash
# Shared body of the batch scripts: run (or continue) a psph scene with a
# wall-time budget, and resubmit the job while psph exits with code 75
# ("checkpointed, not finished").  Sourced by slurm.sh and pbs.sh with:
#   PSPH_LAUNCH   the MPI launcher line, e.g. "srun" or "mpiexec -n 64"
#   PSPH_SUBMIT   the command that resubmits this job script
#   PSPH_WALLTIME the wall-clock budget handed to psph (--walltime)
# User settings (environment): PSPH_CONFIG (default configs/bubble_hires.yaml, the
# 3D bubble scene at cluster resolution), PSPH_OUT, PSPH_VENV, PSPH_EXTRA; or
# PSPH_VALIDATE, the arguments of a validation run instead of a scene, e.g.
# "static_drop_3d --resolution 40 --model diffuse" (split at spaces, no quotes; the job
# adds --checkpoint PSPH_OUT and --json PSPH_OUT/result.json; PSPH_OUT defaults to
# runs/validate_<the arguments>; they are kept in PSPH_OUT/validate.args, from which a
# resubmitted job given only PSPH_OUT takes them).
# PSPH_SUBMIT may contain @OUT@, replaced by the output folder.
set -uo pipefail

venv="${PSPH_VENV:-.venv}"
[[ -f "$venv/bin/activate" ]] && source "$venv/bin/activate"

if [[ -z "${PSPH_VALIDATE:-}" && -n "${PSPH_OUT:-}" && -f "${PSPH_OUT}/validate.args" ]]; then
  PSPH_VALIDATE="$(cat "$PSPH_OUT/validate.args")"  # (a resubmitted validation job)
fi
if [[ -n "${PSPH_VALIDATE:-}" ]]; then
  read -r -a vargs <<< "$PSPH_VALIDATE"
  if (( ${#vargs[@]} == 0 )); then
    echo "psph job: PSPH_VALIDATE holds no arguments" >&2; exit 2
  fi
  case " $PSPH_VALIDATE " in
    *" --checkpoint "*|*" --checkpoint="*|*" --json "*|*" --json="*|*\'*|*\"*)
      echo "psph job: PSPH_VALIDATE='$PSPH_VALIDATE': no --checkpoint, --json or quotes" \
           "(the job gives the first two; the arguments are split at spaces)" >&2; exit 2 ;;
  esac
  out="${PSPH_OUT:-runs/validate_$(printf '%s' "${vargs[*]}" | tr -cs 'A-Za-z0-9.=-' '_')}"
  mkdir -p "$out" || { echo "psph job: cannot create $out" >&2; exit 2; }
  printf '%s\n' "${vargs[*]}" > "$out/validate.args"
  state="(fresh start)"
  compgen -G "$out/ckpt_*.h5" >/dev/null && state="(continues from its newest checkpoint)"
  echo "psph job: validate ${vargs[*]} -> $out $state walltime ${PSPH_WALLTIME}"
  cmd=(python -m psph validate "${vargs[@]}" --checkpoint "$out" --json "$out/result.json")
else
  config="${PSPH_CONFIG:-configs/bubble_hires.yaml}"
  out="${PSPH_OUT:-runs/$(basename "$config" .yaml)}"
  cmd=(python -m psph "$config" --out "$out")
  state="(fresh start)"
  if compgen -G "$out/checkpoints/ckpt_*.h5" >/dev/null; then
    cmd+=(--restart latest)
    state="--restart latest"
  fi
  echo "psph job: $config -> $out $state walltime ${PSPH_WALLTIME}"
fi
submit="${PSPH_SUBMIT//@OUT@/$out}"

# Forward the scheduler's warning signal to the MPI job; psph checkpoints at
# the next step boundary and exits 75.
child=0
trap '[[ $child -ne 0 ]] && kill -USR1 $child 2>/dev/null' USR1 TERM
# shellcheck disable=SC2086
$PSPH_LAUNCH "${cmd[@]}" --walltime "$PSPH_WALLTIME" ${PSPH_EXTRA:-} &
child=$!
wait $child; rc=$?
# `wait` returns early (>128) when a trapped signal arrives: wait again.
while [[ $rc -gt 128 ]] && kill -0 $child 2>/dev/null; do wait $child; rc=$?; done

case $rc in
  0)  echo "psph job: run complete" ;;
  75) echo "psph job: checkpointed before the time limit; resubmitting"
      $submit || { echo "psph job: resubmission failed" >&2; exit 1; } ;;
  *)  echo "psph job: psph failed with exit code $rc (2 input, 3 unstable); not resubmitting" >&2 ;;
esac
exit $rc
