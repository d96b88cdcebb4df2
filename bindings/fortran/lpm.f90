!> Fortran 2008 bindings of the lumped particle model library (include/lpm/lpm.h).
!>
!> Handles are derived types wrapping the C pointers; strings are passed to C NUL-terminated
!> (trailing blanks trimmed); every function returns the C status as a default integer (LPM_OK = 0,
!> lpm_last_error() tells why a call failed). Field access COPIES into a caller array: fields are
!> computed from the library's internal state and a caller array can be any contiguous
!> real(c_double) array of nx*ny elements, e.g. count(nx, ny) (element (i, j) is cell i-1, j-1),
!> or in 3-D of nx*ny*nz elements, e.g. count(nx, ny, nz) (element (i, j, k) is cell i-1, j-1, k-1).
!>
!> 3-D lattices: the z components are optional arguments, lpm_sim_add_particles(sim, x, y, vx, vy,
!> z=z, vz=vz), lpm_sim_add_parcels(sim, x, y, vx, vy, weight, z=z, vz=vz) and
!> lpm_sim_set_fluid_velocity(sim, ux, uy, uz); the library requires them in 3-D and refuses them in
!> 2-D, with its own message. Fields and the solid mask pass as rank-1, rank-2 or rank-3 arrays.
!>
!> Kinds: lpm_scene_set takes default (c_float) reals as the decimal number they spell (0.1 means
!> 0.1, not the float's 0.100000001490116) and 32- or 64-bit integers; the host-field and field
!> generics take real(c_float) arrays too (converted to and from c_double). Elsewhere a default
!> real or integer of the wrong kind is refused at compile time, the compiler naming both kinds.
!>
!> Errors: when lpm_sim_set_fluid_velocity or lpm_sim_set_field refuses an element, lpm_last_error()
!> names it by the array's 1-based Fortran subscripts, ux(3,3) or values(3,3), where C says ux[18]
!> or cell 18.
module lpm
  use, intrinsic :: iso_c_binding, only: c_ptr, c_null_ptr, c_associated, c_int, c_size_t, c_double, &
                                         c_char, c_null_char, c_f_pointer, c_int8_t, c_loc, c_float, &
                                         c_int32_t, c_int64_t, c_long
  use, intrinsic :: ieee_arithmetic, only: ieee_is_finite
  implicit none
  private

  integer, parameter, public :: LPM_OK = 0, LPM_ERROR_NULL_ARGUMENT = 1, LPM_ERROR_INVALID_VALUE = 2, &
       LPM_ERROR_UNKNOWN_NAME = 3, LPM_ERROR_PARSE = 4, LPM_ERROR_MISSING_PARAMETER = 5, &
       LPM_ERROR_INCOMPATIBLE = 6, LPM_ERROR_UNSTABLE = 7, LPM_ERROR_SIZE_MISMATCH = 8, &
       LPM_ERROR_OUTSIDE_LATTICE = 9, LPM_ERROR_NUMERICAL = 10, LPM_ERROR_IO = 11, &
       LPM_ERROR_OUT_OF_MEMORY = 12, LPM_ERROR_CORRUPT = 13, LPM_ERROR_VERSION = 14, &
       LPM_ERROR_UNSUPPORTED = 15, LPM_ERROR_INTERNAL = 16

  !> A scene: what to simulate (parameters by name).
  type, public :: lpm_scene_t
     type(c_ptr) :: handle = c_null_ptr
  end type lpm_scene_t

  !> A simulation: the state of one lattice.
  type, public :: lpm_sim_t
     type(c_ptr) :: handle = c_null_ptr
  end type lpm_sim_t

  public :: lpm_version_string, lpm_status_name, lpm_last_error
  public :: lpm_scene_create, lpm_scene_destroy, lpm_scene_set, lpm_scene_get, lpm_scene_load
  public :: lpm_sim_create, lpm_sim_destroy, lpm_sim_add_particles, lpm_sim_add_parcels, &
            lpm_sim_set_fluid_velocity, lpm_sim_set_field, lpm_sim_step, lpm_sim_get_field, &
            lpm_sim_get_real, lpm_sim_get_box, lpm_sim_save, lpm_sim_load, lpm_sim_save_file, &
            lpm_sim_load_file

  !> lpm_scene_set(scene, name, value): value as text, or as a real (c_double or default c_float)
  !> or integer (32- or 64-bit) number.
  interface lpm_scene_set
     module procedure scene_set_text, scene_set_real, scene_set_float, scene_set_integer, scene_set_int64
  end interface lpm_scene_set

  !> Host fields and readable fields, for rank-1, rank-2 and rank-3 arrays of real(c_double) or
  !> real(c_float) (default real).
  interface lpm_sim_set_fluid_velocity
     module procedure set_fluid_velocity_1, set_fluid_velocity_2, set_fluid_velocity_3, &
                      set_fluid_velocity_1f, set_fluid_velocity_2f, set_fluid_velocity_3f
  end interface lpm_sim_set_fluid_velocity
  interface lpm_sim_set_field
     module procedure set_field_1, set_field_2, set_field_3, set_field_1f, set_field_2f, set_field_3f
  end interface lpm_sim_set_field
  interface lpm_sim_get_field
     module procedure get_field_1, get_field_2, get_field_3, get_field_1f, get_field_2f, get_field_3f
  end interface lpm_sim_get_field

  ! The last C message a wrapper rewrote in Fortran subscripts, and the rewrite: lpm_last_error()
  ! gives the rewrite while C's (per-thread) last error is still that message. Fixed length (never
  ! reallocated); compiled with OpenMP (threadprivate) each thread has its own pair, as in C;
  ! without OpenMP a thread failing at the same time as another may get C's own wording.
  integer, parameter :: message_length = 1024
  character(len=message_length), save :: rewritten_from = "", rewritten_to = ""
  !$omp threadprivate(rewritten_from, rewritten_to)

  interface
     function c_version_string() bind(C, name="lpm_version_string") result(text)
       import :: c_ptr
       type(c_ptr) :: text
     end function c_version_string
     function c_status_name(status) bind(C, name="lpm_status_name") result(text)
       import :: c_ptr, c_int
       integer(c_int), value :: status
       type(c_ptr) :: text
     end function c_status_name
     function c_last_error() bind(C, name="lpm_last_error") result(text)
       import :: c_ptr
       type(c_ptr) :: text
     end function c_last_error
     function c_scene_create(scene) bind(C, name="lpm_scene_create") result(status)
       import :: c_ptr, c_int
       type(c_ptr), intent(out) :: scene
       integer(c_int) :: status
     end function c_scene_create
     subroutine c_scene_destroy(scene) bind(C, name="lpm_scene_destroy")
       import :: c_ptr
       type(c_ptr), value :: scene
     end subroutine c_scene_destroy
     function c_scene_set(scene, name, value) bind(C, name="lpm_scene_set") result(status)
       import :: c_ptr, c_int, c_char
       type(c_ptr), value :: scene
       character(kind=c_char), intent(in) :: name(*), value(*)
       integer(c_int) :: status
     end function c_scene_set
     function c_scene_set_real(scene, name, value) bind(C, name="lpm_scene_set_real") result(status)
       import :: c_ptr, c_int, c_char, c_double
       type(c_ptr), value :: scene
       character(kind=c_char), intent(in) :: name(*)
       real(c_double), value :: value
       integer(c_int) :: status
     end function c_scene_set_real
     function c_scene_get(scene, name, buffer, capacity, length) bind(C, name="lpm_scene_get") result(status)
       import :: c_ptr, c_char, c_size_t, c_int
       type(c_ptr), value :: scene
       character(kind=c_char), intent(in) :: name(*)
       character(kind=c_char), intent(out) :: buffer(*)
       integer(c_size_t), value :: capacity
       integer(c_size_t), intent(out) :: length
       integer(c_int) :: status
     end function c_scene_get
     function c_scene_load(scene, path) bind(C, name="lpm_scene_load") result(status)
       import :: c_ptr, c_int, c_char
       type(c_ptr), value :: scene
       character(kind=c_char), intent(in) :: path(*)
       integer(c_int) :: status
     end function c_scene_load
     function c_sim_create(scene, sim) bind(C, name="lpm_sim_create") result(status)
       import :: c_ptr, c_int
       type(c_ptr), value :: scene
       type(c_ptr), intent(out) :: sim
       integer(c_int) :: status
     end function c_sim_create
     subroutine c_sim_destroy(sim) bind(C, name="lpm_sim_destroy")
       import :: c_ptr
       type(c_ptr), value :: sim
     end subroutine c_sim_destroy
     function c_sim_add_particles(sim, count, x, y, z, vx, vy, vz) bind(C, name="lpm_sim_add_particles") &
          result(status)
       import :: c_ptr, c_int, c_size_t, c_double
       type(c_ptr), value :: sim
       integer(c_size_t), value :: count
       real(c_double), intent(in) :: x(*), y(*), vx(*), vy(*)
       type(c_ptr), value :: z, vz
       integer(c_int) :: status
     end function c_sim_add_particles
     function c_sim_add_parcels(sim, count, x, y, z, vx, vy, vz, weight) bind(C, name="lpm_sim_add_parcels") &
          result(status)
       import :: c_ptr, c_int, c_size_t, c_double
       type(c_ptr), value :: sim
       integer(c_size_t), value :: count
       real(c_double), intent(in) :: x(*), y(*), vx(*), vy(*), weight(*)
       type(c_ptr), value :: z, vz
       integer(c_int) :: status
     end function c_sim_add_parcels
     function c_sim_set_fluid_velocity(sim, ncells, ux, uy, uz) bind(C, name="lpm_sim_set_fluid_velocity") &
          result(status)
       import :: c_ptr, c_int, c_size_t, c_double
       type(c_ptr), value :: sim
       integer(c_size_t), value :: ncells
       real(c_double), intent(in) :: ux(*), uy(*)
       type(c_ptr), value :: uz
       integer(c_int) :: status
     end function c_sim_set_fluid_velocity
     function c_sim_set_field(sim, field, ncells, values) bind(C, name="lpm_sim_set_field") result(status)
       import :: c_ptr, c_int, c_size_t, c_double, c_char
       type(c_ptr), value :: sim
       character(kind=c_char), intent(in) :: field(*)
       integer(c_size_t), value :: ncells
       real(c_double), intent(in) :: values(*)
       integer(c_int) :: status
     end function c_sim_set_field
     function c_sim_step(sim, nsteps) bind(C, name="lpm_sim_step") result(status)
       import :: c_ptr, c_int
       type(c_ptr), value :: sim
       integer(c_int), value :: nsteps
       integer(c_int) :: status
     end function c_sim_step
     function c_sim_get_field(sim, field, ncells, out) bind(C, name="lpm_sim_get_field") result(status)
       import :: c_ptr, c_int, c_size_t, c_double, c_char
       type(c_ptr), value :: sim
       character(kind=c_char), intent(in) :: field(*)
       integer(c_size_t), value :: ncells
       real(c_double), intent(out) :: out(*)
       integer(c_int) :: status
     end function c_sim_get_field
     function c_sim_get_real(sim, name, value) bind(C, name="lpm_sim_get_real") result(status)
       import :: c_ptr, c_int, c_double, c_char
       type(c_ptr), value :: sim
       character(kind=c_char), intent(in) :: name(*)
       real(c_double), intent(out) :: value
       integer(c_int) :: status
     end function c_sim_get_real
     function c_sim_get_box(sim, lo, hi) bind(C, name="lpm_sim_get_box") result(status)
       import :: c_ptr, c_int, c_long
       type(c_ptr), value :: sim
       integer(c_long), intent(out) :: lo(3), hi(3)
       integer(c_int) :: status
     end function c_sim_get_box
     function c_sim_save(sim, buffer, capacity, size) bind(C, name="lpm_sim_save") result(status)
       import :: c_ptr, c_size_t, c_int
       type(c_ptr), value :: sim
       type(c_ptr), value :: buffer
       integer(c_size_t), value :: capacity
       integer(c_size_t), intent(out) :: size
       integer(c_int) :: status
     end function c_sim_save
     function c_sim_load(buffer, size, sim) bind(C, name="lpm_sim_load") result(status)
       import :: c_ptr, c_size_t, c_int, c_int8_t
       integer(c_int8_t), intent(in) :: buffer(*)
       integer(c_size_t), value :: size
       type(c_ptr), intent(out) :: sim
       integer(c_int) :: status
     end function c_sim_load
     function c_sim_save_file(sim, path) bind(C, name="lpm_sim_save_file") result(status)
       import :: c_ptr, c_int, c_char
       type(c_ptr), value :: sim
       character(kind=c_char), intent(in) :: path(*)
       integer(c_int) :: status
     end function c_sim_save_file
     function c_sim_load_file(path, sim) bind(C, name="lpm_sim_load_file") result(status)
       import :: c_ptr, c_int, c_char
       character(kind=c_char), intent(in) :: path(*)
       type(c_ptr), intent(out) :: sim
       integer(c_int) :: status
     end function c_sim_load_file
  end interface

