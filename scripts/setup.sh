#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine: installs the packages, builds tangle (Release) and runs
# the main job on the embedded default scene, writing its outputs to out/default/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
./build/tangle run --clean --out out/default
