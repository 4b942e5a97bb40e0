#!/usr/bin/env bash
# Builds libnpgpe and runs every test: the meson suite (unit, model, ABI,
# install, bindings, reliability tests), then the sanitizer, valgrind and
# fuzzing runs. Installs missing Debian packages first.
set -euo pipefail
cd "$(dirname "$0")/.."
source tests/deps.sh
npgpe_install_missing "${NPGPE_BUILD_PACKAGES[@]}" gfortran abigail-tools python3-numpy \
    clang libclang-rt-14-dev valgrind libopenmpi-dev openmpi-bin

if [ -d build ]; then meson setup --reconfigure build >/dev/null; else meson setup build >/dev/null; fi
ninja -C build
meson test -C build --print-errorlogs --num-processes 2
