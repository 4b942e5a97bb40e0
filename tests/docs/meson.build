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
