! The Fortran module beyond the example's surface: lpm_scene_get, lpm_sim_add_parcels (weights),
! memory checkpoints (lpm_sim_save / lpm_sim_load: the loaded copy steps to the same bits) and
! refusals (a short value buffer, mismatched array sizes). Exits non-zero on the first failure.
program test_fortran
  ! (exact real comparisons are intended: a restart must give the same bits)
  use, intrinsic :: iso_c_binding, only: c_double, c_int8_t
  use lpm
  implicit none
  type(lpm_scene_t) :: scene
  type(lpm_sim_t) :: sim, copy, damaged
  character(len=32) :: text
  character(len=3) :: short
  real(c_double) :: x(3), y(3), vx(3), vy(3), w(3), particles, steps
  real(c_double) :: a(8, 8), b(8, 8)
  integer(c_int8_t), allocatable :: bytes(:)

  call check(lpm_scene_create(scene), "scene_create")
  call check(lpm_scene_set(scene, "lattice.nx", 8), "nx")
  call check(lpm_scene_set(scene, "lattice.ny", 8), "ny")
  call check(lpm_scene_set(scene, "lattice.dx", 0.1_c_double), "dx")
  call check(lpm_scene_set(scene, "lattice.dy", 0.1_c_double), "dy")
  call check(lpm_scene_set(scene, "time.dt", 0.01_c_double), "dt")
  call check(lpm_scene_set(scene, "particle.diameter", 1.0e-3_c_double), "diameter")
  call check(lpm_scene_set(scene, "particle.density", 2500.0_c_double), "density")
  call check(lpm_scene_set(scene, "drag", "stokes"), "drag")
  call check(lpm_scene_set(scene, "collisions", "on"), "collisions")

  text = "unchanged"
  call check(lpm_scene_get(scene, "drag", text), "scene_get")
  if (text /= "stokes") call die("lpm_scene_get(drag) = '" // trim(text) // "', expected 'stokes'")
  short = "abc"
  call check(lpm_scene_get(scene, "collisions", short), "scene_get into 3 characters")
  if (short /= "on") call die("lpm_scene_get(collisions) = '" // short // "'")
  if (lpm_scene_get(scene, "particle.density", short) /= LPM_ERROR_SIZE_MISMATCH) &
       call die("lpm_scene_get into a too short value must be LPM_ERROR_SIZE_MISMATCH")
  if (short /= "on") call die("a refused lpm_scene_get changed its value")

  call check(lpm_sim_create(scene, sim), "sim_create")
  call lpm_scene_destroy(scene)
  x = [0.15_c_double, 0.42_c_double, 0.43_c_double]
  y = [0.35_c_double, 0.55_c_double, 0.56_c_double]
  vx = [0.1_c_double, -0.2_c_double, 0.3_c_double]
  vy = [0.0_c_double, 0.1_c_double, -0.1_c_double]
  w = [1.0e-3_c_double, 2.5_c_double, 1.0e6_c_double]
  if (lpm_sim_add_parcels(sim, x, y, vx, vy, w(1:2)) /= LPM_ERROR_SIZE_MISMATCH) &
       call die("mismatched weight size must be refused")
  call check(lpm_sim_add_parcels(sim, x, y, vx, vy, w), "add_parcels")
  call check(lpm_sim_get_real(sim, "particles", particles), "particles")
  if (abs(particles - sum(w)) > 1.0e-9_c_double * sum(w)) call die("particles /= sum of weights")
  call check(lpm_sim_step(sim, 3), "step")

  call check(lpm_sim_save(sim, bytes), "save")
  if (size(bytes) < 100) call die("checkpoint too small")
  call check(lpm_sim_load(bytes, copy), "load")
  call check(lpm_sim_get_real(copy, "steps", steps), "steps")
  if (steps /= 3.0_c_double) call die("loaded copy has the wrong step count")
  bytes(size(bytes) / 2) = not(bytes(size(bytes) / 2))
  if (lpm_sim_load(bytes, damaged) /= LPM_ERROR_CORRUPT) call die("a damaged checkpoint must be refused")
  call check(lpm_sim_step(sim, 5), "step original")
  call check(lpm_sim_step(copy, 5), "step copy")
  call check(lpm_sim_get_field(sim, "velocity_x", a), "field a")
  call check(lpm_sim_get_field(copy, "velocity_x", b), "field b")
  if (any(a /= b)) call die("restarted copy differs from the original")
  call check(lpm_sim_get_field(sim, "count", a), "count a")
  call check(lpm_sim_get_field(copy, "count", b), "count b")
  if (any(a /= b)) call die("restarted copy's counts differ")
  call lpm_sim_destroy(copy)
  call lpm_sim_destroy(sim)
  deallocate(bytes)  ! a main program's allocatables live to its end: valgrind would call it lost
  print *, "test_fortran: all checks passed"

contains

  subroutine check(status, what)
    integer, intent(in) :: status
    character(len=*), intent(in) :: what
    if (status /= LPM_OK) call die(what // ": " // lpm_status_name(status) // ": " // lpm_last_error())
  end subroutine check

  subroutine die(message)
    character(len=*), intent(in) :: message
    print *, "test_fortran: FAILED: " // message
    error stop 1
  end subroutine die

end program test_fortran
