! A Fortran host built out of tree against the installed module (use lpm) and liblpm_fortran.
program consumer_fortran
  use, intrinsic :: iso_c_binding, only: c_double
  use lpm
  implicit none
  type(lpm_scene_t) :: scene
  type(lpm_sim_t) :: sim
  real(c_double) :: particles

  call check(lpm_scene_create(scene))
  call check(lpm_scene_set(scene, "lattice.nx", 8))
  call check(lpm_scene_set(scene, "lattice.ny", 8))
  call check(lpm_scene_set(scene, "lattice.dx", 0.1_c_double))
  call check(lpm_scene_set(scene, "lattice.dy", 0.1_c_double))
  call check(lpm_scene_set(scene, "time.dt", 0.1_c_double))
  call check(lpm_scene_set(scene, "particle.diameter", 1.0e-3_c_double))
  call check(lpm_scene_set(scene, "particle.density", 2500.0_c_double))
  call check(lpm_sim_create(scene, sim))
  call check(lpm_sim_add_particles(sim, [0.41_c_double], [0.42_c_double], [0.1_c_double], [0.0_c_double]))
  call check(lpm_sim_step(sim, 3))
  call check(lpm_sim_get_real(sim, "particles", particles))
  if (particles /= 1.0_c_double) error stop "consumer_fortran: wrong particle count"
  print "(a, a, a)", "consumer_fortran: lumped ", lpm_version_string(), ", 1 particle after 3 steps"
  call lpm_sim_destroy(sim)
  call lpm_scene_destroy(scene)

contains

  subroutine check(status)
    integer, intent(in) :: status
    if (status /= LPM_OK) then
       print "(a)", "consumer_fortran: " // lpm_status_name(status) // ": " // lpm_last_error()
       error stop 1
    end if
  end subroutine check

end program consumer_fortran
