#!/usr/bin/env bash
# The embedded numbers of docs/embedded.md: per-call latency and stack depth
# (npgpe-latency), the largest stack frames of the core (-fstack-usage), and
# the object code of the core in the static library, here and in each
# cross-built tree of tests/cross/run.sh that exists.
#
#   bash tests/latency/run.sh [npgpe-latency options, e.g. --fifo]
#
# NPGPE_BUILD: the build tree (default build).
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${NPGPE_BUILD:-build}
[ -f "$build/build.ninja" ] || meson setup "$build" >/dev/null
ninja -C "$build" -j "${NPGPE_JOBS:-2}" tests/latency/npgpe-latency src/libnpgpe.a \
    tests/latency/libnpgpe_core_stack_usage.a >/dev/null

# text + data + bss of the core's objects (src/core/*.cpp) in libnpgpe.a.
core_size() { # SIZE-PROGRAM ARCHIVE
    "$1" "$2" | awk '$6 ~ /^core_/ { t += $1; d += $2; b += $3; n++ }
        END { printf "%d | %d | %d | %d", n, t, d, b }'
}
echo "## Object code of the core (src/core) in libnpgpe.a"
echo
echo "| target | objects | text (bytes) | data | bss |"
echo "|---|---|---|---|---|"
echo "| $(uname -m) | $(core_size size "$build/src/libnpgpe.a") |"
for tree in build-cross/*/build; do
    [ -f "$tree/src/libnpgpe.a" ] || continue
    triplet=$(sed -n "s/^c = '\(.*\)-gcc'$/\1/p" "$tree/../cross.ini")
    echo "| $triplet | $(core_size "$triplet-size" "$tree/src/libnpgpe.a") |"
done
echo

echo "## Largest stack frames of the core (-fstack-usage, $(uname -m))"
echo
echo "| bytes | kind | function | at |"
echo "|---|---|---|---|"
find "$build/tests/latency" -name '*.su' -exec cat {} + | sort -t$'\t' -k2,2nr | awk -F'\t' '
    { split($1, at, ":"); sub(/^.*\//, "", at[1]); f = $1; sub(/^[^:]*:[0-9]+:[0-9]+:/, "", f)
      sub(/\(.*/, "", f); sub(/<.*/, "", f); n = split(f, w, " "); name = n ? w[n] : "?"
      if (name == "" || name == ")") name = "?"
      if (!seen[name at[1]]++ && shown++ < 8) printf "| %s | %s | `%s` | %s:%s |\n", $2, $3, name, at[1], at[2] }'
echo

echo "## Latency and stack depth per call ($(uname -m), $(nproc) cores)"
echo
# Every symbol bound at start, GSL's own calls included: a lazily bound first
# call runs the dynamic linker's resolver, whose stack is not the library's.
LD_BIND_NOW=1 "$build/tests/latency/npgpe-latency" "$@"
