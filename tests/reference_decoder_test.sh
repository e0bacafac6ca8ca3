#!/bin/sh
# The spec's independent Python decoder (tools/reference_decoder.py) must
# agree bit for bit with the C++ decoder on files the encoder writes: the
# samples with several option sets, and the small synthetic inputs of
# tests/golden/make_inputs.py (primitive modes, degenerate and non-manifold
# triangles, isolated vertices, N = 0, V = 1, NORMAL/TANGENT targets,
# chunks). Draco bases: the Python decoder has no Draco decoder, so it takes
# the base mesh from the `dmc decode` output (--mesh-from); the streams
# themselves are still decoded independently.
# Usage: reference_decoder_test.sh DMC SAMPLES_DIR TOOLS_DIR
set -eu
DMC=$1 SAMPLES=$2 TOOLS=$3
PY=/usr/bin/python3
if ! $PY -c "import numpy" 2>/dev/null; then
  echo "python3-numpy not installed; skipping the reference decoder check"
  exit 77
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
i=0
check() {  # check INPUT OPTIONS...
  f=$1; shift
  i=$((i + 1))
  "$DMC" encode "$f" -o "$tmp/c$i.glb" "$@" -q
  "$DMC" decode "$tmp/c$i.glb" -o "$tmp/d$i.glb"
  $PY "$TOOLS/reference_decoder.py" "$tmp/c$i.glb" --compare "$tmp/d$i.glb" --mesh-from "$tmp/d$i.glb" > "$tmp/log" || {
    cat "$tmp/log"; echo "mismatch: $f $*"; exit 1; }
  grep -q ": compared" "$tmp/log" || { cat "$tmp/log"; echo "nothing compared: $f $*"; exit 1; }
  echo "$(basename "$f") $*: $(tail -n 1 "$tmp/log")"
}
for opts in "--error 0.05" "--error 0.5 --strategy s0" "--bits 6 --basis 9 --predictor parallelogram" \
            "--error 0.01 --strategy s3 --cost length" "--error 0.2 --strategy s1"; do
  for f in "$SAMPLES"/*.glb; do
    # shellcheck disable=SC2086
    check "$f" --base raw $opts
  done
done
for f in "$SAMPLES"/*.glb; do
  check "$f"                      # Draco base
done
$PY "$TOOLS/../tests/golden/make_inputs.py" "$tmp/in" > /dev/null
for f in "$tmp"/in/*.gltf; do
  check "$f" --base raw
  check "$f" --base raw --bits 12 --basis 10 --strategy s3 --predictor parallelogram
  # Draco cannot encode a mesh whose triangles are all degenerate
  [ "$(basename "$f")" = one-degenerate.gltf ] || check "$f"   # Draco base
done
check "$tmp/in/shapes.gltf" --base raw --representation per-target
check "$tmp/in/rigid.gltf" --base raw --bits 6 --basis 0
check "$tmp/in/one-vertex.gltf" --base raw --bits 6 --basis 2
check "$tmp/in/points.gltf" --base raw --bits 16 --basis 3
echo "$i files: the reference decoder agrees with dmc decode on all"
