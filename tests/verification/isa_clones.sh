#!/bin/bash
# D-83: the element pass's instruction-set copies (EJ_ISA_CLONES) give the same bits. Runs the
# default deck for 20 us here (AVX-512 copy where the CPU has it) and under QEMU's user-mode
# emulator as a Haswell (AVX2 and FMA, no AVX-512: the AVX2 copy) and compares the state hashes.
# (An emulated CPU without FMA cannot be compared with this one: glibc's libm picks other
# exp / log / pow code there, with other last bits, whatever this build does.)
# Skips (77) without qemu-x86_64 (Debian package qemu-user).
set -euo pipefail
ejecta=$1
src=$2
command -v qemu-x86_64 > /dev/null || { echo "qemu-x86_64 not installed: skipped"; exit 77; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
run() {
  "$@" run "$src/inputs/landmine/small_flat_plate.toml" --out "$work/r" --threads 1 --quiet \
    --set output.field_interval=0 --set 'run.end_time="20 us"' 2> /dev/null |
    grep -o 'state_hash [0-9a-f]*'
}
here=$(run "$ejecta")
avx2=$(run qemu-x86_64 -cpu Haswell "$ejecta")
echo "this CPU: $here; emulated Haswell: $avx2"
[ -n "$here" ] && [ "$here" = "$avx2" ]
