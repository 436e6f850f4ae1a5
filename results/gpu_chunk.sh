#!/usr/bin/env bash
# One training chunk of the results/ runs, on the device machine after
# ../shared/gpu's setup: Vanilla, PSM and Tracking side by side on one GPU,
# 4096 envs each, every run resumed from its checkpoint in IN_DIR (or started
# fresh), and the newest checkpoints plus the logs copied to $OUT at the end.
#
#   bash results/gpu_chunk.sh SECONDS IN_DIR
#
# (DEVICE, NUM_ENVS, SAVE_INTERVAL, FORK override the defaults for a CPU dry run.)
# IN_DIR holds `<run>.pt` from the previous chunk's $OUT (none on the first)
# and the tracking clip `walk1_subject2.csv`. Each run is the documented
# continuation `mjlab-psm train --task T --device cuda --num-envs 4096
# --resume-from <run>.pt`.
#
# PSM starts from Vanilla's checkpoint at iteration FORK (300) with
# `--fork-from`: until the style curriculum starts there
# (`PsmStyleCfg.upper_iters[0]`) the two tasks are the same MDP with the same
# PPO settings (`mjlab_psm.tasks.fork`), so one shared locomotion phase is the
# matched start for both and saves 300 iterations of device time.
set -uo pipefail
secs=$1
in=$(realpath "$2")
out=${OUT:-/tmp/out}
fork=${FORK:-300}
device=${DEVICE:-cuda} num_envs=${NUM_ENVS:-4096} save=${SAVE_INTERVAL:-25}
runs=/tmp/runs
mkdir -p "$runs" "$out"
end=$(($(date +%s) + secs))
export OMP_NUM_THREADS=4

launch() { # run-name task checkpoint-or-empty [extra args...]
  local name=$1 task=$2 ckpt=$3
  shift 3
  local resume=()
  [ -n "$ckpt" ] && resume=(--resume-from "$ckpt")
  [[ "$ckpt" == *vanilla_$fork.pt ]] && resume=(--fork-from "$ckpt")
  mkdir -p "$runs/$name"
  (
    cd "$runs/$name" &&
      timeout $((end - $(date +%s))) python3 -m mjlab_psm.cli train --task "$task" \
        --device "$device" --num-envs "$num_envs" --iterations 5000 --save-interval "$save" \
        "${resume[@]}" "$@" >>"$runs/$name/stdout.log" 2>&1
  ) &
}

newest() { # newest model_N.pt under a run's logs
  find "$runs/$1/logs" -name 'model_*.pt' 2>/dev/null |
    awk -F'model_' '{split($2, a, "."); print a[1], $0}' | sort -n | tail -1 | cut -d' ' -f2
}

ckpt_or_empty() { [ -f "$in/$1.pt" ] && echo "$in/$1.pt" || true; }

launch vanilla G1-Velocity-Vanilla "$(ckpt_or_empty vanilla)"
# Tracking runs only while its clip is carried (leave it out to give the GPU to the others).
[ -f "$in/walk1_subject2.csv" ] &&
  launch tracking G1-Tracking "$(ckpt_or_empty tracking)" --motion-file "$in/walk1_subject2.csv"
if [ -f "$in/psm.pt" ]; then
  launch psm G1-Velocity-PSM "$in/psm.pt"
elif [ -f "$in/vanilla_$fork.pt" ]; then
  launch psm G1-Velocity-PSM "$in/vanilla_$fork.pt"
else
  # First chunk: fork as soon as Vanilla has written model_FORK.pt.
  (
    while [ "$(date +%s)" -lt $((end - 60)) ]; do
      f=$(find "$runs/vanilla/logs" -name "model_$fork.pt" 2>/dev/null | head -1)
      if [ -n "$f" ]; then
        sleep 10 # let torch.save finish
        cp "$f" "$runs/vanilla_$fork.pt" && cp "$f" "$out/vanilla_$fork.pt"
        launch psm G1-Velocity-PSM "$runs/vanilla_$fork.pt"
        wait
        exit
      fi
      sleep 5
    done
  ) &
fi
wait

for name in vanilla psm tracking; do
  f=$(newest "$name")
  [ -n "$f" ] && cp "$f" "$out/$name.pt"
  echo "== $name: ${f:-no checkpoint}"
  grep -E "Learning iteration|Iteration time|Mean reward|Mean episode length" \
    "$runs/$name/stdout.log" 2>/dev/null | tail -4
  grep -E "Error|Traceback" "$runs/$name/stdout.log" 2>/dev/null | tail -3
done
tar czf "$out/logs.tgz" -C "$runs" \
  $(cd "$runs" && find . \( -name 'stdout.log' -o -name 'events.out.*' -o -name '*.yaml' \) | sort)
ls -la "$out"
