# Benchmarks: built, never run by `meson test`.
bench_models = executable('bench_models', 'bench_models.c', dependencies : npgpe_dep)

# The optimizer against its floors (tests/bench/RESULTS.md; run.sh runs it
# with the Python alternative). The floors use the library's eigensolver,
# compiled here with the library's flags.
bench_optimizer = executable('bench_optimizer', 'bench_optimizer.c', 'bench_floors.cpp',
  '../../src/core/symmetric_eigen.cpp',
  include_directories : include_directories('../../src'),
  cpp_args : ['-DEIGEN_NO_DEBUG', '-DEIGEN_MPL2_ONLY'],
  dependencies : [npgpe_dep, eigen, gsl, m_dep])

# Episodes to a target: libnpgpe's Newton options against CMA-ES
# (sample_efficiency.sh runs it beside cmaes_alternative.py).
bench_sample_efficiency = executable('bench_sample_efficiency', 'bench_sample_efficiency.c',
  dependencies : [npgpe_dep, gsl, m_dep])

# Where a quadrotor flight's time goes, against its right-hand-side floor.
bench_flight = executable('bench_flight', 'bench_flight.cpp', dependencies : npgpe_internal_dep)
