#!/usr/bin/env python3
"""Checks of the built library against its public headers (tests/abi).

  check_library.py exports      INCLUDE_DIR LIBNPGPE.so VERSION_NODE
      The dynamic symbol table defines exactly the NPGPE_API functions of the
      headers, both ways, each a function, each in the version node.
  check_library.py soname       LIBNPGPE.so SONAME
      DT_SONAME is the ABI version, not the release.
  check_library.py header-rules INCLUDE_DIR
      Enumerators carry explicit values (inserting one never renumbers the
      rest), unique within their enum; every public function is npgpe_*;
      a struct defined in a public header starts with its size or version.
  check_library.py static-names LIBNPGPE.a
      Every global symbol the static archive defines is npgpe_* or lives in
      C++ namespace libnpgpe (or is a member of a public opaque type), so that
      linking it statically cannot collide with a user's names.

Tools come from $NM and $READELF (default nm, readelf). Exit 0 pass, 1 fail.
"""

import os
import re
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import header_api  # noqa: E402

NM = os.environ.get('NM', 'nm')
READELF = os.environ.get('READELF', 'readelf')


def run(cmd):
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if p.returncode != 0:
        sys.exit('%s failed (%d):\n%s' % (' '.join(cmd), p.returncode, p.stderr))
    return p.stdout


def fail(problems):
    for p in problems:
        print('FAIL:', p)
    return 1 if problems else 0


def check_exports(include_dir, lib, node):
    api = header_api.load(include_dir)
    declared = set(api.functions)
    exported = {}
    problems = []
    for line in run([NM, '-D', '--defined-only', lib]).splitlines():
        parts = line.split()
        if len(parts) < 2:
            continue
        kind, sym = parts[-2], parts[-1]
        if kind == 'A' and sym == node:
            continue  # the version definition itself
        name, _, version = sym.partition('@')
        version = version.lstrip('@')
        exported[name] = (kind, version)
    for name in sorted(declared - set(exported)):
        f = api.functions[name]
        problems.append('%s declared NPGPE_API at %s but not exported by %s' % (name, f.where(), lib))
    for name in sorted(set(exported) - declared):
        problems.append('%s exported (%s) but declared in no public header: it leaks'
                        % (name, exported[name][0]))
    for name in sorted(set(exported) & declared):
        kind, version = exported[name]
        if kind not in ('T', 't', 'i'):
            problems.append('%s is exported as nm type %r, not as a function' % (name, kind))
        if version != node:
            problems.append('%s has symbol version %r, expected %r (src/npgpe.map)'
                            % (name, version or '(none)', node))
    print('%d functions declared in %s, %d symbols exported'
          % (len(declared), ', '.join(api.headers), len(exported)))
    return fail(problems)


def check_soname(lib, soname):
    out = run([READELF, '-d', lib])
    m = re.search(r'\(SONAME\)\s+Library soname: \[([^\]]+)\]', out)
    if not m:
        return fail(['%s has no DT_SONAME' % lib])
    print('SONAME', m.group(1))
    if m.group(1) != soname:
        return fail(['SONAME is %s, expected %s' % (m.group(1), soname)])
    return 0


def check_header_rules(include_dir):
    api = header_api.load(include_dir)
    problems = []
    for e in api.enums.values():
        seen = {}
        for n, v in e.enumerators:
            if v is None:
                problems.append('%s:%d: enumerator %s of %s has no explicit value'
                                % (e.header, e.line, n, e.name))
            elif v in seen:
                problems.append('%s:%d: %s and %s of %s share the value %d'
                                % (e.header, e.line, seen[v], n, e.name, v))
            else:
                seen[v] = n
    for f in api.functions.values():
        if not f.name.startswith('npgpe_'):
            problems.append('%s: public function %s is not in the npgpe_ namespace'
                            % (f.where(), f.name))
    for name, first, header, line in api.structs:
        words = re.findall(r'\w+', first)
        if not words or words[-1] not in ('size', 'struct_size', 'version'):
            problems.append('%s:%d: public struct %s must start with its size or version '
                            '(first member: %r)' % (header, line, name, first))
    for macro in ('NPGPE_VERSION_MAJOR', 'NPGPE_VERSION_MINOR', 'NPGPE_VERSION_PATCH'):
        if macro not in api.defines:
            problems.append('%s is not defined as an integer in the public headers' % macro)
    print('%d enums, %d functions, %d public structs checked'
          % (len(api.enums), len(api.functions), len(api.structs)))
    return fail(problems)


_MANGLED = re.compile(r'^_Z(?:T[VISTh]|GV|Th[n0-9_]*|Tv[n0-9_]*|TC)?N?[KVr]*(\d+)')


def _owner(sym):
    """The outermost name of a mangled C++ symbol, or None for a C name."""
    m = _MANGLED.match(sym)
    if not m:
        return None if not sym.startswith('_Z') else ''
    n = int(m.group(1))
    return sym[m.end():m.end() + n]


def check_static_names(archive):
    problems = []
    count = 0
    for line in run([NM, '--defined-only', '-g', archive]).splitlines():
        parts = line.split()
        if len(parts) != 3:
            continue
        kind, sym = parts[1], parts[2]
        if kind in ('W', 'V', 'w', 'v', 'u'):
            continue  # weak and unique: template instances, merged by the linker
        count += 1
        if sym.startswith('npgpe_'):
            continue
        owner = _owner(sym)
        if owner is not None and (owner == 'libnpgpe' or owner.startswith('npgpe')):
            continue
        problems.append('%s defines global %s (%s) outside npgpe_ / namespace libnpgpe'
                        % (archive, sym, kind))
    print('%d strong global symbols in %s' % (count, archive))
    return fail(problems)


def main(argv):
    if len(argv) < 2:
        sys.exit(__doc__)
    cmd, args = argv[1], argv[2:]
    if cmd == 'exports' and len(args) == 3:
        return check_exports(*args)
    if cmd == 'soname' and len(args) == 2:
        return check_soname(*args)
    if cmd == 'header-rules' and len(args) == 1:
        return check_header_rules(*args)
    if cmd == 'static-names' and len(args) == 1:
        return check_static_names(*args)
    sys.exit(__doc__)


if __name__ == '__main__':
    sys.exit(main(sys.argv))
