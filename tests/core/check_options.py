#!/usr/bin/env python3
"""The option table, the header and docs/options.md agree:

  check_options.py check|fix HEADER OPTIONS_DEF DOC LIBRARY

- every enumerator of npgpe_option in HEADER has a row of OPTIONS_DEF with
  the same number, and every row an enumerator; each row's name is its ID in
  lower case;
- the library's npgpe_option_info names each option so and gives, for every
  method the option applies to, the default the enumerator's comment states
  ("default 1e-6", "default NPGPE_STEP_UNIT", "default 1e-3 (PGPE), 1
  (natural)", "default min(batch_size, 4096)": 4096);
- DOC is the list generated from the library and the header (`fix` writes it).
Exit 1 naming each difference.
"""

import ctypes
import re
import sys

METHODS = [('PGPE', 0), ('natural', 1), ('Newton', 2)]


def header_enums(text):
    """{enumerator: value} of every enum in the header, and the npgpe_option
    enumerators in order as (name, number, comment)."""
    values, options = {}, []
    for body, tag in re.findall(r'typedef enum\s*\{(.*?)\}\s*(\w+);', text, re.S):
        for name, number, comment in re.findall(
                r'(NPGPE_\w+)\s*=\s*(-?\d+)\s*,?\s*(?:/\*\*<\s*(.*?)\s*\*/)?', body, re.S):
            values[name] = int(number)
            if tag == 'npgpe_option':
                options.append((name, int(number), ' '.join(comment.split())))
    return values, options


def def_rows(text):
    """(ID, number, name, columns) of each row of the table."""
    rows = []
    for m in re.finditer(r'^NPGPE_OPTION\(', text, re.M):
        depth, i, cols, start = 1, m.end(), [], m.end()
        while depth:
            c = text[i]
            if c == '(':
                depth += 1
            elif c == ')':
                depth -= 1
            if (c == ',' and depth == 1) or depth == 0:
                cols.append(' '.join(text[start:i].split()))
                start = i + 1
            i += 1
        rows.append((cols[0], int(cols[1]), cols[2], cols))
    return rows


def documented_defaults(comment, values):
    """{method name or None: value} from "default X (PGPE), Y (natural)"."""
    m = re.search(r'default (.*)$', comment)
    if not m:
        return None
    text = m.group(1)
    if text.startswith('min(batch_size, 4096)'):
        return {None: 4096.0}
    out = {}
    for part in text.split(', '):
        v = re.match(r'(\S+)(?: \((\w+)\))?$', part.strip())
        if not v:
            return None
        word = v.group(1)
        out[v.group(2)] = float(values[word]) if word in values else float(word)
    return out


def number(x):
    if x == 5e-324:
        return '0'  # an open bound: the nearest double inside it
    if x == sys.float_info.max:
        return 'DBL_MAX'
    if x == int(x) and abs(x) < 2 ** 53:
        return str(int(x))
    return repr(x)


def generate(lib, options, values, rows):
    lines = [
        '# Options',
        '',
        'Every option of a handle, as `npgpe_set_option` / `npgpe_get_option` take',
        'them and `npgpe_option_info` describes them. This list is generated from',
        'the library and include/npgpe.h by `tests/core/check_options.py fix` (the',
        'test options-table-matches-header checks it); the rows themselves are',
        'declared once, in src/core/options.def.',
        '',
        'Ranges are closed; `(0` is an open lower bound (the smallest positive double).',
        'An option that does not apply to a method reads its default there and its',
        'setter gives NPGPE_ESTATE (—). "While sampling": whether it may change after',
        'the first sample of a batch (else NPGPE_ESTATE until the next step).',
        'A setter checks its value against the method, dim and batch_size alone;',
        'the rules that tie two options together (antithetic sampling and an even',
        'max_pending, double sampling and a pair in each half of the batch, the',
        'regression estimator on a batch smaller than its coefficients and sample',
        'reuse) are checked by the first sample of a batch, which refuses them',
        'with NPGPE_EINVAL, so that the setters may be called in any order.',
        '',
        '| # | option | range | PGPE | natural | Newton | while sampling | set by |',
        '|---|---|---|---|---|---|---|---|',
    ]
    while_sampling = {r[1]: r[3][9] != '0' for r in rows}
    for enumerator, num, comment in options:
        cells = []
        rng = ''
        for _, m in METHODS:
            info = option_info(lib, num, m)
            if info is None:
                return None
            name, lo, hi, default, applies = info
            rng = '%s%s, %s]' % ('(' if lo == 5e-324 else '[', number(lo), number(hi))
            if enumerator == 'NPGPE_OPTION_MAX_PENDING':
                default_text = 'min(batch_size, 4096)'  # the library's 4096 is for large batches
            else:
                default_text = enum_name(values, enumerator, default)
            cells.append(default_text if applies else '—')
        setter = comment.split(';')[0]
        lines.append('| %d | `%s` | %s | %s | %s | `%s` |' % (num, name, rng, ' | '.join(cells),
                                                       'yes' if while_sampling.get(num) else 'no', setter))
    return '\n'.join(lines) + '\n'


