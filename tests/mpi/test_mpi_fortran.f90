! Module lpm_mpi under mpirun (ctest mpi_fortran_np2, _np3): every rank runs the serial simulation
! (module lpm) and its box of the distributed one side by side and compares, bit for bit, every
! field of its box and the global scalars, for
!   - slabs along y given as lo/hi, through an integer communicator (use mpi);
!   - the balanced tiling (lo and hi left out; lpm_sim_get_box reads the box back, and the boxes
!     must tile the lattice), through a type(MPI_Comm) where the module has mpi_f08;
!   - checkpoints: lpm_sim_save on all ranks leaves the serial bytes in rank 0's array, and
!     lpm_sim_load_mpi (from those bytes) and lpm_sim_load_file_mpi (from a serial file) restart
!     them on the other tiling, stepping on to the serial bits;
!   - refusals on every rank (LPM_ERROR_INVALID_VALUE, no simulation) when one rank's lo has two
!     entries or one rank gives lo without hi, which must not leave the other ranks waiting.
! Each rank counts its failures; the program stops with status 1 on every rank if any rank had one.
program test_mpi_fortran
  use, intrinsic :: iso_c_binding, only: c_double, c_int8_t, c_int64_t, c_associated
  use mpi
  use lpm
  use lpm_mpi
#ifdef LPM_HAVE_MPI_F08
  use mpi_f08, only: MPI_Comm
#endif
  implicit none
  integer, parameter :: nx = 10, ny = 8, nparticles = 400, nfields = 6
  character(len=16), parameter :: fields(nfields) = [character(len=16) :: 'count', 'velocity_x', 'velocity_y', &
       'volume_fraction', 'kinetic_energy', 'sigma_x']
  character(len=24), parameter :: scalars(8) = [character(len=24) :: 'time', 'steps', 'particles', &
       'kinetic_energy', 'momentum_x', 'momentum_y', 'drag_work_total', 'collision_work_total']
  type(lpm_scene_t) :: scene
  type(lpm_sim_t) :: serial, slabs, balanced, restarted, refused
#ifdef LPM_HAVE_MPI_F08
  type(MPI_Comm) :: world
#endif
  integer(c_int8_t), allocatable :: serial_bytes(:), bytes(:)
  real(c_double), allocatable :: x(:), y(:), vx(:), vy(:)
  integer :: ierr, rank, ranks, failures, total_failures, p, slab_lo(3), slab_hi(3), lo(3), hi(3)
  integer :: cells, all_cells
  character(len=*), parameter :: path = 'test_mpi_fortran.lpmc'

  call MPI_Init(ierr)
  call MPI_Comm_rank(MPI_COMM_WORLD, rank, ierr)
  call MPI_Comm_size(MPI_COMM_WORLD, ranks, ierr)
  failures = 0

  call check(lpm_scene_create(scene), 'scene_create')
  call check(lpm_scene_set(scene, 'lattice.nx', nx), 'nx')
  call check(lpm_scene_set(scene, 'lattice.ny', ny), 'ny')
  call check(lpm_scene_set(scene, 'lattice.dx', 0.01_c_double), 'dx')
  call check(lpm_scene_set(scene, 'lattice.dy', 0.01_c_double), 'dy')
  call check(lpm_scene_set(scene, 'time.dt', 2.0e-3_c_double), 'dt')
  call check(lpm_scene_set(scene, 'particle.diameter', 1.0e-4_c_double), 'diameter')
  call check(lpm_scene_set(scene, 'particle.density', 2500.0_c_double), 'density')
  call check(lpm_scene_set(scene, 'drag', 'stokes'), 'drag')
  call check(lpm_scene_set(scene, 'collisions', 'on'), 'collisions')
  call check(lpm_scene_set(scene, 'gravity', 'on'), 'gravity')
  call check(lpm_scene_set(scene, 'boundary.ylo', 'wall'), 'ylo')
  call check(lpm_scene_set(scene, 'boundary.xlo', 'periodic'), 'xlo')
  call check(lpm_scene_set(scene, 'boundary.xhi', 'periodic'), 'xhi')

  ! the serial run gets every particle, in rank order: rank r's are those with mod(p, ranks) = r
  call check(lpm_sim_create(scene, serial), 'serial create')
  call particles_of(-1)
  call check(lpm_sim_add_particles(serial, x, y, vx, vy), 'serial add_particles')

  ! 1. slabs along y, integer communicator
  slab_lo = [0, rank * ny / ranks, 0]
  slab_hi = [nx, (rank + 1) * ny / ranks, 1]
  call check(lpm_sim_create_mpi(scene, MPI_COMM_WORLD, slab_lo, slab_hi, slabs), 'create_mpi, slabs')
  call check(lpm_sim_get_box(slabs, lo, hi), 'get_box, slabs')
  if (any(lo /= slab_lo) .or. any(hi /= slab_hi)) call fail('get_box does not give the slab back')
  call particles_of(rank)
  call check(lpm_sim_add_particles(slabs, x, y, vx, vy), 'add_particles, slabs')
  call step_both(slabs, 6)
  call compare(slabs, 'slabs')

  ! checkpoints: the distributed save is the serial checkpoint, on rank 0
  call check(lpm_sim_save(serial, serial_bytes), 'serial save')
  call check(lpm_sim_save(slabs, bytes), 'save, slabs')
  if (rank == 0) then
     if (size(bytes) /= size(serial_bytes)) then
        call fail('the distributed checkpoint has another size than the serial one')
     else if (any(bytes /= serial_bytes)) then
        call fail('the distributed checkpoint differs from the serial one')
     end if
  else if (size(bytes) /= 0) then
     call fail('a rank other than 0 got checkpoint bytes')
  end if

  ! 2. the balanced tiling: that checkpoint restarted, through type(MPI_Comm) where there is one
