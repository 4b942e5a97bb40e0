subdir('core')
subdir('models')
subdir('capi')

version_script = meson.current_source_dir() / 'npgpe.map'

libnpgpe = both_libraries('npgpe',
  core_sources + models_sources + capi_sources,
  include_directories : [inc, include_directories('.')],
  dependencies : [eigen, gsl, m_dep],
  cpp_args : ['-DNPGPE_BUILDING', '-DEIGEN_NO_DEBUG', '-DEIGEN_MPL2_ONLY'],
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
npgpe_internal_dep = declare_dependency(link_with : libnpgpe.get_static_lib(),
  include_directories : [inc, include_directories('.')],
  dependencies : [eigen, gsl, m_dep])

pkg = import('pkgconfig')
pkg.generate(libnpgpe,
  name : 'npgpe',
  filebase : 'npgpe',
  description : 'Newton policy gradients with parameter exploration',
  libraries_private : ['-lstdc++', '-lm'],
  requires_private : ['gsl'])
