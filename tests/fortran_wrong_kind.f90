! Must not compile: default-real arrays where lpm_sim_add_particles takes real(c_double). ctest
! fortran_wrong_kind passes when the compiler refuses it naming both kinds, REAL(4) and REAL(8).
program fortran_wrong_kind
  use lpm
  implicit none
  type(lpm_sim_t) :: sim
  real :: x(1) = 0.5
  print *, lpm_sim_add_particles(sim, x, x, x, x)
end program fortran_wrong_kind