#ifdef LPM_HAVE_MPI_F08
  if (.not. lpm_mpi_has_f08) call fail('built with mpi_f08 but lpm_mpi_has_f08 is false')
  world%MPI_VAL = MPI_COMM_WORLD
  call check(lpm_sim_load_mpi(bytes, world, sim=balanced), 'load_mpi, balanced (type(MPI_Comm))')
#else
  if (lpm_mpi_has_f08) call fail('built without mpi_f08 but lpm_mpi_has_f08 is true')
  call check(lpm_sim_load_mpi(bytes, MPI_COMM_WORLD, sim=balanced), 'load_mpi, balanced')
#endif
  call check(lpm_sim_get_box(balanced, lo, hi), 'get_box, balanced')
  if (any(lo < 0) .or. any(hi > [nx, ny, 1]) .or. any(hi < lo)) call fail('a balanced box outside the lattice')
  cells = product(hi - lo)
  call MPI_Allreduce(cells, all_cells, 1, MPI_INTEGER, MPI_SUM, MPI_COMM_WORLD, ierr)
  if (all_cells /= nx * ny) call fail('the balanced boxes do not cover the lattice once')
  call step_both(balanced, 4)
  call compare(balanced, 'balanced, restarted from memory')
  call lpm_sim_destroy(balanced)
  call lpm_sim_destroy(slabs)

  ! 3. a serial checkpoint file, restarted on the slabs (integer communicator)
  call serial_file()
  call check(lpm_sim_load_file_mpi(path, MPI_COMM_WORLD, slab_lo, slab_hi, restarted), 'load_file_mpi, slabs')
  call step_both(restarted, 3)
  call compare(restarted, 'slabs, restarted from a serial file')
  call lpm_sim_destroy(restarted)
#ifdef LPM_HAVE_MPI_F08
  call serial_file()
  call check(lpm_sim_load_file_mpi(path, world, sim=restarted), 'load_file_mpi, balanced (type(MPI_Comm))')
  call step_both(restarted, 2)
  call compare(restarted, 'balanced, restarted from a serial file')
  call lpm_sim_destroy(restarted)
