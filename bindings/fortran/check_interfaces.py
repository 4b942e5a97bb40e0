#!/usr/bin/env python3
"""Checks the bind(c) interfaces of the Fortran module against the C header.

  check_interfaces.py [--selftest] npgpe_module.f90 INCLUDE_DIR

The module is the one compiled: npgpe.f90 with the text gen_interfaces.py
writes from the header in place of its include lines. The generator and
this checker map C types to Fortran each by its own rules, and gfortran
compiles the result, so a mapping mistake in either shows here or there.

For every `function|subroutine X(...) bind(c, name='npgpe_...')`:
  - the C function is declared NPGPE_API in include/*.h;
  - the dummy arguments are as many as the C parameters, and each has the
    Fortran declaration that passes the C type (table below): a C scalar is a
    `value` dummy of the matching iso_c_binding kind, a C pointer is a dummy
    passed by reference (or a `type(c_ptr), value`), a pointer to const is
    not intent(out)/intent(inout), and the result matches the C return type;
over the whole module:
  - every function of npgpe.h has an interface;
  - every enumerator of npgpe.h's enums and every NPGPE_VERSION_* and
    NPGPE_FLAG_* macro is a named constant with the header's value.
gfortran compiles the interfaces but cannot see the header: this is the check
that they say what the library does. --selftest plants known mistakes and
expects each to be caught. Exit 0 pass, 1 fail.
"""

import os
import re
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', 'tests', 'abi'))
import binding_check  # noqa: E402

# iso_c_binding kind -> C types passed (by value, or pointed to by reference).
KINDS = {
    ('integer', 'c_int'): {'int', 'enum', 'unsigned int'},  # Fortran has no unsigned
    ('integer', 'c_size_t'): {'size_t'},
    ('integer', 'c_int64_t'): {'uint64_t', 'int64_t'},
    ('integer', 'c_int32_t'): {'int', 'unsigned int', 'enum'},
    ('integer', 'c_int8_t'): {'char', 'signed char', 'unsigned char', 'void'},
    ('real', 'c_double'): {'double'},
    ('character', 'c_char'): {'char'},
}


def logical_lines(text):
    """Lower-cased statements: comments dropped, & continuations joined."""
    out, cur = [], ''
    for raw in text.splitlines():
        line = re.sub(r"!.*$", '', raw)  # the interfaces carry no '!' in strings
        stripped = line.strip()
        if not stripped:
            continue
        if stripped.startswith('&'):
            stripped = stripped[1:].lstrip()
        if stripped.endswith('&'):
            cur += stripped[:-1] + ' '
            continue
        out.append((cur + stripped).lower())
        cur = ''
    return out


class Dummy:
    def __init__(self, name):
        self.name = name
        self.type = None      # ('integer', 'c_int'), ('type', 'c_ptr'), ...
        self.value = False
        self.intent = None
        self.array = False


def parse_decl(stmt):
    """(type spec, attributes, [(name, is array)]) of a declaration, or None."""
    m = re.match(r'(integer|real|character|type|logical)\s*\(([^)]*)\)\s*(.*?)::\s*(.*)$', stmt)
    if not m:
        return None
    base, kind, attrs, names = m.groups()
    kind = kind.replace('kind=', '').strip()
    attrs = [a.strip() for a in re.split(r',(?![^()]*\))', attrs) if a.strip()]
    entities = []
    for e in re.split(r',(?![^()]*\))', names):
        e = e.strip()
        mm = re.match(r'(\w+)\s*(\(.*\))?', e)
        if mm:
            entities.append((mm.group(1), bool(mm.group(2))))
    return (base, kind), attrs, entities


def parse_interfaces(text):
    """{c name: (fortran name, 'function'|'subroutine', [Dummy], result type)}."""
    lines = logical_lines(text)
    found, i = {}, 0
    while i < len(lines):
        m = re.match(r'(function|subroutine)\s+(\w+)\s*\(([^)]*)\)\s*bind\s*\(\s*c\s*,\s*'
                     r"name\s*=\s*['\"](\w+)['\"]\s*\)\s*(?:result\s*\(\s*(\w+)\s*\))?$", lines[i])
        if not m:
            i += 1
            continue
        kind, fname, args, cname, result = m.groups()
        dummies = {a.strip(): Dummy(a.strip()) for a in args.split(',') if a.strip()}
        order = [a.strip() for a in args.split(',') if a.strip()]
        result_name, result_type = result or fname, None
        i += 1
        while i < len(lines) and not re.match(r'end\s*(function|subroutine)\b', lines[i]):
            d = parse_decl(lines[i])
            if d:
                tspec, attrs, entities = d
                for name, is_array in entities:
                    if name == result_name:
                        result_type = tspec
                    elif name in dummies:
                        du = dummies[name]
                        du.type, du.array = tspec, is_array or any(
                            a.startswith('dimension') for a in attrs)
                        du.value = 'value' in attrs
                        for a in attrs:
                            im = re.match(r'intent\s*\(\s*(in|out|inout)\s*\)', a)
                            if im:
                                du.intent = im.group(1)
            i += 1
        found[cname] = (fname, kind, [dummies[a] for a in order], result_type)
        i += 1
    return found


