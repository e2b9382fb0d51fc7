!> Stop requests from the operating system. signals_install makes SIGINT and
!> SIGTERM set a flag instead of killing the process; the step loop polls it
!> (signal_pending) and stops between two steps, and the program then writes a
!> checkpoint and exits with its own status (sphf: 20). The handler only
!> stores the signal's number (async-signal-safe) and puts the default action
!> back for both signals, so a second SIGINT or SIGTERM kills at once.
!> Only sphf installs the handler: in Python, SIGINT is Python's own
!> (KeyboardInterrupt) and pysph_f.run handles it between two calls into the solver.
module sph_signals
  use, intrinsic :: iso_c_binding, only: c_int, c_funptr, c_funloc, c_null_funptr
  implicit none
  private
  public :: signals_install, signal_pending, signal_name, sigint, sigterm

  integer(c_int), parameter :: sigint = 2, sigterm = 15   !< Linux numbers (every architecture)
  integer(c_int), volatile, save :: pending = 0

  interface
    !> signal(2) of the C library: on glibc the handler stays installed (BSD semantics).
    function c_signal(signum, handler) bind(C, name='signal') result(previous)
      import :: c_int, c_funptr
      integer(c_int), value :: signum
      type(c_funptr), value :: handler
      type(c_funptr) :: previous
    end function c_signal
  end interface

contains

  !> Catch SIGINT and SIGTERM from now on.
  subroutine signals_install()
    type(c_funptr) :: previous
    pending = 0
    previous = c_signal(sigint, c_funloc(on_signal))
    previous = c_signal(sigterm, c_funloc(on_signal))
  end subroutine signals_install

  !> The signal received (sigint or sigterm), 0 for none.
  integer function signal_pending()
    signal_pending = pending
  end function signal_pending

  function signal_name(signum) result(name)
    integer, intent(in) :: signum
    character(len=:), allocatable :: name
    select case (signum)
    case (sigint)
      name = 'SIGINT'
    case (sigterm)
      name = 'SIGTERM'
    case default
      name = 'a signal'
    end select
  end function signal_name

  subroutine on_signal(signum) bind(C)
    integer(c_int), value, intent(in) :: signum
    type(c_funptr) :: previous
    pending = signum
    previous = c_signal(sigint, c_null_funptr)    ! SIG_DFL
    previous = c_signal(sigterm, c_null_funptr)
  end subroutine on_signal

end module sph_signals
