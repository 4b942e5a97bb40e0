project('libnpgpe', ['c', 'cpp'],
  version : '1.0.0',
  license : 'MIT',
  meson_version : '>=1.0.0',
  default_options : ['c_std=c99', 'cpp_std=c++17', 'warning_level=2',
                     'buildtype=release', 'b_ndebug=if-release'])

# The ABI version (SONAME libnpgpe.so.1) moves only on an incompatible change;
# the library version above follows releases.
abi_version = '1'

cc = meson.get_compiler('c')
cxx = meson.get_compiler('cpp')
eigen = dependency('eigen3', version : '>=3.3', include_type : 'system')
gsl = dependency('gsl')
m_dep = cc.find_library('m', required : false)
thread_dep = dependency('threads')

inc = include_directories('include')

# Optional parts (meson_options.txt). Tests need cmocka; without it, or with
# -Dtests=disabled, nothing below tests/ is configured.
cmocka = dependency('cmocka', required : get_option('tests'))
build_tests = cmocka.found()
build_examples = not get_option('examples').disabled()
# The bindings install what a user links: the Python package (pure Python)
# and, when a Fortran compiler is found, the module npgpe.mod with the
# compiled module procedures (libnpgpe_fortran.a). Their directories are also
# variables of npgpe.pc (pythondir, fmoddir, fflags, flibs).
build_bindings = not get_option('bindings').disabled()
python = import('python').find_installation('/usr/bin/python3', required : false)
install_python = build_bindings and python.found()
python_dir = install_python ? python.get_install_dir(pure : true) : ''
# Relative to the prefix, as the other install directories.
if python_dir.startswith(get_option('prefix') + '/')
  python_dir = python_dir.replace(get_option('prefix') + '/', '')
endif
python_dir = python_dir.strip('/')
have_fortran = build_bindings and add_languages('fortran', native : false,
                                               required : get_option('bindings'))
# Debian's place for gfortran's modules (module format 15, gfortran 8 and later).
fortran_moddir = get_option('libdir') / 'fortran' / 'gfortran-mod-15'

subdir('include')
subdir('src')
if build_examples
  subdir('examples')
endif
if build_bindings
  subdir('bindings')
endif
subdir('docs')
if build_tests
  subdir('tests')
endif

# `meson test` runs the quick suites; `meson test --setup full` (what
# tests/run-all.sh runs) adds the install suite, which configures, builds and
# installs a second copy of the project.
add_test_setup('quick', exclude_suites : ['install'], is_default : true)
add_test_setup('full')
