core_tests = [
  'test_api',
  'test_estimators',
  'test_lqr_convergence',
  'test_memory_bound',
  'test_newton_options',
  'test_sample_bound',
  'test_sample_reuse',
]
foreach t : core_tests
  exe = executable(t, t + '.c', 'helpers.c',
    dependencies : [npgpe_dep, cmocka, gsl, m_dep])
  test(t, exe, suite : 'core', timeout : 300)
endforeach

# Internals, through the static archive.
test('test_newton_direction',
  executable('test_newton_direction', 'test_newton_direction.cpp',
    dependencies : [npgpe_internal_dep, cmocka]),
  suite : 'core')

test('test_regression_stderr',
  executable('test_regression_stderr', 'test_regression_stderr.cpp',
    dependencies : [npgpe_internal_dep, cmocka]),
  suite : 'core')
