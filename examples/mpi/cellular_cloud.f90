! A Fortran MPI host with its own 2-D decomposition (module lpm_mpi, docs/mpi.md): the ranks form
! a px x py grid (MPI_Cart_create; 2 x 2 on 4 ranks), each keeps its fluid arrays u(ilo:ihi,
! jlo:jhi), v(ilo:ihi, jlo:jhi) of an analytic cellular flow (counter-rotating cells whose strength
! varies in time) and hands the library that box. A cloud of particles settles through the cells
! onto a floor; each rank adds the particles that start in its own box. Every 10 steps rank 0
! prints the global totals (lpm_sim_get_real, collective); at the end rank 0 runs the same scene
! in the serial library (its particles in rank order, as the distributed call concatenates them)
! and checks that every total is bit-identical, and each rank checks its box's count field
! against the serial one. Exit status 1 on every rank when anything differs.
! Usage: mpirun -np N cellular_cloud_mpi_f
program cellular_cloud
  use, intrinsic :: iso_c_binding, only: c_double, c_int64_t
  use mpi_f08
  use lpm
  use lpm_mpi
  implicit none
  integer, parameter :: nx = 32, ny = 24, nparticles = 3000, steps = 40, ntotals = 7
  real(c_double), parameter :: dx = 0.01_c_double, pi = 3.141592653589793_c_double
  character(len=16), parameter :: totals(ntotals) = [character(len=16) :: 'time', 'particles', 'particles_out', &
       'kinetic_energy', 'momentum_x', 'momentum_y', 'drag_work_total']
  type(MPI_Comm) :: cart
  type(lpm_scene_t) :: scene
  type(lpm_sim_t) :: sim, serial
  integer :: rank, ranks, dims(2), coords(2), ilo, ihi, jlo, jhi, step, r, t, bad, all_bad
  real(c_double), allocatable :: u(:, :), v(:, :), counts(:, :), x(:), y(:), vx(:), vy(:)
  real(c_double), allocatable :: all_x(:), all_y(:), all_v(:)
  real(c_double) :: mine(ntotals), whole(nx, ny), value

  call MPI_Init()
  call MPI_Comm_size(MPI_COMM_WORLD, ranks)
  dims = 0
  call MPI_Dims_create(ranks, 2, dims)
  call MPI_Cart_create(MPI_COMM_WORLD, 2, dims, [.false., .false.], .false., cart)
  call MPI_Comm_rank(cart, rank)
  call MPI_Cart_coords(cart, rank, 2, coords)
  call box_of(coords, ilo, ihi, jlo, jhi)           ! my cells, 1-based: u(ilo:ihi, jlo:jhi)
  allocate(u(ilo:ihi, jlo:jhi), v(ilo:ihi, jlo:jhi), counts(ilo:ihi, jlo:jhi))

  call make_scene(scene)
  ! the library's box, as in C: cells lo <= index < hi (0-based), the third axis 0..1 in 2-D
  call check(lpm_sim_create_mpi(scene, cart, [ilo - 1, jlo - 1, 0], [ihi, jhi, 1], sim), 'create_mpi')
  call cloud_in(ilo, ihi, jlo, jhi)
  call check(lpm_sim_add_particles(sim, x, y, vx, vy), 'add_particles')   ! collective
  if (rank == 0) print '(7(a, i0), a)', 'cellular_cloud: ', ranks, ' ranks as ', &
       dims(1), ' x ', dims(2), ' boxes of the ', nx, ' x ', ny, ' lattice, ', nparticles, ' particles, ', steps, ' steps'
  do step = 1, steps
     call flow(step, u, v)
     call check(lpm_sim_set_fluid_velocity(sim, u, v), 'set_fluid_velocity')  ! local: my box
     call check(lpm_sim_step(sim, 1), 'step')                                  ! collective
     if (mod(step, 10) == 0) then
        do t = 1, ntotals
           call check(lpm_sim_get_real(sim, totals(t), mine(t)), 'get_real')    ! collective, global
        end do
        if (rank == 0) print '(a, f6.3, a, f7.1, a, f6.1, a, es12.5, a, es12.5)', 't = ', mine(1), &
             ' s: particles ', mine(2), ', out ', mine(3), ', kinetic energy ', mine(4), ', momentum_y ', mine(6)
     end if
  end do
  call check(lpm_sim_get_field(sim, 'count', counts), 'get_field count')       ! local: my box

  ! the same scene in the serial library, on every rank (rank 0 checks the totals, every rank
  ! its own box's count field): the particles of every rank's box, in rank order
  bad = 0
  call check(lpm_sim_create(scene, serial), 'serial create')
  allocate(all_x(0), all_y(0))
  do r = 0, ranks - 1
     call MPI_Cart_coords(cart, r, 2, coords)
     block
       integer :: a, b, c, d
       call box_of(coords, a, b, c, d)
       call cloud_in(a, b, c, d)
     end block
     all_x = [all_x, x]
     all_y = [all_y, y]
  end do
  allocate(all_v(size(all_x)))
  all_v = 0
  call check(lpm_sim_add_particles(serial, all_x, all_y, all_v, all_v), 'serial add_particles')
  do step = 1, steps
     block
       real(c_double) :: su(nx, ny), sv(nx, ny)
       call flow(step, su, sv)
       call check(lpm_sim_set_fluid_velocity(serial, su, sv), 'serial set_fluid_velocity')
     end block
     call check(lpm_sim_step(serial, 1), 'serial step')
  end do
  do t = 1, ntotals
     call check(lpm_sim_get_real(serial, totals(t), value), 'serial get_real')
     if (transfer(value, 0_c_int64_t) /= transfer(mine(t), 0_c_int64_t)) then
        if (rank == 0) print '(a, es24.16, a, es24.16)', 'cellular_cloud: ' // trim(totals(t)) // ' = ', &
             mine(t), ' differs from the serial run''s ', value
        bad = bad + 1
     end if
  end do
  call check(lpm_sim_get_field(serial, 'count', whole), 'serial get_field count')
  if (any(transfer(counts, 0_c_int64_t, size(counts)) /= &
          transfer(whole(ilo:ihi, jlo:jhi), 0_c_int64_t, size(counts)))) then
     print '(a, i0, a)', 'cellular_cloud: rank ', rank, ': the count field of my box differs from the serial run'
     bad = bad + 1
  end if
  call lpm_sim_destroy(serial)
  call MPI_Allreduce(bad, all_bad, 1, MPI_INTEGER, MPI_SUM, cart)
  if (rank == 0 .and. all_bad == 0) print '(a, i0, a)', 'cellular_cloud: the ', ntotals, &
       ' totals and every box''s count field are bit-identical to the serial run'

  call lpm_sim_destroy(sim)                       ! collective, before MPI_Finalize
  call lpm_scene_destroy(scene)
  call MPI_Comm_free(cart)
  call MPI_Finalize()
  if (all_bad /= 0) error stop 1

contains

  !> The 1-based cells ilo..ihi, jlo..jhi of the rank at grid coordinates c: the lattice cut
  !> evenly along x into dims(1) parts and along y into dims(2).
  subroutine box_of(c, i0, i1, j0, j1)
    integer, intent(in) :: c(2)
    integer, intent(out) :: i0, i1, j0, j1
    i0 = c(1) * nx / dims(1) + 1
    i1 = (c(1) + 1) * nx / dims(1)
    j0 = c(2) * ny / dims(2) + 1
    j1 = (c(2) + 1) * ny / dims(2)
  end subroutine box_of

  !> The cellular flow at a step on the cells of u's own bounds: u = a sin(2 pi x/L) cos(pi y/H),
  !> v = -(2 H/L) a cos(2 pi x/L) sin(pi y/H) (divergence-free, no flow through floor and top).
  subroutine flow(s, uu, vv)
    integer, intent(in) :: s
    real(c_double), intent(out) :: uu(:, :), vv(:, :)
    integer :: i, j, i0, j0
    real(c_double) :: a, xc, yc
    ! the bounds of the actual arguments: my box (ilo, jlo) or the whole lattice (1, 1)
    i0 = 1
    j0 = 1
    if (size(uu, 1) /= nx .or. size(uu, 2) /= ny) then
       i0 = ilo
       j0 = jlo
    end if
    a = 0.01_c_double * (1 + 0.5_c_double * sin(0.1_c_double * s))
    do j = 1, size(uu, 2)
       do i = 1, size(uu, 1)
          xc = (i0 + i - 1.5_c_double) * dx
          yc = (j0 + j - 1.5_c_double) * dx
          uu(i, j) = a * sin(2 * pi * xc / (nx * dx)) * cos(pi * yc / (ny * dx))
          vv(i, j) = -2 * real(ny, c_double) / nx * a * cos(2 * pi * xc / (nx * dx)) * sin(pi * yc / (ny * dx))
       end do
    end do
  end subroutine flow

  !> x, y, vx, vy: the particles of the cloud (a disc in the upper middle of the lattice) that start
  !> in cells i0..i1, j0..j1, in the cloud's order.
  subroutine cloud_in(i0, i1, j0, j1)
    integer, intent(in) :: i0, i1, j0, j1
    real(c_double) :: px(nparticles), py(nparticles), radius, angle
    logical :: inside(nparticles)
    integer :: p, n
    do p = 1, nparticles
       radius = 0.06_c_double * sqrt(frac(0.6180339887498949_c_double * p))
       angle = 2 * pi * frac(0.7548776662466927_c_double * p)
       px(p) = 0.16_c_double + radius * cos(angle)
       py(p) = 0.16_c_double + radius * sin(angle)
       inside(p) = px(p) >= (i0 - 1) * dx .and. px(p) < i1 * dx .and. py(p) >= (j0 - 1) * dx .and. py(p) < j1 * dx
    end do
    n = count(inside)
    if (allocated(x)) deallocate(x, y, vx, vy)
    allocate(x(n), y(n), vx(n), vy(n))
    x = pack(px, inside)
    y = pack(py, inside)
    vx = 0
    vy = 0
  end subroutine cloud_in

  pure real(c_double) function frac(a)
    real(c_double), intent(in) :: a
    frac = a - aint(a)
  end function frac

  subroutine make_scene(s)
    type(lpm_scene_t), intent(out) :: s
    call check(lpm_scene_create(s), 'scene_create')
    call check(lpm_scene_set(s, 'lattice.nx', nx), 'lattice.nx')
    call check(lpm_scene_set(s, 'lattice.ny', ny), 'lattice.ny')
    call check(lpm_scene_set(s, 'lattice.dx', dx), 'lattice.dx')
    call check(lpm_scene_set(s, 'lattice.dy', dx), 'lattice.dy')
    call check(lpm_scene_set(s, 'time.dt', 0.05_c_double), 'time.dt')
    call check(lpm_scene_set(s, 'particle.diameter', 1.0e-4_c_double), 'particle.diameter')
    call check(lpm_scene_set(s, 'particle.density', 2500.0_c_double), 'particle.density')
    call check(lpm_scene_set(s, 'drag', 'stokes'), 'drag')
    call check(lpm_scene_set(s, 'collisions', 'on'), 'collisions')
    call check(lpm_scene_set(s, 'gravity', 'on'), 'gravity')
    call check(lpm_scene_set(s, 'boundary.ylo', 'wall'), 'boundary.ylo')     ! the floor; the top is open
    call check(lpm_scene_set(s, 'boundary.xlo', 'periodic'), 'boundary.xlo')
    call check(lpm_scene_set(s, 'boundary.xhi', 'periodic'), 'boundary.xhi')
  end subroutine make_scene

  !> A failed call: the other ranks may wait in a collective call, so the whole job stops.
  subroutine check(status, what)
    integer, intent(in) :: status
    character(len=*), intent(in) :: what
    if (status /= LPM_OK) then
       print '(a)', 'cellular_cloud: ' // what // ': ' // lpm_status_name(status) // ' (' // lpm_last_error() // ')'
       call MPI_Abort(MPI_COMM_WORLD, 1)
    end if
  end subroutine check

end program cellular_cloud
