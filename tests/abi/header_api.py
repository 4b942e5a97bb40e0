"""The public C interface of libnpgpe, read from its headers.

Every test that compares something with "the API" (the exported symbols, the
Julia ccalls, the Fortran interfaces, the Python prototypes) gets it from
here, so that a function added to include/*.h is picked up without editing
any list. The parser knows the subset of C the public headers use: NPGPE_API
function declarations, typedef'd enums with explicit values, opaque struct
typedefs, function pointer typedefs (callbacks), object-like integer #defines. Anything it does not understand in a
declaration is an error, not a guess.
"""

import os
import re

# Words that make up a C type name; a declarator whose last word is not one of
# these (nor a typedef) names the parameter.
_TYPE_WORDS = {
    'void', 'char', 'short', 'int', 'long', 'float', 'double', 'signed',
    'unsigned', '_Bool', 'size_t', 'ptrdiff_t',
    'int8_t', 'int16_t', 'int32_t', 'int64_t',
    'uint8_t', 'uint16_t', 'uint32_t', 'uint64_t',
}
_QUALIFIERS = {'const', 'volatile', 'restrict'}

# Canonical spellings of the multi-word builtins.
_CANON = {
    'signed char': 'signed char', 'unsigned char': 'unsigned char',
    'short': 'short', 'short int': 'short', 'signed short': 'short',
    'unsigned short': 'unsigned short', 'unsigned short int': 'unsigned short',
    'int': 'int', 'signed': 'int', 'signed int': 'int',
    'unsigned': 'unsigned int', 'unsigned int': 'unsigned int',
    'long': 'long', 'long int': 'long', 'signed long': 'long',
    'unsigned long': 'unsigned long', 'unsigned long int': 'unsigned long',
    'long long': 'long long', 'unsigned long long': 'unsigned long long',
}


class HeaderError(Exception):
    pass


class CType:
    """A parameter or return type: base name, constness of the base, pointer depth.

    kind is 'builtin', 'enum', 'opaque' (a struct known only by pointer) or
    'callback' (a function pointer typedef, api.callbacks[base], at depth 0).
    Top-level const (double *const p) does not change the ABI and is dropped;
    an array parameter (double x[12]) is the pointer it decays to.
    """

    def __init__(self, base, kind, const=False, depth=0):
        self.base, self.kind, self.const, self.depth = base, kind, const, depth

    def is_pointer(self):
        return self.depth > 0

    def pointee(self):
        return CType(self.base, self.kind, self.const, self.depth - 1)

    def __eq__(self, other):
        return (self.base, self.kind, self.const, self.depth) == \
            (other.base, other.kind, other.const, other.depth)

    def __repr__(self):
        return ('const ' if self.const else '') + self.base + '*' * self.depth


class Function:
    def __init__(self, name, ret, params, header, line):
        self.name, self.ret, self.params = name, ret, params
        self.header, self.line = header, line

    def where(self):
        return '%s:%d' % (self.header, self.line)

    def __repr__(self):
        return '%r %s(%s)' % (self.ret, self.name,
                              ', '.join('%r %s' % (t, n) for t, n in self.params))


class Enum:
    def __init__(self, name, enumerators, header, line):
        self.name = name
        self.enumerators = enumerators  # list of (name, value or None if implicit)
        self.header, self.line = header, line


class Api:
    def __init__(self):
        self.functions = {}   # name -> Function, in declaration order
        self.enums = {}       # typedef name -> Enum
        self.opaque = set()   # typedef names of opaque structs
        self.callbacks = {}   # typedef name -> Function, of function pointer typedefs
        self.structs = []     # (name, first member declaration, header, line) of defined structs
        self.defines = {}     # NAME -> int, object-like integer macros
        self.headers = []

    def constants(self):
        """Every enumerator and integer macro: NAME -> value."""
        out = dict(self.defines)
        for e in self.enums.values():
            for n, v in e.enumerators:
                out[n] = v
        return out


