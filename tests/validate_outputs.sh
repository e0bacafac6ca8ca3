#!/bin/sh
# Every file dmc writes passes the Khronos glTF-Validator: no errors, and no
# error or warning its input did not have. Converts the samples with several
# option sets, and the real-world files of ../shared/data when present.
# Usage: validate_outputs.sh DMC SAMPLES_DIR DATA_DIR
set -eu
DMC=$1 SAMPLES=$2 DATA=$3
HERE=$(cd "$(dirname "$0")" && pwd)
if ! command -v node >/dev/null 2>&1 || [ ! -f "${DMC_NODE_MODULES:-$HERE/../viewer-sample/node_modules}/gltf-validator/module.mjs" ]; then
  echo "node or the gltf-validator npm package is missing (npm ci in viewer-sample/); skipping"
  exit 77
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
n=0
check() {  # check INPUT OUTPUT-NAME OPTIONS...
  in=$1; name=$2; shift 2
  n=$((n + 1))
  "$DMC" encode "$in" -o "$tmp/$name" -q "$@"
  node "$HERE/web/validate.mjs" "$tmp/$name" "$in"
}
for f in "$SAMPLES"/*.glb; do
  b=$(basename "$f" .glb)
  check "$f" "$b.glb"
  check "$f" "$b.fallback.glb" --fallback
  check "$f" "$b.raw.glb" --base raw --error 0.2
  check "$f" "$b.s0.glb" --strategy s0 --bits 5 --basis 6
  check "$f" "$b.gltf" --error 0.1
  "$DMC" decode "$tmp/$b.glb" -o "$tmp/$b.decoded.glb"
  node "$HERE/web/validate.mjs" "$tmp/$b.decoded.glb" "$f"
done
if [ -d "$DATA/realworld" ]; then
  for f in "$DATA"/realworld/*.glb "$DATA"/realworld/*/*.gltf; do
    b=$(basename "$f"); b=${b%.*}
    check "$f" "$b.glb"
    check "$f" "$b.static.glb" --keep-static --fallback
    check "$f" "$b.max.glb" --max-error 0.001 --weight-bits 16
    "$DMC" decode "$tmp/$b.glb" -o "$tmp/$b.decoded.glb"
    node "$HERE/web/validate.mjs" "$tmp/$b.decoded.glb" "$f"
  done
  check "$DATA/horse-gallop.glb" horse-gallop.glb --error 0.138
else
  echo "../shared/data not present: real-world files skipped"
fi
echo "validated $n outputs"
