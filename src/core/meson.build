core_sources = files(
  'engine.cpp',
  'checkpoint.cpp',
  'generator.cpp',
  'gaussian.cpp',
  'newton_direction.cpp',
  'symmetric_eigen.cpp',
  'pending_samples.cpp',
  'sample_bound.cpp',
)
