#!/usr/bin/env bash
# One training chunk of the results/ runs, on the device machine after
# ../shared/gpu's setup: the runs in RUNS side by side on one GPU, 4096 envs
# each, every run resumed from its checkpoint in IN_DIR (or started fresh),
# and the newest checkpoints plus the logs copied to $OUT at the end.
#
#   RUNS="vanilla psm tracking_walk1_subject2" bash results/gpu_chunk.sh SECONDS IN_DIR
#
# Runs: `vanilla`, `psm`, `tracking_<clip>` (G1-Tracking on IN_DIR/<clip>.csv)
# and `fullbody_<clip>` (G1-Tracking-FullBody on it); a `_seed<N>` suffix
# (`vanilla_seed7`, `psm_seed7`, `tracking_walk1_subject2_seed7`) trains that
# run with `--seed N` instead of the task's 42 (its own `<run>.pt`;
# `psm_seed7` forks from `vanilla_seed7`).
# IN_DIR holds `<run>.pt` from the previous chunk's $OUT (none on the first)
# and the tracking clips. Each run is the documented continuation
# `mjlab-psm train --task T --device cuda --num-envs 4096 --resume-from <run>.pt`.
# Runs on one GPU share it (98 % busy with two), so list only those that
# should get this chunk. DEVICE, NUM_ENVS, SAVE_INTERVAL, FORK, RUNS_DIR, ITERATIONS
# (per run and chunk, default 5000: until the time is up) and OMP_NUM_THREADS
# (4) override the defaults (e.g. for a CPU dry run: DEVICE=cpu NUM_ENVS=4
# SAVE_INTERVAL=1 FORK=3 OMP_NUM_THREADS=1).
# When the time is up, `timeout` sends SIGTERM and each run saves the
# iteration it has reached (`mjlab_psm.tasks.velocity.rl.SavesWhenStopped`).
# To stop one run at an iteration while another goes on, or to give runs
# different PSM_ARGS, call the script twice side by side with their own OUT and
# RUNS_DIR, e.g. `(OUT=$OUT/a RUNS_DIR=/tmp/a ITERATIONS=150
# RUNS=tracking_walk1_subject2 bash results/gpu_chunk.sh S IN > trk.log 2>&1) &
# RUNS=psm bash results/gpu_chunk.sh S IN; wait` after setup.
#
# PSM starts from Vanilla's checkpoint at iteration FORK (300) with
# `--fork-from`: until the style curriculum starts there
# (`PsmStyleCfg.upper_iters[0]`) the two tasks are the same MDP with the same
# PPO settings (`mjlab_psm.tasks.fork`), so one shared locomotion phase is the
# matched start for both and saves 300 iterations of device time. Without
# IN_DIR/psm.pt or IN_DIR/vanilla_FORK.pt, PSM waits for this chunk's Vanilla
# to write model_FORK.pt. PSM_PREDICTOR (a path) gives PSM runs that predictor
# instead of the bundled one (e.g. src/mjlab_psm/assets/predictor_g1.pt, that
# of the seed-42 `psm` runs); a run continues only on the predictor it started
# with (its checkpoints record it). PSM_ARGS adds train arguments to PSM runs,
# e.g. `RUNS=psm_steplen PSM_ARGS="--reward-weight style_step_length 1.0"`
# continues IN_DIR/psm_steplen.pt (a copy of psm.pt) with a stronger pull, and
# `RUNS=psm_steps PSM_ARGS="--reward-weight style_stride 2.5 style_step_period 2.5"`
# continues IN_DIR/psm_steps.pt (a copy of in_progress/psm_steps_2039.pt; with
# none there it forks IN_DIR/vanilla_steps_300.pt, a copy of vanilla_300.pt)
# with step terms at 2.5 instead of the default's 1.5. PSM_PREDICTOR and
# PSM_ARGS apply to every PSM run of a call: give runs that differ in them
# calls of their own, side by side.
set -uo pipefail
secs=$1
in=$(realpath "$2")
out=${OUT:-/tmp/out}
fork=${FORK:-300}
device=${DEVICE:-cuda} num_envs=${NUM_ENVS:-4096} save=${SAVE_INTERVAL:-25}
run_names=${RUNS:-vanilla psm tracking_walk1_subject2}
runs=${RUNS_DIR:-/tmp/runs} # where the runs train (a fresh machine's /tmp)
mkdir -p "$runs" "$out"
end=$(($(date +%s) + secs))
export OMP_NUM_THREADS=${OMP_NUM_THREADS:-4}

