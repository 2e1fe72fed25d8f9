#!/usr/bin/env bash
# Quick start 1/2: install what is missing, build (release), run the default scene.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup-debian.sh
cmake --preset release
cmake --build --preset release
# The default scene: the small hybrid land mine (a quarter model; C-4 buried in sand under a
# steel plate; about 5 s on 2 cores). Its log ends with the impulse on the plate (the quarter's
# and the full model's), the energy ratio and the cost per entity-cycle.
out=out/small_flat_plate
./build/release/bin/ejecta run inputs/landmine/small_flat_plate.toml --out "$out" "$@"
# PNG plots (energies, per part, impulse, plate centre, particle count) where python3-matplotlib
# is installed.
./build/release/bin/ejecta plot "$out" || echo "(no plots: python3-matplotlib is not installed)"
echo "results: $(pwd)/$out  (summary.json, glstat.csv, matsum.csv, rcforc.csv, nodout.csv, elout.csv, fields.xdmf for ParaView, *.png, restart_0000.h5, log.txt)"