def enum_name(values, enumerator, default):
    """The enumerator of an enumeration option's default (its prefix from the option)."""
    prefix = {'NPGPE_OPTION_GRADIENT_BASELINE': 'NPGPE_BASELINE_', 'NPGPE_OPTION_HESSIAN_BASELINE':
              'NPGPE_BASELINE_', 'NPGPE_OPTION_ESTIMATOR': 'NPGPE_ESTIMATOR_',
              'NPGPE_OPTION_STEP_CONTROL': 'NPGPE_STEP_', 'NPGPE_OPTION_SAFEGUARD': 'NPGPE_SAFEGUARD_'}
    p = prefix.get(enumerator)
    for k, v in values.items():
        if p and k.startswith(p) and v == default:
            return '`%s`' % k
    return number(default)


def option_info(lib, o, m):
    f = lib.npgpe_option_info
    f.restype = ctypes.c_int
    name, lo, hi, d, a = (ctypes.c_char_p(), ctypes.c_double(), ctypes.c_double(), ctypes.c_double(),
                          ctypes.c_int())
    s = f(ctypes.c_int(o), ctypes.c_int(m), ctypes.byref(name), ctypes.byref(lo), ctypes.byref(hi),
          ctypes.byref(d), ctypes.byref(a))
    if s != 0:
        return None
    return name.value.decode(), lo.value, hi.value, d.value, bool(a.value)


def main(argv):
    if len(argv) != 5 or argv[0] not in ('check', 'fix'):
        sys.exit(__doc__)
    mode, header, table, doc, library = argv
    values, options = header_enums(open(header).read())
    rows = def_rows(open(table).read())
    lib = ctypes.CDLL(library)
    bad = []
    in_header = {n[len('NPGPE_OPTION_'):]: num for n, num, _ in options}
    in_table = {r[0]: r[1] for r in rows}
    for r in rows:
        if len(r[3]) != 14:
            bad.append('row %s of %s has %d columns, not 14' % (r[0], table, len(r[3])))
    for ident in sorted(set(in_header) | set(in_table)):
        if ident not in in_table:
            bad.append('NPGPE_OPTION_%s has no row in %s' % (ident, table))
        elif ident not in in_header:
            bad.append('row %s of %s has no enumerator in %s' % (ident, table, header))
        elif in_header[ident] != in_table[ident]:
            bad.append('NPGPE_OPTION_%s is %d in the header, %d in the table' % (ident, in_header[ident],
                                                                               in_table[ident]))
    for ident, _, name, _ in rows:
        if name != ident.lower():
            bad.append('row %s is named %s, not %s' % (ident, name, ident.lower()))
    if option_info(lib, len(rows), 2) is not None:
        bad.append('npgpe_option_info describes option %d, beyond the table' % len(rows))
    for enumerator, num, comment in options:
        want = documented_defaults(comment, values)
        if want is None:
            bad.append('%s: its comment states no default ("default X")' % enumerator)
            continue
        for method, m in METHODS:
            info = option_info(lib, num, m)
            if info is None:
                bad.append('npgpe_option_info refuses %s' % enumerator)
                break
            name, _, _, default, applies = info
            if name != enumerator[len('NPGPE_OPTION_'):].lower():
                bad.append('npgpe_option_info names %s "%s"' % (enumerator, name))
            stated = want.get(method, want.get(None))
            if applies and stated is not None and stated != default:
                bad.append('%s: the header says default %r for %s, the library %r'
                           % (enumerator, stated, method, default))
            if applies and stated is None:
                bad.append('%s: the header states no default for %s' % (enumerator, method))
    text = generate(lib, options, values, rows)
    if text is None:
        bad.append('npgpe_option_info refuses an option of the header')
    elif mode == 'fix':
        open(doc, 'w').write(text)
    else:
        try:
            current = open(doc).read()
        except OSError:
            current = ''
        if current != text:
            bad.append('%s is not the generated list: run %s fix %s' % (doc, sys.argv[0], ' '.join(argv[1:])))
    for b in bad:
        print(b)
    print('%d options, %d differences' % (len(options), len(bad)))
    return 1 if bad else 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
