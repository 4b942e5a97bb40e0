# Reliability: no allocation in the loop, checkpoints, misuse, extreme
# returns, thread safety, and replay of the fuzzers' corpora.
test('test_no_alloc',
  executable('test_no_alloc', 'test_no_alloc.c', 'alloc_counter.cpp',
    dependencies : [npgpe_dep, cmocka]),
  suite : ['reliability', 'c'], timeout : 300)

# Every create function under injected allocation failure: NPGPE_ENOMEM,
# silent, GSL's error handler untouched.
test('test_create_enomem',
  executable('test_create_enomem', 'test_create_enomem.c', 'alloc_counter.cpp',
    dependencies : [npgpe_dep, cmocka, gsl]),
  suite : ['reliability', 'c'], timeout : 300)

# docs/checkpoint-format.md's field listings, printed by the code that reads
# and writes blobs: the document must hold exactly what it prints.
checkpoint_format = executable('checkpoint_format', 'checkpoint_format.cpp',
  dependencies : [npgpe_internal_dep])
format_doc = meson.project_source_root() / 'docs' / 'checkpoint-format.md'
test('checkpoint_format_document', checkpoint_format, args : ['--check', format_doc],
  suite : ['reliability', 'docs'])

# The generator against GSL's gsl_rng_mt19937, which wrote the old blobs.
test('test_generator',
  executable('test_generator', 'test_generator.cpp',
    dependencies : [npgpe_internal_dep, gsl, cmocka]),
  suite : ['reliability', 'c'], timeout : 300)

test('test_checkpoint',
  executable('test_checkpoint', 'test_checkpoint.c',
    c_args : ['-DNPGPE_FORMAT_DOC="' + format_doc + '"'],
    dependencies : [npgpe_dep, cmocka, m_dep]),
  suite : ['reliability', 'c'], timeout : 600)

foreach t : ['test_misuse', 'test_return_magnitudes']
  test(t, executable(t, t + '.c', dependencies : [npgpe_dep, cmocka, m_dep]),
    suite : ['reliability', 'c'], timeout : 300)
endforeach

test('test_threads',
  executable('test_threads', 'test_threads.c', dependencies : [npgpe_dep, cmocka, thread_dep]),
  suite : ['reliability', 'c', 'threads'], timeout : 300)

# The fuzzers' seed corpus and kept reproducers, replayed without libFuzzer.
foreach t : ['api', 'load']
  test('fuzz_replay_' + t,
    executable('fuzz_replay_' + t, '../fuzz/fuzz_' + t + '.c', '../fuzz/replay.c',
      dependencies : [npgpe_dep, m_dep]),
    args : [meson.current_source_dir() / '../fuzz/corpus' / t],
    suite : ['reliability', 'c', 'fuzz'], timeout : 300)
endforeach
