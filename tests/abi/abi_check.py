#!/usr/bin/env python3
"""The ABI gate: libabigail's view of libnpgpe against the committed baseline.

  abi_check.py dump  LIB INCLUDE_DIR OUT.abi
      Writes the ABI of LIB (abidw XML, public types only) to OUT.abi. This is
      what tests/abi/update-baseline.sh runs.
  abi_check.py check LIB INCLUDE_DIR BASELINE_DIR
      Compares LIB with BASELINE_DIR/<its SONAME>.abi. Passes when nothing
      changed or when the only changes are additions (new functions, new
      enumerators); fails on anything else: a removed function, a changed
      parameter or return type, a renumbered enumerator, a changed SONAME.
  abi_check.py selftest CC...
      Builds pairs of small libraries with the C compiler CC and checks that
      the gate gives the expected verdict for each kind of change, so that a
      libabigail upgrade that changes its exit codes cannot silently open it.

abidiff's exit status is a bit set: 1 error, 2 usage error, 4 the ABI
changed, 8 the change is incompatible. libabigail sets 8 only for removed
symbols; a parameter whose type changed is reported with 4 alone. Our policy
(docs/abi.md) allows additions only, so 4 is accepted only when the
same comparison without added symbols (--no-added-syms) reports nothing.

Exit 0 pass, 1 fail, 77 skip (tools missing, or a baseline for another
architecture). Tools from $ABIDW, $ABIDIFF, $READELF.
"""

import os
import re
import shutil
import subprocess
import sys
import tempfile

ABIDW = os.environ.get('ABIDW', 'abidw')
ABIDIFF = os.environ.get('ABIDIFF', 'abidiff')
READELF = os.environ.get('READELF', 'readelf')
SKIP = 77

ABIDIFF_ERROR, ABIDIFF_USAGE_ERROR, ABIDIFF_ABI_CHANGE, ABIDIFF_ABI_INCOMPATIBLE_CHANGE = 1, 2, 4, 8


def _run(cmd):
    return subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def soname(lib):
    p = _run([READELF, '-d', lib])
    m = re.search(r'\(SONAME\)\s+Library soname: \[([^\]]+)\]', p.stdout)
    return m.group(1) if m else None


def dump(lib, include_dir, out):
    """abidw of lib, restricted to what the public headers declare.

    --headers-dir with --drop-private-types turns a struct defined outside
    include/ (struct npgpe, whose layout is the engine's business) into a
    declaration-only opaque type, so that the engine may change freely.
    Locations and build paths are left out so that the baseline does not
    depend on where it was built.
    """
    cmd = [ABIDW, '--headers-dir', include_dir, '--drop-private-types',
           '--exported-interfaces-only', '--no-corpus-path', '--no-comp-dir-path',
           '--no-show-locs', '--type-id-style', 'hash', lib]
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if p.returncode != 0:
        raise RuntimeError('%s failed (%d): %s' % (' '.join(cmd), p.returncode, p.stderr))
    xml = p.stdout
    # abi-instr paths are relative to the build directory: keep them from the
    # source tree's top down (src/capi/npgpe.cpp).
    xml = re.sub(r"(<abi-instr [^>]*path=')(?:[^']*/)?(src/[^']*)'", r"\1\2'", xml)
    with open(out, 'w', encoding='utf-8') as f:
        f.write(xml)
    return xml


def undescribed_functions(xml):
    """Exported function symbols without a declaration (no DWARF for them)."""
    symbols = set(re.findall(r"<elf-symbol name='([^']+)'[^>]*type='func-type'", xml))
    described = set(re.findall(r"<function-decl name='[^']*' mangled-name='([^']+)'", xml))
    described |= set(re.findall(r"<function-decl name='([^']+)'[^>]*elf-symbol-id=", xml))
    return sorted(symbols - described)


def architecture(xml):
    m = re.search(r"<abi-corpus [^>]*architecture='([^']*)'", xml)
    return m.group(1) if m else None


