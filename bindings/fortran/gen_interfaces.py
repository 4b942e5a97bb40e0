#!/usr/bin/env python3
"""Writes the Fortran module: npgpe.f90 with what follows from include/npgpe.h.

  gen_interfaces.py INCLUDE_DIR HEADER_API_DIR npgpe.f90 OUTPUT

OUTPUT (npgpe_module.f90, the source that is compiled) is npgpe.f90 with its
two include lines replaced by the generated text, so that the build
recompiles it whenever the header changes. From npgpe.h as
tests/abi/header_api.py reads it, the first (npgpe_c.inc, before `contains`)
holds
  - a named constant for every enumerator and integer macro, with its value;
  - a bind(c) interface c_npgpe_<name> for every function (the raw layer);
  - the public statement of the module: every c_npgpe_* and npgpe_* name;
and the second (npgpe_f.inc, after `contains`) the Fortran-terms
function npgpe_<name> of every function that npgpe.f90 does not define itself
and whose parameters the rules of term_param() cover (scalars, one-value
outputs, strings, the dim-long arrays of ARRAYS; other arrays and buffers
are written by hand).
A function added to the header is in the module at the next build.

How a C parameter is passed (what check_interfaces.py then verifies):
  a number or an enum        integer(c_int|c_size_t|c_int64_t) / real(c_double), value
  a handle, void *           type(c_ptr), value
  T ** (npgpe **out)         type(c_ptr), intent(out)
  const T * (T a number)     T, intent(in) :: x(*)      (the header's inputs are arrays)
  const void *               integer(c_int8_t), intent(in) :: x(*)   (bytes)
  char *                     character(kind=c_char), intent(out) :: x(*)
  T * (T a number)           T, intent(out) :: x        (one value written) unless
                             ARRAYS lists it:           T, intent(out) :: x(*)
  a callback typedef         type(c_funptr), value
C cannot say whether a T * is one value or an array, so the arrays a
function writes are listed below; a listed name the header lacks is an
error, so the table cannot drift silently.
"""

import os
import re
import sys

