capi_sources = files(
  'npgpe.cpp',
  'checkpoint.cpp',
  'lqr.cpp',
  'quadrotor.cpp',
)
