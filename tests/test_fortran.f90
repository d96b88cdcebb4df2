! The Fortran module beyond the example's surface: lpm_scene_get, lpm_sim_add_parcels (weights),
! memory checkpoints (lpm_sim_save / lpm_sim_load: the loaded copy steps to the same bits) and
! refusals (a short value buffer, mismatched array sizes); default kinds (a default-real literal is
! the decimal it spells, 64-bit integers, default-real host and field arrays) and error messages
! that name elements by Fortran subscripts (ux(3,3), not C's ux[18]). Exits non-zero on the first
! failure; lpm_sim_get_box of a serial simulation (the whole lattice). Then a 3-D scene (three_d_scene).
program test_fortran
  ! (exact real comparisons are intended: a restart must give the same bits)
  use, intrinsic :: iso_c_binding, only: c_double, c_int8_t, c_int64_t, c_float
  use, intrinsic :: ieee_arithmetic, only: ieee_value, ieee_quiet_nan
  use lpm
  implicit none
  type(lpm_scene_t) :: scene
  type(lpm_sim_t) :: sim, copy, damaged
  character(len=32) :: text
  character(len=3) :: short
  real(c_double) :: x(3), y(3), vx(3), vy(3), w(3), particles, steps
  real(c_double) :: a(8, 8), b(8, 8), nan
  real(c_float) :: af(8, 8), bf(8, 8)
  real(c_double) :: line(64)
  integer(c_int8_t), allocatable :: bytes(:)
  character(len=:), allocatable :: message
  integer :: lo(3), hi(3)

  call check(lpm_scene_create(scene), "scene_create")
  call check(lpm_scene_set(scene, "lattice.nx", 8), "nx")
  call check(lpm_scene_set(scene, "lattice.ny", 8_c_int64_t), "ny as a 64-bit integer")
  call check(lpm_scene_set(scene, "lattice.dx", 0.1), "dx as a default real")
  call check(lpm_scene_set(scene, "lattice.dy", 0.1_c_double), "dy")
  call check(lpm_scene_set(scene, "time.dt", 0.01_c_double), "dt")
  call check(lpm_scene_set(scene, "particle.diameter", 1.0e-3), "diameter as a default real")
  ! a default-real literal means the decimal it spells: the double 0.1, not the float's 0.100000001
  call expect_text(scene, "lattice.dx", "0.10000000000000001")
  call expect_text(scene, "lattice.dy", "0.10000000000000001")
  call expect_text(scene, "particle.diameter", "0.001")
  call expect_text(scene, "lattice.ny", "8")
  call check(lpm_scene_set(scene, "particle.diameter", 0.3), "0.3 as a default real")
  call expect_text(scene, "particle.diameter", "0.29999999999999999")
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
  ! a serial simulation holds the whole lattice: cells 0 <= index < 8 in x and y, 0 <= z < 1
  lo = -7
  hi = -7
  call check(lpm_sim_get_box(sim, lo, hi), "get_box")
  if (any(lo /= [0, 0, 0]) .or. any(hi /= [8, 8, 1])) call die("2-D lpm_sim_get_box is not the whole lattice")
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

  ! default-real host and field arrays: converted to and from real(c_double)
  af = 0.25
  bf = -0.5
  af(2, 1) = 0.1
  call check(lpm_sim_set_fluid_velocity(sim, af, bf), "fluid velocity from default reals")
  call check(lpm_sim_get_field(sim, "fluid_velocity_x", a), "fluid_velocity_x")
  if (a(1, 1) /= 0.25_c_double .or. a(2, 1) /= real(0.1, c_double)) call die("default-real ux not passed as it is")
  bf = 0
  call check(lpm_sim_get_field(sim, "fluid_velocity_y", bf), "fluid_velocity_y into default reals")
  if (any(bf /= -0.5)) call die("fluid_velocity_y read into default reals")
  call check(lpm_sim_set_fluid_velocity(sim, reshape(af, [64]), reshape(bf, [64])), "rank-1 default reals")

  ! a refused element is named by its Fortran subscripts (C says ux[18] and cell 18)
  nan = ieee_value(nan, ieee_quiet_nan)
  a = 0
  b = 0
  a(3, 3) = nan
  call expect_error(lpm_sim_set_fluid_velocity(sim, a, b), LPM_ERROR_INVALID_VALUE, &
       "lpm_sim_set_fluid_velocity: fluid velocity ux(3,3) = nan is not finite", "ux(3,3) = nan")
  a(3, 3) = 0
  b(2, 5) = nan
  call expect_error(lpm_sim_set_fluid_velocity(sim, a, b), LPM_ERROR_INVALID_VALUE, &
       "lpm_sim_set_fluid_velocity: fluid velocity uy(2,5) = nan is not finite", "uy(2,5) = nan")
  line = 0
  line(19) = nan
  call expect_error(lpm_sim_set_fluid_velocity(sim, line, line), LPM_ERROR_INVALID_VALUE, &
       "lpm_sim_set_fluid_velocity: fluid velocity ux(19) = nan is not finite", "rank-1 ux(19) = nan")
  af = 0
  af(8, 8) = real(nan, c_float)
  call expect_error(lpm_sim_set_fluid_velocity(sim, af, af), LPM_ERROR_INVALID_VALUE, &
       "lpm_sim_set_fluid_velocity: fluid velocity ux(8,8) = nan is not finite", "default-real ux(8,8) = nan")
  call expect_error(lpm_sim_set_field(sim, "solid", b), LPM_ERROR_INVALID_VALUE, &
       "lpm_sim_set_field: field 'solid': value nan at values(2,5) is not finite", "solid(2,5) = nan")
  b(2, 5) = 0
  b(4, 1) = 2
  call expect_error(lpm_sim_set_field(sim, "solid", b), LPM_ERROR_INVALID_VALUE, &
       "lpm_sim_set_field: field 'solid' takes 0 or 1, got 2 at values(4,1)", "solid(4,1) = 2")
  line = 0
  line(64) = nan
  call expect_error(lpm_sim_set_field(sim, "fluid_velocity_y", line), LPM_ERROR_INVALID_VALUE, &
       "lpm_sim_set_field: field 'fluid_velocity_y': value nan at values(64) is not finite", "rank-1 values(64)")
  ! a later failure with no index is C's own message, not the last rewrite
  if (lpm_sim_get_field(sim, "no_such_field", a) == LPM_OK) call die("an unknown field must be refused")
  message = lpm_last_error()
  if (index(message, "values(") /= 0 .or. index(message, "no_such_field") == 0) &
       call die("stale Fortran message after another failure: " // message)
  call lpm_sim_destroy(sim)
  deallocate(bytes, message)  ! a main program's allocatables live to its end: valgrind would call it lost
  call three_d_scene()
  print *, "test_fortran: all checks passed"

contains

  !> A 3-D scene: particles with z and vz, rank-3 host fields (uz), solid mask and fields, default
  !> reals, refusals in the library's words (the 2-D forms on a 3-D lattice, z on a 2-D one) and
  !> refused elements named by three subscripts.
  subroutine three_d_scene()
    integer, parameter :: nx = 4, ny = 3, nz = 5
    type(lpm_scene_t) :: scene3
    type(lpm_sim_t) :: sim3, flat
    real(c_double) :: u(nx, ny, nz), v(nx, ny, nz), w(nx, ny, nz), field(nx, ny, nz), cells(nx * ny * nz)
    real(c_float) :: field_f(nx, ny, nz)
    real(c_double) :: px(2), py(2), pz(2), pvx(2), pvy(2), pvz(2), value
    integer :: i, j, k, box_lo(3), box_hi(3)
    call check(lpm_scene_create(scene3), "3-D scene_create")
    call check(lpm_scene_set(scene3, "lattice.nx", nx), "3-D nx")
    call check(lpm_scene_set(scene3, "lattice.ny", ny), "3-D ny")
    call check(lpm_scene_set(scene3, "lattice.dx", 0.1_c_double), "3-D dx")
    call check(lpm_scene_set(scene3, "lattice.dy", 0.1_c_double), "3-D dy")
    call check(lpm_scene_set(scene3, "time.dt", 0.01_c_double), "3-D dt")
    call check(lpm_scene_set(scene3, "particle.diameter", 1.0e-3_c_double), "3-D diameter")
    call check(lpm_scene_set(scene3, "particle.density", 2500.0_c_double), "3-D density")
    call check(lpm_scene_set(scene3, "drag", "stokes"), "3-D drag")
    call check(lpm_scene_set(scene3, "gravity", "on"), "3-D gravity")
    call check(lpm_sim_create(scene3, flat), "a 2-D sim for the refusals")
    call check(lpm_scene_set(scene3, "lattice.nz", nz), "nz")
    call check(lpm_scene_set(scene3, "lattice.dz", 0.1_c_double), "dz")
    call check(lpm_sim_create(scene3, sim3), "3-D sim_create")
    call lpm_scene_destroy(scene3)
    call check(lpm_sim_get_real(sim3, "nz", value), "nz scalar")
    if (value /= nz) call die("3-D: nz scalar")
    call check(lpm_sim_get_box(sim3, box_lo, box_hi), "3-D get_box")
    if (any(box_lo /= 0) .or. any(box_hi /= [nx, ny, nz])) call die("3-D lpm_sim_get_box is not the whole lattice")

    px = [0.15_c_double, 0.35_c_double]
    py = [0.25_c_double, 0.05_c_double]
    pz = [0.35_c_double, 0.45_c_double]
    pvx = 0
    pvy = 0
    pvz = [0.0_c_double, 0.1_c_double]
    ! the 2-D forms pass no z: the library refuses them on a 3-D lattice, and adds nothing
    call expect_error(lpm_sim_add_particles(sim3, px, py, pvx, pvy), LPM_ERROR_NULL_ARGUMENT, &
         "lpm_sim_add_particles: z is NULL", "2-D add_particles on a 3-D lattice")
    call expect_error(lpm_sim_add_parcels(sim3, px, py, pvx, pvy, [1.0_c_double, 1.0_c_double]), &
         LPM_ERROR_NULL_ARGUMENT, "lpm_sim_add_parcels: z is NULL", "2-D add_parcels on a 3-D lattice")
    call expect_error(lpm_sim_add_particles(sim3, px, py, pvx, pvy, z=pz), LPM_ERROR_NULL_ARGUMENT, &
         "lpm_sim_add_particles: vz is NULL", "3-D add_particles without vz")
    if (lpm_sim_add_particles(sim3, px, py, pvx, pvy, z=pz(1:1), vz=pvz) /= LPM_ERROR_SIZE_MISMATCH) &
         call die("3-D: a short z must be refused")
    if (lpm_sim_add_parcels(sim3, px, py, pvx, pvy, [1.0_c_double, 1.0_c_double], z=pz, vz=pvz(2:2)) &
         /= LPM_ERROR_SIZE_MISMATCH) call die("3-D: a short vz must be refused")
    call check(lpm_sim_add_particles(sim3, px(1:1), py(1:1), pvx(1:1), pvy(1:1), z=pz(1:1), vz=pvz(1:1)), &
         "3-D add_particles")
    call check(lpm_sim_add_parcels(sim3, px(2:2), py(2:2), pvx(2:2), pvy(2:2), [2.5_c_double], z=pz(2:2), &
         vz=pvz(2:2)), "3-D add_parcels")
    call check(lpm_sim_get_field(sim3, "count", field), "3-D count")
    ! (0.15, 0.25, 0.35) is cell (1, 2, 3) from 0: element (2, 3, 4); (0.35, 0.05, 0.45) element (4, 1, 5)
    if (field(2, 3, 4) /= 1 .or. field(4, 1, 5) /= 2.5_c_double .or. sum(field) /= 3.5_c_double) &
         call die("3-D: particles not in their cells' elements")
    call expect_error(lpm_sim_add_particles(flat, px, py, pvx, pvy, z=pz, vz=pvz), LPM_ERROR_INVALID_VALUE, &
         "lpm_sim_add_particles: z and vz must be NULL on a 2-D lattice", "3-D add_particles on a 2-D lattice")

    do k = 1, nz
       do j = 1, ny
          do i = 1, nx
             u(i, j, k) = i
             v(i, j, k) = 10 * j
             w(i, j, k) = 100 * k + i
          end do
       end do
    end do
    call expect_error(lpm_sim_set_fluid_velocity(sim3, u, v), LPM_ERROR_NULL_ARGUMENT, &
         "lpm_sim_set_fluid_velocity: uz is NULL", "3-D fluid velocity without uz")
    call expect_error(lpm_sim_set_fluid_velocity(flat, u(:, :, 1), v(:, :, 1), w(:, :, 1)), LPM_ERROR_INVALID_VALUE, &
         "lpm_sim_set_fluid_velocity: uz must be NULL on a 2-D lattice", "uz on a 2-D lattice")
    if (lpm_sim_set_fluid_velocity(sim3, u, v, w(:, :, 1:2)) /= LPM_ERROR_SIZE_MISMATCH) call die("3-D: a short uz")
    call check(lpm_sim_set_fluid_velocity(sim3, u, v, w), "3-D fluid velocity")
    call check(lpm_sim_get_field(sim3, "fluid_velocity_z", field), "fluid_velocity_z")
    if (any(field /= w)) call die("3-D: fluid_velocity_z differs from uz(nx, ny, nz)")
    call check(lpm_sim_get_field(sim3, "fluid_velocity_y", cells), "rank-1 fluid_velocity_y")
    if (any(cells /= reshape(v, [nx * ny * nz]))) call die("3-D: rank-1 field differs")
    call check(lpm_sim_set_fluid_velocity(sim3, real(u, c_float), real(v, c_float), real(w, c_float)), &
         "3-D default-real fluid velocity")
    call check(lpm_sim_get_field(sim3, "fluid_velocity_x", field_f), "3-D field into default reals")
    if (any(field_f /= real(u, c_float))) call die("3-D: default-real fluid_velocity_x")
    w(3, 2, 4) = ieee_value(w(3, 2, 4), ieee_quiet_nan)
    call expect_error(lpm_sim_set_fluid_velocity(sim3, u, v, w), LPM_ERROR_INVALID_VALUE, &
         "lpm_sim_set_fluid_velocity: fluid velocity uz(3,2,4) = nan is not finite", "uz(3,2,4) = nan")
    w(3, 2, 4) = 0

    ! the solid mask as a rank-3 array; a refused value named by three subscripts
    field = 0
    field(1, 1, 1) = 1
    call check(lpm_sim_set_field(sim3, "solid", field), "3-D solid")
    field(1, 1, 1) = 0
    call check(lpm_sim_get_field(sim3, "solid", field), "3-D solid read back")
    if (field(1, 1, 1) /= 1 .or. sum(field) /= 1) call die("3-D: solid cell not where it was set")
    field(4, 3, 2) = 2
    call expect_error(lpm_sim_set_field(sim3, "solid", field), LPM_ERROR_INVALID_VALUE, &
         "lpm_sim_set_field: field 'solid' takes 0 or 1, got 2 at values(4,3,2)", "solid(4,3,2) = 2")
    call check(lpm_sim_set_field(sim3, "fluid_velocity_z", real(field * 0, c_float)), "3-D default-real set_field")

    call check(lpm_sim_step(sim3, 5), "3-D step")
    call check(lpm_sim_get_real(sim3, "momentum_z", value), "momentum_z")
    if (.not. (value < 0)) call die("3-D: gravity (0, 0, -9.81) must pull the particles down")
    call lpm_sim_destroy(sim3)
    call lpm_sim_destroy(flat)
  end subroutine three_d_scene

  subroutine check(status, what)
    integer, intent(in) :: status
    character(len=*), intent(in) :: what
    if (status /= LPM_OK) call die(what // ": " // lpm_status_name(status) // ": " // lpm_last_error())
  end subroutine check

  !> The status and the whole of lpm_last_error() of a call expected to fail.
  subroutine expect_error(status, expected_status, expected, what)
    integer, intent(in) :: status, expected_status
    character(len=*), intent(in) :: expected, what
    if (status /= expected_status) call die(what // ": status " // lpm_status_name(status))
    if (lpm_last_error() /= expected) call die(what // ": lpm_last_error() = '" // lpm_last_error() // &
         "', expected '" // expected // "'")
  end subroutine expect_error

  subroutine expect_text(scene, name, expected)
    type(lpm_scene_t), intent(in) :: scene
    character(len=*), intent(in) :: name, expected
    character(len=32) :: value
    call check(lpm_scene_get(scene, name, value), "scene_get " // name)
    if (value /= expected) call die(name // " = '" // trim(value) // "', expected '" // expected // "'")
  end subroutine expect_text

  subroutine die(message)
    character(len=*), intent(in) :: message
    print *, "test_fortran: FAILED: " // message
    error stop 1
  end subroutine die

end program test_fortran
