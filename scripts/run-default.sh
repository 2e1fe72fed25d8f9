#!/usr/bin/env bash
# Quick start 1/2: install what is missing, build (release), run the default scene.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup-debian.sh
cmake --preset release
cmake --build --preset release
# The default scene: Taylor bar impact (the land mine scene replaces it when it exists).
./build/release/bin/ejecta run inputs/verification/taylor_bar.toml --out out/taylor_bar "$@"
echo "results: $(pwd)/out/taylor_bar  (summary.json, glstat.csv, matsum.csv, fields.xdmf for ParaView, restart_0000.h5, log.txt)"
