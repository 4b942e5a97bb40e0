#!/usr/bin/env bash
# The main job: builds libnpgpe and runs the quick settings of the paper's
# three experiments (Table I, Figure 2, Table II), leaving their Markdown
# tables, CSV files and PNG plots in one folder.
#
#   bash examples/run-demo.sh [OUT_DIR]      (default out/demo, from the repo root)
#
# Installs what is missing with apt-get first (Debian/Ubuntu). Extra flags for
# the programs can be passed in NPGPE_DEMO_FLAGS, e.g. NPGPE_DEMO_FLAGS="--seed 7".
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
out=${1:-out/demo}

source tests/deps.sh
npgpe_install_missing "${NPGPE_BUILD_PACKAGES[@]}" python3-matplotlib

if [ ! -f build/build.ninja ]; then
    meson setup build
fi
ninja -C build

mkdir -p "$out"
# The Debian interpreter has python3-matplotlib, whatever python3 is first on PATH.
export NPGPE_PYTHON=${NPGPE_PYTHON:-/usr/bin/python3}
start=$SECONDS
for program in table1 figure2 table2; do
    echo "run-demo: npgpe-$program --quick --out $out" >&2
    # shellcheck disable=SC2086
    build/examples/paper/npgpe-$program --quick --out "$out" ${NPGPE_DEMO_FLAGS:-}
    echo
done
echo "run-demo: done in $((SECONDS - start)) s; tables, CSVs and plots are in $out:" >&2
ls -1 "$out" >&2
