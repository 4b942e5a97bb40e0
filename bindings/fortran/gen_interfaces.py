#!/usr/bin/env python3
"""Writes the raw layer of the Fortran module from include/npgpe.h.

  gen_interfaces.py INCLUDE_DIR HEADER_API_DIR OUTPUT

OUTPUT (npgpe_c.inc, included by npgpe.f90) holds, for npgpe.h as
tests/abi/header_api.py reads it:
  - a named constant for every enumerator and integer macro, with its value;
  - a bind(c) interface c_npgpe_<name> for every function, and a public
    statement naming them all.
A function added to the header is in the module at the next build.

How a C parameter is passed (what check_interfaces.py then verifies):
  a number or an enum        integer(c_int|c_size_t|c_int64_t) / real(c_double), value
  a handle, void *           type(c_ptr), value
  T ** (npgpe **out)         type(c_ptr), intent(out)
  const T * (T a number)     T, intent(in) :: x(*)      (the header's inputs are arrays)
  const void *               integer(c_int8_t), intent(in) :: x(*)   (bytes)
  char *                     character(kind=c_char), intent(out) :: x(*)
  T * (T a number)           T, intent(out) :: x        (one value written) unless
                             ARRAY_OUTPUTS lists it:    T, intent(out) :: x(*)
  a callback typedef         type(c_funptr), value
C cannot say whether a T * is one value or an array, so the arrays a
function writes are listed below; a listed name the header lacks is an
error, so the table cannot drift silently.
"""

import os
import sys

ARRAY_OUTPUTS = {
    'npgpe_sample': {'theta'},
    'npgpe_sample_batch': {'thetas', 'ids'},
    'npgpe_get_mean': {'mean'},
    'npgpe_get_sigma': {'sigma'},
    'npgpe_get_gradient': {'g'},
    'npgpe_get_hessian': {'H'},
    'npgpe_get_gradient_stderr': {'se'},
    'npgpe_get_hessian_stderr': {'se'},
    'npgpe_get_best': {'theta'},
    'npgpe_get_bounds': {'lower', 'upper'},
}

# header_api's canonical C type -> the iso_c_binding type passing it. Fortran
# has no unsigned integers: an unsigned is passed in the signed kind of its size.
KINDS = {
    'int': 'integer(c_int)', 'unsigned int': 'integer(c_int)',
    'int32_t': 'integer(c_int32_t)', 'uint32_t': 'integer(c_int32_t)',
    'int64_t': 'integer(c_int64_t)', 'uint64_t': 'integer(c_int64_t)',
    'size_t': 'integer(c_size_t)',
    'double': 'real(c_double)', 'float': 'real(c_float)',
    'char': 'character(kind=c_char)',
}

HEADER = 'npgpe.h'
INDENT = ' ' * 8
WIDTH = 100


class GenError(Exception):
    pass


def kind_of(ct, where):
    if ct.kind == 'enum':
        return 'integer(c_int)'
    if ct.base not in KINDS:
        raise GenError('%s: no Fortran kind for C type %r' % (where, ct))
    return KINDS[ct.base]


def dummy(fname, ct, pname):
    """(type spec with attributes, array suffix) of one dummy argument."""
    where = '%s(%s)' % (fname, pname)
    if ct.kind == 'callback':
        return 'type(c_funptr), value', ''
    if ct.depth == 0:
        return kind_of(ct, where) + ', value', ''
    if ct.depth >= 2:
        return 'type(c_ptr), intent(out)', ''
    if ct.kind == 'opaque':
        return 'type(c_ptr), value', ''
    if ct.base == 'void':
        return ('integer(c_int8_t), intent(in)', '(*)') if ct.const else ('type(c_ptr), value', '')
    if ct.const or ct.base == 'char':
        return kind_of(ct, where) + (', intent(in)' if ct.const else ', intent(out)'), '(*)'
    if pname in ARRAY_OUTPUTS.get(fname, ()):
        return kind_of(ct, where) + ', intent(out)', '(*)'
    return kind_of(ct, where) + ', intent(out)', ''


