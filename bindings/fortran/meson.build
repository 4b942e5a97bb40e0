# The Fortran module is checked against the header without a compiler
# (check_interfaces.py), then built with gfortran and run on an objective
# written in Fortran. Without gfortran only the second part is skipped.
fortran_check_args = [files('npgpe.f90'),
  meson.project_source_root() / 'include',
  meson.project_source_root() / 'tests' / 'abi']
test('fortran-interfaces-match-header', bindings_python,
  args : [files('check_interfaces.py')] + fortran_check_args,
  env : {'PYTHONDONTWRITEBYTECODE' : '1'}, suite : ['bindings', 'fortran'])
test('fortran-interface-checker-catches-mistakes', bindings_python,
  args : [files('check_interfaces.py'), '--selftest'] + fortran_check_args,
  env : {'PYTHONDONTWRITEBYTECODE' : '1'}, suite : ['bindings', 'fortran'])

if add_languages('fortran', required : false, native : false)
  fortran_quadratic = executable('test_fortran_quadratic',
    'npgpe.f90', 'tests/test_quadratic.f90',
    fortran_args : ['-std=f2018'],
    link_with : libnpgpe.get_shared_lib(),
    link_language : 'fortran')
  test('fortran-newton-converges-on-a-quadratic', fortran_quadratic,
    suite : ['bindings', 'fortran'], timeout : 300)
else
  warning('no Fortran compiler: the Fortran binding is checked but not built ' +
          '(Debian: apt-get install gfortran)')
endif
