models_sources = files(
  'cascaded_pd_controller.cpp',
  'discounted_riccati.cpp',
  'finite_horizon_gain.cpp',
  'flight.cpp',
  'gsl_error_guard.cpp',
  'lqr_problem.cpp',
  'quadrotor.cpp',
  'quadrotor_dynamics.cpp',
  'reference_trajectory.cpp',
  'zoh_integrator.cpp',
)
