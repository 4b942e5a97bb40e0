capi_sources = files(
  'npgpe.cpp',
  'lqr.cpp',
  'quadrotor.cpp',
)
