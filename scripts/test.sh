#!/usr/bin/env bash
# Builds tangle and runs the default test suite (everything except the long studies,
# which carry the ctest label "long": run those with  ctest --test-dir build -L long).
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
ctest --test-dir build -LE long --output-on-failure -j"$(nproc)" --timeout 600
