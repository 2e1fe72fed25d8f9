#!/usr/bin/env bash
# The CI perf tier (issue 20): a short set of the project's figures and the machine's own floor
# (memory triad, arithmetic), each figure also as a ratio to that floor; perf/ci/report.py
# writes perf/ci/latest.json and compares the ratios with perf/ci/baseline.json. Exit 1 when a
# normalised figure is slower than the baseline by more than the threshold; every change is
# printed. Under two minutes on 2 cores after the build.
#   bash perf/run-ci.sh [--threshold X] [--update-baseline] [--out DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
report_args=()
out=build/perf-ci
while [[ $# -gt 0 ]]; do
  case "$1" in
    --threshold) report_args+=(--threshold "$2"); shift 2 ;;
    --update-baseline) report_args+=(--update-baseline); shift ;;
    --out) out="$2"; shift 2 ;;
    *) echo "run-ci.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
bin=build/release/bin
[[ -f build/release/CMakeCache.txt ]] || cmake --preset release >/dev/null
cmake --build --preset release --target ejecta bench_machine bench_hex_cycle bench_sph \
  bench_contact bench_output -j 2 >/dev/null
rm -rf "$out" && mkdir -p "$out"
export EJECTA_BENCH_MIN_TIME=0.1
bench() {  # name binary filter
  "$bin/$2" --benchmark_filter="$3" --benchmark_repetitions=5 \
    --benchmark_format=json --benchmark_out="$out/$1.json" >/dev/null 2>"$out/$1.err"
}
bench machine bench_machine 'BM_Machine'
bench hex bench_hex_cycle 'BM_HexCycle/n:(32|64)/threads:(1|2)/material:0/'
bench sph bench_sph 'BM_SphCycle/n:(16|32)/threads:(1|2)/variant:0/'
bench neighbors bench_sph 'BM_NeighborBuild/n:32/variant:0/threads:1/'
bench contact bench_contact 'BM_Contact(Force|SearchAndForce)/n:100/'
# One snapshot of the 1 M-particle field output (float32).
bench output bench_output 'BM_FieldSnapshot/particles:1/float32:1/'
# The default land mine scene to 30 us (hybrid: conversion at 10.5 us, bonded particles,
# contact, symmetry), three runs; the best counts.
for k in 1 2 3; do
  "$bin/ejecta" run inputs/landmine/small_flat_plate.toml --out "$out/landmine_$k" --quiet \
    --set 'run.end_time="30 us"' >/dev/null
done
# The distributed layer: the scaling cube (48^3 J2 steel, 100 cycles) on 2 MPI ranks x 1
# thread, three runs; the best counts (skipped in a build without MPI).
if command -v mpirun >/dev/null && grep -q "EJECTA_ENABLE_MPI:BOOL=ON" build/release/CMakeCache.txt; then
  for k in 1 2 3; do
    OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpirun -np 2 "$bin/ejecta" run \
      perf/decks/scaling_cube.toml --out "$out/mpi2_$k" --quiet --threads 1 \
      --set run.max_cycles=100 >/dev/null
  done
fi
python3 perf/ci/report.py --raw "$out" --baseline perf/ci/baseline.json \
  --latest perf/ci/latest.json "${report_args[@]}"