def result(fname, ct):
    if ct.depth == 0 and ct.base == 'void':
        return None
    if ct.depth >= 1:
        return 'type(c_ptr)'
    return kind_of(ct, fname + ' result')


def fortran_names(params):
    """Fortran is case-blind: H beside h becomes h_."""
    seen, out = set(), []
    for _, pname in params:
        name = pname.lower()
        while name in seen:
            name += '_'
        seen.add(name)
        out.append(name)
    return out


def wrap(words, first, cont, end=''):
    """Statement lines no wider than WIDTH, continued with &."""
    lines, cur = [], first
    for k, w in enumerate(words):
        piece = w + (', ' if k + 1 < len(words) else end)
        if len(cur) + len(piece.rstrip()) > WIDTH and cur.strip():
            lines.append(cur.rstrip() + ' &')
            cur = cont
        cur += piece
    lines.append(cur.rstrip())
    return lines


def interface(f):
    cname, fname = f.name, 'c_' + f.name
    names = fortran_names(f.params)
    ret = result(cname, f.ret)
    kind = 'function' if ret else 'subroutine'
    head = '%s%s %s(%s)' % (INDENT, kind, fname, ', '.join(names))
    bind = "bind(c, name='%s')" % cname
    out = wrap(str(f).split(', '), INDENT + '! ', INDENT + '!     ')
    out = [l[:-2] if l.endswith(' &') else l for l in out]
    if len(head) + 1 + len(bind) <= WIDTH:
        out.append(head + ' ' + bind)
    else:
        out += [head + ' &', INDENT + ' ' * 8 + bind]
    out.append(INDENT + '    import')
    for (ct, pname), name in zip(f.params, names):
        spec, dims = dummy(cname, ct, pname)
        out.append('%s    %s :: %s%s' % (INDENT, spec, name, dims))
    if ret:
        out.append('%s    %s :: %s' % (INDENT, ret, fname))
    out.append('%send %s' % (INDENT, kind))
    return out


def constants(api):
    out = []
    for e in api.enums.values():
        out.append('    ! %s' % e.name)
        value = -1
        for name, v in e.enumerators:
            value = value + 1 if v is None else v
            out.append('    integer(c_int), parameter, public :: %s = %d' % (name, value))
    out.append('    ! integer macros')
    for name, v in api.defines.items():
        kind = 'integer' if name.startswith('NPGPE_VERSION_') else 'integer(c_int)'
        if not -2**31 <= v < 2**31:
            kind, v = 'integer(c_int64_t)', '%d_c_int64_t' % v
        out.append('    %s, parameter, public :: %s = %s' % (kind, name, v))
    return out


def generate(include_dir, header_api):
    api = header_api.Api()
    header_api.parse_header(os.path.join(include_dir, HEADER), api)
    for fname, params in sorted(ARRAY_OUTPUTS.items()):
        f = api.functions.get(fname)
        missing = params - {p for _, p in f.params} if f else params
        if missing:
            raise GenError('ARRAY_OUTPUTS: %s has no parameter %s in %s'
                           % (fname, ', '.join(sorted(missing)), HEADER))
    lines = ['! Generated from include/%s by bindings/fortran/gen_interfaces.py: do not edit.' % HEADER,
             '', '    ! ---- constants of %s (part of the ABI: never renumbered) ----' % HEADER]
    lines += constants(api)
    lines += ['', '    ! ---- the C functions, as declared in %s ----' % HEADER, '    interface']
    for f in api.functions.values():
        lines += interface(f) + ['']
    lines[-1] = '    end interface'
    lines += [''] + wrap(['c_' + n for n in api.functions], '    public :: ', '        ')
    return '\n'.join(lines) + '\n'


def main(argv):
    if len(argv) != 4:
        sys.exit(__doc__)
    include_dir, header_api_dir, output = argv[1:]
    sys.path.insert(0, header_api_dir)
    import header_api
    try:
        text = generate(include_dir, header_api)
    except (GenError, header_api.HeaderError) as e:
        sys.exit('gen_interfaces.py: %s' % e)
    with open(output, 'w', encoding='utf-8') as out:
        out.write(text)
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv))