launch() { # run-name task [train args...]
  local name=$1 task=$2 seed=()
  shift 2
  [[ $name == *_seed* ]] && seed=(--seed "${name##*_seed}")
  mkdir -p "$runs/$name"
  (
    cd "$runs/$name" &&
      timeout $((end - $(date +%s))) python3 -m mjlab_psm.cli train --task "$task" \
        --device "$device" --num-envs "$num_envs" --iterations "${ITERATIONS:-5000}" --save-interval "$save" \
        "${seed[@]}" "$@" >>"$runs/$name/stdout.log" 2>&1
  ) &
}

resume() { [ -f "$in/$1.pt" ] && echo "--resume-from $in/$1.pt" || true; }
psm_args="${PSM_PREDICTOR:+--predictor $(realpath "$PSM_PREDICTOR")} ${PSM_ARGS:-}"

newest() { # newest model_N.pt under a run's logs
  find "$runs/$1/logs" -name 'model_*.pt' 2>/dev/null |
    awk -F'model_' '{split($2, a, "."); print a[1], $0}' | sort -n | tail -1 | cut -d' ' -f2
}

fork_psm_when_ready() { # psm-run vanilla-run
  while [ "$(date +%s)" -lt $((end - 60)) ]; do
    f=$(find "$runs/$2/logs" -name "model_$fork.pt" 2>/dev/null | head -1)
    if [ -n "$f" ]; then
      sleep 10 # let torch.save finish
      cp "$f" "$runs/$2_$fork.pt"
      launch "$1" G1-Velocity-PSM --fork-from "$runs/$2_$fork.pt" $psm_args
      wait
      return
    fi
    sleep 5
  done
}

for name in $run_names; do
  case $name in
  vanilla | vanilla_seed*) launch "$name" G1-Velocity-Vanilla $(resume "$name") ;;
  psm | psm_*)
    base=vanilla${name#psm}
    if [ -f "$in/$name.pt" ]; then
      launch "$name" G1-Velocity-PSM --resume-from "$in/$name.pt" $psm_args
    elif [ -f "$in/${base}_$fork.pt" ]; then
      launch "$name" G1-Velocity-PSM --fork-from "$in/${base}_$fork.pt" $psm_args
    else
      fork_psm_when_ready "$name" "$base" &
    fi
    ;;
  tracking_* | fullbody_*)
    clip=${name#*_}
    clip="$in/${clip%_seed*}.csv" # tracking_<clip>_seed7 tracks <clip> too
    task=G1-Tracking
    [ "${name%%_*}" = fullbody ] && task=G1-Tracking-FullBody
    [ -f "$clip" ] || { echo "== $name: no clip $clip" && continue; }
    launch "$name" $task $(resume "$name") --motion-file "$clip"
    ;;
  *) echo "== unknown run $name (vanilla, psm, tracking_<clip>, fullbody_<clip>)" ;;
  esac
done
wait

for name in $run_names; do
  f=$(newest "$name")
  [ -n "$f" ] && cp "$f" "$out/$name.pt"
  if [[ $name == vanilla* ]]; then # bring back PSM's start once this run passed it
    forked=$(find "$runs/$name/logs" -name "model_$fork.pt" 2>/dev/null | head -1)
    [ -n "$forked" ] && cp "$forked" "$out/${name}_$fork.pt"
  fi
  echo "== $name: ${f:-no checkpoint}"
  grep -E "Learning iteration|Iteration time|Mean reward|Mean episode length" \
    "$runs/$name/stdout.log" 2>/dev/null | tail -4
  grep -E "Error|Traceback" "$runs/$name/stdout.log" 2>/dev/null | tail -3
done
tar czf "$out/logs.tgz" -C "$runs" \
  $(cd "$runs" && find . \( -name 'stdout.log' -o -name 'events.out.*' -o -name '*.yaml' \) | sort)
ls -la "$out"
