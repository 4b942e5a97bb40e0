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

subdir('include')
subdir('src')
subdir('examples')
subdir('tests')
subdir('bindings')
