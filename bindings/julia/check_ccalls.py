#!/usr/bin/env python3
"""Checks every ccall of NPGPE.jl against the C header and the built library.

  check_ccalls.py [--selftest] NPGPE.jl INCLUDE_DIR LIBNPGPE.so

No Julia runtime is available on the build machines, so the binding is
checked as text. For each `ccall((:name, libnpgpe), Ret, (Args...,), args...)`:
  - name is exported by LIBNPGPE.so (nm -D --defined-only) and declared
    NPGPE_API in include/*.h;
  - the number of argument types is the header's, and so is the number of
    arguments passed;
  - Ret and every argument type is the Julia spelling of the header's C type
    (table below; const is not expressed in Julia);
and, over the whole file:
  - every function of npgpe.h (the core header) is called somewhere;
  - every enumerator of the enums of npgpe.h is an @enum member of the same
    name (without NPGPE_) and value, and enums are ::Cint;
  - no @ccall (this checker reads the ccall form only).
With --selftest, known mistakes are planted in the binding and each must be
caught. Exit 0 pass, 1 fail.
"""

import functools
import os
import re
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', 'tests', 'abi'))
import binding_check  # noqa: E402

# Julia type -> the C types (header_api canonical names) it passes by value.
SCALARS = {
    'Cint': {'int', 'enum'}, 'Int32': {'int', 'enum'},
    'Cuint': {'unsigned int'}, 'UInt32': {'unsigned int'},
    'Csize_t': {'size_t'},
    'UInt64': {'uint64_t'}, 'Int64': {'int64_t'},
    'Cdouble': {'double'}, 'Float64': {'double'},
    'Cchar': {'char'}, 'UInt8': {'char', 'unsigned char'}, 'Cuchar': {'unsigned char'},
}


def string_end(text, i):
    """Index just past the string literal that opens at text[i] (a '"'), or
    the end of text if it is not closed."""
    j = i + 1
    while j < len(text) and text[j] != '"':
        j += 2 if text[j] == '\\' else 1
    return min(j + 1, len(text))


def strip_comments(text):
    out, i, n = [], 0, len(text)
    while i < n:
        if text.startswith('#=', i):
            depth, i = 1, i + 2
            while i < n and depth:
                if text.startswith('#=', i):
                    depth, i = depth + 1, i + 2
                elif text.startswith('=#', i):
                    depth, i = depth - 1, i + 2
                else:
                    out.append('\n' if text[i] == '\n' else ' ')
                    i += 1
        elif text[i] == '#':
            while i < n and text[i] != '\n':
                i += 1
        elif text.startswith('"""', i):
            j = text.find('"""', i + 3)
            j = n if j < 0 else j + 3
            out.append(re.sub(r'[^\n]', ' ', text[i:j]))  # docstrings: blank, keep lines
            i = j
        elif text[i] == '"':
            j = string_end(text, i)
            out.append(text[i:j])
            i = j
        elif text[i] == "'" and re.match(r"'(\\.|[^\\'])'", text[i:i + 4]):
            m = re.match(r"'(\\.|[^\\'])'", text[i:i + 4])
            out.append(m.group(0))
            i += len(m.group(0))
        else:
            out.append(text[i])
            i += 1
    return ''.join(out)


def balanced(text, start):
    """Index just past the bracket closing the one at text[start]."""
    pairs = {'(': ')', '[': ']', '{': '}'}
    stack, i = [], start
    while i < len(text):
        c = text[i]
        if c == '"':
            i = string_end(text, i)
            continue
        if c in pairs:
            stack.append(pairs[c])
        elif c in ')]}':
            if not stack or stack.pop() != c:
                raise ValueError('unbalanced %r at %d' % (c, i))
            if not stack:
                return i + 1
        i += 1
    raise ValueError('unclosed bracket at %d' % start)


def split_top(text):
    """Splits at the commas that are not nested in brackets or strings."""
    parts, depth, cur, i = [], 0, [], 0
    while i < len(text):
        c = text[i]
        if c == '"':
            j = string_end(text, i)
            cur.append(text[i:j])
            i = j
            continue
        if c in '([{':
            depth += 1
        elif c in ')]}':
            depth -= 1
        if c == ',' and depth == 0:
            parts.append(''.join(cur).strip())
            cur = []
        else:
            cur.append(c)
        i += 1
    last = ''.join(cur).strip()
    if last:
        parts.append(last)
    return parts


def tuple_items(text):
    text = text.strip()
    if not (text.startswith('(') and text.endswith(')')):
        raise ValueError('argument types are not a tuple literal: %r' % text)
    inner = text[1:-1].strip()
    if not inner:
        return []
    items = split_top(inner)
    if len(items) == 1 and not inner.rstrip().endswith(','):
        raise ValueError('(%s) is not a tuple: write (%s,)' % (inner, inner))
    return items


def julia_matches(jt, c):
    """Whether Julia type jt (text) passes C type c (header_api.CType)."""
    jt = re.sub(r'\s+', '', jt)
    if c.kind == 'callback':  # a function pointer, from @cfunction
        return jt == 'Ptr{Cvoid}'
    m = re.fullmatch(r'(Ptr|Ref)\{(.+)\}', jt)
    if m:
        if c.depth == 0:
            return False
        inner = m.group(2)
        if inner == 'Cvoid':
            return c.depth == 1 and (c.kind == 'opaque' or c.base == 'void')
        return julia_matches(inner, c.pointee())
    if jt == 'Cstring':
        return c.depth == 1 and c.base == 'char'
    if jt == 'Cvoid':
        return c.depth == 0 and c.base == 'void'
    if c.depth != 0:
        return False
    return ('enum' if c.kind == 'enum' else c.base) in SCALARS.get(jt, set())


