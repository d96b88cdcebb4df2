!> Fortran 2008 bindings of lumped over MPI (include/lpm/lpm_mpi.h, docs/mpi.md): each rank creates
!> the simulation of its own box of one global lattice and uses it with module lpm's procedures.
!>
!>   use lpm
!>   use lpm_mpi
!>   status = lpm_sim_create_mpi(scene, comm, lo, hi, sim)   ! collective over comm
!>
!> comm is an integer communicator handle (use mpi, mpif.h) or, where this module was built with
!> mpi_f08, a type(MPI_Comm). The box: cells lo(a) <= index < hi(a) on each axis, as in C (0-based,
!> hi one past the last cell; 3 entries each, in 2-D the third ones 0 and 1), so a host array
!> u(ilo:ihi, jlo:jhi) is the box lo = [ilo - 1, jlo - 1, 0], hi = [ihi, jhi, 1]. Leaving out lo and
!> hi on every rank asks for a balanced tiling; lpm_sim_get_box (module lpm) reads a box back.
!> A lo or hi that is not of 3 entries, or one given without the other, is passed on as a box with
!> hi < lo, so that the call fails on every rank (LPM_ERROR_INVALID_VALUE, naming this rank)
!> instead of leaving the other ranks waiting in it.
!>
!> As in module lpm, every function returns the C status as a default integer (LPM_OK = 0;
!> lpm_last_error() tells why) and sim is intent(out): it must not hold a simulation. The fields
!> of such a simulation are its box's, x fastest: lpm_sim_get_field(sim, 'count', count) into an
!> array declared count(ilo:ihi, jlo:jhi). Which lpm_sim_* calls are collective (create, load,
!> add_particles, step, get_real, save, set_field of "solid", destroy) and which are local
!> (get_field, set_fluid_velocity): lpm/lpm_mpi.h and docs/mpi.md.
module lpm_mpi
  use, intrinsic :: iso_c_binding, only: c_ptr, c_null_ptr, c_loc, c_int, c_long, c_size_t, c_char, &
                                         c_int8_t, c_null_char
  use lpm, only: lpm_scene_t, lpm_sim_t
#ifdef LPM_HAVE_MPI_F08
  use mpi_f08, only: MPI_Comm
#endif
  implicit none
  private

  public :: lpm_sim_create_mpi, lpm_sim_load_mpi, lpm_sim_load_file_mpi
  !> .true. where this module has the type(MPI_Comm) overloads (built with mpi_f08)
  logical, parameter, public :: lpm_mpi_has_f08 = &
#ifdef LPM_HAVE_MPI_F08
       .true.
#else
       .false.
#endif

  !> lpm_sim_create_mpi(scene, comm, lo, hi, sim): this rank's part of a distributed simulation.
  interface lpm_sim_create_mpi
     module procedure create_integer
#ifdef LPM_HAVE_MPI_F08
     module procedure create_f08
#endif
  end interface lpm_sim_create_mpi

  !> lpm_sim_load_mpi(bytes, comm, lo, hi, sim): a checkpoint (rank 0's bytes; other ranks' are
  !> not read, a zero-size array will do) restarted on this communicator and tiling.
  interface lpm_sim_load_mpi
     module procedure load_integer
#ifdef LPM_HAVE_MPI_F08
     module procedure load_f08
#endif
  end interface lpm_sim_load_mpi

  !> lpm_sim_load_file_mpi(path, comm, lo, hi, sim): the same from a file that rank 0 reads.
  interface lpm_sim_load_file_mpi
     module procedure load_file_integer
#ifdef LPM_HAVE_MPI_F08
     module procedure load_file_f08