def _strip_comments(text):
    # Keep newlines so that line numbers survive.
    def blank(m):
        return re.sub(r'[^\n]', ' ', m.group(0))
    text = re.sub(r'/\*.*?\*/', blank, text, flags=re.S)
    return re.sub(r'//[^\n]*', blank, text)


def _int_value(expr):
    expr = expr.strip()
    while expr.startswith('(') and expr.endswith(')'):
        expr = expr[1:-1].strip()
    m = re.fullmatch(r'([-+]?)\s*(0[xX][0-9a-fA-F]+|\d+)[uUlL]*', expr)
    if not m:
        raise HeaderError('not an integer constant: %r' % expr)
    v = int(m.group(2), 0)
    return -v if m.group(1) == '-' else v


def _line_of(text, pos):
    return text.count('\n', 0, pos) + 1


def parse_type(decl, api, allow_name=True):
    """(CType, parameter name or None) of one declaration like 'const double *mean0'."""
    decl = decl.strip()
    array = False
    m = re.search(r'\[[^\]]*\]\s*$', decl)
    if m:
        array = True
        decl = decl[:m.start()]
    if re.search(r'[()\[\]]', decl):
        raise HeaderError('unsupported declarator (function pointer or nested array): %r' % decl)
    tokens = re.findall(r'\*|[A-Za-z_]\w*', decl)
    if ''.join(tokens).replace('*', '') != re.sub(r'[\s*]', '', decl):
        raise HeaderError('unparsed characters in %r' % decl)
    name = None
    if allow_name and tokens and tokens[-1] != '*' and tokens[-1] not in _QUALIFIERS:
        last = tokens[-1]
        words_before = [t for t in tokens[:-1] if t != '*' and t not in _QUALIFIERS]
        if words_before and last not in _TYPE_WORDS and last not in api.enums \
                and last not in api.opaque and last not in api.callbacks:
            name = last
            tokens = tokens[:-1]
    const = False
    depth = 0
    words = []
    for t in tokens:
        if t == '*':
            depth += 1
        elif t in _QUALIFIERS:
            if depth == 0:
                const = const or t == 'const'
            # a qualifier after a '*' qualifies the pointer itself: no ABI effect
            # for the top level, and the headers use no other kind
        elif t == 'struct' or t == 'enum':
            words.append(t)
        else:
            if depth:
                raise HeaderError('type word after "*" in %r' % decl)
            words.append(t)
    if array:
        depth += 1
    if not words:
        raise HeaderError('no type in %r' % decl)
    if words[0] in ('struct', 'enum'):
        if len(words) != 2:
            raise HeaderError('bad tagged type in %r' % decl)
        base = words[1]
        kind = 'opaque' if words[0] == 'struct' else 'enum'
    elif len(words) == 1 and (words[0] in api.enums):
        base, kind = words[0], 'enum'
    elif len(words) == 1 and words[0] in api.opaque:
        base, kind = words[0], 'opaque'
    elif len(words) == 1 and words[0] in api.callbacks:
        base, kind = words[0], 'callback'
    else:
        joined = ' '.join(words)
        if any(w not in _TYPE_WORDS for w in words):
            raise HeaderError('unknown type %r in %r' % (joined, decl))
        base, kind = _CANON.get(joined, joined), 'builtin'
    return CType(base, kind, const, depth), name


def _parse_params(text, api):
    text = text.strip()
    if text == 'void' or text == '':
        if text == '':
            raise HeaderError('empty parameter list (write "void")')
        return []
    params = []
    for p in text.split(','):
        if p.strip() == '...':
            raise HeaderError('variadic functions are not supported by the bindings')
        params.append(parse_type(p, api))
    return params


