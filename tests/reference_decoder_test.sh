#!/bin/sh
# The spec's independent Python decoder (tools/reference_decoder.py) must
# agree bit for bit with the C++ decoder on files the encoder writes.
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
for opts in "--error 0.05" "--error 0.5 --strategy s0" "--bits 6 --basis 9 --predictor parallelogram" \
            "--error 0.01 --strategy s3 --cost length" "--error 0.2 --strategy s1"; do
  for f in "$SAMPLES"/*.glb; do
    i=$((i + 1))
    "$DMC" encode "$f" -o "$tmp/c$i.glb" --base raw $opts -q
    "$DMC" decode "$tmp/c$i.glb" -o "$tmp/d$i.glb"
    $PY "$TOOLS/reference_decoder.py" "$tmp/c$i.glb" --compare "$tmp/d$i.glb" > "$tmp/log" || {
      cat "$tmp/log"; echo "mismatch: $f $opts"; exit 1; }
    tail -n 1 "$tmp/log"
  done
done
