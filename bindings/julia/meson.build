# No Julia runtime on the build machines: NPGPE.jl is checked as text. Every
# ccall must name an exported symbol with the header's arity and C types
# (check_ccalls.py), and the checker must catch planted mistakes (--selftest).
julia_check_args = [files('NPGPE.jl/src/NPGPE.jl'),
  meson.project_source_root() / 'include',
  libnpgpe.get_shared_lib()]
julia_check_env = {
  'NM' : find_program('nm').full_path(),
  'PYTHONDONTWRITEBYTECODE' : '1',
}
test('julia-ccalls-match-header-and-exports', bindings_python,
  args : [files('check_ccalls.py')] + julia_check_args,
  env : julia_check_env, suite : ['bindings', 'julia'])
test('julia-ccall-checker-catches-mistakes', bindings_python,
  args : [files('check_ccalls.py'), '--selftest'] + julia_check_args,
  env : julia_check_env, suite : ['bindings', 'julia'])