@functools.lru_cache(maxsize=None)
def exported_symbols(lib):
    nm = os.environ.get('NM', 'nm')
    out = subprocess.run([nm, '-D', '--defined-only', lib], stdout=subprocess.PIPE, text=True,
                         check=True).stdout
    return {l.split()[-1].split('@')[0] for l in out.splitlines() if len(l.split()) >= 2}


def parse_enums(text):
    """{member: (enum type, base type, value)} of every @enum."""
    members = {}
    for m in re.finditer(r'@enum\s+(\w+)(?:::(\w+))?\s+(begin\b(.*?)\bend|[^\n]*)', text, re.S):
        body = m.group(4) if m.group(4) is not None else m.group(3)
        for name, value in re.findall(r'(\w+)\s*=\s*(-?\d+)', body):
            members[name] = (m.group(1), m.group(2), int(value))
    return members


def check(text, api, lib, source='NPGPE.jl'):
    """(problems, summary) of the binding `text` (raw Julia source)."""
    exported = exported_symbols(lib)
    text = strip_comments(text)
    problems, called = [], set()

    if '@ccall' in text:
        problems.append('@ccall is used; write ccall((:name, libnpgpe), ...) so it can be checked')
    for m in re.finditer(r'\bccall\s*\(', text):
        line = text.count('\n', 0, m.start()) + 1
        where = '%s:%d' % (os.path.basename(source), line)
        try:
            end = balanced(text, m.end() - 1)
            args = split_top(text[m.end():end - 1])
            if len(args) < 3:
                raise ValueError('ccall needs (function, library), a return type and a tuple')
            target = re.fullmatch(r'\(\s*:(\w+)\s*,\s*(\w+)\s*\)', args[0])
            if not target:
                raise ValueError('first argument %r is not (:name, libnpgpe)' % args[0])
            name, library = target.groups()
            ret, types, values = args[1], tuple_items(args[2]), args[3:]
        except (ValueError, IndexError) as e:
            problems.append('%s: cannot read this ccall: %s' % (where, e))
            continue
        called.add(name)
        if library != 'libnpgpe':
            problems.append('%s: %s is called in %s, not libnpgpe' % (where, name, library))
        if name not in exported:
            problems.append('%s: %s is not exported by %s' % (where, name, os.path.basename(lib)))
        f, why = binding_check.declared(api, name, len(types), where)
        if why:
            problems.append(why)
            continue
        if len(values) != len(types):
            problems.append('%s: %s declares %d argument types but passes %d values'
                            % (where, name, len(types), len(values)))
        if not julia_matches(ret, f.ret):
            problems.append('%s: %s returns %r, the ccall says %s' % (where, name, f.ret, ret))
        for i, (jt, (ct, pname)) in enumerate(zip(types, f.params)):
            if not julia_matches(jt, ct):
                problems.append('%s: %s argument %d (%r %s) declared as %s'
                                % (where, name, i + 1, ct, pname, jt))

    problems += binding_check.unbound(api, called, 'is not bound: no ccall names it')

    enums = parse_enums(text)
    for cname, value in binding_check.core_enumerators(api):
        jname = cname[len('NPGPE_'):]
        if jname not in enums:
            problems.append('%s (= %d) has no @enum member %s' % (cname, value, jname))
            continue
        etype, base, jvalue = enums[jname]
        if jvalue != value:
            problems.append('@enum %s: %s = %d, the header says %d' % (etype, jname, jvalue, value))
        if base != 'Cint':
            problems.append('@enum %s must be ::Cint (C enums are int), is ::%s' % (etype, base))
    return problems, '%d ccalls of %d functions checked' % (
        len(re.findall(r'\bccall\s*\(', text)), len(called))



# Mistakes the checker must catch: (description, old text, new text) applied
# to the real binding; each must add at least one problem.
MUTATIONS = [
    ('size_t passed as Cint',
     '(Ptr{Cvoid}, Csize_t), opt, n)', '(Ptr{Cvoid}, Cint), opt, n)'),
    ('an argument type dropped',
     '(Ptr{Cvoid}, UInt64, Cdouble), opt, id, ret)', '(Ptr{Cvoid}, UInt64), opt, id, ret)'),
    ('a value dropped',
     '(Ptr{Cvoid}, UInt64, Cdouble), opt, id, ret)', '(Ptr{Cvoid}, UInt64, Cdouble), opt, id)'),
    ('wrong return type', 'Cstring, (Ptr{Cvoid},), opt)', 'Cint, (Ptr{Cvoid},), opt)'),
    ('misspelt function', ':npgpe_step, libnpgpe', ':npgpe_stepp, libnpgpe'),
    ('pointer depth', '(Ref{Ptr{Cvoid}}, Ptr{Cvoid}, Csize_t)', '(Ref{Cvoid}, Ptr{Cvoid}, Csize_t)'),
    ('renumbered enumerator', 'EINTERNAL = -99', 'EINTERNAL = -98'),
    ('one-element type not a tuple', '(Ptr{Cvoid},), opt), :npgpe_step)',
     '(Ptr{Cvoid}), opt), :npgpe_step)'),
]


def main(argv):
    return binding_check.main(argv, __doc__, check, MUTATIONS, n_extra=1)


if __name__ == '__main__':
    sys.exit(main(sys.argv))