#endif
  call MPI_Barrier(MPI_COMM_WORLD, ierr)
  if (rank == 0) then
     open(newunit=p, file=path, status='old')
     close(p, status='delete')
  end if

  ! 4. a malformed box on the last rank only: refused on every rank, and nobody waits
  if (rank == ranks - 1) then
     p = lpm_sim_create_mpi(scene, MPI_COMM_WORLD, slab_lo(1:2), slab_hi, refused)
  else
     p = lpm_sim_create_mpi(scene, MPI_COMM_WORLD, slab_lo, slab_hi, refused)
  end if
  call expect_refused(p, 'a two-entry lo on the last rank')
  if (rank == ranks - 1) then
     p = lpm_sim_create_mpi(scene, MPI_COMM_WORLD, lo=slab_lo, sim=refused)
  else
     p = lpm_sim_create_mpi(scene, MPI_COMM_WORLD, slab_lo, slab_hi, refused)
  end if
  call expect_refused(p, 'lo without hi on the last rank')

  call lpm_sim_destroy(serial)
  call lpm_scene_destroy(scene)
  call MPI_Allreduce(failures, total_failures, 1, MPI_INTEGER, MPI_SUM, MPI_COMM_WORLD, ierr)
  if (rank == 0) print '(a, i0, a, i0, a)', 'test_mpi_fortran: ', ranks, ' ranks, ', total_failures, ' failures'
  call MPI_Finalize(ierr)
  if (total_failures /= 0) error stop 1

