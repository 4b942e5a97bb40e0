#!/usr/bin/env bash
# Episodes to reach the target, median [IQR] over the seeds, for the paper's
# N-PGPE, each Newton option of libnpgpe and their combinations, beside CMA-ES
# (Debian's python3-cmaes) on the same problems in the same run; one Markdown
# table on stdout. Arguments go to both programs (--seeds N, --problems ...,
# --quad-target R, --quad-budget E).
set -euo pipefail
cd "$(dirname "$0")/../.."
source tests/deps.sh
npgpe_install_missing "${NPGPE_BUILD_PACKAGES[@]}" python3-numpy python3-cmaes
[ -d build ] || meson setup build >/dev/null
ninja -C build tests/bench/bench_sample_efficiency >/dev/null
rows=$(mktemp)
trap 'rm -f "$rows"' EXIT
./build/tests/bench/bench_sample_efficiency "$@" >>"$rows"
/usr/bin/python3 tests/bench/cmaes_alternative.py build/src/libnpgpe.so "$@" >>"$rows"
/usr/bin/python3 - "$rows" <<'PY'
import sys
rows = [l.rstrip("\n").split("\t") for l in open(sys.argv[1]) if l.strip()]
problems = list(dict.fromkeys(r[0] for r in rows))
methods = list(dict.fromkeys(r[1] for r in rows))
cell = {(r[0], r[1]): r[2:] for r in rows}
def fmt(c):
    if c is None:
        return "-"
    med, q1, q3, ok = c
    if med == "inf":
        return "did not converge (%s)" % ok
    return "%s [%s, %s] (%s)" % (med, q1, q3, ok)
print("| method | " + " | ".join(problems) + " |")
print("|---|" + "---|" * len(problems))
for m in methods:
    print("| %s | %s |" % (m, " | ".join(fmt(cell.get((p, m))) for p in problems)))
PY