#endif
  end interface lpm_sim_load_file_mpi

  interface
     function c_sim_create_mpi_f(scene, comm, lo, hi, sim) bind(C, name="lpm_sim_create_mpi_f") result(status)
       import :: c_ptr, c_int
       type(c_ptr), value :: scene
       integer(c_int), value :: comm
       type(c_ptr), value :: lo, hi
       type(c_ptr), intent(out) :: sim
       integer(c_int) :: status
     end function c_sim_create_mpi_f
     ! lpm_sim_load_mpi and lpm_sim_load_file_mpi take a C MPI_Comm, whose type only C knows:
     ! these (lpm_mpi_shim.c, in this library) convert the Fortran handle with MPI_Comm_f2c.
     function c_sim_load_mpi_f(buffer, size, comm, lo, hi, sim) bind(C, name="lpm_fortran_sim_load_mpi") &
          result(status)
       import :: c_ptr, c_int, c_size_t, c_int8_t
       integer(c_int8_t), intent(in) :: buffer(*)
       integer(c_size_t), value :: size
       integer(c_int), value :: comm
       type(c_ptr), value :: lo, hi
       type(c_ptr), intent(out) :: sim
       integer(c_int) :: status
     end function c_sim_load_mpi_f
     function c_sim_load_file_mpi_f(path, comm, lo, hi, sim) bind(C, name="lpm_fortran_sim_load_file_mpi") &
          result(status)
       import :: c_ptr, c_int, c_char
       character(kind=c_char), intent(in) :: path(*)
       integer(c_int), value :: comm
       type(c_ptr), value :: lo, hi
       type(c_ptr), intent(out) :: sim
       integer(c_int) :: status
     end function c_sim_load_file_mpi_f
  end interface

  ! Every specific below reads its optional lo and hi itself (the same block in each, on purpose):
  ! passing an absent assumed-shape argument on to another optional dummy makes gfortran read its
  ! null descriptor (UBSan: a null load), as module lpm notes for its optional z components.

contains

  !> The C box arguments for given (lo and hi both present, 3 entries each) or a refused box.
  subroutine set_box(lo3, hi3, lo_c, hi_c, valid)
    integer, intent(in) :: lo3(3), hi3(3)
    integer(c_long), intent(out) :: lo_c(3), hi_c(3)
    logical, intent(in) :: valid
    if (valid) then
       lo_c = int(lo3, c_long)
       hi_c = int(hi3, c_long)
    else  ! hi < lo on axis x: every rank refuses the tiling, naming this rank
       lo_c = 1
       hi_c = 0
    end if
  end subroutine set_box

  integer function create_integer(scene, comm, lo, hi, sim) result(status)
    type(lpm_scene_t), intent(in) :: scene
    integer, intent(in) :: comm
    integer, intent(in), optional :: lo(:), hi(:)
    type(lpm_sim_t), intent(out) :: sim
    integer(c_long), target :: lo_c(3), hi_c(3)
    integer :: lo3(3), hi3(3)
    logical :: valid
    type(c_ptr) :: lo_address, hi_address
    lo_address = c_null_ptr
    hi_address = c_null_ptr
    if (present(lo) .or. present(hi)) then
       valid = .false.
       lo3 = 0
       hi3 = 0
       if (present(lo) .and. present(hi)) then
          if (size(lo) == 3 .and. size(hi) == 3) then
             valid = .true.
             lo3 = lo
             hi3 = hi
          end if
       end if
       call set_box(lo3, hi3, lo_c, hi_c, valid)
       lo_address = c_loc(lo_c)
       hi_address = c_loc(hi_c)
    end if
    status = c_sim_create_mpi_f(scene%handle, int(comm, c_int), lo_address, hi_address, sim%handle)
  end function create_integer

  integer function load_integer(bytes, comm, lo, hi, sim) result(status)
    integer(c_int8_t), intent(in), contiguous :: bytes(:)
    integer, intent(in) :: comm
    integer, intent(in), optional :: lo(:), hi(:)
    type(lpm_sim_t), intent(out) :: sim
    integer(c_long), target :: lo_c(3), hi_c(3)
    integer :: lo3(3), hi3(3)
    logical :: valid
    type(c_ptr) :: lo_address, hi_address
    lo_address = c_null_ptr
    hi_address = c_null_ptr
    if (present(lo) .or. present(hi)) then
       valid = .false.
       lo3 = 0
       hi3 = 0
       if (present(lo) .and. present(hi)) then
          if (size(lo) == 3 .and. size(hi) == 3) then
             valid = .true.
             lo3 = lo
             hi3 = hi
          end if
       end if
       call set_box(lo3, hi3, lo_c, hi_c, valid)
       lo_address = c_loc(lo_c)
       hi_address = c_loc(hi_c)
    end if
    status = c_sim_load_mpi_f(bytes, int(size(bytes), c_size_t), int(comm, c_int), lo_address, hi_address, &
                              sim%handle)
  end function load_integer

  integer function load_file_integer(path, comm, lo, hi, sim) result(status)
    character(len=*), intent(in) :: path
    integer, intent(in) :: comm
    integer, intent(in), optional :: lo(:), hi(:)
    type(lpm_sim_t), intent(out) :: sim
    integer(c_long), target :: lo_c(3), hi_c(3)
    integer :: lo3(3), hi3(3)
    logical :: valid
    type(c_ptr) :: lo_address, hi_address
    lo_address = c_null_ptr
    hi_address = c_null_ptr
    if (present(lo) .or. present(hi)) then
       valid = .false.
       lo3 = 0
       hi3 = 0
       if (present(lo) .and. present(hi)) then
          if (size(lo) == 3 .and. size(hi) == 3) then
             valid = .true.
             lo3 = lo
             hi3 = hi
          end if
       end if
       call set_box(lo3, hi3, lo_c, hi_c, valid)
       lo_address = c_loc(lo_c)
       hi_address = c_loc(hi_c)
    end if
    status = c_sim_load_file_mpi_f(trim(path) // c_null_char, int(comm, c_int), lo_address, hi_address, &
                                   sim%handle)
  end function load_file_integer