def verdict(baseline, current):
    """(ok, report) for current.abi against baseline.abi."""
    full = _run([ABIDIFF, baseline, current])
    rc = full.returncode
    if rc & (ABIDIFF_ERROR | ABIDIFF_USAGE_ERROR):
        return False, 'abidiff could not compare (exit %d):\n%s' % (rc, full.stdout)
    if rc & ABIDIFF_ABI_INCOMPATIBLE_CHANGE:
        return False, 'incompatible ABI change (abidiff exit %d):\n%s' % (rc, full.stdout)
    if rc & ABIDIFF_ABI_CHANGE:
        rest = _run([ABIDIFF, '--no-added-syms', baseline, current])
        if rest.returncode & (ABIDIFF_ERROR | ABIDIFF_USAGE_ERROR):
            return False, 'abidiff --no-added-syms failed (exit %d):\n%s' % (
                rest.returncode, rest.stdout)
        if rest.returncode != 0:
            return False, ('ABI change other than additions (abidiff exit %d; without added '
                           'symbols still %d):\n%s' % (rc, rest.returncode, rest.stdout))
        return True, 'additions only (compatible):\n' + full.stdout
    return True, 'no ABI change'


def check(lib, include_dir, baseline_dir):
    for tool in (ABIDW, ABIDIFF, READELF):
        if not shutil.which(tool):
            print('SKIP: %s not found (Debian: apt-get install abigail-tools binutils)' % tool)
            return SKIP
    name = soname(lib)
    if not name:
        print('FAIL: %s has no SONAME' % lib)
        return 1
    baseline = os.path.join(baseline_dir, name + '.abi')
    if not os.path.exists(baseline):
        print('FAIL: no baseline %s for SONAME %s. A new SONAME is a new ABI: create its '
              'baseline with tests/abi/update-baseline.sh when it is released.' % (baseline, name))
        return 1
    base_xml = open(baseline, encoding='utf-8').read()
    with tempfile.TemporaryDirectory(prefix='npgpe-abi-') as tmp:
        current = os.path.join(tmp, name + '.abi')
        xml = dump(lib, include_dir, current)
        if architecture(xml) != architecture(base_xml):
            print('SKIP: baseline is for %s, this build is %s'
                  % (architecture(base_xml), architecture(xml)))
            return SKIP
        missing = undescribed_functions(xml)
        if missing:
            print('FAIL: no DWARF for exported %s: abidiff would compare names only. The C API '
                  'sources must be compiled with -g (src/meson.build).' % ', '.join(missing))
            return 1
        ok, report = verdict(baseline, current)
    print('%s against %s: %s' % (lib, baseline, report))
    if not ok:
        print('If no release has shipped the baseline interface yet, regenerate it with '
              'tests/abi/update-baseline.sh. Once released, an incompatible change needs a new '
              'SONAME (abi_version in meson.build); see docs/abi.md.')
    return 0 if ok else 1


# ---- self-test --------------------------------------------------------------

_BASE_H = '''typedef struct t_handle t_handle;
typedef enum { T_OK = 0, T_EINVAL = -1, T_ESTATE = -2 } t_status;
t_status t_create(t_handle **out, int n, const double *x);
double t_value(const t_handle *h);
'''
_BASE_C = '''#include <stdlib.h>
#include "t.h"
struct t_handle { int n; };
t_status t_create(t_handle **out, int n, const double *x)
{ (void)x; *out = malloc(sizeof **out); (*out)->n = n; return T_OK; }
double t_value(const t_handle *h) { return h->n; }
'''
# name: (header, source, the gate should pass)
_CASES = {
    'unchanged': (_BASE_H, _BASE_C, True),
    'function added': (_BASE_H + 'int t_added(int a);\n',
                       _BASE_C + 'int t_added(int a) { return a; }\n', True),
    'enumerator added': (_BASE_H.replace('T_ESTATE = -2', 'T_ESTATE = -2, T_ENEW = -3'),
                         _BASE_C, True),
    'enumerator inserted': (_BASE_H.replace('T_OK = 0,', 'T_OK = 0, T_EFIRST = -7,'),
                            _BASE_C, True),
    'opaque struct grew': (_BASE_H, _BASE_C.replace('{ int n; }', '{ int n; double big[64]; }'),
                           True),
    'function removed': (_BASE_H.replace('double t_value(const t_handle *h);\n', ''),
                         _BASE_C.replace('double t_value(const t_handle *h) { return h->n; }\n',
                                         ''), False),
    'parameter type changed': (_BASE_H.replace('int n, const', 'long n, const'),
                               _BASE_C.replace('int n, const', 'long n, const'), False),
    'return type changed': (_BASE_H.replace('double t_value', 'float t_value'),
                            _BASE_C.replace('double t_value', 'float t_value'), False),
    'parameter added': (_BASE_H.replace('const double *x);', 'const double *x, int flags);'),
                        _BASE_C.replace('const double *x)\n', 'const double *x, int flags)\n')
                        .replace('(void)x;', '(void)x; (void)flags;'), False),
    'enumerator renumbered': (_BASE_H.replace('T_ESTATE = -2', 'T_ESTATE = -3'), _BASE_C, False),
}


