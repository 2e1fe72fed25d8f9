#!/usr/bin/env bash
# Quick start 2/2: install what is missing, build (release, with the nvcc device-code guard
# where nvcc exists), run the fast test tier. Slow tier: ctest --preset slow.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup-debian.sh
cmake --preset release
cmake --build --preset release
ctest --preset release
