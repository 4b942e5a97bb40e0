# Language bindings of the C API. Each checks itself against include/*.h.
bindings_python = find_program('/usr/bin/python3', 'python3')
subdir('python')
subdir('julia')
subdir('fortran')