contains

  !> A NUL-terminated copy of a Fortran string, trailing blanks removed.
  pure function c_string(text) result(terminated)
    character(len=*), intent(in) :: text
    character(kind=c_char, len=len_trim(text) + 1) :: terminated
    terminated = trim(text) // c_null_char
  end function c_string

  !> A Fortran copy of a NUL-terminated C string owned by the library.
  function f_string(pointer) result(text)
    type(c_ptr), intent(in) :: pointer
    character(len=:), allocatable :: text
    character(kind=c_char), pointer :: chars(:)
    integer :: length
    if (.not. c_associated(pointer)) then
       text = ""
       return
    end if
    call c_f_pointer(pointer, chars, [huge(0)])
    length = 0
    do while (chars(length + 1) /= c_null_char)
       length = length + 1
    end do
    allocate(character(len=length) :: text)
    text = transfer(chars(1:length), text)
  end function f_string

  function lpm_version_string() result(text)
    character(len=:), allocatable :: text
    text = f_string(c_version_string())
  end function lpm_version_string

  function lpm_status_name(status) result(text)
    integer, intent(in) :: status
    character(len=:), allocatable :: text
    text = f_string(c_status_name(int(status, c_int)))
  end function lpm_status_name

  !> The message of the last failing call on this thread (element indices as Fortran subscripts
  !> where the failing call was a Fortran wrapper's).
  function lpm_last_error() result(text)
    character(len=:), allocatable :: text
    text = f_string(c_last_error())
    if (len(text) > 0 .and. len(text) < message_length) then
       if (text == rewritten_from) text = trim(rewritten_to)
    end if
  end function lpm_last_error

  !> n >= 0 in decimal digits (no formatted I/O).
  pure function decimal(n) result(text)
    integer(c_int64_t), intent(in) :: n
    character(len=:), allocatable :: text
    integer(c_int64_t) :: rest
    text = ""
    rest = n
    do
       text = achar(iachar("0") + int(mod(rest, 10_c_int64_t))) // text
       rest = rest / 10
       if (rest == 0) exit
    end do
  end function decimal

  !> The 1-based subscripts of 0-based element k of an array of extents dims: "(3,3)".
  pure function subscripts(k, dims) result(text)
    integer(c_int64_t), intent(in) :: k
    integer, intent(in) :: dims(:)
    character(len=:), allocatable :: text
    integer(c_int64_t) :: rest
    integer :: d
    rest = k
    text = "("
    do d = 1, size(dims)
       if (d < size(dims)) then
          text = text // decimal(mod(rest, int(dims(d), c_int64_t)) + 1) // ","
          rest = rest / dims(d)
       else
          text = text // decimal(rest + 1) // ")"
       end if
    end do
  end function subscripts

  !> After a failed call that passed arrays of extents dims: when C's message names an element as
  !> `marker` followed by its 0-based index and `closing` ("fluid velocity ux[" 18 "]"), keeps the
  !> message with those replaced by `name` and the subscripts ("fluid velocity ux" "(3,3)") for
  !> lpm_last_error(). C's own message is not touched.
  subroutine rewrite_index(marker, closing, name, dims)
    character(len=*), intent(in) :: marker, closing, name
    integer, intent(in) :: dims(:)
    character(len=:), allocatable :: message
    integer :: start, finish
    integer(c_int64_t) :: k
    if (size(dims) == 0 .or. any(dims <= 0)) return
    message = f_string(c_last_error())
    if (len(message) == 0 .or. len(message) >= message_length) return
    start = index(message, marker)
    if (start == 0) return
    finish = start + len(marker)
    k = 0
    do while (finish <= len(message))
       if (message(finish:finish) < "0" .or. message(finish:finish) > "9") exit
       k = 10 * k + (iachar(message(finish:finish)) - iachar("0"))
       finish = finish + 1
    end do
    if (finish == start + len(marker)) return  ! no digits: not an index
    if (len(closing) > 0) then
       if (message(finish:min(len(message), finish + len(closing) - 1)) /= closing) return
       finish = finish + len(closing)
    end if
    rewritten_from = message
    rewritten_to = message(1:start - 1) // name // subscripts(k, dims) // message(finish:)
  end subroutine rewrite_index

  !> A default real as the double its shortest decimal spelling means: 0.1 gives 0.1_c_double,
  !> not the float's exact 0.100000001490116 (what real(0.1, c_double) gives).
  function decimal_double(value) result(double)
    real(c_float), intent(in) :: value
    real(c_double) :: double
    character(len=40) :: form, text
    real(c_float) :: back
    integer :: digits
    double = real(value, c_double)
    if (.not. ieee_is_finite(value)) return  ! the library refuses it with its own message
    do digits = 1, 9  ! 9 significant digits always read back as the same float
       ! NUL-terminated within form: libgfortran strndup()s a format, which ASan's strict string
       ! checks read to the first NUL (past the end of a blank-padded variable)
       form = "(es" // decimal(int(digits + 10, c_int64_t)) // "." // decimal(int(digits - 1, c_int64_t)) &
            // ")" // c_null_char
       write(text, form(1:index(form, c_null_char) - 1)) value
       read(text, *) back
       if (transfer(back, 0_c_int32_t) == transfer(value, 0_c_int32_t)) exit
    end do
    read(text, *) double
  end function decimal_double

  integer function lpm_scene_create(scene) result(status)
    type(lpm_scene_t), intent(out) :: scene
    status = c_scene_create(scene%handle)
  end function lpm_scene_create

  subroutine lpm_scene_destroy(scene)
    type(lpm_scene_t), intent(inout) :: scene
    call c_scene_destroy(scene%handle)
    scene%handle = c_null_ptr
  end subroutine lpm_scene_destroy

  integer function scene_set_text(scene, name, value) result(status)
    type(lpm_scene_t), intent(in) :: scene
    character(len=*), intent(in) :: name, value
    status = c_scene_set(scene%handle, c_string(name), c_string(value))
  end function scene_set_text

  integer function scene_set_real(scene, name, value) result(status)
    type(lpm_scene_t), intent(in) :: scene
    character(len=*), intent(in) :: name
    real(c_double), intent(in) :: value
    status = c_scene_set_real(scene%handle, c_string(name), value)
  end function scene_set_real

  integer function scene_set_float(scene, name, value) result(status)
    type(lpm_scene_t), intent(in) :: scene
    character(len=*), intent(in) :: name
    real(c_float), intent(in) :: value
    status = c_scene_set_real(scene%handle, c_string(name), decimal_double(value))
  end function scene_set_float

  integer function scene_set_integer(scene, name, value) result(status)
    type(lpm_scene_t), intent(in) :: scene
    character(len=*), intent(in) :: name
    integer(c_int32_t), intent(in) :: value
    status = c_scene_set_real(scene%handle, c_string(name), real(value, c_double))
  end function scene_set_integer

  integer function scene_set_int64(scene, name, value) result(status)
    type(lpm_scene_t), intent(in) :: scene
    character(len=*), intent(in) :: name
    integer(c_int64_t), intent(in) :: value
    status = c_scene_set_real(scene%handle, c_string(name), real(value, c_double))
  end function scene_set_int64

  !> Reads one parameter as text into value (blank-padded); LPM_ERROR_SIZE_MISMATCH when value is
  !> too short for it (value unchanged).
  integer function lpm_scene_get(scene, name, value) result(status)
    type(lpm_scene_t), intent(in) :: scene
    character(len=*), intent(in) :: name
    character(len=*), intent(inout) :: value
    character(kind=c_char) :: buffer(len(value) + 1)
    integer(c_size_t) :: length
    integer :: i
    length = 0
    status = c_scene_get(scene%handle, c_string(name), buffer, int(len(value) + 1, c_size_t), length)
    if (status /= LPM_OK) return
    value = ""
    do i = 1, int(length)
       value(i:i) = buffer(i)
    end do
  end function lpm_scene_get

  integer function lpm_scene_load(scene, path) result(status)
    type(lpm_scene_t), intent(in) :: scene
    character(len=*), intent(in) :: path
    status = c_scene_load(scene%handle, c_string(path))
  end function lpm_scene_load

  integer function lpm_sim_create(scene, sim) result(status)
    type(lpm_scene_t), intent(in) :: scene
    type(lpm_sim_t), intent(out) :: sim
    status = c_sim_create(scene%handle, sim%handle)
  end function lpm_sim_create

  subroutine lpm_sim_destroy(sim)
    type(lpm_sim_t), intent(inout) :: sim
    call c_sim_destroy(sim%handle)
    sim%handle = c_null_ptr
  end subroutine lpm_sim_destroy

  !> Bins particles (x(p), y(p)) with velocities (vx(p), vy(p)) into lumps; z and vz (keywords:
  !> z=, vz=) are for a 3-D lattice, where the library requires them (and refuses them in 2-D).
  integer function lpm_sim_add_particles(sim, x, y, vx, vy, z, vz) result(status)
    type(lpm_sim_t), intent(in) :: sim
    real(c_double), intent(in), contiguous :: x(:), y(:), vx(:), vy(:)
    real(c_double), intent(in), contiguous, target, optional :: z(:), vz(:)
    type(c_ptr) :: z_address, vz_address
    status = LPM_ERROR_SIZE_MISMATCH
    if (any([size(y), size(vx), size(vy)] /= size(x))) return
    if (present(z)) then
      if (size(z) /= size(x)) return
    end if
    if (present(vz)) then
      if (size(vz) /= size(x)) return
    end if
    ! sizes and addresses are read here, not through another optional dummy: passing an absent
    ! assumed-shape argument on makes gfortran read its null descriptor (UBSan: a null load)
    z_address = c_null_ptr
    vz_address = c_null_ptr
    if (present(z)) z_address = c_loc(z)
    if (present(vz)) vz_address = c_loc(vz)
    status = c_sim_add_particles(sim%handle, int(size(x), c_size_t), x, y, z_address, vx, vy, vz_address)
  end function lpm_sim_add_particles

  !> The same with statistical weights: parcel p stands for weight(p) > 0 real particles.
  integer function lpm_sim_add_parcels(sim, x, y, vx, vy, weight, z, vz) result(status)
    type(lpm_sim_t), intent(in) :: sim
    real(c_double), intent(in), contiguous :: x(:), y(:), vx(:), vy(:), weight(:)
    real(c_double), intent(in), contiguous, target, optional :: z(:), vz(:)
    type(c_ptr) :: z_address, vz_address
    status = LPM_ERROR_SIZE_MISMATCH
    if (any([size(y), size(vx), size(vy), size(weight)] /= size(x))) return
    if (present(z)) then
      if (size(z) /= size(x)) return
    end if
    if (present(vz)) then
      if (size(vz) /= size(x)) return
    end if
    z_address = c_null_ptr
    vz_address = c_null_ptr
    if (present(z)) z_address = c_loc(z)
    if (present(vz)) vz_address = c_loc(vz)
    status = c_sim_add_parcels(sim%handle, int(size(x), c_size_t), x, y, z_address, vx, vy, vz_address, weight)
  end function lpm_sim_add_parcels

  !> The C call behind every rank and kind: n values per component, uz absent in 2-D; dims is the
  !> caller's shape, for a refused element's Fortran subscripts.
  integer function pass_fluid_velocity(sim, n, ux, uy, uz, dims) result(status)
    type(lpm_sim_t), intent(in) :: sim
    integer, intent(in) :: n, dims(:)
    real(c_double), intent(in) :: ux(n), uy(n)
    real(c_double), intent(in), target, optional :: uz(n)
    type(c_ptr) :: uz_address
    uz_address = c_null_ptr
    if (present(uz)) uz_address = c_loc(uz)
    status = c_sim_set_fluid_velocity(sim%handle, int(n, c_size_t), ux, uy, uz_address)
    if (status /= LPM_OK) call rewrite_fluid_velocity(dims)
  end function pass_fluid_velocity

  !> The same from default reals, converted to real(c_double).
  integer function pass_fluid_velocity_f(sim, n, ux, uy, uz, dims) result(status)
    type(lpm_sim_t), intent(in) :: sim
    integer, intent(in) :: n, dims(:)
    real(c_float), intent(in) :: ux(n), uy(n)
    real(c_float), intent(in), optional :: uz(n)
    if (present(uz)) then
       status = pass_fluid_velocity(sim, n, real(ux, c_double), real(uy, c_double), real(uz, c_double), dims)
    else
       status = pass_fluid_velocity(sim, n, real(ux, c_double), real(uy, c_double), dims=dims)
    end if
  end function pass_fluid_velocity_f

  !> C says "fluid velocity ux[18] = ..."; Fortran "fluid velocity ux(3,3) = ...".
  subroutine rewrite_fluid_velocity(dims)
    integer, intent(in) :: dims(:)
    call rewrite_index("fluid velocity ux[", "]", "fluid velocity ux", dims)
    call rewrite_index("fluid velocity uy[", "]", "fluid velocity uy", dims)
    call rewrite_index("fluid velocity uz[", "]", "fluid velocity uz", dims)
  end subroutine rewrite_fluid_velocity

  !> uz is for 3-D lattices (the library requires it there and refuses it in 2-D).
  integer function set_fluid_velocity_1(sim, ux, uy, uz) result(status)
    type(lpm_sim_t), intent(in) :: sim
    real(c_double), intent(in), contiguous :: ux(:), uy(:)
    real(c_double), intent(in), contiguous, optional :: uz(:)
    status = LPM_ERROR_SIZE_MISMATCH
    if (size(uy) /= size(ux)) return
    if (present(uz)) then
       if (size(uz) /= size(ux)) return
    end if
    if (present(uz)) then  ! an absent uz is not passed on (gfortran would read its null descriptor)
       status = pass_fluid_velocity(sim, size(ux), ux, uy, uz, shape(ux))
    else
       status = pass_fluid_velocity(sim, size(ux), ux, uy, dims=shape(ux))
    end if
  end function set_fluid_velocity_1

  integer function set_fluid_velocity_2(sim, ux, uy, uz) result(status)
    type(lpm_sim_t), intent(in) :: sim
    real(c_double), intent(in), contiguous :: ux(:, :), uy(:, :)
    real(c_double), intent(in), contiguous, optional :: uz(:, :)
    status = LPM_ERROR_SIZE_MISMATCH
    if (size(uy) /= size(ux)) return
    if (present(uz)) then
       if (size(uz) /= size(ux)) return
    end if
    if (present(uz)) then  ! an absent uz is not passed on (gfortran would read its null descriptor)
       status = pass_fluid_velocity(sim, size(ux), ux, uy, uz, shape(ux))
    else
       status = pass_fluid_velocity(sim, size(ux), ux, uy, dims=shape(ux))
    end if
  end function set_fluid_velocity_2

  integer function set_fluid_velocity_3(sim, ux, uy, uz) result(status)
    type(lpm_sim_t), intent(in) :: sim
    real(c_double), intent(in), contiguous :: ux(:, :, :), uy(:, :, :)
    real(c_double), intent(in), contiguous, optional :: uz(:, :, :)
    status = LPM_ERROR_SIZE_MISMATCH
    if (size(uy) /= size(ux)) return
    if (present(uz)) then
       if (size(uz) /= size(ux)) return
    end if
    if (present(uz)) then  ! an absent uz is not passed on (gfortran would read its null descriptor)
       status = pass_fluid_velocity(sim, size(ux), ux, uy, uz, shape(ux))
    else
       status = pass_fluid_velocity(sim, size(ux), ux, uy, dims=shape(ux))
    end if
  end function set_fluid_velocity_3

  integer function set_fluid_velocity_1f(sim, ux, uy, uz) result(status)
    type(lpm_sim_t), intent(in) :: sim
    real(c_float), intent(in), contiguous :: ux(:), uy(:)
    real(c_float), intent(in), contiguous, optional :: uz(:)
    status = LPM_ERROR_SIZE_MISMATCH
    if (size(uy) /= size(ux)) return
    if (present(uz)) then
       if (size(uz) /= size(ux)) return
    end if
    if (present(uz)) then  ! an absent uz is not passed on (gfortran would read its null descriptor)
       status = pass_fluid_velocity_f(sim, size(ux), ux, uy, uz, shape(ux))
    else
       status = pass_fluid_velocity_f(sim, size(ux), ux, uy, dims=shape(ux))
    end if
  end function set_fluid_velocity_1f

  integer function set_fluid_velocity_2f(sim, ux, uy, uz) result(status)
    type(lpm_sim_t), intent(in) :: sim
    real(c_float), intent(in), contiguous :: ux(:, :), uy(:, :)
    real(c_float), intent(in), contiguous, optional :: uz(:, :)
    status = LPM_ERROR_SIZE_MISMATCH
    if (size(uy) /= size(ux)) return
    if (present(uz)) then
       if (size(uz) /= size(ux)) return
    end if
    if (present(uz)) then  ! an absent uz is not passed on (gfortran would read its null descriptor)
       status = pass_fluid_velocity_f(sim, size(ux), ux, uy, uz, shape(ux))
    else
       status = pass_fluid_velocity_f(sim, size(ux), ux, uy, dims=shape(ux))
    end if
  end function set_fluid_velocity_2f

  integer function set_fluid_velocity_3f(sim, ux, uy, uz) result(status)
    type(lpm_sim_t), intent(in) :: sim
    real(c_float), intent(in), contiguous :: ux(:, :, :), uy(:, :, :)
    real(c_float), intent(in), contiguous, optional :: uz(:, :, :)
    status = LPM_ERROR_SIZE_MISMATCH
    if (size(uy) /= size(ux)) return
    if (present(uz)) then
       if (size(uz) /= size(ux)) return
    end if
    if (present(uz)) then  ! an absent uz is not passed on (gfortran would read its null descriptor)
       status = pass_fluid_velocity_f(sim, size(ux), ux, uy, uz, shape(ux))
    else
       status = pass_fluid_velocity_f(sim, size(ux), ux, uy, dims=shape(ux))
    end if
  end function set_fluid_velocity_3f

  !> The C call behind every rank and kind of lpm_sim_set_field (dims: the caller's shape).
  integer function pass_field(sim, field, n, values, dims) result(status)
    type(lpm_sim_t), intent(in) :: sim
    character(len=*), intent(in) :: field
    integer, intent(in) :: n, dims(:)
    real(c_double), intent(in) :: values(n)
    status = c_sim_set_field(sim%handle, c_string(field), int(n, c_size_t), values)
    if (status /= LPM_OK) call rewrite_index(" at cell ", "", " at values", dims)
  end function pass_field

  integer function set_field_1(sim, field, values) result(status)
    type(lpm_sim_t), intent(in) :: sim
    character(len=*), intent(in) :: field
    real(c_double), intent(in), contiguous :: values(:)
    status = pass_field(sim, field, size(values), values, shape(values))
  end function set_field_1

  integer function set_field_2(sim, field, values) result(status)
    type(lpm_sim_t), intent(in) :: sim
    character(len=*), intent(in) :: field
    real(c_double), intent(in), contiguous :: values(:, :)
    status = pass_field(sim, field, size(values), values, shape(values))
  end function set_field_2

  integer function set_field_3(sim, field, values) result(status)
    type(lpm_sim_t), intent(in) :: sim
    character(len=*), intent(in) :: field
    real(c_double), intent(in), contiguous :: values(:, :, :)
    status = pass_field(sim, field, size(values), values, shape(values))
  end function set_field_3

  integer function set_field_1f(sim, field, values) result(status)
    type(lpm_sim_t), intent(in) :: sim
    character(len=*), intent(in) :: field
    real(c_float), intent(in), contiguous :: values(:)
    status = pass_field(sim, field, size(values), real(values, c_double), shape(values))
  end function set_field_1f

  integer function set_field_2f(sim, field, values) result(status)
    type(lpm_sim_t), intent(in) :: sim
    character(len=*), intent(in) :: field
    real(c_float), intent(in), contiguous :: values(:, :)
    status = pass_field(sim, field, size(values), real(values, c_double), shape(values))
  end function set_field_2f

  integer function set_field_3f(sim, field, values) result(status)
    type(lpm_sim_t), intent(in) :: sim
    character(len=*), intent(in) :: field
    real(c_float), intent(in), contiguous :: values(:, :, :)
    status = pass_field(sim, field, size(values), real(values, c_double), shape(values))
  end function set_field_3f

  integer function lpm_sim_step(sim, nsteps) result(status)
    type(lpm_sim_t), intent(in) :: sim
    integer, intent(in) :: nsteps
    status = c_sim_step(sim%handle, int(nsteps, c_int))
  end function lpm_sim_step

  !> Copies a field into values (nx*ny elements, nx*ny*nz in 3-D); values is unchanged when the
  !> call fails.
  integer function get_field_into(sim, field, n, values) result(status)
    type(lpm_sim_t), intent(in) :: sim
    character(len=*), intent(in) :: field
    integer, intent(in) :: n
    real(c_double), intent(inout) :: values(n)
    status = c_sim_get_field(sim%handle, c_string(field), int(n, c_size_t), values)
  end function get_field_into

  integer function get_field_1(sim, field, values) result(status)
    type(lpm_sim_t), intent(in) :: sim
    character(len=*), intent(in) :: field
    real(c_double), intent(inout), contiguous :: values(:)
    status = get_field_into(sim, field, size(values), values)
  end function get_field_1

  integer function get_field_2(sim, field, values) result(status)
    type(lpm_sim_t), intent(in) :: sim
    character(len=*), intent(in) :: field
    real(c_double), intent(inout), contiguous :: values(:, :)
    status = get_field_into(sim, field, size(values), values)
  end function get_field_2

  integer function get_field_3(sim, field, values) result(status)
    type(lpm_sim_t), intent(in) :: sim
    character(len=*), intent(in) :: field
    real(c_double), intent(inout), contiguous :: values(:, :, :)
    status = get_field_into(sim, field, size(values), values)
  end function get_field_3

  !> Into default-real arrays: each value rounded to real(c_float); unchanged when the call fails.
  integer function get_field_1f(sim, field, values) result(status)
    type(lpm_sim_t), intent(in) :: sim
    character(len=*), intent(in) :: field
    real(c_float), intent(inout), contiguous :: values(:)
    real(c_double), allocatable :: double(:)
    allocate(double(size(values)))
    status = get_field_into(sim, field, size(values), double)
    if (status == LPM_OK) values = real(double, c_float)
  end function get_field_1f

  integer function get_field_2f(sim, field, values) result(status)
    type(lpm_sim_t), intent(in) :: sim
    character(len=*), intent(in) :: field
    real(c_float), intent(inout), contiguous :: values(:, :)
    real(c_double), allocatable :: double(:)
    allocate(double(size(values)))
    status = get_field_into(sim, field, size(values), double)
    if (status == LPM_OK) values = reshape(real(double, c_float), shape(values))
  end function get_field_2f

  integer function get_field_3f(sim, field, values) result(status)
    type(lpm_sim_t), intent(in) :: sim
    character(len=*), intent(in) :: field
    real(c_float), intent(inout), contiguous :: values(:, :, :)
    real(c_double), allocatable :: double(:)
    allocate(double(size(values)))
    status = get_field_into(sim, field, size(values), double)
    if (status == LPM_OK) values = reshape(real(double, c_float), shape(values))
  end function get_field_3f

  integer function lpm_sim_get_real(sim, name, value) result(status)
    type(lpm_sim_t), intent(in) :: sim
    character(len=*), intent(in) :: name
    real(c_double), intent(out) :: value
    status = c_sim_get_real(sim%handle, c_string(name), value)
  end function lpm_sim_get_real

  !> The box of the global lattice this simulation holds, as in C: cells lo(a) <= index < hi(a)
  !> (0-based, hi one past the last cell) on axes x, y, z; in 2-D lo(3) = 0 and hi(3) = 1. A serial
  !> simulation holds the whole lattice, one of module lpm_mpi its rank's box: a host array
  !> u(lo(1)+1:hi(1), lo(2)+1:hi(2)) then matches its fields. lo and hi are unchanged on failure.
  integer function lpm_sim_get_box(sim, lo, hi) result(status)
    type(lpm_sim_t), intent(in) :: sim
    integer, intent(inout) :: lo(3), hi(3)
    integer(c_long) :: lo_c(3), hi_c(3)
    lo_c = 0
    hi_c = 0
    status = c_sim_get_box(sim%handle, lo_c, hi_c)
    if (status /= LPM_OK) return
    lo = int(lo_c)
    hi = int(hi_c)
  end function lpm_sim_get_box

  !> The checkpoint in memory: bytes is allocated to its exact size.
  integer function lpm_sim_save(sim, bytes) result(status)
    type(lpm_sim_t), intent(in) :: sim
    integer(c_int8_t), allocatable, target, intent(out) :: bytes(:)
    integer(c_size_t) :: needed, written
    needed = 0
    written = 0
    status = c_sim_save(sim%handle, c_null_ptr, 0_c_size_t, needed)
    if (status /= LPM_OK) return
    allocate(bytes(needed))
    status = c_sim_save(sim%handle, c_loc(bytes), needed, written)
  end function lpm_sim_save

  !> A new simulation from a checkpoint made by lpm_sim_save (or read from a file); like
  !> lpm_sim_create, sim must not hold a simulation (intent(out) resets the handle).
  integer function lpm_sim_load(bytes, sim) result(status)
    integer(c_int8_t), intent(in), contiguous :: bytes(:)
    type(lpm_sim_t), intent(out) :: sim
    status = c_sim_load(bytes, int(size(bytes), c_size_t), sim%handle)
  end function lpm_sim_load

  integer function lpm_sim_save_file(sim, path) result(status)
    type(lpm_sim_t), intent(in) :: sim
    character(len=*), intent(in) :: path
    status = c_sim_save_file(sim%handle, c_string(path))
  end function lpm_sim_save_file

  integer function lpm_sim_load_file(path, sim) result(status)
    character(len=*), intent(in) :: path
    type(lpm_sim_t), intent(out) :: sim
    status = c_sim_load_file(c_string(path), sim%handle)
  end function lpm_sim_load_file

end module lpm
