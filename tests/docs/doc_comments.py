#!/usr/bin/env python3
"""Doc comments of the public headers, for Doxygen.

  doc_comments.py check HEADER...   exit 1, naming them, if a public function
                                    (a declaration starting with NPGPE_API)
                                    has no /** */ or /**< */ comment
  doc_comments.py fix HEADER...     rewrite comment openers in place, so that
                                    the existing comments become doc comments

`fix` is mechanical and may be rerun (it changes nothing the second time):
  - a block comment whose last line is directly followed by a declaration
    (NPGPE_API, typedef, #define, an enumerator) opens with /** instead of /*;
  - a one-line comment after code on the same line opens with /**< ;
  - the first comment of the file, at line 1, becomes the file's
    documentation (/** @file).
Comments followed by a blank line (section rules, notes) are left alone.
Only comment openers change; declarations and comment text do not.
"""

import re
import sys

DECL = re.compile(r'^\s*(NPGPE_API\b|typedef\b|#\s*define\s+NPGPE_|NPGPE_[A-Z0-9_]+\s*(=|,|$))')
TRAILING = re.compile(r'^(?P<code>\s*\S.*?)/\*(?![*!])(?P<rest>.*\*/\s*)$')


def block_comments(lines):
    """(start, end) line indices of comments that start a line."""
    i = 0
    while i < len(lines):
        if lines[i].lstrip().startswith('/*'):
            j = i
            while '*/' not in lines[j]:
                j += 1
            yield i, j
            i = j + 1
        else:
            i += 1


def fix(lines):
    out = list(lines)
    for start, end in block_comments(lines):
        line = out[start]
        if start == 0 and line.rstrip() == '/*':
            out[0] = '/**\n * @file\n'
            continue
        if end + 1 < len(lines) and DECL.match(lines[end + 1]) and not line.lstrip().startswith('/**'):
            out[start] = line.replace('/*', '/**', 1)
    for n, line in enumerate(out):
        if line.lstrip().startswith(('/*', '*')):
            continue
        m = TRAILING.match(line)
        if m and '*/' not in m.group('code') and '"' not in m.group('code'):
            out[n] = m.group('code') + '/**<' + m.group('rest')
    return out


def undocumented(lines):
    """Names of the NPGPE_API functions without a doc comment."""
    missing = []
    for n, line in enumerate(lines):
        if not line.lstrip().startswith('NPGPE_API'):
            continue
        name = re.search(r'\b(npgpe_\w+)\s*\(', line)
        end = n
        while ';' not in lines[end]:
            end += 1
        documented = any('/**<' in l for l in lines[n:end + 1])
        if not documented and n > 0 and lines[n - 1].rstrip().endswith('*/'):
            k = n - 1
            while not lines[k].lstrip().startswith('/*'):
                k -= 1
            documented = lines[k].lstrip().startswith(('/**', '/*!'))
        if not documented:
            missing.append(name.group(1) if name else line.strip())
    return missing


def main(argv):
    if len(argv) < 2 or argv[0] not in ('check', 'fix'):
        sys.exit(__doc__)
    status = 0
    for path in argv[1:]:
        with open(path) as f:
            lines = f.readlines()
        if argv[0] == 'fix':
            new = fix(lines)
            if new != lines:
                with open(path, 'w') as f:
                    f.writelines(new)
            continue
        missing = undocumented(lines)
        for name in missing:
            print('%s: %s has no /** */ doc comment' % (path, name))
        if not any(l.lstrip().startswith('NPGPE_API') for l in lines):
            print('%s: no NPGPE_API declaration found' % path)
            status = 1
        status = status or (1 if missing else 0)
    if argv[0] == 'check' and status == 0:
        print('every public function of %s has a doc comment' % ', '.join(argv[1:]))
    return status


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
