!> What the Fortran example hosts share: their command line (one OUTPUT_FILE; --help and usage
!> errors as every example program answers them), stopping on a failed call, frac.
module example_host
  use, intrinsic :: iso_c_binding, only: c_double
  use, intrinsic :: iso_fortran_env, only: error_unit, output_unit
  use lpm, only: LPM_OK, lpm_status_name, lpm_last_error
  implicit none
  private
  public :: read_output_file, check, frac

  character(len=64), save :: program_name = 'example'
  ! the format of the messages, NUL-terminated inside its buffer: under AddressSanitizer,
  ! libgfortran's format parser reads a literal format one byte past its end
  character(len=4), save :: lines = '(a)' // achar(0)

contains

  !> The program's one argument, OUTPUT_FILE. --help (-h) prints the usage (its lines, trailing
  !> blanks trimmed) and stops; an unknown option, a second argument or none is a usage error:
  !> what is wrong and the usage on stderr, exit status 2.
  subroutine read_output_file(name, usage, path)
    character(len=*), intent(in) :: name, usage(:)
    character(len=*), intent(out) :: path
    character(len=1024) :: arg
    integer :: i, length
    program_name = name
    path = ''
    do i = 1, command_argument_count()
       call get_command_argument(i, arg, length)
       if (arg == '--help' .or. arg == '-h') then
          call print_usage(output_unit)
          stop
       end if
       if (arg(1:1) == '-' .and. length > 1) call usage_error('unknown option ' // trim(arg))
       if (len_trim(path) > 0) call usage_error('unexpected argument ' // trim(arg))
       path = arg
    end do
    if (len_trim(path) == 0) call usage_error('no OUTPUT_FILE')
  contains
    subroutine print_usage(unit)
      integer, intent(in) :: unit
      integer :: line
      write(unit, lines(1:3)) (trim(usage(line)), line = 1, size(usage))
    end subroutine print_usage
    subroutine usage_error(what)
      character(len=*), intent(in) :: what
      write(error_unit, lines(1:3)) trim(name) // ': ' // what
      call print_usage(error_unit)
      stop 2, quiet=.true.
    end subroutine usage_error
  end subroutine read_output_file

  !> Stops the program (exit status 1) with the library's message when a call failed.
  subroutine check(status, what)
    integer, intent(in) :: status
    character(len=*), intent(in) :: what
    if (status /= LPM_OK) then
       write(*, lines(1:3)) trim(program_name) // ': ' // what // ': ' // lpm_status_name(status) // ' (' // &
            lpm_last_error() // ')'
       error stop 1
    end if
  end subroutine check

  pure real(c_double) function frac(a)
    real(c_double), intent(in) :: a
    frac = a - aint(a)  ! a >= 0 in the examples, so this is a - floor(a)
  end function frac

end module example_host
