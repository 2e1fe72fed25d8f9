#!/usr/bin/env bash
# Installs the Debian 12 packages Ejecta's build needs, only those missing ('apt-get update'
# once, and only when something is missing). Idempotent: a second run touches nothing.
# Required packages must install (python3: the perf tier's report); optional ones (MPI, FFTW,
# matplotlib) only warn.
set -euo pipefail

required=(
  cmake g++ make pkg-config
  libeigen3-dev libhdf5-dev libtomlplusplus-dev libcli11-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev python3
)
optional=(libopenmpi-dev openmpi-bin libfftw3-dev python3-matplotlib)

missing() {
  local pkg
  for pkg in "$@"; do
    dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep "install ok installed" >/dev/null || echo "$pkg"
  done
}

mapfile -t need < <(missing "${required[@]}")
mapfile -t want < <(missing "${optional[@]}")
if ((${#need[@]} == 0 && ${#want[@]} == 0)); then
  echo "setup: all packages present"
  exit 0
fi

SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
if ((${#need[@]} > 0)); then
  echo "setup: installing ${need[*]}"
  $SUDO apt-get install -y -qq --no-install-recommends "${need[@]}"
fi
if ((${#want[@]} > 0)); then
  echo "setup: installing optional ${want[*]}"
  $SUDO apt-get install -y -qq --no-install-recommends "${want[@]}" ||
    echo "setup: warning: optional packages not installed (${want[*]}); the build turns those parts off"
fi
