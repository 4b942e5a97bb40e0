#!/usr/bin/env python3
"""The release number is defined once, as meson.build's project version; every
other file that states it must agree:

  check_version.py VERSION SOURCE_ROOT

include/npgpe.h (NPGPE_VERSION_MAJOR/MINOR/PATCH), bindings/python/pyproject.toml,
bindings/julia/NPGPE.jl/Project.toml, and CHANGELOG.md, which must have a
section for it. (The Fortran module's NPGPE_VERSION_* are written from the
header at build time.) Exit 1 naming each file that disagrees.
"""

import os
import re
import sys


def read(root, path):
    with open(os.path.join(root, path)) as f:
        return f.read()


def triple(text, pattern):
    parts = []
    for part in ('MAJOR', 'MINOR', 'PATCH'):
        m = re.search(pattern % part, text)
        parts.append(m.group(1) if m else '?')
    return '.'.join(parts)


def main(argv):
    if len(argv) != 2:
        sys.exit(__doc__)
    version, root = argv
    found = {
        'include/npgpe.h': triple(read(root, 'include/npgpe.h'),
                                  r'#define\s+NPGPE_VERSION_%s\s+(\d+)'),
    }
    for path in ('bindings/python/pyproject.toml', 'bindings/julia/NPGPE.jl/Project.toml'):
        m = re.search(r'(?m)^version\s*=\s*"([^"]+)"', read(root, path))
        found[path] = m.group(1) if m else '?'
    changelog = read(root, 'CHANGELOG.md')
    found['CHANGELOG.md'] = version if re.search(
        r'(?m)^## \[?%s\]?' % re.escape(version), changelog) else 'no "## %s" section' % version
    bad = {p: v for p, v in found.items() if v != version}
    for p, v in sorted(found.items()):
        print('%-40s %s%s' % (p, v, '' if p not in bad else '   <- meson.build says ' + version))
    return 1 if bad else 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
