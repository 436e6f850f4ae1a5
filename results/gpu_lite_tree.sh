#!/usr/bin/env bash
# Shrinks the working tree that travels with every device call, so that
# gpu_parts.sh's pieces grow and fewer calls carry them: a branch `gpu-lite`
# of HEAD without results/' files but its scripts and the PATHs given. The
# jobs read their checkpoints and clips from a carried IN_DIR (`.work/gpu_in`
# in docs/gpu.md), so no checkpoint needs to travel in the tree: without them
# it is ~3 MB and the wheels go in 4 pieces (with results/' 70 MB of
# checkpoints no carry is left).
#
#   bash results/gpu_lite_tree.sh on [PATH ...]   # keep these too (globs)
#   GPU_WITH_CACHE=1 bash ../shared/gpu/stage.sh && bash results/gpu_parts.sh
#   ... the device calls (docs/gpu.md) ...
#   bash results/gpu_lite_tree.sh off             # back to the branch it left
#
# `on` needs a clean tree: the files it drops stay committed on the branch
# it left, and `off` checks that branch out again and deletes `gpu-lite`.
# Slim what comes back into results/policies/in_progress/ after `off`.
set -euo pipefail
cd "$(git rev-parse --show-toplevel)"
from=.git/gpu-lite-from
case ${1:-} in
on)
  shift
  [ -z "$(git status --porcelain)" ] || { echo "gpu_lite_tree: commit or stash first" >&2; exit 2; }
  [ ! -f "$from" ] || { echo "gpu_lite_tree: already on (run 'off')" >&2; exit 2; }
  git symbolic-ref --short HEAD > "$from"
  git checkout -q -b gpu-lite
  shopt -s nullglob
  keep=(results/*.sh "$@")
  git ls-files results | grep -vxF -f <(printf '%s\n' "${keep[@]}") |
    git rm -q --cached --pathspec-from-file=-
  git commit -q -m "gpu-lite: the tree for device calls"
  git clean -fdq results
  echo "gpu-lite: $(git ls-files -z | xargs -0 du -cb | tail -1 | cut -f1) bytes travel"
  ;;
off)
  [ -f "$from" ] || { echo "gpu_lite_tree: not on" >&2; exit 2; }
  git checkout -q "$(cat "$from")" && git branch -q -D gpu-lite && rm "$from"
  echo "back on $(git symbolic-ref --short HEAD)"
  ;;
*) sed -n '2,17p' "$0" >&2 && exit 2 ;;
esac
