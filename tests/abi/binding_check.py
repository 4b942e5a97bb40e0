"""What the binding checkers (bindings/fortran/check_interfaces.py,
bindings/julia/check_ccalls.py) share: the command line, the API read from
the headers by header_api, the functions every binding must bind, and the
selftest that plants known mistakes and expects each to be caught.

A checker is check(text, api, *extra) -> (problems, summary line), where text
is its binding's source and extra the checker's own arguments (the built
library for Julia). The command line of every checker is
    CHECKER [--selftest] SOURCE... INCLUDE_DIR EXTRA...
with the SOURCEs read as one text. Each checker finds this module (and
header_api) in tests/abi, two folders up from its own.
"""

import sys

import header_api

CORE_HEADER = 'npgpe.h'


def core_functions(api):
    """Names of the functions every binding binds: those of npgpe.h."""
    return {n for n, f in api.functions.items() if f.header == CORE_HEADER}


def core_enumerators(api):
    """(enumerator, value) of every enum of npgpe.h, in header order."""
    return [(n, v) for e in api.enums.values() if e.header == CORE_HEADER
            for n, v in e.enumerators]


def declared(api, cname, nargs, where):
    """(the header's Function, None) if cname is declared with nargs
    parameters, else (None, the problem)."""
    f = api.functions.get(cname)
    if f is None:
        return None, '%s: %s is declared in no public header' % (where, cname)
    if nargs != len(f.params):
        return None, '%s: %s takes %d arguments (%s), the binding declares %d' % (
            where, cname, len(f.params), f, nargs)
    return f, None


def unbound(api, bound, how):
    """A problem for every core function that `bound` lacks."""
    return ['%s (%s) %s' % (n, api.functions[n].where(), how)
            for n in sorted(core_functions(api) - set(bound))]


def selftest(text, api, extra, check, mutations):
    """0 if the clean text passes and every mutation (what, old, new) is caught."""
    base, _ = check(text, api, *extra)
    if base:
        print('selftest needs a clean binding first:', *base, sep='\n  ')
        return 1
    failures = 0
    for what, old, new in mutations:
        if old not in text:
            print('selftest: %r not found in the binding (update the mutations)' % old)
            failures += 1
            continue
        problems, _ = check(text.replace(old, new, 1), api, *extra)
        failures += not problems
        print('%-32s %s' % (what, ('caught: ' + problems[0]) if problems else 'NOT CAUGHT'))
    return 1 if failures else 0


def main(argv, usage, check, mutations, n_extra=0):
    """The checker's exit status: 0 pass, 1 fail (usage on bad arguments)."""
    args = [a for a in argv[1:] if a != '--selftest']
    if len(args) < 2 + n_extra:
        sys.exit(usage)
    sources, include_dir = args[:-1 - n_extra], args[-1 - n_extra]
    extra = args[len(args) - n_extra:]
    api = header_api.load(include_dir)
    text = '\n'.join(open(s, encoding='utf-8').read() for s in sources)
    if '--selftest' in argv:
        return selftest(text, api, extra, check, mutations)
    problems, summary = check(text, api, *extra)
    print('%s, against %s (%d core functions)'
          % (summary, ', '.join(api.headers), len(core_functions(api))))
    for p in problems:
        print('FAIL:', p)
    return 1 if problems else 0
