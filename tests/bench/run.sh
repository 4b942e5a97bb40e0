#!/bin/sh
# The whole libnpgpe benchmark: builds what is missing, runs bench_optimizer
# (the optimizer against its floors, the Newton step at d = 1000, peak RSS,
# the models), bench_flight (a quadrotor flight against its right-hand side),
# python_alternative.py (SciPy's quadrotor and a vectorized numpy Table I),
# examples/parallel_quadrotor (threads) and examples/mpi (1 and 2 ranks), and
# prints one Markdown table. See tests/bench/RESULTS.md.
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
meson compile -C "$build" bench_optimizer bench_flight parallel_quadrotor >&2
mpi_exe=$build/examples/mpi/mpi_quadrotor
if grep -q mpi_quadrotor "$build/build.ninja"; then
    meson compile -C "$build" mpi_quadrotor >&2
fi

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
# shellcheck disable=SC2086
"$build/tests/bench/bench_flight" $bench_args
# A current numpy runs slower under these two; see tests/bench/RESULTS.md.
# shellcheck disable=SC2086
env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1 \
    "$py" "$here/python_alternative.py" --lib "$lib" --bench "$bench" $py_args

# Quadrotor batches on all cores, and over MPI ranks (wall time: the machine's
# other load counts here, see the load average).
threads=$(nproc)
"$build/examples/parallel_quadrotor" --threads "$threads" --batch 64 --iterations 2 | awk -F '\t' '/^summary/ {
    printf "| quadrotor batch of 64 flown on %d threads vs 1 (parallel_quadrotor), wall s; load average %s | %.3f | %.3f on 1 thread | %.2fx speed-up (CPU split %.2fx) | %s |\n", $2, $8, $4, $3, $5, $6, $7 ? "same mu trajectory" : "TRAJECTORY DIFFERS" }'
if [ -x "$mpi_exe" ] && command -v mpirun >/dev/null 2>&1; then
    export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
    for np in 1 2; do
        mpirun --oversubscribe -np $np "$mpi_exe" --batch 64 --iterations 2 | awk '/^summary/'
    done | awk -F '\t' '
        { wall[$2] = $5; opt[$2] = $6; sc[$2] = $7; ga[$2] = $8; fmax[$2] = $9; fmean[$2] = $10; b = $3 }
        END {
            printf "| MPI: N-PGPE iteration, batch %d, 1 vs 2 ranks, wall s (rank 0 at 2 ranks: optimizer %.6f, scatter %.6f, gather+wait %.4f; flying max %.4f mean %.4f) | %.4f | %.4f at 1 rank | %.2fx speed-up | |\n", b, opt[2], sc[2], ga[2], fmax[2], fmean[2], wall[2], wall[1], wall[1] / wall[2] }'
fi
