#!/usr/bin/env bash
# Re-packs ../shared/gpu/stage.sh's .gpu/p1..p4 (run it first, with
# GPU_WITH_CACHE=1) into pieces that each travel with this working tree under
# the device's carry limit (CARRY_MIB, 64), sized from the tree as it is now:
#
#   .gpu/q00 .. .gpu/qNN  one tar of every wheel, the stubs and the Warp kernel
#                         cache, split into pieces of (carry - tree - 1 MiB)
#   .gpu/p4lite           setup.sh, env.sh's writer and this project's wheel (1 MB)
#
# Device calls, back to back (the machine stays warm 30 s): for each piece,
# `mkdir -p /tmp/parts && cp .gpu/qNN/* /tmp/parts/` with carry [".gpu/qNN"];
# then every job with carry [".gpu/p4lite", ...]: `bash .gpu/p4lite/setup.sh &&
# source .gpu/p4lite/env.sh && ...`. setup.sh joins and installs the pieces on
# its first call on a machine and refreshes only this project's wheel after.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root/.gpu"
[ -f p1/warp.part.00 ] || { echo "gpu_parts: run ../shared/gpu/stage.sh first" >&2; exit 2; }
[ -f p3/warp-kernel-cache-sm90-g1.tgz ] || { echo "gpu_parts: stage with GPU_WITH_CACHE=1" >&2; exit 2; }
limit=$((${CARRY_MIB:-64} * 1024 * 1024))
tree=$(cd "$root" && git ls-files -z --cached --others --exclude-standard |
  xargs -0 du -cb 2>/dev/null | tail -1 | cut -f1)
piece=$((limit - tree - (1 << 20)))
if [ "$piece" -lt $((8 << 20)) ]; then
  echo "gpu_parts: the working tree is $((tree >> 20)) MiB of the $((limit >> 20)) MiB" \
    "carry: too little room for the wheels; slim results/policies" >&2
  exit 4
fi
warp=$(ls "$root"/.gpu/dl/warp_lang-*.whl | head -1)
rm -rf stage q[0-9][0-9] p4lite
mkdir -p stage/whl
cat p1/warp.part.00 p2/warp.part.01 p3/warp.part.02 > "stage/whl/$(basename "$warp")"
cp p4/whl/*.whl stage/whl/ && rm -f stage/whl/mjlab_psm-*.whl
cp -r p4/stubs stage/ && cp p3/warp-kernel-cache-sm90-g1.tgz stage/
tar cf - -C stage . | split -b "$piece" -d -a 2 - piece.
n=0
for f in piece.*; do
  dir=$(printf 'q%02d' "$n") && mkdir "$dir" && mv "$f" "$dir/" && n=$((n + 1))
done
rm -rf stage
mkdir -p p4lite/whl && cp p4/whl/mjlab_psm-*.whl p4lite/whl/
cat > p4lite/setup.sh <<EOF
#!/usr/bin/env bash
# On the device, from the project root, after the $n pieces are in /tmp/parts.
set -euo pipefail
here=\$(cd "\$(dirname "\${BASH_SOURCE[0]}")" && pwd)
if [ ! -f /tmp/site/.done ]; then
  got=\$(ls /tmp/parts/piece.* 2>/dev/null | wc -l)
  if [ "\$got" != $n ]; then
    echo "setup: /tmp/parts holds \$got of $n pieces: the machine was replaced; copy them again" >&2
    exit 4
  fi
  rm -rf /tmp/stage && mkdir -p /tmp/stage && cat /tmp/parts/piece.* | tar xf - -C /tmp/stage
  python3 -m pip install -q --no-index --no-deps --no-compile --no-cache-dir --target /tmp/site \\
    /tmp/stage/whl/*.whl "\$here"/whl/*.whl
  cp -r /tmp/stage/stubs/* /tmp/site/
  mkdir -p /root/.cache && tar xzf /tmp/stage/warp-kernel-cache-sm90-g1.tgz -C /root/.cache
  rm -rf /tmp/stage && touch /tmp/site/.done
else
  python3 -m pip install -q --no-index --no-deps --no-compile --no-cache-dir --upgrade \\
    --target /tmp/site "\$here"/whl/mjlab_psm-*.whl
fi
echo 'export PYTHONPATH=/tmp/site MUJOCO_GL=disable MJLAB_WARP_QUIET=1 PYTHONUNBUFFERED=1' > "\$here/env.sh"
echo "setup: ok (\$(python3 -c 'import sys; print(sys.version.split()[0])'))"
EOF
du -sh q[0-9][0-9] p4lite
echo "$n pieces of at most $((piece >> 20)) MiB; each with the working tree" \
  "($((tree >> 20)) MiB) under the $((limit >> 20)) MiB carry"
