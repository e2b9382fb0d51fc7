!> Cubic-spline kernel (the paper's eq. 3), support 2h, for dim = 1, 2, 3.
module sph_kernel
  use sph_kinds, only: dp, pi
  implicit none
  private
  public :: kernel_alpha, kernel_w, kernel_dwdr, kernel_w_dwdr

contains

  !> Normalisation alpha_d of eq. 3: 1/h, 15/(7 pi h^2), 3/(2 pi h^3).
  pure function kernel_alpha(dim, h) result(alpha)
    integer, intent(in) :: dim
    real(dp), intent(in) :: h
    real(dp) :: alpha
    select case (dim)
    case (1)
      alpha = 1.0_dp / h
    case (2)
      alpha = 15.0_dp / (7.0_dp * pi * h * h)
    case default
      alpha = 3.0_dp / (2.0_dp * pi * h * h * h)
    end select
  end function kernel_alpha

  !> W(r, h).
  pure function kernel_w(dim, r, h) result(w)
    integer, intent(in) :: dim
    real(dp), intent(in) :: r, h
    real(dp) :: w, q
    q = r / h
    if (q < 1.0_dp) then
      w = 2.0_dp / 3.0_dp - q * q + 0.5_dp * q * q * q
    else if (q < 2.0_dp) then
      w = (2.0_dp - q)**3 / 6.0_dp
    else
      w = 0.0_dp
    end if
    w = w * kernel_alpha(dim, h)
  end function kernel_w

  !> dW/dr at (r, h); grad_i W_ij = x_ij / r * dW/dr.
  pure function kernel_dwdr(dim, r, h) result(dwdr)
    integer, intent(in) :: dim
    real(dp), intent(in) :: r, h
    real(dp) :: dwdr, q
    q = r / h
    if (q < 1.0_dp) then
      dwdr = -2.0_dp * q + 1.5_dp * q * q
    else if (q < 2.0_dp) then
      dwdr = -0.5_dp * (2.0_dp - q)**2
    else
      dwdr = 0.0_dp
    end if
    dwdr = dwdr * kernel_alpha(dim, h) / h
  end function kernel_dwdr

  !> Both at once, sharing the normalisation (the form the rate loops use).
  pure subroutine kernel_w_dwdr(dim, r, h, w, dwdr)
    integer, intent(in) :: dim
    real(dp), intent(in) :: r, h
    real(dp), intent(out) :: w, dwdr
    real(dp) :: q, a
    q = r / h
    a = kernel_alpha(dim, h)
    if (q < 1.0_dp) then
      w = a * (2.0_dp / 3.0_dp - q * q + 0.5_dp * q * q * q)
      dwdr = a / h * (-2.0_dp * q + 1.5_dp * q * q)
    else if (q < 2.0_dp) then
      w = a * (2.0_dp - q)**3 / 6.0_dp
      dwdr = -0.5_dp * a / h * (2.0_dp - q)**2
    else
      w = 0.0_dp
      dwdr = 0.0_dp
    end if
  end subroutine kernel_w_dwdr

end module sph_kernel
