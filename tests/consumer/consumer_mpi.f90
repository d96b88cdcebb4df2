! An out-of-tree host of the installed module lpm_mpi (tests/install_consumer.sh): it compiles
! against lpm.mod and lpm_mpi.mod from the prefix and runs with only its own RUNPATH to the
! prefix's lib (liblpm_mpi_fortran's $ORIGIN finds liblpm_mpi and liblpm). It makes no MPI call
! (lpm_sim_create_mpi is only referenced: run with an argument it would need MPI_Init).
program consumer_mpi
  use lpm
  use lpm_mpi
  implicit none
  type(lpm_scene_t) :: scene
  type(lpm_sim_t) :: sim
  integer :: status
  status = lpm_scene_create(scene)
  if (command_argument_count() > 0) status = lpm_sim_create_mpi(scene, 0, sim=sim)
  print '(a, l1)', 'lpm_mpi: type(MPI_Comm) overloads: ', lpm_mpi_has_f08
  call lpm_scene_destroy(scene)
end program consumer_mpi
