core_sources = files(
  'engine.cpp',
  'checkpoint.cpp',
  'generator.cpp',
  'gaussian.cpp',
  'line_search.cpp',
  'newton_direction.cpp',
  'symmetric_eigen.cpp',
  'trust_region.cpp',
  'pending_samples.cpp',
  'regression_estimator.cpp',
  'sample_bound.cpp',
  'sigma_adaptation.cpp',
)
