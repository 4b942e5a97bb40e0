lqr_ask_tell = executable('lqr_ask_tell', 'lqr_ask_tell.c',
  dependencies : [npgpe_dep, m_dep])
fly_quadrotor = executable('fly_quadrotor', 'fly_quadrotor.c',
  dependencies : [npgpe_dep, m_dep])
subdir('paper')
parallel_quadrotor = executable('parallel_quadrotor', 'parallel_quadrotor.c', 'example_args.c',
  dependencies : [npgpe_dep, m_dep, thread_dep])
subdir('mpi')
subdir('embedded')
