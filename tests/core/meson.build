core_tests = [
  'test_api',
  'test_estimators',
  'test_lqr_convergence',
  'test_memory_bound',
  'test_newton_options',
  'test_noise_safeguard',
  'test_sample_bound',
  'test_stop_criteria',
  'test_bounds',
  'test_create_messages',
  'test_sample_reuse',
  'test_sigma_adaptation',
  'test_options',
  'test_misfit',
  'test_average_mean',
]
foreach t : core_tests
  exe = executable(t, t + '.c', 'helpers.c',
    dependencies : [npgpe_dep, cmocka, gsl, m_dep])
  test(t, exe, suite : 'core', timeout : 300)
endforeach

# Internals, through the static archive.
foreach t : ['test_newton_direction', 'test_symmetric_eigen', 'test_regression_stderr',
           'test_min_norm_fit', 'test_line_search', 'test_sigma_shape', 'test_stall_restart']
  test(t, executable(t, t + '.cpp', dependencies : [npgpe_internal_dep, cmocka]), suite : 'core')
endforeach

# With pieces of tests/reliability: the checkpoint envelope's reader
# (blob_layout.h) and the allocation counter.
foreach t, extra : {'test_stop_checkpoint' : ['helpers.c'],
                    'test_stop_no_alloc' : ['../reliability/alloc_counter.cpp'],
                    'test_step_work' : ['helpers.c', '../reliability/alloc_counter.cpp']}
  test(t, executable(t, t + '.c', extra,
    include_directories : include_directories('../reliability'),
    dependencies : [npgpe_dep, cmocka, gsl, m_dep]),
    suite : 'core')
endforeach

# The option table (src/core/options.def), the header's npgpe_option and
# docs/options.md agree, through the library's npgpe_option_info. A Python
# program loads the library: the docs suite, which the sanitizer runs leave
# to the plain build.
test('options-table-matches-header', find_program('/usr/bin/python3', 'python3'),
  args : [files('check_options.py'), 'check',
          meson.project_source_root() / 'include' / 'npgpe.h',
          meson.project_source_root() / 'src' / 'core' / 'options.def',
          meson.project_source_root() / 'docs' / 'options.md',
          libnpgpe.get_shared_lib().full_path()],
  env : {'PYTHONDONTWRITEBYTECODE' : '1'},
  depends : libnpgpe.get_shared_lib(),
  suite : 'docs')
