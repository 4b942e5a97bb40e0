# Worst-case numbers for embedded hosts, built and never run by `meson test`:
# tests/latency/run.sh runs them and docs/embedded.md holds their tables.
# Linked statically, as a controller's firmware would link libnpgpe.
npgpe_latency = executable('npgpe-latency', 'latency.c',
  include_directories : inc,
  link_with : libnpgpe.get_static_lib(),
  dependencies : [gsl, m_dep, thread_dep])

# The core alone compiled with -fstack-usage: one frame size per function
# (src/core/*.su beside its objects). Built by run.sh only.
npgpe_core_stack_usage = static_library('npgpe_core_stack_usage', core_sources,
  include_directories : [inc, include_directories('../../src')],
  dependencies : [eigen, gsl],
  cpp_args : npgpe_cpp_args + ['-fstack-usage'],
  gnu_symbol_visibility : 'hidden',
  build_by_default : false)
