#!/usr/bin/env bash
# The test suite under the sanitizers and valgrind, each in its own build
# directory under the repository root (git-ignored as /build*/):
#   asan      build-asan/: -fsanitize=address,undefined (no recovery, leak
#             checks on) and the meson test suite. Suites that load the
#             library into another program (bindings, ABI) run with the ASan
#             runtime preloaded and leak checks off, as those programs are not
#             built with ASan and their own leaks are not ours. The install
#             suite (a build of an installed copy: packaging, no new code
#             path; minutes under ASan) runs in the plain build only (`meson
#             test --setup full` of tests/run-all.sh); the default test setup
#             leaves it out here too.
#   valgrind  memcheck, zero errors and zero definite/indirect leaks, on the
#             C test suites (core, models, reliability) of a plain build:
#             $NPGPE_BUILD if set, else build/ if configured, else build-valgrind/.
#   tsan      build-tsan/: -fsanitize=thread, the thread tests (distinct
#             handles in distinct threads).
# SANITIZE_STEPS="asan valgrind tsan" (the default) picks the steps.
# Fails on the first report.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
cd "$root"
steps="${SANITIZE_STEPS:-asan valgrind tsan}"
jobs="${SANITIZE_JOBS:-2}"

setup() { # dir, meson options...
    local dir="$1"
    shift
    if [ ! -f "$dir/build.ninja" ]; then
        meson setup "$dir" "$@" >"$dir.setup.log" 2>&1 || { cat "$dir.setup.log" >&2; exit 1; }
    fi
}

# The ninja targets that the tests of the given suites need: their
# executables and the libraries (not the examples and benchmarks).
# Arguments: build dir, then "+suite" to select or "-suite" to leave out.
test_targets() {
    /usr/bin/python3 - "$@" <<'PY'
import json, os, sys
build, picks = sys.argv[1], sys.argv[2:]
want = {p[1:] for p in picks if p[0] == "+"}
drop = {p[1:] for p in picks if p[0] == "-"}
info = os.path.join(build, "meson-info")
out = set()
for t in json.load(open(os.path.join(info, "intro-targets.json"))):
    if t["type"] in ("shared library", "static library") and os.sep + "src" + os.sep in t["defined_in"]:
        out.update(os.path.relpath(f, build) for f in t["filename"])
for t in json.load(open(os.path.join(info, "intro-tests.json"))):
    suites = {x.split(":")[-1] for x in t["suite"]} | {t["name"]}
    if (want and not suites & want) or suites & drop:
        continue
    exe = t["cmd"][0]
    if os.path.abspath(exe).startswith(os.path.abspath(build) + os.sep):
        out.add(os.path.relpath(exe, build))
print(" ".join(sorted(out)))
PY
}

build() { # dir, targets...
    local dir="$1"
    shift
    ninja -C "$dir" "$@" >"$dir.build.log" 2>&1 || { grep -E -A5 "FAILED|error" "$dir.build.log" | head -60 >&2; exit 1; }
}

step_asan() {
    local flags="-fno-sanitize-recover=all -fno-omit-frame-pointer"
    setup "$root/build-asan" -Db_sanitize=address,undefined -Doptimization=1 -Ddebug=true \
        -Dc_args="$flags" -Dcpp_args="$flags"
    # shellcheck disable=SC2046
    # The MPI test runs an example through mpirun (not a test executable, so
    # not selected here); Open MPI itself is not built with ASan.
    # The docs suite checks text and the paper programs' --help, no library
    # code path: plain build only.
    build "$root/build-asan" $(test_targets "$root/build-asan" -install -mpi -docs)
    local asan="detect_leaks=1:allocator_may_return_null=1:detect_stack_use_after_return=1:strict_string_checks=1:check_initialization_order=1"
    local ubsan="print_stacktrace=1:halt_on_error=1"
    ASAN_OPTIONS="$asan" UBSAN_OPTIONS="$ubsan" \
        meson test -C "$root/build-asan" --no-rebuild --print-errorlogs --num-processes "$jobs" \
        --timeout-multiplier 4 --no-suite bindings --no-suite abi --no-suite install --no-suite mpi \
        --no-suite docs
    local libasan
    libasan="$(gcc -print-file-name=libasan.so)"
    LD_PRELOAD="$libasan" ASAN_OPTIONS="detect_leaks=0:verify_asan_link_order=0:allocator_may_return_null=1" \
        UBSAN_OPTIONS="$ubsan" \
        meson test -C "$root/build-asan" --no-rebuild --print-errorlogs --num-processes "$jobs" \
        --timeout-multiplier 4 --suite bindings --suite abi
    echo "sanitize: AddressSanitizer + UndefinedBehaviorSanitizer: no report"
}

step_valgrind() {
    local dir="${NPGPE_BUILD:-}"
    if [ -z "$dir" ]; then
        if [ -f "$root/build/build.ninja" ]; then dir="$root/build"; else dir="$root/build-valgrind"; fi
    fi
    setup "$dir"
    # shellcheck disable=SC2046
    build "$dir" $(test_targets "$dir" +core +models +reliability)
    local vg="valgrind --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite,indirect"
    vg="$vg --show-leak-kinds=definite,indirect --trace-children=yes --quiet"
    meson test -C "$dir" --no-rebuild --print-errorlogs --num-processes "$jobs" \
        --timeout-multiplier 20 --wrap="$vg" --suite core --suite models --suite reliability
    echo "sanitize: valgrind memcheck: no error, no leak"
}

step_tsan() {
    # -O0: the thread tests are small, the instrumented library compiles faster.
    setup "$root/build-tsan" -Db_sanitize=thread -Doptimization=0 -Ddebug=true
    # shellcheck disable=SC2046
    build "$root/build-tsan" $(test_targets "$root/build-tsan" +threads +test_quadrotor_threads)
    TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1" \
        meson test -C "$root/build-tsan" --no-rebuild --print-errorlogs --timeout-multiplier 10 \
        test_threads test_quadrotor_threads
    echo "sanitize: ThreadSanitizer: no race"
}

for s in $steps; do
    start=$SECONDS
    "step_$s"
    echo "sanitize: $s took $((SECONDS - start)) s"
done
