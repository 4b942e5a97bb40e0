# Benchmarks: built, never run by `meson test`.
bench_models = executable('bench_models', 'bench_models.c', dependencies : npgpe_dep)

# The optimizer against its floors (tests/bench/RESULTS.md; run.sh runs it
# with the Python alternative). The floors, Eigen's solver among them, and
# the library's eigensolver are compiled here with the library's flags (no
# SIMD, no contraction), so that a ratio compares algorithms, not flags.
bench_optimizer = executable('bench_optimizer', 'bench_optimizer.c', 'bench_floors.cpp',
  '../../src/core/symmetric_eigen.cpp',
  include_directories : include_directories('../../src'),
  cpp_args : npgpe_eigen_args,
  dependencies : [npgpe_dep, eigen, gsl, m_dep])

# Episodes to a target: libnpgpe's Newton options against CMA-ES
# (sample_efficiency.sh runs it beside cmaes_alternative.py).
bench_sample_efficiency = executable('bench_sample_efficiency', 'bench_sample_efficiency.c',
  dependencies : [npgpe_dep, gsl, m_dep])

# Where a quadrotor flight's time goes, against its right-hand-side floor.
bench_flight = executable('bench_flight', 'bench_flight.cpp', dependencies : npgpe_internal_dep)
# libnpgpe beside CMA-ES (python3-cmaes) and NLopt BOBYQA (python3-nlopt) on
# test functions, the bundled LQR and the quadrotor, deterministic and noisy
# (docs/beyond-the-paper.md): `ninja -C build bench-peers`, or
#   tests/bench/bench_peers.py build/src/libnpgpe.so [--seeds N] [--only TEXT]
run_target('bench-peers',
  command : [find_program('python3', '/usr/bin/python3'), files('bench_peers.py'),
             libnpgpe.get_shared_lib()])
