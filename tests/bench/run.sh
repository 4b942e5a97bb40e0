#!/bin/sh
# The whole libnpgpe benchmark: builds what is missing, runs bench_optimizer
# (the optimizer against its floors, peak RSS, the models) and
# python_alternative.py (SciPy's quadrotor and a vectorized numpy Table I),
# and prints one Markdown table. See tests/bench/RESULTS.md.
#
#   tests/bench/run.sh [--quick | --full] [BUILD_DIR]     (BUILD_DIR default: build)
#
#   --quick   a minute or so: short timing budgets, one SciPy flight, Table I
#             at 2 runs for N in {100, 1000}
#   (default) about 5 minutes: three SciPy flights, Table I at 10 runs for
#             N in {100, 1000, 10000}, all five columns of npgpe-table1
#   --full    Table I at the paper's 100 runs for all six N, in C and in
#             numpy (long: an hour or more on two cores)
#
# Times are CPU seconds of the measuring thread (set BENCH_CLOCK=wall for wall
# time in bench_optimizer); every figure is also given as a ratio measured in
# the same run.
set -eu

here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
mode=default
build=$root/build
for a in "$@"; do
    case $a in
    --quick) mode=quick ;;
    --full) mode=full ;;
    -h | --help) sed -n '2,20p' "$0"; exit 0 ;;
    -*) echo "run.sh: unknown option $a" >&2; exit 2 ;;
    *) build=$a ;;
    esac
done

py=/usr/bin/python3 # Debian's, with numpy and scipy (a pyenv python3 on PATH may lack them)
if [ ! -f "$build/build.ninja" ]; then
    meson setup "$build" "$root" >&2
fi
meson compile -C "$build" bench_optimizer >&2

lib=$build/src/libnpgpe.so.1
bench=$build/tests/bench/bench_optimizer
case $mode in
quick) bench_args=--quick; py_args="--flights 1 --runs 2 --sizes 100,1000" ;;
full) bench_args=; py_args="--flights 5 --runs 100 --sizes 100,500,1000,5000,10000,20000" ;;
*) bench_args=; py_args="--flights 3 --runs 10 --sizes 100,1000,10000" ;;
esac

echo "| measure | libnpgpe | floor or Python alternative | ratio | target |"
echo "|---|---|---|---|---|"
"$py" - "$build" "$lib" <<'EOF'
import ctypes, json, os, platform, subprocess, sys
build, lib = sys.argv[1], sys.argv[2]
model = "?"
for line in subprocess.run(["lscpu"], capture_output=True, text=True).stdout.splitlines():
    if line.startswith("Model name:"):
        model = line.split(":", 1)[1].strip()
cores = subprocess.run(["nproc"], capture_output=True, text=True).stdout.strip()
opts = {o["name"]: o["value"] for o in json.loads(subprocess.run(
    ["meson", "introspect", "--buildoptions", build], capture_output=True, text=True).stdout)}
cmds = json.load(open(os.path.join(build, "compile_commands.json")))
flags, cxx = "?", "c++"
for c in cmds:
    if c["file"].endswith("src/core/engine.cpp"):
        words = c["command"].split()
        cxx = words[0]
        flags = " ".join(f for f in words if f.startswith(("-O", "-march", "-mtune", "-f", "-DNDEBUG", "-DEIGEN", "-g"))
                         and not f.startswith(("-fdiagnostics", "-fPIC", "-fvisibility")))
cxx = subprocess.run([cxx, "--version"], capture_output=True, text=True).stdout.splitlines()[0]
v = ctypes.CDLL(lib)
v.npgpe_version_string.restype = ctypes.c_char_p
row = lambda m, x: print(f"| {m} | {x} | | | |")
row("machine", f"{model}, {cores} cores, {platform.system()} {platform.release()}")
row("compiler and flags of the core", f"{cxx}; buildtype {opts.get('buildtype')}: {flags}")
row("library version", v.npgpe_version_string().decode())
row("clock", "CPU time of the measuring thread" if os.environ.get("BENCH_CLOCK") != "wall" else "wall")
EOF
# shellcheck disable=SC2086
"$bench" $bench_args
# A current numpy runs slower under these two; see tests/bench/RESULTS.md.
# shellcheck disable=SC2086
env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1 \
    "$py" "$here/python_alternative.py" --lib "$lib" --bench "$bench" $py_args
