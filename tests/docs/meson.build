# Documentation and packaging metadata checked against their sources.
docs_py = find_program('/usr/bin/python3', 'python3')
docs_env = {'PYTHONDONTWRITEBYTECODE' : '1'}
test('every-public-function-has-a-doc-comment', docs_py,
  args : [files('doc_comments.py'), 'check',
          meson.project_source_root() / 'include' / 'npgpe.h',
          meson.project_source_root() / 'include' / 'npgpe_models.h'],
  env : docs_env, suite : 'docs')
test('version-files-match-meson-build', docs_py,
  args : [files('check_version.py'), meson.project_version(), meson.project_source_root()],
  env : docs_env, suite : 'docs')

# The runs, iterations and flights stated under the paper tables of
# docs/paper.md are those the programs run by default.
if is_variable('paper_programs')
  settings_args = [files('check_settings.py'), meson.project_source_root() / 'docs' / 'paper.md']
  paper_exes = []
  foreach name, exe : paper_programs
    settings_args += name + '=' + exe.full_path()
    paper_exes += exe
  endforeach
  test('paper-docs-state-the-programs-default-settings', docs_py,
    args : settings_args,
    depends : paper_exes,
    env : docs_env, suite : 'docs')
endif
