# examples/mpi defines mpi_quadrotor when MPI is found (and -Dexamples is not disabled).
mpirun = find_program('mpirun', 'mpiexec', required : false)
if is_variable('mpi_quadrotor') and mpirun.found()
  test('mpi_two_ranks_give_the_single_process_trajectory',
    find_program('test_mpi_trajectory.sh'),
    args : [mpirun.full_path(), mpi_quadrotor.full_path()],
    depends : mpi_quadrotor,
    env : ['OMPI_ALLOW_RUN_AS_ROOT=1', 'OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1',
           'OMPI_MCA_rmaps_base_oversubscribe=1'],
    suite : 'mpi',
    timeout : 120)
endif
