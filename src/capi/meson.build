capi_sources = files(
  'npgpe.cpp',
  'stop.cpp',
  'checkpoint.cpp',
  'lqr.cpp',
  'quadrotor.cpp',
)
