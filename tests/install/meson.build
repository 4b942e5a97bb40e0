# Install into a temporary prefix (the library alone, cmocka hidden) and
# build user programs out of tree against it: C with pkg-config (shared,
# static, fully static), CMake, Fortran, Python, man pages. See
# install_test.py. Suite `install`, outside the default test setup:
# `meson test --setup full` (tests/run-all.sh) runs it.
install_py = find_program('/usr/bin/python3', 'python3')
install_programs = [meson.current_source_dir() / 'consumer.c']
# The C example users copy from, when it is there.
if import('fs').exists(meson.project_source_root() / 'examples' / 'lqr_ask_tell.c')
  install_programs += meson.project_source_root() / 'examples' / 'lqr_ask_tell.c'
endif
test('install-and-build-with-pkg-config', install_py,
  args : [files('install_test.py'),
          '--meson'] + find_program('meson').full_path() + [
          '--cc'] + cc.cmd_array() + [
          '--cxx'] + cxx.cmd_array() + (have_fortran ? [
          '--fc'] + meson.get_compiler('fortran').cmd_array() : []) + [
          '--source', meson.project_source_root(),
          '--programs'] + install_programs,
  suite : 'install', timeout : 1800)
