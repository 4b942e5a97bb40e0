#!/usr/bin/env bash
# Builds libnpgpe and runs every test: the meson suite with its full setup
# (unit, model, ABI, docs, bindings, reliability tests, and the install suite
# that the default `meson test` leaves out), then the sanitizer, valgrind and
# fuzzing runs. Installs missing Debian packages first.
set -euo pipefail
cd "$(dirname "$0")/.."
source tests/deps.sh
npgpe_install_missing "${NPGPE_BUILD_PACKAGES[@]}" "${NPGPE_TEST_PACKAGES[@]}" \
    clang libclang-rt-14-dev valgrind libopenmpi-dev openmpi-bin

if [ -d build ]; then meson setup --reconfigure build >/dev/null; else meson setup build >/dev/null; fi
ninja -C build
meson test -C build --setup full --print-errorlogs --num-processes 2

# The same suite under ASan+UBSan, the C tests under valgrind memcheck, the
# thread tests under TSan, then each libFuzzer target for FUZZ_SECONDS (60).
NPGPE_BUILD=build bash tests/sanitize/run.sh
bash tests/fuzz/run.sh
# Cross suites under qemu-user, opt-in (half an hour each here; docs/embedded.md): NPGPE_CROSS="arm64 s390x".
for arch in ${NPGPE_CROSS:-}; do bash tests/cross/run.sh "$arch"; done