#ifdef LPM_HAVE_MPI_F08
  ! type(MPI_Comm): its Fortran handle, comm%MPI_VAL, goes the integer way.

  integer function create_f08(scene, comm, lo, hi, sim) result(status)
    type(lpm_scene_t), intent(in) :: scene
    type(MPI_Comm), intent(in) :: comm
    integer, intent(in), optional :: lo(:), hi(:)
    type(lpm_sim_t), intent(out) :: sim
    integer(c_long), target :: lo_c(3), hi_c(3)
    integer :: lo3(3), hi3(3)
    logical :: valid
    type(c_ptr) :: lo_address, hi_address
    lo_address = c_null_ptr
    hi_address = c_null_ptr
    if (present(lo) .or. present(hi)) then
       valid = .false.
       lo3 = 0
       hi3 = 0
       if (present(lo) .and. present(hi)) then
          if (size(lo) == 3 .and. size(hi) == 3) then
             valid = .true.
             lo3 = lo
             hi3 = hi
          end if
       end if
       call set_box(lo3, hi3, lo_c, hi_c, valid)
       lo_address = c_loc(lo_c)
       hi_address = c_loc(hi_c)
    end if
    status = c_sim_create_mpi_f(scene%handle, int(comm%MPI_VAL, c_int), lo_address, hi_address, sim%handle)
  end function create_f08

  integer function load_f08(bytes, comm, lo, hi, sim) result(status)
    integer(c_int8_t), intent(in), contiguous :: bytes(:)
    type(MPI_Comm), intent(in) :: comm
    integer, intent(in), optional :: lo(:), hi(:)
    type(lpm_sim_t), intent(out) :: sim
    integer(c_long), target :: lo_c(3), hi_c(3)
    integer :: lo3(3), hi3(3)
    logical :: valid
    type(c_ptr) :: lo_address, hi_address
    lo_address = c_null_ptr
    hi_address = c_null_ptr
    if (present(lo) .or. present(hi)) then
       valid = .false.
       lo3 = 0
       hi3 = 0
       if (present(lo) .and. present(hi)) then
          if (size(lo) == 3 .and. size(hi) == 3) then
             valid = .true.
             lo3 = lo
             hi3 = hi
          end if
       end if
       call set_box(lo3, hi3, lo_c, hi_c, valid)
       lo_address = c_loc(lo_c)
       hi_address = c_loc(hi_c)
    end if
    status = c_sim_load_mpi_f(bytes, int(size(bytes), c_size_t), int(comm%MPI_VAL, c_int), lo_address, &
                              hi_address, sim%handle)
  end function load_f08

  integer function load_file_f08(path, comm, lo, hi, sim) result(status)
    character(len=*), intent(in) :: path
    type(MPI_Comm), intent(in) :: comm
    integer, intent(in), optional :: lo(:), hi(:)
    type(lpm_sim_t), intent(out) :: sim
    integer(c_long), target :: lo_c(3), hi_c(3)
    integer :: lo3(3), hi3(3)
    logical :: valid
    type(c_ptr) :: lo_address, hi_address
    lo_address = c_null_ptr
    hi_address = c_null_ptr
    if (present(lo) .or. present(hi)) then
       valid = .false.
       lo3 = 0
       hi3 = 0
       if (present(lo) .and. present(hi)) then
          if (size(lo) == 3 .and. size(hi) == 3) then
             valid = .true.
             lo3 = lo
             hi3 = hi
          end if
       end if
       call set_box(lo3, hi3, lo_c, hi_c, valid)
       lo_address = c_loc(lo_c)
       hi_address = c_loc(hi_c)
    end if
    status = c_sim_load_file_mpi_f(trim(path) // c_null_char, int(comm%MPI_VAL, c_int), lo_address, &
                                   hi_address, sim%handle)
  end function load_file_f08
#endif

end module lpm_mpi
