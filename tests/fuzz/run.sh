#!/usr/bin/env bash
# Builds the two libFuzzer targets with clang -fsanitize=fuzzer,address,undefined
# into build-fuzz/ and runs each for FUZZ_SECONDS (default 60) seconds, both at
# once. Fails on any finding (crash, sanitizer report, leak, timeout, OOM), and
# prints the executions per second and in total of each.
#   FUZZ_SECONDS=3600 tests/fuzz/run.sh      # longer
#   FUZZ_JOBS=1 tests/fuzz/run.sh            # one after the other
# A finding leaves its input in build-fuzz/artifacts/; replay it with
#   build-fuzz/fuzz_api build-fuzz/artifacts/crash-...
# and, once fixed, keep it in tests/fuzz/corpus/<target>/ where
# fuzz_replay_<target> of the normal test suite replays it.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
build="$root/build-fuzz"
seconds="${FUZZ_SECONDS:-60}"
jobs="${FUZZ_JOBS:-2}"
cd "$root"

for tool in clang clang++; do
    command -v "$tool" >/dev/null || { echo "fuzz: $tool is missing (apt-get install clang libclang-rt-14-dev)" >&2; exit 1; }
done

flags="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g"
if [ ! -f "$build/build.ninja" ]; then
    CC=clang CXX=clang++ meson setup "$build" --buildtype=debugoptimized -Db_lundef=false \
        -Dc_args="$flags -fsanitize=fuzzer-no-link" -Dcpp_args="$flags -fsanitize=fuzzer-no-link" \
        -Dc_link_args="$flags" -Dcpp_link_args="$flags" >"$build.setup.log" 2>&1 \
        || { cat "$build.setup.log" >&2; exit 1; }
fi
ninja -C "$build" src/libnpgpe.a >/dev/null

for t in api load; do
    clang $flags -fsanitize=fuzzer -O1 -I"$root/include" -c "$root/tests/fuzz/fuzz_$t.c" -o "$build/fuzz_$t.o"
    clang++ $flags -fsanitize=fuzzer "$build/fuzz_$t.o" "$build/src/libnpgpe.a" \
        $(pkg-config --libs gsl) -lm -o "$build/fuzz_$t"
done

mkdir -p "$build/artifacts"
export ASAN_OPTIONS="detect_leaks=1:allocator_may_return_null=1:abort_on_error=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
run_one() {
    local t="$1" max_len="$2"
    local work="$build/corpus-$t"
    mkdir -p "$work"
    "$build/fuzz_$t" "$work" "$root/tests/fuzz/corpus/$t" \
        -max_total_time="$seconds" -max_len="$max_len" -timeout=10 -rss_limit_mb=2048 \
        -print_final_stats=1 -artifact_prefix="$build/artifacts/$t-" >"$build/fuzz_$t.log" 2>&1
}
status=0
if [ "$jobs" -ge 2 ]; then
    run_one api 4096 & pid_api=$!
    run_one load 16384 & pid_load=$!
    wait $pid_api || status=1
    wait $pid_load || status=1
else
    run_one api 4096 || status=1
    run_one load 16384 || status=1
fi

for t in api load; do
    log="$build/fuzz_$t.log"
    execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
    rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
    cov=$(grep -Eo 'cov: [0-9]+' "$log" | tail -1 || true)
    echo "fuzz_$t: ${execs:-?} executions in ${seconds} s, ${rate:-?} exec/s, ${cov:-cov: ?}"
done
if [ "$status" -ne 0 ] || ls "$build/artifacts/" 2>/dev/null | grep -q .; then
    echo "fuzz: FINDING — see the logs and inputs below" >&2
    for t in api load; do
        # The report from its first line on: the signal, the stack, the input.
        sed -n '/ERROR: \|runtime error\|==[0-9]*==.*deadly signal/,$p' "$build/fuzz_$t.log" | head -60 >&2 || true
    done
    ls -l "$build/artifacts/" >&2 || true
    for f in "$build/artifacts/"*; do
        [ -f "$f" ] || continue
        echo "fuzz: $(basename "$f") as base64 (decode with base64 -d into a file, replay as above):" >&2
        base64 -w 76 "$f" >&2
    done
    exit 1
fi
echo "fuzz: no finding"
