# Benchmarks: built, never run by `meson test`.
bench_models = executable('bench_models', 'bench_models.c', dependencies : npgpe_dep)

# Episodes to a target: libnpgpe's Newton options against CMA-ES
# (sample_efficiency.sh runs it beside cmaes_alternative.py).
bench_sample_efficiency = executable('bench_sample_efficiency', 'bench_sample_efficiency.c',
  dependencies : [npgpe_dep, gsl, m_dep])
