# Benchmarks: built, never run by `meson test`.
bench_models = executable('bench_models', 'bench_models.c', dependencies : npgpe_dep)
