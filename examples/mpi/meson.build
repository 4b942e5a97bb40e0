# The MPI example builds only where an MPI implementation is found (Debian:
# libopenmpi-dev); tests/mpi runs it when mpirun is there too.
mpi_dep = dependency('mpi', language : 'c', required : false)
if mpi_dep.found()
  mpi_quadrotor = executable('mpi_quadrotor', 'mpi_quadrotor.c', '../example_args.c',
    dependencies : [npgpe_dep, mpi_dep, m_dep])
endif