def parse_header(path, api):
    raw = open(path, encoding='utf-8').read()
    header = os.path.basename(path)
    api.headers.append(header)
    for m in re.finditer(r'^[ \t]*#[ \t]*define[ \t]+([A-Z][A-Z0-9_]*)[ \t]+([^\n]+)$', raw, re.M):
        body = _strip_comments(m.group(2)).strip()
        try:
            api.defines[m.group(1)] = _int_value(body)
        except HeaderError:
            pass  # not an integer macro (NPGPE_API and the like)
    text = _strip_comments(raw)
    # Preprocessor lines (with continuations) become blank lines.
    text = re.sub(r'^[ \t]*#(?:[^\n]*\\\n)*[^\n]*', lambda m: '\n' * m.group(0).count('\n'),
                  text, flags=re.M)

    for m in re.finditer(r'\btypedef\s+struct\s+(\w+)\s+(\w+)\s*;', text):
        api.opaque.add(m.group(2))
        api.opaque.add(m.group(1))
    for m in re.finditer(r'\b(typedef\s+)?enum\s*(\w*)\s*\{([^}]*)\}\s*(\w*)\s*;', text):
        name = m.group(4) if m.group(1) else m.group(2)
        if not name:
            raise HeaderError('%s:%d: anonymous enum without typedef name'
                              % (header, _line_of(text, m.start())))
        enumerators = []
        for item in m.group(3).split(','):
            item = item.strip()
            if not item:
                continue
            if '=' in item:
                n, v = item.split('=', 1)
                enumerators.append((n.strip(), _int_value(v)))
            else:
                enumerators.append((item, None))
        api.enums[name] = Enum(name, enumerators, header, _line_of(text, m.start()))
    for m in re.finditer(r'\b(?:typedef\s+)?struct\s+(\w+)\s*\{([^}]*)\}', text):
        first = m.group(2).split(';', 1)[0].strip()
        api.structs.append((m.group(1), first, header, _line_of(text, m.start())))

    for m in re.finditer(r'\btypedef\s+([^;(){}]+?)\(\s*\*\s*(\w+)\s*\)\s*\(([^()]*)\)\s*;', text):
        ret, _ = parse_type(m.group(1), api, allow_name=False)
        api.callbacks[m.group(2)] = Function(m.group(2), ret, _parse_params(m.group(3), api), header,
                                             _line_of(text, m.start()))

    for m in re.finditer(r'\bNPGPE_API\b', text):
        end = text.find(';', m.end())
        if end < 0:
            raise HeaderError('%s:%d: NPGPE_API without a declaration'
                              % (header, _line_of(text, m.start())))
        decl = ' '.join(text[m.end():end].split())
        d = re.fullmatch(r'(.+?)\b(\w+)\s*\((.*)\)', decl)
        if not d or '(' in d.group(3) or '{' in decl:
            raise HeaderError('%s:%d: cannot parse %r' % (header, _line_of(text, m.start()), decl))
        ret, _ = parse_type(d.group(1), api, allow_name=False)
        f = Function(d.group(2), ret, _parse_params(d.group(3), api), header,
                     _line_of(text, m.start()))
        if f.name in api.functions:
            raise HeaderError('%s: %s declared twice' % (f.where(), f.name))
        api.functions[f.name] = f


def load(include_dir):
    """The Api of every header in include_dir (the installed public headers)."""
    api = Api()
    headers = sorted(f for f in os.listdir(include_dir) if f.endswith('.h'))
    if not headers:
        raise HeaderError('no headers in %s' % include_dir)
    # Typedefs first, in every header, so that a declaration may use a type
    # from a header parsed later.
    pre = Api()
    for h in headers:
        try:
            parse_header(os.path.join(include_dir, h), pre)
        except HeaderError:
            pass
    api.enums, api.opaque = pre.enums, pre.opaque
    for h in headers:
        parse_header(os.path.join(include_dir, h), api)
    return api


if __name__ == '__main__':
    import sys
    a = load(sys.argv[1] if len(sys.argv) > 1 else 'include')
    for f in a.functions.values():
        print(f.where(), f)
    for e in a.enums.values():
        print('enum', e.name, e.enumerators)
    print('opaque', sorted(a.opaque))
    print('defines', a.defines)