contains

  !> x, y, vx, vy: the particles of rank r (all of them, in rank order, for r = -1).
  subroutine particles_of(r)
    integer, intent(in) :: r
    integer :: q, k, n, from, to, pp
    if (allocated(x)) deallocate(x, y, vx, vy)
    from = r
    to = r
    if (r < 0) then
       from = 0
       to = ranks - 1
    end if
    n = 0
    do q = from, to
       n = n + (nparticles - q + ranks - 1) / ranks
    end do
    allocate(x(n), y(n), vx(n), vy(n))
    k = 0
    do q = from, to
       do pp = q, nparticles - 1, ranks
          k = k + 1
          x(k) = 0.1_c_double * frac(0.6180339887498949_c_double * pp)
          y(k) = 0.02_c_double + 0.06_c_double * frac(0.7548776662466927_c_double * pp)
          vx(k) = 0.2_c_double * (frac(0.5698402909980532_c_double * pp) - 0.5_c_double)
          vy(k) = 0.2_c_double * (frac(0.3819660112501051_c_double * pp) - 0.5_c_double)
       end do
    end do
  end subroutine particles_of

  pure real(c_double) function frac(a)
    real(c_double), intent(in) :: a
    frac = a - aint(a)
  end function frac

  !> The host's flow at step s: a cellular flow u(i, j) on the whole lattice; the distributed
  !> simulation gets its box's part, u(lo(1)+1:hi(1), lo(2)+1:hi(2)).
  subroutine flow(s, u, v)
    integer, intent(in) :: s
    real(c_double), intent(out) :: u(nx, ny), v(nx, ny)
    real(c_double), parameter :: pi = 3.141592653589793_c_double
    real(c_double) :: xc, yc, a
    integer :: i, j
    a = 0.05_c_double * (1.0_c_double + 0.1_c_double * s)
    do j = 1, ny
       do i = 1, nx
          xc = 2 * pi * (i - 0.5_c_double) / nx
          yc = pi * (j - 0.5_c_double) / ny
          u(i, j) = a * sin(xc) * cos(yc)
          v(i, j) = -2 * a * cos(xc) * sin(yc)
       end do
    end do
  end subroutine flow

  !> The serial simulation's state now in the file `path` (written on rank 0, seen by all).
  subroutine serial_file()
    if (rank == 0) call check(lpm_sim_save_file(serial, path), 'serial save_file')
    call MPI_Barrier(MPI_COMM_WORLD, ierr)
  end subroutine serial_file

  !> nsteps of the serial and the distributed simulation, each given the flow of its cells.
  subroutine step_both(sim, nsteps)
    type(lpm_sim_t), intent(in) :: sim
    integer, intent(in) :: nsteps
    real(c_double) :: u(nx, ny), v(nx, ny)
    real(c_double), allocatable :: ub(:, :), vb(:, :)
    integer :: s, blo(3), bhi(3)
    call check(lpm_sim_get_box(sim, blo, bhi), 'get_box')
    do s = 1, nsteps
       call flow(s, u, v)
       call check(lpm_sim_set_fluid_velocity(serial, u, v), 'serial set_fluid_velocity')
       ub = u(blo(1) + 1:bhi(1), blo(2) + 1:bhi(2))
       vb = v(blo(1) + 1:bhi(1), blo(2) + 1:bhi(2))
       call check(lpm_sim_set_fluid_velocity(sim, ub, vb), 'set_fluid_velocity of the box')
       call check(lpm_sim_step(serial, 1), 'serial step')
       call check(lpm_sim_step(sim, 1), 'step')
    end do
  end subroutine step_both

  !> Every field of this rank's box and every scalar, bit for bit against the serial run.
  subroutine compare(sim, what)
    type(lpm_sim_t), intent(in) :: sim
    character(len=*), intent(in) :: what
    real(c_double) :: whole(nx, ny), a, b
    real(c_double), allocatable :: box(:, :)
    integer :: f, blo(3), bhi(3)
    call check(lpm_sim_get_box(sim, blo, bhi), 'get_box')
    allocate(box(blo(1) + 1:bhi(1), blo(2) + 1:bhi(2)))
    do f = 1, nfields
       call check(lpm_sim_get_field(serial, fields(f), whole), 'serial get_field ' // trim(fields(f)))
       call check(lpm_sim_get_field(sim, fields(f), box), 'get_field ' // trim(fields(f)))
       if (size(box) == 0) cycle
       if (any(transfer(box, 0_c_int64_t, size(box)) /= &
               transfer(whole(blo(1) + 1:bhi(1), blo(2) + 1:bhi(2)), 0_c_int64_t, size(box)))) &
            call fail(what // ': field ' // trim(fields(f)) // ' differs from the serial run')
    end do
    do f = 1, size(scalars)
       call check(lpm_sim_get_real(serial, scalars(f), a), 'serial get_real ' // trim(scalars(f)))
       call check(lpm_sim_get_real(sim, scalars(f), b), 'get_real ' // trim(scalars(f)))
       if (transfer(a, 0_c_int64_t) /= transfer(b, 0_c_int64_t)) &
            call fail(what // ': scalar ' // trim(scalars(f)) // ' differs from the serial run')
    end do
    call check(lpm_sim_get_real(serial, 'particles', a), 'particles')
    if (a < 0.9_c_double * nparticles) call fail(what // ': particles were lost (the scene proves little)')
  end subroutine compare

  subroutine expect_refused(status, what)
    integer, intent(in) :: status
    character(len=*), intent(in) :: what
    character(len=:), allocatable :: message
    message = lpm_last_error()
    if (status /= LPM_ERROR_INVALID_VALUE) then
       call fail(what // ': status ' // lpm_status_name(status) // ', expected LPM_ERROR_INVALID_VALUE')
    else if (index(message, 'rank ') == 0 .or. index(message, 'hi < lo') == 0) then
       call fail(what // ': unexpected message ' // message)
    end if
    if (c_associated(refused%handle)) call fail(what // ': a refused call made a simulation')
  end subroutine expect_refused

  subroutine fail(what)
    character(len=*), intent(in) :: what
    print '(a, i0, a)', 'test_mpi_fortran: rank ', rank, ': FAILED: ' // what
    failures = failures + 1
  end subroutine fail

  !> A call that must succeed: on failure the other ranks may be waiting in a collective call, so
  !> the whole job stops.
  subroutine check(status, what)
    integer, intent(in) :: status
    character(len=*), intent(in) :: what
    integer :: error
    if (status /= LPM_OK) then
       print '(a, i0, a)', 'test_mpi_fortran: rank ', rank, ': FAILED: ' // what // ': ' // &
            lpm_status_name(status) // ': ' // lpm_last_error()
       call MPI_Abort(MPI_COMM_WORLD, 1, error)
    end if
  end subroutine check

end program test_mpi_fortran