# The arrays of npgpe.h's functions and their lengths. A T * the function
# writes is one value unless listed here; a listed 'dim' array is an
# assumed-shape array of npgpe_dim(h) values in the Fortran-terms layer (its
# size checked, NPGPE_EINVAL otherwise); other lengths are written by hand.
ARRAYS = {
    'npgpe_sample': {'theta': 'dim'},
    'npgpe_sample_batch': {'thetas': 'k*dim', 'ids': 'k'},
    'npgpe_get_mean': {'mean': 'dim'},
    'npgpe_get_sigma': {'sigma': 'dim'},
    'npgpe_get_gradient': {'g': 'dim'},
    'npgpe_get_hessian': {'H': 'dim*dim'},
    'npgpe_get_gradient_stderr': {'se': 'dim'},
    'npgpe_get_hessian_stderr': {'se': 'dim*dim'},
    'npgpe_get_best': {'theta': 'dim'},
    'npgpe_set_bounds': {'lower': 'dim', 'upper': 'dim'},
    'npgpe_get_bounds': {'lower': 'dim', 'upper': 'dim'},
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
    if pname in ARRAYS.get(fname, ()):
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


# ---- the Fortran-terms layer ---------------------------------------------------

class NotCovered(Exception):
    pass


def term_param(fname, ct, pname, name, returns_status, has_h):
    """(declaration, actual argument, [lines before the call], [lines after],
    [local declarations]) of one parameter in Fortran terms."""
    if ct.kind == 'opaque' and ct.depth == 1:
        return 'type(c_ptr), intent(in) :: ' + name, name, [], [], []
    if ct.depth == 0 and ct.kind != 'callback':
        c = 'enum' if ct.kind == 'enum' else ct.base
        if c == 'int' and pname == 'on':
            return 'logical, intent(in) :: ' + name, 'c_bool_int(%s)' % name, [], [], []
        if c in ('enum', 'int', 'unsigned int'):
            return 'integer, intent(in) :: ' + name, 'int(%s, c_int)' % name, [], [], []
        if c == 'double':
            return 'real(c_double), intent(in) :: ' + name, name, [], [], []
        if c in ('uint64_t', 'int64_t'):
            return 'integer(c_int64_t), intent(in) :: ' + name, name, [], [], []
        if c == 'size_t' and returns_status:
            check = ['if (%s < 0) then' % name, '    status = NPGPE_EINVAL', '    return', 'end if']
            return 'integer, intent(in) :: ' + name, 'int(%s, c_size_t)' % name, check, [], []
    length = ARRAYS.get(fname, {}).get(pname)
    if ct.depth == 1 and ct.base == 'double' and length == 'dim' and returns_status and has_h:
        check = ['if (size(%s) /= npgpe_dim(h)) then' % name, '    status = NPGPE_EINVAL',
                 '    return', 'end if']
        return ('real(c_double), intent(%s) :: %s(:)' % ('in' if ct.const else 'out', name), name,
                check, [], [])
    if ct.depth == 1 and not ct.const and ct.kind != 'opaque' and length is None:
        c = 'enum' if ct.kind == 'enum' else ct.base
        if c == 'double':
            return 'real(c_double), intent(out) :: ' + name, name, [], [], []
        if c in ('uint64_t', 'int64_t'):
            return 'integer(c_int64_t), intent(out) :: ' + name, name, [], [], []
        if c in ('enum', 'int', 'unsigned int', 'size_t'):
            t = 't_' + name
            return ('integer, intent(out) :: ' + name, t, ['%s = 0' % t],
                    ['%s = int(%s)' % (name, t)], ['%s :: %s' % (kind_of(ct.pointee(), fname), t)])
    if ct.depth == 2 and ct.base == 'char' and ct.const:
        t = 't_' + name
        return ('character(len=:), allocatable, intent(out) :: ' + name, t,
                ['%s = c_null_ptr' % t],  # a failed call may leave it unwritten
                ['%s = c_to_f_string(%s)' % (name, t)], ['type(c_ptr) :: ' + t])
    raise NotCovered()


def term_result(ct):
    """(function prefix, result declaration or None, how the call's value is kept)."""
    if ct.depth == 0 and ct.base == 'void':
        return None
    if ct.kind == 'enum' and ct.base == 'npgpe_status':
        return 'integer function', None, 'status = %s'
    if ct.depth == 0 and (ct.kind == 'enum' or ct.base in ('size_t', 'int', 'unsigned int')):
        return 'integer function', None, 'res = int(%s)'
    if ct.depth == 0 and ct.base in ('uint64_t', 'int64_t'):
        return 'integer(c_int64_t) function', None, 'res = %s'
    if ct.depth == 0 and ct.base == 'double':
        return 'real(c_double) function', None, 'res = %s'
    if ct.depth == 1 and ct.base == 'char' and ct.const:
        return 'function', 'character(len=:), allocatable :: res', 'res = c_to_f_string(%s)'
    raise NotCovered()


def fortran_terms(f):
    """The lines of npgpe_<name> over c_npgpe_<name>; NotCovered if a type is
    not one the rules know."""
    names = fortran_names(f.params)
    res = term_result(f.ret)
    status = res is not None and res[2].startswith('status')
    if {'status', 'res'} & set(names):
        raise NotCovered()
    has_h = bool(f.params) and f.params[0][0].kind == 'opaque' and names[0] == 'h'
    decls, args, before, after, local = [], [], [], [], []
    for (ct, pname), name in zip(f.params, names):
        d, a, b, af, lo = term_param(f.name, ct, pname, name, status, has_h)
        decls.append(d)
        args.append(a)
        before += b
        after += af
        local += lo
    call = 'c_%s(%s)' % (f.name, ', '.join(args))
    if res is None:
        head, body, end = 'subroutine %s(%s)' % (f.name, ', '.join(names)), ['call ' + call], \
            'end subroutine'
    else:
        head = '%s %s(%s) result(%s)' % (res[0], f.name, ', '.join(names),
                                           'status' if status else 'res')
        body, end = [res[2] % call], 'end function'
        if res[1]:
            decls.append(res[1])
    out = wrap(str(f).split(', '), '    ! ', '    !     ')
    out = [l[:-2] if l.endswith(' &') else l for l in out]
    out.append('    ' + head)
    out += ['        ' + l for l in decls + local + before + body + after]
    out += ['    ' + end, '']
    return out


def handwritten(module_text):
    """Names of the npgpe_* procedures npgpe.f90 defines itself."""
    return set(m.lower() for m in re.findall(
        r'^[ \t]*(?!end\b)[^!\n]*?\b(?:function|subroutine)[ \t]+(npgpe_\w+)[ \t]*\(',
        module_text, re.M | re.I))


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


def generate(include_dir, header_api, module_text):
    """(SPEC_OUT text, CONTAINS_OUT text)."""
    api = header_api.Api()
    header_api.parse_header(os.path.join(include_dir, HEADER), api)
    for fname, params in sorted(ARRAYS.items()):
        f = api.functions.get(fname)
        missing = set(params) - {p for _, p in f.params} if f else set(params)
        if missing:
            raise GenError('ARRAYS: %s has no parameter %s in %s'
                           % (fname, ', '.join(sorted(missing)), HEADER))
    lines = ['! Generated from include/%s by bindings/fortran/gen_interfaces.py: do not edit.' % HEADER,
             '', '    ! ---- constants of %s (part of the ABI: never renumbered) ----' % HEADER]
    lines += constants(api)
    lines += ['', '    ! ---- the C functions, as declared in %s ----' % HEADER, '    interface']
    for f in api.functions.values():
        lines += interface(f) + ['']
    lines[-1] = '    end interface'
    own = handwritten(module_text)
    contains = ['! Generated from include/%s by bindings/fortran/gen_interfaces.py: do not edit.'
                % HEADER, '']
    generated = []
    for f in api.functions.values():
        if f.name in own:
            continue
        try:
            contains += fortran_terms(f)
            generated.append(f.name)
        except NotCovered:
            pass  # the raw layer only
    public = ['c_' + n for n in api.functions] + sorted(own) + generated
    lines += [''] + wrap(public, '    public :: ', '        ')
    return '\n'.join(lines) + '\n', '\n'.join(contains) + '\n'


def inline(module_text, spec, contains):
    """module_text with its include lines of npgpe_c.inc and npgpe_f.inc
    replaced by spec and contains."""
    for name, text in (('npgpe_c.inc', spec), ('npgpe_f.inc', contains)):
        line = re.compile(r"^[ \t]*include[ \t]+'%s'[ \t]*$" % re.escape(name), re.M | re.I)
        if len(line.findall(module_text)) != 1:
            raise GenError("npgpe.f90 must have one line include '%s'" % name)
        module_text = line.sub(lambda m: text.rstrip('\n'), module_text)
    return module_text


def main(argv):
    if len(argv) != 5:
        sys.exit(__doc__)
    include_dir, header_api_dir, module, output = argv[1:]
    sys.path.insert(0, header_api_dir)
    import header_api
    with open(module, encoding='utf-8') as f:
        module_text = f.read()
    try:
        text = inline(module_text, *generate(include_dir, header_api, module_text))
    except (GenError, header_api.HeaderError) as e:
        sys.exit('gen_interfaces.py: %s' % e)
    with open(output, 'w', encoding='utf-8') as out:
        out.write(text)
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv))