def parse_constants(text):
    consts = {}
    for stmt in logical_lines(text):
        m = re.match(r'integer\s*(?:\([^)]*\))?\s*,[^:]*\bparameter\b[^:]*::\s*(.*)$', stmt)
        if m:
            for name, value in re.findall(r'(\w+)\s*=\s*(-?\d+)(?:_\w+)?', m.group(1)):
                consts[name] = int(value)
    return consts


def dummy_matches(du, c):
    """Whether dummy argument du passes C parameter type c; a reason if not."""
    if du.type is None:
        return 'not declared'
    if c.kind == 'callback':  # a function pointer: type(c_funptr), value (from c_funloc)
        return None if du.type == ('type', 'c_funptr') and du.value else \
            'a C function pointer is passed as type(c_funptr), value'
    if du.value:
        if du.array:
            return 'an array cannot be passed by value'
        if du.type == ('type', 'c_ptr'):
            return None if c.depth >= 1 else 'type(c_ptr), value passes a pointer, C has %r' % c
        if c.depth != 0:
            return 'passed by value, C has the pointer %r' % c
        kinds = KINDS.get(du.type, set())
        return None if ('enum' if c.kind == 'enum' else c.base) in kinds else \
            '%s(%s) does not pass %r' % (du.type[0], du.type[1], c)
    # by reference: the dummy is what the C pointer points to
    if c.depth == 0:
        return 'passed by reference, C has the scalar %r' % c
    if c.const and c.depth == 1 and du.intent in ('out', 'inout'):
        return 'C points to const, the dummy is intent(%s)' % du.intent
    target = c.pointee()
    if du.type == ('type', 'c_ptr'):
        return None if target.depth >= 1 else 'type(c_ptr) by reference is a pointer to a pointer'
    if target.depth != 0:
        return '%s(%s) by reference does not pass %r' % (du.type[0], du.type[1], c)
    if target.base == 'void' and du.type[0] in ('integer', 'character'):
        return None  # a buffer of bytes
    kinds = KINDS.get(du.type, set())
    return None if ('enum' if target.kind == 'enum' else target.base) in kinds else \
        '%s(%s) by reference does not pass %r' % (du.type[0], du.type[1], c)


def result_matches(kind, rtype, c):
    if kind == 'subroutine':
        return c.base == 'void' and c.depth == 0
    if rtype is None:
        return False
    if rtype == ('type', 'c_ptr'):
        return c.depth >= 1
    if c.depth != 0:
        return False
    return ('enum' if c.kind == 'enum' else c.base) in KINDS.get(rtype, set())


def check(text, api):
    """(problems, summary) of the module text against the header."""
    problems = []
    interfaces = parse_interfaces(text)
    for cname, (fname, kind, dummies, rtype) in sorted(interfaces.items()):
        if not cname.startswith('npgpe_'):
            continue  # libc helpers such as strlen
        f, why = binding_check.declared(api, cname, len(dummies), fname)
        if why:
            problems.append(why)
            continue
        if not result_matches(kind, rtype, f.ret):
            problems.append('%s: %s %s does not return %r' % (fname, kind,
                            '%s(%s)' % rtype if rtype else '', f.ret))
        for k, (du, (ct, pname)) in enumerate(zip(dummies, f.params)):
            why = dummy_matches(du, ct)
            if why:
                problems.append('%s: argument %d %s (C %r %s): %s'
                                % (fname, k + 1, du.name, ct, pname, why))
    problems += binding_check.unbound(api, interfaces, 'has no bind(c) interface')
    consts = parse_constants(text)
    wanted = {n.lower(): v for n, v in binding_check.core_enumerators(api)}
    wanted.update({n.lower(): v for n, v in api.defines.items()
                   if n.startswith(('NPGPE_VERSION_', 'NPGPE_FLAG_'))})
    for name, value in sorted(wanted.items()):
        if name not in consts:
            problems.append('no named constant %s (= %d)' % (name.upper(), value))
        elif consts[name] != value:
            problems.append('%s = %d, the header says %d' % (name.upper(), consts[name], value))
    return problems, '%d bind(c) interfaces checked' % len(interfaces)


MUTATIONS = [
    ('size_t passed as c_int',
     'integer(c_size_t), value :: max_pending', 'integer(c_int), value :: max_pending'),
    ('value dropped on a scalar', 'real(c_double), value :: alpha', 'real(c_double) :: alpha'),
    ('argument dropped', 'function c_npgpe_report_return(h, id, ret)',
     'function c_npgpe_report_return(h, id)'),
    ('const pointer written', 'real(c_double), intent(in) :: returns(*)',
     'real(c_double), intent(out) :: returns(*)'),
    ('wrong result kind', 'integer(c_size_t) :: c_npgpe_pending', 'integer(c_int) :: c_npgpe_pending'),
    ('misspelt binding name', "bind(c, name='npgpe_step')", "bind(c, name='npgpe_stepp')"),
    ('renumbered constant', 'NPGPE_EINTERNAL = -99', 'NPGPE_EINTERNAL = -98'),
    ('handle by reference', 'function c_npgpe_step(h) bind(c, name=\'npgpe_step\')\n'
     '            import\n            type(c_ptr), value :: h',
     'function c_npgpe_step(h) bind(c, name=\'npgpe_step\')\n'
     '            import\n            type(c_ptr) :: h'),
]


def main(argv):
    return binding_check.main(argv, __doc__, check, MUTATIONS)


if __name__ == '__main__':
    sys.exit(main(sys.argv))
