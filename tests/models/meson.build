foreach t : ['test_lqr', 'test_quadrotor', 'test_table2_calibration']
  test(t, executable(t, t + '.c', dependencies : [npgpe_dep, cmocka, m_dep]),
    suite : 'models', timeout : 120)
endforeach

# The allocation counter of tests/reliability, interposed in these executables.
foreach t : ['test_flight_no_alloc', 'test_lqr_rollout']
  test(t,
    executable(t, t + '.c', '../reliability/alloc_counter.cpp',
      include_directories : include_directories('../reliability'),
      dependencies : [npgpe_dep, cmocka, m_dep]),
    suite : 'models', timeout : 120)
endforeach

test('test_quadrotor_threads',
  executable('test_quadrotor_threads', 'test_quadrotor_threads.c',
    dependencies : [npgpe_dep, cmocka, thread_dep]),
  suite : 'models', timeout : 120)

# Internals, through the static archive.
test('test_rotor_terms',
  executable('test_rotor_terms', 'test_rotor_terms.cpp',
    dependencies : [npgpe_internal_dep, cmocka]),
  suite : 'models')
