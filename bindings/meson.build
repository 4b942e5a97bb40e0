# Language bindings of the C API. Each checks itself against include/*.h.
bindings_python = find_program('/usr/bin/python3', 'python3')
subdir('python')
if build_tests
  subdir('julia') # checks only: nothing to install
endif
subdir('fortran')
