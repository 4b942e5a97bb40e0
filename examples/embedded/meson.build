# A fixed-period host that allocates nothing after initialisation (see main.c).
embedded_tuner = static_library('embedded_tuner', 'tuner.c', dependencies : npgpe_dep)
embedded_loop = executable('embedded_loop', 'main.c',
  link_with : embedded_tuner, dependencies : npgpe_dep)

# Its guarantees, with the allocation counter of tests/reliability.
embedded_cmocka = dependency('cmocka', required : false)
if embedded_cmocka.found()
  test('embedded_reset_resumes_identically_and_periods_allocate_nothing',
    executable('test_embedded', 'test_embedded.c', '../../tests/reliability/alloc_counter.cpp',
      include_directories : include_directories('../../tests/reliability'),
      link_with : embedded_tuner, dependencies : [npgpe_dep, embedded_cmocka]),
    suite : ['embedded', 'c'], timeout : 120)
endif
