# `meson install` installs the package into Debian's dist-packages under the
# prefix (npgpe.pc's pythondir), with _installed.py recording the libdir, so
# that the installed package loads the installed library without
# environment variables.
if install_python
  install_subdir('npgpe', install_dir : python_dir, exclude_directories : ['__pycache__'])
  configure_file(input : '_installed.py.in', output : '_installed.py',
    configuration : {'libdir' : get_option('prefix') / get_option('libdir')},
    install_dir : python_dir / 'npgpe')
endif
if not build_tests
  subdir_done()
endif

# The ctypes binding: nothing to build; its unittest suites run against the
# library of this build tree, with Debian's interpreter (which has numpy).
python_test_env = {
  'NPGPE_LIBRARY' : libnpgpe.get_shared_lib().full_path(),
  'PYTHONPATH' : meson.current_source_dir(),
  'NPGPE_INCLUDE_DIR' : meson.project_source_root() / 'include',
  'NPGPE_HEADER_API' : meson.project_source_root() / 'tests' / 'abi',
  'PYTHONDONTWRITEBYTECODE' : '1',
}
foreach t : ['test_prototypes', 'test_optimizer', 'test_models', 'test_stop_and_bounds']
  test('python-' + t.substring(5).replace('_', '-'), bindings_python,
    args : [files('tests/run.py'), t],
    env : python_test_env,
    depends : libnpgpe.get_shared_lib(),
    suite : ['bindings', 'python'],
    timeout : 300)
endforeach
