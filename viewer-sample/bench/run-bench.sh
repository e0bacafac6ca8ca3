#!/usr/bin/env bash
# Decode benchmark (see bench/run-bench.mjs): builds the WASM decoder if needed,
# prepares the inputs with the native dmc ($DMC) and gltfpack, then runs Node,
# headless Chromium and native. Usage: bench/run-bench.sh [--runs N] [NAME ...]
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
./build-wasm.sh
exec node bench/run-bench.mjs "$@"
