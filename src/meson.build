subdir('core')
subdir('models')
subdir('capi')

version_script = meson.current_source_dir() / 'npgpe.map'

# -ffp-contract=off: g++ fuses a * b + c into one FMA instruction where the
# target has one (AArch64, s390x, x86-64 with -march=haswell), even under
# -std=c++17, and the fused result is rounded once instead of twice. The
# same seed must give the same trajectory bit for bit on every platform.
# The same seed gives the same trajectory on every platform: no fused
# multiply-add (g++ contracts a*b+c on AArch64 and s390x) and no explicit SIMD in
# Eigen (SSE2 packets on x86-64, NEON fused multiply-adds on AArch64, scalar code
# on s390x sum in different orders).
# The core's Eigen configuration, also that of the benchmarks' floors.
npgpe_eigen_args = ['-DEIGEN_NO_DEBUG', '-DEIGEN_MPL2_ONLY', '-ffp-contract=off', '-DEIGEN_DONT_VECTORIZE']
npgpe_cpp_args = ['-DNPGPE_BUILDING'] + npgpe_eigen_args

# The C API translation units are compiled with -g whatever the build type:
# abidiff (tests/abi) reads the exported functions' signatures from their
# DWARF. Only these files, so that the Eigen-heavy core does not grow the
# library tenfold; -g does not change the generated code, and
# `meson install --strip` (or dh_strip) removes it as usual.
npgpe_capi = static_library('npgpe_capi', capi_sources,
  include_directories : [inc, include_directories('.')],
  dependencies : [eigen, gsl, m_dep],
  cpp_args : npgpe_cpp_args + (get_option('debug') ? [] : ['-g']),
  gnu_symbol_visibility : 'hidden',
  pic : true,
  install : false)

libnpgpe = both_libraries('npgpe',
  core_sources + models_sources,
  link_whole : npgpe_capi,
  include_directories : [inc, include_directories('.')],
  dependencies : [eigen, gsl, m_dep],
  cpp_args : npgpe_cpp_args,
  gnu_symbol_visibility : 'hidden',
  link_args : ['-Wl,--version-script=' + version_script],
  link_depends : version_script,
  version : meson.project_version(),
  soversion : abi_version,
  install : true)

# What programs inside this tree link against.
npgpe_dep = declare_dependency(link_with : libnpgpe.get_shared_lib(),
  include_directories : inc)
# Tests of internals link the static archive and see the core's headers.
# They compile the core's headers with the core's Eigen configuration: a
# translation unit with Eigen's SIMD on would lay out and free Eigen objects
# differently from the core's (an ODR violation ASan reports).
npgpe_internal_dep = declare_dependency(link_with : libnpgpe.get_static_lib(),
  include_directories : [inc, include_directories('.')],
  compile_args : ['-DEIGEN_DONT_VECTORIZE', '-ffp-contract=off'],
  dependencies : [eigen, gsl, m_dep])

# npgpe.pc, written from npgpe.pc.in rather than by pkgconfig.generate():
# handed the library, generate() turns its build dependencies into
# `Requires.private: eigen3, gsl`, and pkg-config resolves Requires.private
# even without --static, so every user would need Eigen's and GSL's .pc files.
# Eigen is header-only and internal; what the static archive needs at link
# time (GSL with the CBLAS it was built against, libstdc++, libm) is spelled
# out in Libs.private instead.
gsl_static_libs = ['-lgsl', '-lgslcblas']
if gsl.type_name() == 'pkgconfig'
  gsl_static_libs = ['-lgsl', gsl.get_variable(pkgconfig : 'GSL_CBLAS_LIB', default_value : '-lgslcblas')]
  gsl_libdir = gsl.get_variable(pkgconfig : 'libdir', default_value : '/usr/lib')
  if not (gsl_libdir == '/usr/lib' or gsl_libdir.startswith('/usr/lib/'))
    gsl_static_libs = ['-L' + gsl_libdir] + gsl_static_libs
  endif
endif
pc_conf = configuration_data()
pc_conf.set('prefix', get_option('prefix'))
# An absolute libdir or includedir stays as given ('${prefix}' / '/x' is '/x').
pc_conf.set('libdir', '${prefix}' / get_option('libdir'))
pc_conf.set('includedir', '${prefix}' / get_option('includedir'))
pc_conf.set('version', meson.project_version())
pc_conf.set('libs_private', ' '.join(gsl_static_libs + ['-lstdc++', '-lm']))
# Where the bindings are installed: the Python package's directory, and the
# Fortran module's with the flags that compile and link a program using it.
binding_variables = []
if install_python
  binding_variables += 'pythondir=' + ('${prefix}' / python_dir)
endif
if have_fortran
  binding_variables += ['fmoddir=' + ('${prefix}' / fortran_moddir),
                        'fflags=-I${fmoddir}',
                        'flibs=-L${libdir} -lnpgpe_fortran -lnpgpe']
endif
pc_conf.set('binding_variables', '\n'.join(binding_variables) + (binding_variables.length() > 0 ? '\n' : ''))
configure_file(input : 'npgpe.pc.in',
  output : 'npgpe.pc',
  configuration : pc_conf,
  install_dir : get_option('libdir') / 'pkgconfig')

# The CMake package: find_package(npgpe) gives the imported targets
# npgpe::npgpe and npgpe::npgpe_static (src/npgpeConfig.cmake.in).
cmake = import('cmake')
cmake_install_dir = get_option('libdir') / 'cmake' / 'npgpe'
cmake.write_basic_package_version_file(name : 'npgpe',
  version : meson.project_version(),
  compatibility : 'SameMajorVersion',
  install_dir : cmake_install_dir)
cmake_conf = configuration_data()
cmake_conf.set('INCLUDEDIR', get_option('includedir'))
cmake_conf.set('LIBDIR', get_option('libdir'))
cmake_conf.set('SOVERSION', abi_version)
cmake_conf.set('LIBS_PRIVATE', ' '.join(gsl_static_libs + ['-lstdc++', '-lm']))
cmake.configure_package_config_file(name : 'npgpe',
  input : 'npgpeConfig.cmake.in',
  configuration : cmake_conf,
  install_dir : cmake_install_dir)
