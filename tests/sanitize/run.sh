#!/usr/bin/env bash
# The test suite under the sanitizers and valgrind, each in its own build
# directory under the repository root (git-ignored as /build*/):
#   asan      build-asan/: -fsanitize=address,undefined (no recovery, leak
#             checks on) and the whole meson test suite. Suites that load the
#             library into another program (bindings, ABI, install) run with
#             the ASan runtime preloaded and leak checks off, as those programs
#             are not built with ASan and their own leaks are not ours.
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

step_asan() {
    local flags="-fno-sanitize-recover=all -fno-omit-frame-pointer"
    setup "$root/build-asan" -Db_sanitize=address,undefined -Doptimization=1 -Ddebug=true \
        -Dc_args="$flags" -Dcpp_args="$flags"
    ninja -C "$root/build-asan" >/dev/null
    local asan="detect_leaks=1:allocator_may_return_null=1:detect_stack_use_after_return=1:strict_string_checks=1:check_initialization_order=1"
    local ubsan="print_stacktrace=1:halt_on_error=1"
    ASAN_OPTIONS="$asan" UBSAN_OPTIONS="$ubsan" \
        meson test -C "$root/build-asan" --no-rebuild --print-errorlogs --num-processes "$jobs" \
        --timeout-multiplier 4 --no-suite bindings --no-suite abi --no-suite install
    local libasan
    libasan="$(gcc -print-file-name=libasan.so)"
    LD_PRELOAD="$libasan" ASAN_OPTIONS="detect_leaks=0:verify_asan_link_order=0:allocator_may_return_null=1" \
        UBSAN_OPTIONS="$ubsan" \
        meson test -C "$root/build-asan" --no-rebuild --print-errorlogs --num-processes "$jobs" \
        --timeout-multiplier 4 --suite bindings --suite abi --suite install
    echo "sanitize: AddressSanitizer + UndefinedBehaviorSanitizer: no report"
}

step_valgrind() {
    local dir="${NPGPE_BUILD:-}"
    if [ -z "$dir" ]; then
        if [ -f "$root/build/build.ninja" ]; then dir="$root/build"; else dir="$root/build-valgrind"; fi
    fi
    setup "$dir"
    ninja -C "$dir" >/dev/null
    local vg="valgrind --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite,indirect"
    vg="$vg --show-leak-kinds=definite,indirect --trace-children=yes --quiet"
    meson test -C "$dir" --no-rebuild --print-errorlogs --num-processes "$jobs" \
        --timeout-multiplier 20 --wrap="$vg" --suite core --suite models --suite reliability
    echo "sanitize: valgrind memcheck: no error, no leak"
}

step_tsan() {
    setup "$root/build-tsan" -Db_sanitize=thread -Doptimization=1 -Ddebug=true
    local tests
    tests="$(meson introspect --tests "$root/build-tsan" | /usr/bin/python3 -c '
import json, sys
print(" ".join(t["name"] for t in json.load(sys.stdin) if "threads" in t["name"] or "threads" in t["suite"]))')"
    local targets
    targets="$(meson introspect --tests "$root/build-tsan" | /usr/bin/python3 -c '
import json, os, sys
root = sys.argv[1]
print(" ".join(os.path.relpath(t["cmd"][0], root) for t in json.load(sys.stdin)
               if "threads" in t["name"] or "threads" in t["suite"]))' "$root/build-tsan")"
    # shellcheck disable=SC2086
    ninja -C "$root/build-tsan" $targets >/dev/null
    # shellcheck disable=SC2086
    TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1" \
        meson test -C "$root/build-tsan" --no-rebuild --print-errorlogs --timeout-multiplier 10 $tests
    echo "sanitize: ThreadSanitizer: no race ($tests)"
}

for s in $steps; do
    start=$SECONDS
    "step_$s"
    echo "sanitize: $s took $((SECONDS - start)) s"
done
