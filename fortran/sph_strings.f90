!> Numbers as text, for the messages of the deck reader and the driver.
module sph_strings
  use sph_kinds, only: dp
  implicit none
  private
  public :: itoa, rtoa

contains

  function itoa(i) result(s)
    integer, intent(in) :: i
    character(len=:), allocatable :: s
    character(len=24) :: buf
    write (buf, '(i0)') i
    s = trim(buf)
  end function itoa

  function rtoa(x) result(s)
    real(dp), intent(in) :: x
    character(len=:), allocatable :: s
    character(len=32) :: buf
    write (buf, '(g0.6)') x
    s = trim(adjustl(buf))
  end function rtoa

end module sph_strings
