#!/usr/bin/env bash
# Re-packs ../shared/gpu/stage.sh's .gpu/p1..p4 (run it first, with
# GPU_WITH_CACHE=1) into parts that each travel with this working tree
# (~24 MB tracked, mostly results/policies; a warp piece with it is ~60 MB)
# under the 64 MiB carry:
#
#   .gpu/w1 .. .gpu/w4  the warp wheel in four pieces of ~36 MB
#   .gpu/p3b            the Warp kernel cache and the mujoco wheel (~34 MB)
#   .gpu/p4             the other wheels and setup.sh (~33 MB)
#   .gpu/p4lite         setup.sh and this project's wheel (1 MB), for chunks
#
# Device calls, back to back: for P in w1 w2 w3 w4 p3b,
# `mkdir -p /tmp/parts && cp .gpu/P/* /tmp/parts/` with carry [".gpu/P"];
# then `bash .gpu/p4/setup.sh` with carry [".gpu/p4"]; then the chunks with
# carry [".gpu/p4lite", ".work/gpu_in"] (results/README.md).
set -euo pipefail
cd "$(dirname "$0")/../.gpu"
[ -f p1/warp.part.00 ] || { echo "gpu_parts: run ../shared/gpu/stage.sh first" >&2; exit 2; }
[ -f p3/warp-kernel-cache-sm90-g1.tgz ] || { echo "gpu_parts: stage with GPU_WITH_CACHE=1" >&2; exit 2; }
tmp=$(mktemp -d)
cat p1/warp.part.00 p2/warp.part.01 p3/warp.part.02 > "$tmp/warp.whl"
(cd "$tmp" && split -n 4 -d -a 2 warp.whl warp.part.)
rm -rf w1 w2 w3 w4 p3b p4lite
for i in 1 2 3 4; do mkdir "w$i" && mv "$tmp/warp.part.0$((i - 1))" "w$i/"; done
mkdir p3b && mv p3/warp-kernel-cache-sm90-g1.tgz p4/whl/mujoco-*.whl p3b/
rm -rf "$tmp" p1 p2 p3
# setup.sh then expects four warp pieces and installs the wheel moved to p3b.
chmod u+w p4/setup.sh
sed -i -e 's/"\$n" != 3/"$n" != 4/; s/holds \$n of 3/holds $n of 4/' \
  -e 's#"\$p4"/whl/\*\.whl$#"$p4"/whl/*.whl /tmp/parts/*.whl#' p4/setup.sh
grep -q '/tmp/parts/\*.whl' p4/setup.sh || { echo "gpu_parts: setup.sh changed upstream; edit by hand" >&2; exit 3; }
mkdir -p p4lite/whl && cp -r p4/setup.sh p4/stubs p4lite/ && cp p4/whl/mjlab_psm-*.whl p4lite/whl/
du -sh w1 w2 w3 w4 p3b p4 p4lite
# Each part travels with the working tree (tracked and untracked files git does
# not ignore): refuse here a part that would exceed the carry (CARRY_MIB, 64).
limit=$((${CARRY_MIB:-64} * 1024 * 1024))
tree=$(cd .. && git ls-files -z --cached --others --exclude-standard |
  xargs -0 du -cb 2>/dev/null | tail -1 | cut -f1)
largest=0
for part in w1 w2 w3 w4 p3b p4; do
  total=$(($(du -sb "$part" | cut -f1) + tree))
  [ "$total" -gt "$largest" ] && largest=$total
  if [ "$total" -gt "$limit" ]; then
    echo "gpu_parts: $part with the working tree is $((total >> 20)) MiB, over the" \
      "$((limit >> 20)) MiB carry (tree $((tree >> 20)) MiB): slim results/policies" >&2
    exit 4
  fi
done
echo "largest part with the working tree: $((largest >> 20)) of $((limit >> 20)) MiB"
