#!/usr/bin/env bash
# Quick start, part 2: set up and run every test.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
ctest --test-dir "${BUILD_DIR:-build}" -j"$(nproc)" --output-on-failure
