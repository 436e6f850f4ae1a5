#!/usr/bin/env bash
# PSM's GPU speed figures in one command, after ../shared/gpu's setup
# (docs/gpu.md, "On a GPU machine without network access"): the CUDA-graph
# check with compiled kernels, PSM vs Vanilla iteration time with what ran, then the
# check without compiled kernels. Each output lands in $OUT (or ./speed_out).
#
#   bash benchmarks/gpu_speed.sh [NUM_ENVS]
#
# OVERHEAD_ARGS adds psm_overhead.py arguments, e.g. Vanilla with the steering
# term PSM has: OVERHEAD_ARGS="--reward-weight track_turn_rate 2.0"
set -uo pipefail
envs=${1:-4096}
out=$(mkdir -p "${OUT:-speed_out}" && cd "${OUT:-speed_out}" && pwd)
cd "$(dirname "$0")"
quiet() { grep -v -e '^\[INFO\]' -e '^[|+]' -e '^Module ' -e 'took .* ms'; }
check() { # output-name seconds [check args...]: every replay against the eager code
  local name=$1 secs=$2
  shift 2
  timeout "$secs" python3 psm_cuda_graph_check.py --num-envs "$envs" --steps 45 "$@" 2>&1 |
    quiet | tail -20 | tee "$out/$name.txt"
}
nvidia-smi --query-gpu=name,memory.total --format=csv,noheader | tee "$out/device.txt"
check check_compile 170 --compile
compiled_ok=$(tail -1 "$out/check_compile.txt" | grep -c '^ok')
# Time what ran: the compiled graphs even if their check failed (the figure
# then says what a fix would gain), else the uncompiled ones.
opts=(--cuda-graph --predictor-dtype float16)
if [ "$compiled_ok" = 1 ] || grep -q 'max |diff|' "$out/check_compile.txt"; then
  opts+=(--compile --with-uncompiled-psm)
else
  opts+=(--fused-style)
fi
echo "compiled graphs ok: $compiled_ok; timing ${opts[*]}" | tee "$out/timing.txt"
# shellcheck disable=SC2086 # OVERHEAD_ARGS is a list of words
timeout 230 python3 psm_overhead.py --num-envs "$envs" --device cuda --rounds 6 "${opts[@]}" ${OVERHEAD_ARGS:-} 2>&1 |
  quiet | tail -8 | tee -a "$out/timing.txt"
# The uncompiled graphs' check last: a call cut short still brings back the
# compiled check and the timing, the figures the issue asks for.
check check 150
