#!/usr/bin/env bash
# Cross-builds libnpgpe and its C tests for ARCH with Debian's cross
# toolchain, runs the C test suites under qemu-user, and checks that
# checkpoints and same-seed trajectories are portable between this machine
# and ARCH. Prints one line per suite and one per portability check; exits
# non-zero if any fails.
#
#   bash tests/cross/run.sh arm64|s390x|armhf
#
# Environment: NPGPE_BUILD (native build tree, default build), NPGPE_CROSS_DIR
# (default build-cross/ARCH), NPGPE_CROSS_SUITES (default "core models
# reliability embedded"). The suites left out need what the target lacks:
# abi (libabigail reads the build machine's baseline), install (builds
# consumers natively), bindings (Python and Fortran toolchains of the target),
# mpi (no MPI for the target).
#
# libgsl-dev is not co-installable across architectures in Debian 12 (it ships
# /usr/bin/gsl-config), and installing a foreign libc6 pins the host's to the
# same version, so the target's GSL and cmocka are not installed: their .debs
# are fetched with apt-get download (after dpkg --add-architecture) and
# unpacked into a private sysroot, beside the cross toolchain's own libc.
set -euo pipefail
arch=${1:-}
case "$arch" in
arm64) triplet=aarch64-linux-gnu cpu_family=aarch64 endian=little qemu=qemu-aarch64-static ;;
s390x) triplet=s390x-linux-gnu cpu_family=s390x endian=big qemu=qemu-s390x-static ;;
armhf) triplet=arm-linux-gnueabihf cpu_family=arm endian=little qemu=qemu-arm-static ;;
*)
    echo "usage: $0 arm64|s390x|armhf" >&2
    exit 2
    ;;
esac
cd "$(dirname "$0")/../.."
src=$PWD
start=$SECONDS
source tests/deps.sh
as_root() { if [ "$(id -u)" -eq 0 ]; then "$@"; else sudo "$@"; fi; }

# ---- toolchain and the target's libraries ----------------------------------
npgpe_install_missing "${NPGPE_BUILD_PACKAGES[@]}" "crossbuild-essential-$arch" qemu-user-static
if ! dpkg --print-foreign-architectures | grep -qx "$arch"; then
    as_root dpkg --add-architecture "$arch"
    as_root apt-get update -qq
