#!/bin/sh
# Regenerates the ABI baseline tests/abi/<SONAME>.abi (abidw XML) from a
# build of this source tree, with the options the abidiff test uses.
#
#   tests/abi/update-baseline.sh [BUILD_DIR]
#
# Without BUILD_DIR a temporary build is configured and removed afterwards.
# Run it when a release is tagged, after `meson test --suite abi` has shown
# that the changes since the last baseline are additions only; commit the
# result with the release. Never run it to silence a failing abidiff test on
# a released interface: an incompatible change needs a new SONAME (abi_version
# in meson.build), and then this script writes that SONAME's first baseline.
set -eu

here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../.." && pwd)
py=/usr/bin/python3
[ -x "$py" ] || py=python3

if [ $# -ge 1 ]; then
    build=$1
    [ -f "$build/build.ninja" ] || meson setup "$build" "$src"
else
    build=$(mktemp -d "${TMPDIR:-/tmp}/npgpe-baseline.XXXXXX")
    trap 'rm -rf "$build"' EXIT INT TERM
    meson setup "$build" "$src" >/dev/null
fi
meson compile -C "$build" src/npgpe:shared_library >/dev/null

lib="$build/src/libnpgpe.so"
soname=$(readelf -d "$lib" | sed -n 's/.*(SONAME).*\[\(.*\)\]/\1/p')
[ -n "$soname" ] || { echo "error: $lib has no SONAME" >&2; exit 1; }
out="$here/$soname.abi"

new="$build/$soname.abi.new"
"$py" "$here/abi_check.py" dump "$lib" "$src/include" "$new"
if [ -f "$out" ]; then
    echo "Changes from the previous baseline:"
    abidiff "$out" "$new" || true
fi
mv "$new" "$out"
echo "wrote $out"
