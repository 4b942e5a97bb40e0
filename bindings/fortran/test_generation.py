#!/usr/bin/env python3
"""A function and an enum added to npgpe.h are in the Fortran module at the
next build, with no edit of npgpe.f90.

  test_generation.py npgpe.f90 INCLUDE_DIR [FORTRAN_COMPILER...]

Copies the headers, declares two functions and an enum in the copy of
npgpe.h, runs gen_interfaces.py on it and expects the declarations written
below (by hand, from the rules in gen_interfaces.py's docstring); then
check_interfaces.py must pass the module against the changed header, and,
given a compiler, the module must compile with -std=f2018. A table entry
naming a parameter the header lacks must be refused. Exit 0 pass, 1 fail.
"""

import os
import re
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, '..', '..', 'tests', 'abi'))
import check_interfaces  # noqa: E402
import gen_interfaces  # noqa: E402
import header_api  # noqa: E402

ADDED = '''
typedef enum npgpe_probe { NPGPE_PROBE_A = 0, NPGPE_PROBE_B = 7 } npgpe_probe;
NPGPE_API npgpe_status npgpe_probe_get(const npgpe *h, npgpe_probe p, double *value);
NPGPE_API npgpe_status npgpe_probe_info(npgpe_probe p, const char **name, size_t n, int on);
'''

EXPECTED_SPEC = [
    'integer(c_int), parameter, public :: NPGPE_PROBE_B = 7',
    "function c_npgpe_probe_get(h, p, value) bind(c, name='npgpe_probe_get')",
    'type(c_ptr), value :: h',
    'integer(c_int), value :: p',
    'real(c_double), intent(out) :: value',
    'integer(c_int) :: c_npgpe_probe_get',
    "function c_npgpe_probe_info(p, name, n, on) bind(c, name='npgpe_probe_info')",
    'type(c_ptr), intent(out) :: name',
    'integer(c_size_t), value :: n',
    'integer(c_int), value :: on',
]
EXPECTED_CONTAINS = [
    'integer function npgpe_probe_get(h, p, value) result(status)',
    'status = c_npgpe_probe_get(h, int(p, c_int), value)',
    'integer function npgpe_probe_info(p, name, n, on) result(status)',
    'character(len=:), allocatable, intent(out) :: name',
    'logical, intent(in) :: on',
    'if (n < 0) then',
    'status = c_npgpe_probe_info(int(p, c_int), t_name, int(n, c_size_t), c_bool_int(on))',
    'name = c_to_f_string(t_name)',
]


def main(argv):
    if len(argv) < 3:
        sys.exit(__doc__)
    module, include_dir, fc = argv[1], argv[2], argv[3:]
    module_text = open(module, encoding='utf-8').read()
    failures = []
    with tempfile.TemporaryDirectory() as tmp:
        inc = os.path.join(tmp, 'include')
        shutil.copytree(include_dir, inc)
        path = os.path.join(inc, 'npgpe.h')
        text = open(path, encoding='utf-8').read()
        end = text.rindex('#ifdef __cplusplus')
        open(path, 'w', encoding='utf-8').write(text[:end] + ADDED + text[end:])

        spec, contains = gen_interfaces.generate(inc, header_api, module_text)
        for want, got, where in ([(w, spec, 'npgpe_c.inc') for w in EXPECTED_SPEC]
                                 + [(w, contains, 'npgpe_f.inc') for w in EXPECTED_CONTAINS]):
            if want not in got:
                failures.append('%s lacks: %s' % (where, want))
        public = spec[spec.rindex('public ::'):]
        for name in ('c_npgpe_probe_get', 'npgpe_probe_get', 'npgpe_probe_info'):
            if not re.search(r'\b%s\b' % name, public):
                failures.append('npgpe_c.inc: %s is not public' % name)

        problems, summary = check_interfaces.check(
            '\n'.join((module_text, spec, contains)), header_api.load(inc))
        failures += ['check_interfaces: ' + p for p in problems]
        print(summary)

        if fc:
            source = os.path.join(tmp, 'npgpe_module.f90')
            open(source, 'w', encoding='utf-8').write(
                gen_interfaces.inline(module_text, spec, contains))
            r = subprocess.run(fc + ['-std=f2018', '-c', source, '-J' + tmp,
                                     '-o', os.path.join(tmp, 'npgpe.o')],
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
            if r.returncode:
                failures.append('the module does not compile:\n' + r.stdout)
            else:
                print('compiled with', ' '.join(fc))

        gen_interfaces.ARRAYS['npgpe_get_mean'] = {'mu': 'dim'}
        try:
            gen_interfaces.generate(include_dir, header_api, module_text)
            failures.append('an ARRAYS entry naming no parameter was accepted')
        except gen_interfaces.GenError as e:
            print('refused as it should be:', e)

    for f in failures:
        print('FAIL:', f)
    return 1 if failures else 0


if __name__ == '__main__':
    sys.exit(main(sys.argv))
