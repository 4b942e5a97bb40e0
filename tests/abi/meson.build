# The stable ABI: exported symbols, SONAME, version, header rules, and the
# libabigail baseline. Every check reads the API from include/*.h.
abi_py = find_program('/usr/bin/python3', 'python3')
abi_env = {
  'PYTHONDONTWRITEBYTECODE' : '1',
  'NM' : find_program('nm').full_path(),
  'READELF' : find_program('readelf').full_path(),
}
abidw = find_program('abidw', required : false)
abidiff = find_program('abidiff', required : false)
if abidw.found() and abidiff.found()
  abi_env += {'ABIDW' : abidw.full_path(), 'ABIDIFF' : abidiff.full_path()}
else
  warning('abigail-tools not found: the ABI baseline tests will be skipped')
endif

public_include_dir = meson.project_source_root() / 'include'
libnpgpe_shared = libnpgpe.get_shared_lib()
check_library = files('check_library.py')
abi_check = files('abi_check.py')

test('exported-symbols-equal-header-functions', abi_py,
  args : [check_library, 'exports', public_include_dir, libnpgpe_shared, 'NPGPE_' + abi_version],
  env : abi_env, suite : 'abi')
test('soname-is-abi-version', abi_py,
  args : [check_library, 'soname', libnpgpe_shared, 'libnpgpe.so.' + abi_version],
  env : abi_env, suite : 'abi')
test('public-enums-have-fixed-values', abi_py,
  args : [check_library, 'header-rules', public_include_dir],
  env : abi_env, suite : 'abi')
test('static-archive-defines-only-npgpe-names', abi_py,
  args : [check_library, 'static-names', libnpgpe.get_static_lib()],
  env : abi_env, suite : 'abi')

test_version = executable('test_version', 'test_version.c',
  c_args : ['-DNPGPE_PROJECT_VERSION="@0@"'.format(meson.project_version())],
  dependencies : [npgpe_dep, cmocka])
test('library-version-is-the-release-in-meson-build', test_version, suite : 'abi')

test('abidiff-against-baseline', abi_py,
  args : [abi_check, 'check', libnpgpe_shared, public_include_dir, meson.current_source_dir()],
  env : abi_env, suite : 'abi', timeout : 300)
test('abidiff-gate-verdicts', abi_py,
  args : [abi_check, 'selftest'] + cc.cmd_array(),
  env : abi_env, suite : 'abi', timeout : 300)
