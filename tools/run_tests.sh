#!/usr/bin/env bash
# Builds evorec and runs the whole test suite with ctest (what CI runs).
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh build
ctest --test-dir build --output-on-failure -j"$(nproc)" --timeout 900
