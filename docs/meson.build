# The reference manual from the headers' /** */ comments: HTML in
# build/docs/html (`meson compile -C build docs`) and man pages installed in
# share/man/man3: npgpe.h(3) and npgpe_models.h(3) with every declaration,
# npgpe(3) and npgpe_models(3) pointing at them, one link page per function
# (`man npgpe_step`).
doxygen = find_program('doxygen', required : get_option('docs'))
if doxygen.found()
  doxyfile = configure_file(input : 'Doxyfile.in', output : 'Doxyfile',
    configuration : {
      'VERSION' : meson.project_version(),
      'OUTDIR' : meson.current_build_dir(),
      'INPUT' : ' '.join([meson.project_source_root() / 'include' / 'npgpe.h',
                          meson.project_source_root() / 'include' / 'npgpe_models.h']),
    })
  custom_target('docs',
    input : [doxyfile, files('../include/npgpe.h', '../include/npgpe_models.h')],
    output : ['html', 'man3'],
    command : [find_program('/usr/bin/python3', 'python3'), files('doxygen.py'),
               doxygen, '@INPUT0@', meson.current_build_dir()],
    build_by_default : true,
    install : true,
    install_dir : [false, get_option('mandir')])
endif
