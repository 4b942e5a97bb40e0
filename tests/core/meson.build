core_tests = [
  'test_api',
  'test_estimators',
  'test_newton_direction',
  'test_lqr_convergence',
  'test_sample_bound',
]
foreach t : core_tests
  exe = executable(t, t + '.c', 'helpers.c',
    dependencies : [npgpe_dep, cmocka, m_dep])
  test(t, exe, suite : 'core', timeout : 300)
endforeach
