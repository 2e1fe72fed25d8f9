#!/usr/bin/env bash
# The memory-space discipline check (docs/decisions.md D-46): builds `ejecta` with the device
# arrays in CheckedDeviceSpace, where host code cannot index them (a host read of device state
# without a mirror is a compile error) and every mirror is a real copy (an edit never copied
# back changes the result), then runs every to-the-end row of tests/data/state_hashes.txt with
# it and with the release build's `ejecta`: the state_hashes must be the same (and the table's).
# Usage: bash scripts/check-memory-spaces.sh [-j N]
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=2
[[ "${1:-}" == "-j" ]] && jobs="$2"
build=build/spaces
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DEJECTA_CHECK_MEMORY_SPACES=ON \
  -DEJECTA_ENABLE_TESTS=OFF -DEJECTA_ENABLE_PERF=OFF -DEJECTA_ENABLE_CUDA_GUARD=OFF >/dev/null
cmake --build "$build" --target ejecta -j "$jobs"
cmake --preset release >/dev/null
cmake --build --preset release --target ejecta -j "$jobs"
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
fail=0 rows=0
hashOf() { sed -n 's/.*"state_hash": *"\([0-9a-f]*\)".*/\1/p' "$1/summary.json"; }
while IFS='|' read -r deck overrides cycles hash; do
  deck=$(echo "$deck" | xargs) overrides=$(echo "$overrides" | xargs)
  cycles=$(echo "$cycles" | xargs) hash=$(echo "$hash" | xargs)
  [[ -z "$deck" || "$deck" == \#* || "$cycles" != 0 ]] && continue
  path=$(find inputs -name "$deck" | head -1)
  args=(run "$path" --out "$out/$rows" --quiet)
  [[ -n "$overrides" ]] && args+=(--set "$overrides")
  "$build/bin/ejecta" "${args[@]}" >/dev/null
  got=$(hashOf "$out/$rows")
  args[3]="$out/$rows.host"
  build/release/bin/ejecta "${args[@]}" >/dev/null
  host=$(hashOf "$out/$rows.host")
  if [[ "$got" == "$host" && "$got" == "$hash" ]]; then
    echo "ok    $deck ${overrides:+($overrides) }$got"
  else
    echo "FAIL  $deck ${overrides:+($overrides) }checked $got, host build $host, table $hash"
    fail=1
  fi
  rows=$((rows + 1))
done < tests/data/state_hashes.txt
# The default scene past its charge's conversion (births, bonded particles, mirror images,
# contact with particle slaves): the two builds against each other.
lm=(run inputs/landmine/small_flat_plate.toml --quiet --set 'run.end_time="30 us"')
"$build/bin/ejecta" "${lm[@]}" --out "$out/lm" >/dev/null
build/release/bin/ejecta "${lm[@]}" --out "$out/lm.host" >/dev/null
if [[ "$(hashOf "$out/lm")" == "$(hashOf "$out/lm.host")" ]]; then
  echo "ok    small_flat_plate.toml (run.end_time=30 us) $(hashOf "$out/lm")"
else
  echo "FAIL  small_flat_plate.toml (run.end_time=30 us) checked $(hashOf "$out/lm"), host build $(hashOf "$out/lm.host")"
  fail=1
fi
echo "$((rows + 1)) runs checked with device arrays in CheckedDeviceSpace"
exit $fail
