# Installed: the module file npgpe.mod in fortran_moddir (npgpe.pc's fmoddir;
# `gfortran $(pkg-config --variable=fflags npgpe) prog.f90
# $(pkg-config --variable=flibs npgpe)`) and the compiled module procedures in
# libnpgpe_fortran.a. A .mod file belongs to the compiler that wrote it.
# The module compiled is npgpe_module.f90: npgpe.f90 with, in place of its
# two include lines, the raw layer (constants and bind(c) interfaces) and the
# Fortran-terms functions that only translate scalar types, written from
# include/npgpe.h at build time, so every function of the header is bound
# without editing the module (and a header change recompiles it).
header_api_dir = meson.project_source_root() / 'tests' / 'abi'
npgpe_generated = custom_target('npgpe_module.f90',
  output : 'npgpe_module.f90',
  input : ['gen_interfaces.py', meson.project_source_root() / 'include' / 'npgpe.h',
           header_api_dir / 'header_api.py', 'npgpe.f90'],
  command : [bindings_python, '@INPUT0@', meson.project_source_root() / 'include', header_api_dir,
             '@INPUT3@', '@OUTPUT@'],
  env : {'PYTHONDONTWRITEBYTECODE' : '1'})
if have_fortran
  libnpgpe_fortran = static_library('npgpe_fortran', npgpe_generated,
    fortran_args : ['-std=f2018'],
    pic : true,
    install : true)
  # The compiler writes npgpe.mod into the library's private directory.
  custom_target('npgpe.mod',
    output : 'npgpe.mod',
    command : [bindings_python, '-c', 'import shutil, sys; shutil.copyfile(sys.argv[1], sys.argv[2])',
               meson.current_build_dir() / 'libnpgpe_fortran.a.p' / 'npgpe.mod', '@OUTPUT@'],
    depends : libnpgpe_fortran,
    install : true,
    install_dir : fortran_moddir)
endif
if not build_tests
  subdir_done()
endif

# The generated module is checked against the header without a compiler
# (check_interfaces.py), then built with gfortran and run on an objective
# written in Fortran. Without gfortran only the second part is skipped.
fortran_check_args = [npgpe_generated, meson.project_source_root() / 'include']
test('fortran-interfaces-match-header', bindings_python,
  args : [files('check_interfaces.py')] + fortran_check_args,
  env : {'PYTHONDONTWRITEBYTECODE' : '1'}, suite : ['bindings', 'fortran'])
test('fortran-interface-checker-catches-mistakes', bindings_python,
  args : [files('check_interfaces.py'), '--selftest'] + fortran_check_args,
  env : {'PYTHONDONTWRITEBYTECODE' : '1'}, suite : ['bindings', 'fortran'])

# A function and an enum added to a copy of the header reach the module
# (compiled too when gfortran is there).
test('fortran-module-follows-a-new-header-function', bindings_python,
  args : [files('test_generation.py', 'npgpe.f90'), meson.project_source_root() / 'include'] +
         (have_fortran ? meson.get_compiler('fortran').cmd_array() : []),
  env : {'PYTHONDONTWRITEBYTECODE' : '1'}, suite : ['bindings', 'fortran'])

if have_fortran
  fortran_quadratic = executable('test_fortran_quadratic',
    npgpe_generated, 'tests/test_quadratic.f90',
    fortran_args : ['-std=f2018'],
    link_with : libnpgpe.get_shared_lib(),
    link_language : 'fortran')
  test('fortran-newton-converges-on-a-quadratic', fortran_quadratic,
    suite : ['bindings', 'fortran'], timeout : 300)
else
  warning('no Fortran compiler: the Fortran binding is checked but not built ' +
          '(Debian: apt-get install gfortran)')
endif
