foreach t : ['test_lqr', 'test_quadrotor', 'test_table2_calibration']
  test(t, executable(t, t + '.c', dependencies : [npgpe_dep, cmocka, m_dep]),
    suite : 'models', timeout : 120)
endforeach

# The allocation counter of tests/reliability, interposed in this executable.
test('test_flight_no_alloc',
  executable('test_flight_no_alloc', 'test_flight_no_alloc.c', '../reliability/alloc_counter.cpp',
    include_directories : include_directories('../reliability'),
    dependencies : [npgpe_dep, cmocka]),
  suite : 'models', timeout : 120)

test('test_quadrotor_threads',
  executable('test_quadrotor_threads', 'test_quadrotor_threads.c',
    dependencies : [npgpe_dep, cmocka, thread_dep]),
  suite : 'models', timeout : 120)
