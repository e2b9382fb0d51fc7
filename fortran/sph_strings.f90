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

  !> Six significant digits, trailing zeros dropped: 0.2, 1500, 1.5E-09, 2.5E+11, NaN, Infinity.
  function rtoa(x) result(s)
    real(dp), intent(in) :: x
    character(len=:), allocatable :: s
    character(len=32) :: buf
    integer :: e, k
    if (x == 0.0_dp) then
      s = '0'
      return
    end if
    if (abs(x) >= 1.0e-3_dp .and. abs(x) < 1.0e6_dp) then
      ! keep six significant digits of the fixed form, then drop trailing zeros
      write (buf, '(f0.'//itoa(max(0, 5 - floor(log10(abs(x)))))//')') x
      if (index(buf, '.') > 0) then
        k = len_trim(buf)
        do while (buf(k:k) == '0')
          k = k - 1
        end do
        if (buf(k:k) == '.') k = k - 1
        buf = buf(1:k)
      end if
      if (buf(1:1) == '.') buf = '0'//buf
      if (buf(1:2) == '-.') buf = '-0'//buf(2:)
      s = trim(adjustl(buf))
    else
      write (buf, '(es13.5e3)') x
      buf = adjustl(buf)
      e = index(buf, 'E')
      if (e > 0) then
        k = e - 1
        do while (buf(k:k) == '0')
          k = k - 1
        end do
        if (buf(k:k) == '.') k = k - 1
        ! exponent: sign and at least two digits (E-09, E+300)
        do while (len_trim(buf(e + 2:)) > 2 .and. buf(e + 2:e + 2) == '0')
          buf(e + 2:) = buf(e + 3:)
        end do
        buf = buf(1:k)//buf(e:)
      end if
      s = trim(buf)
    end if
  end function rtoa

end module sph_strings
