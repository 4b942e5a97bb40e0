lqr_ask_tell = executable('lqr_ask_tell', 'lqr_ask_tell.c',
  dependencies : [npgpe_dep, m_dep])
fly_quadrotor = executable('fly_quadrotor', 'fly_quadrotor.c',
  dependencies : [npgpe_dep, m_dep])
subdir('paper')