fi
dir=$(realpath -m "${NPGPE_CROSS_DIR:-build-cross/$arch}")
sysroot=$dir/sysroot
target_debs=(libgsl-dev libgsl27 libgslcblas0 libcmocka-dev libcmocka0)
if [ ! -f "$sysroot/.complete" ]; then
    rm -rf "$dir/debs" "$sysroot"
    mkdir -p "$dir/debs" "$sysroot"
    fetch() { (cd "$dir/debs" && apt-get download -qq "${target_debs[@]/%/:$arch}" 2>/dev/null); }
    fetch || { as_root apt-get update -qq && fetch; }
    for deb in "$dir"/debs/*.deb; do dpkg-deb -x "$deb" "$sysroot"; done
    touch "$sysroot/.complete"
fi
# The .pc files name /usr: point them into the sysroot; Eigen is the build
# machine's (header-only, architecture-independent).
pcdir=$dir/pkgconfig
mkdir -p "$pcdir"
for pc in "$sysroot/usr/lib/$triplet/pkgconfig/"*.pc; do
    sed -e "s|=/usr\$|=$sysroot/usr|" -e "s|\([=LI]\)/usr/|\1$sysroot/usr/|g" "$pc" >"$pcdir/$(basename "$pc")"
done
cp /usr/share/pkgconfig/eigen3.pc "$pcdir/"
runtime_libs=$sysroot/usr/lib/$triplet
# QEMU_LD_PREFIX in the guest's environment serves a child the test execs
# (through binfmt_misc, where registered).
wrapper=("$qemu" -L "/usr/$triplet" -E "LD_LIBRARY_PATH=$runtime_libs" -E "QEMU_LD_PREFIX=/usr/$triplet")
cat >"$dir/cross.ini" <<EOF
[binaries]
c = '$triplet-gcc'
cpp = '$triplet-g++'
ar = '$triplet-ar'
strip = '$triplet-strip'
pkgconfig = 'pkg-config'
exe_wrapper = ['$(IFS="|"; echo "${wrapper[*]}" | sed "s/|/', '/g")']

[properties]
pkg_config_libdir = ['$pcdir']

[host_machine]
system = 'linux'
cpu_family = '$cpu_family'
cpu = '$cpu_family'
endian = '$endian'
EOF
echo "$arch: toolchain and sysroot ready ($((SECONDS - start)) s)"

# ---- build: the library, the suites' programs, the portability program ------
suites=(${NPGPE_CROSS_SUITES:-core models reliability embedded})
t0=$SECONDS
[ -f "$dir/build/build.ninja" ] || rm -rf "$dir/build"
setup=(--cross-file "$dir/cross.ini")
[ -d "$dir/build" ] && setup=(--reconfigure)
meson setup "$dir/build" "${setup[@]}" >"$dir/setup.log" 2>&1 || {
    tail -20 "$dir/setup.log" >&2
    exit 1
}
mapfile -t targets < <(python3 - "$dir/build" "${suites[@]}" <<'EOF'
import json, os, subprocess, sys
build, suites = sys.argv[1], set(sys.argv[2:])
tests = json.loads(subprocess.check_output(["meson", "introspect", "--tests", build]))
for t in tests:
    # A suite of a subproject-less build is 'libnpgpe:<name>'.
    if suites & {s.split(":")[-1] for s in t["suite"]}:
        print(os.path.relpath(t["cmd"][0], build))
print("tests/cross/checkpoint_portability")
EOF
)
ninja -C "$dir/build" -j "${NPGPE_JOBS:-2}" "${targets[@]}" >"$dir/ninja.log" || {
    tail -40 "$dir/ninja.log" >&2
    exit 1
}
echo "$arch: cross-built the library and ${#targets[@]} programs ($((SECONDS - t0)) s)"

# ---- the suites under qemu-user --------------------------------------------
# test_checkpoint re-executes itself to resume in a new process: the kernel
# runs a target binary only where binfmt_misc has qemu registered (Debian's
# qemu-user-static does so under systemd; a container may lack it). Without
# it that test runs on its own, and only its re-executing case may fail, with
# exec's status 127; the portability checks below resume across processes
# (and platforms) anyway.
can_exec=0
grep -qs enabled "/proc/sys/fs/binfmt_misc/qemu-$cpu_family" && can_exec=1
status=0
for suite in "${suites[@]}"; do
    t0=$SECONDS
    log=$dir/test-$suite.log
    mapfile -t names < <(meson introspect --tests "$dir/build" | python3 -c '
import json, sys
s = sys.argv[1]
for t in json.load(sys.stdin):
    if s in {x.split(":")[-1] for x in t["suite"]}:
        print(t["name"])' "$suite")
    alone=()
    if [ $can_exec = 0 ] && printf '%s\n' "${names[@]}" | grep -qx test_checkpoint; then
        alone=(test_checkpoint)
        mapfile -t names < <(printf '%s\n' "${names[@]}" | grep -vx test_checkpoint)
    fi
    if meson test -C "$dir/build" --no-rebuild "${names[@]}" --num-processes 2 \
        --timeout-multiplier 10 --print-errorlogs >"$log" 2>&1; then
        verdict=passed
    else
        verdict=FAILED
        status=1
    fi
    counts=$(awk '/^(Ok|Fail|Skipped|Timeout):/ {printf "%s%s %s", sep, $2, tolower($1); sep=", "}' "$log" |
        sed 's/://g')
    echo "$arch suite $suite: $verdict ($counts; $((SECONDS - t0)) s)"
    [ "$verdict" = passed ] || grep -E '^ *[0-9]+/[0-9]+ .*(FAIL|TIMEOUT)' "$log" >&2 || true
    for t in "${alone[@]}"; do
        out=$dir/test-$t.log
        "${wrapper[@]}" "$dir/build/tests/reliability/$t" >"$out" 2>&1 || true
        failed=$(sed -n 's/^\[  FAILED  \] \(test_[a-z_]*\)$/\1/p' "$out" | sort -u)
        passed=$(grep -c '^\[       OK \]' "$out" || true)
        if [ "$failed" = test_resumed_run_continues_bit_identically_in_a_new_process ] &&
            grep -q 'the resuming process failed (status 32512)' "$out"; then
            echo "$arch   $t: $passed cases passed; the one that re-executes itself cannot" \
                "exec a $arch binary without binfmt_misc here (resume across processes: see below)"
        else
            echo "$arch   $t: FAILED (see $out)"
            status=1
        fi
    done
done

# ---- portability against this machine --------------------------------------
t0=$SECONDS
native_build=${NPGPE_BUILD:-build}
[ -f "$native_build/build.ninja" ] || meson setup "$native_build" >/dev/null
ninja -C "$native_build" -j "${NPGPE_JOBS:-2}" tests/cross/checkpoint_portability >/dev/null
native=("$native_build/tests/cross/checkpoint_portability")
target=("${wrapper[@]}" "$dir/build/tests/cross/checkpoint_portability")
here=$(uname -m)
work=$dir/portability
rm -rf "$work"
mkdir -p "$work/from-native" "$work/from-target"

# Compares two traces run by run (a save or resume prints every run in turn);
# on a difference prints the first differing lines.
same() {
    if cmp -s <(sort -s -k1,1 "$1") <(sort -s -k1,1 "$2"); then return 0; fi
    diff <(sort -s -k1,1 "$1") <(sort -s -k1,1 "$2") | sed -n '2p;4p' | cut -c1-160 >&2
    return 1
}
same_bytes() { diff -rq "$1" "$2" >&2; }
check() {
    if "$@"; then echo "$arch $label: yes"; else
        echo "$arch $label: NO"
        status=1
    fi
}

"${native[@]}" full >"$work/native.full"
"${target[@]}" full >"$work/target.full" || true
samples=$(grep -c ' theta ' "$work/native.full")
steps=$(grep -c ' mu ' "$work/native.full")
label="same-seed trajectory identical to $here ($samples samples, $steps means)"
check same "$work/native.full" "$work/target.full"

"${native[@]}" save "$work/from-native" >"$work/native.before"
"${target[@]}" resume "$work/from-native" >"$work/target.after" || true
cat "$work/native.before" "$work/target.after" >"$work/native-then-target"
label="checkpoint from $here: resumed bit-identically"
check same "$work/native.full" "$work/native-then-target"

"${target[@]}" save "$work/from-target" >"$work/target.before" || true
"${native[@]}" resume "$work/from-target" >"$work/native.after" || true
cat "$work/target.before" "$work/native.after" >"$work/target-then-native"
label="checkpoint to $here: resumed bit-identically"
check same "$work/native.full" "$work/target-then-native"

label="checkpoint bytes identical to $here's ($(ls "$work/from-native" | wc -l) blobs)"
check same_bytes "$work/from-native" "$work/from-target"
echo "$arch: portability checks ($((SECONDS - t0)) s); total $((SECONDS - start)) s"
exit $status