def _build(cc, tmp, name, header, source, soname_, debug=True):
    d = os.path.join(tmp, name.replace(' ', '_'))
    os.makedirs(os.path.join(d, 'include'))
    with open(os.path.join(d, 'include', 't.h'), 'w') as f:
        f.write(header)
    with open(os.path.join(d, 't.c'), 'w') as f:
        f.write(source)
    with open(os.path.join(d, 't.map'), 'w') as f:
        f.write('T_1 { global: t_*; local: *; };\n')
    lib = os.path.join(d, 'libt.so')
    p = _run(cc + (['-g'] if debug else []) + ['-O2', '-fPIC', '-shared', '-I' + os.path.join(d, 'include'),
                   '-Wl,--version-script=' + os.path.join(d, 't.map'),
                   '-Wl,-soname,' + soname_, '-o', lib, os.path.join(d, 't.c')])
    if p.returncode != 0:
        raise RuntimeError('cannot build the %s library:\n%s' % (name, p.stdout))
    return lib, os.path.join(d, 'include')


def selftest(cc):
    for tool in (ABIDW, ABIDIFF):
        if not shutil.which(tool):
            print('SKIP: %s not found (Debian: apt-get install abigail-tools)' % tool)
            return SKIP
    failures = 0
    with tempfile.TemporaryDirectory(prefix='npgpe-abi-selftest-') as tmp:
        lib, inc = _build(cc, tmp, 'baseline', _BASE_H, _BASE_C, 'libt.so.1')
        baseline = os.path.join(tmp, 'baseline.abi')
        dump(lib, inc, baseline)
        cases = dict(_CASES)
        cases['SONAME changed'] = (_BASE_H, _BASE_C, False)
        for name, (header, source, expect) in cases.items():
            so = 'libt.so.2' if name == 'SONAME changed' else 'libt.so.1'
            lib, inc = _build(cc, tmp, name, header, source, so)
            current = os.path.join(tmp, name.replace(' ', '_') + '.abi')
            dump(lib, inc, current)
            ok, report = verdict(baseline, current)
            good = ok == expect
            failures += not good
            print('%-24s gate %-6s expected %-6s %s' % (name, 'passes' if ok else 'fails',
                                                        'pass' if expect else 'fail',
                                                        'ok' if good else 'WRONG'))
            if not good:
                print(report)
        # Without DWARF abidiff sees symbol names only and passes any signature
        # change: the gate must refuse such a library instead.
        lib, inc = _build(cc, tmp, 'no debug info', _BASE_H, _BASE_C, 'libt.so.1', debug=False)
        missing = undescribed_functions(dump(lib, inc, os.path.join(tmp, 'nodebug.abi')))
        good = missing == ['t_create', 't_value']
        failures += not good
        print('%-24s gate %-6s expected %-6s %s' % ('no debug info', 'fails' if missing else
                                                    'passes', 'fail', 'ok' if good else 'WRONG'))
    return 1 if failures else 0


def main(argv):
    if len(argv) >= 2 and argv[1] == 'selftest' and len(argv) > 2:
        return selftest(argv[2:])
    if len(argv) == 5 and argv[1] == 'dump':
        xml = dump(argv[2], argv[3], argv[4])
        missing = undescribed_functions(xml)
        if missing:
            print('error: no DWARF for %s' % ', '.join(missing), file=sys.stderr)
            return 1
        return 0
    if len(argv) == 5 and argv[1] == 'check':
        return check(argv[2], argv[3], argv[4])
    print(__doc__, file=sys.stderr)
    return 2


if __name__ == '__main__':
    sys.exit(main(sys.argv))
