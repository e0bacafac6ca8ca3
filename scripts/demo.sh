#!/usr/bin/env bash
# Quick start, part 1: set up, compress a bundled sample, print size and error.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
mkdir -p out
SAMPLE=${1:-samples/bending-tube.glb}
OUT=out/$(basename "${SAMPLE%.glb}").dmc.glb
build/converter/dmc encode "$SAMPLE" -o "$OUT"
build/converter/dmc compare "$SAMPLE" "$OUT"
