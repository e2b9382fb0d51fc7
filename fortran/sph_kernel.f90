!> Cubic-spline kernel (the paper's eq. 3), support 2h, for dim = 1, 2, 3.
module sph_kernel
  use sph_kinds, only: dp, pi
  implicit none
  private
  public :: kernel_alpha, kernel_w, kernel_dwdr, kernel_w_dwdr, kernel_gradient_factors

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

  !> alpha_d / h^k from 1/h: the rate passes evaluate the kernel for every pair,
  !> and one division there (1/h) instead of three (r/h, alpha_d, /h) took a tenth
  !> off the 3D step.
  pure function alpha_over_h(dim, hinv, k) result(a)
    integer, intent(in) :: dim, k
    real(dp), intent(in) :: hinv
    real(dp) :: a
    select case (dim)
    case (1)
      a = hinv
    case (2)
      a = 15.0_dp / (7.0_dp * pi) * hinv * hinv
    case default
      a = 3.0_dp / (2.0_dp * pi) * hinv * hinv * hinv
    end select
    if (k == 1) a = a * hinv
  end function alpha_over_h

  !> W(r, h).
  pure function kernel_w(dim, r, h) result(w)
    integer, intent(in) :: dim
    real(dp), intent(in) :: r, h
    real(dp) :: w, q, hinv
    hinv = 1.0_dp / h
    q = r * hinv
    if (q < 1.0_dp) then
      w = 2.0_dp / 3.0_dp - q * q + 0.5_dp * q * q * q
    else if (q < 2.0_dp) then
      w = (2.0_dp - q)**3 / 6.0_dp
    else
      w = 0.0_dp
    end if
    w = w * alpha_over_h(dim, hinv, 0)
  end function kernel_w

  !> dW/dr at (r, h); grad_i W_ij = x_ij / r * dW/dr.
  pure function kernel_dwdr(dim, r, h) result(dwdr)
    integer, intent(in) :: dim
    real(dp), intent(in) :: r, h
    real(dp) :: dwdr, q, hinv
    real(dp) :: t, inner, outer
    hinv = 1.0_dp / h
    q = r * hinv
    ! both pieces, each a statement of its own, and a select instead of branches: the
    ! rate passes evaluate it for a whole neighbour row in vector instructions
    ! (kernel_gradient_factors)
    t = 2.0_dp - q
    inner = -2.0_dp * q + 1.5_dp * q * q
    outer = -0.5_dp * t**2
    dwdr = merge(merge(inner, outer, q < 1.0_dp), 0.0_dp, q < 2.0_dp) * alpha_over_h(dim, hinv, 1)
  end function kernel_dwdr

  !> For one neighbour row of nrow pairs, from the squared distances r2 and the pair
  !> smoothing lengths h: the distances r and the gradient factors fac = dW/dr(r, h) / r
  !> of grad_i W_ij = x_ij fac, 0 outside 0 < r < 2h. One loop over the row without
  !> branches (kernel_dwdr has none), which the compiler vectorises: pair by pair, the
  !> square root and the two divisions were a chain of latencies.
  subroutine kernel_gradient_factors(dim, nrow, r2, h, r, fac)
    integer, intent(in) :: dim, nrow
    real(dp), intent(in) :: r2(nrow), h(nrow)
    real(dp), intent(out) :: r(nrow), fac(nrow)
    real(dp) :: dwdr, r_safe
    integer :: k
    do k = 1, nrow
      r(k) = sqrt(r2(k))
      dwdr = kernel_dwdr(dim, r(k), h(k))
      r_safe = merge(r(k), 1.0_dp, r(k) > 0.0_dp)
      fac(k) = merge(dwdr / r_safe, 0.0_dp, r(k) > 0.0_dp .and. r(k) < 2.0_dp * h(k))
    end do
  end subroutine kernel_gradient_factors

  !> Both at once, sharing the normalisation.
  pure subroutine kernel_w_dwdr(dim, r, h, w, dwdr)
    integer, intent(in) :: dim
    real(dp), intent(in) :: r, h
    real(dp), intent(out) :: w, dwdr
    real(dp) :: q, a, hinv
    hinv = 1.0_dp / h
    q = r * hinv
    a = alpha_over_h(dim, hinv, 0)
    if (q < 1.0_dp) then
      w = a * (2.0_dp / 3.0_dp - q * q + 0.5_dp * q * q * q)
      dwdr = a * hinv * (-2.0_dp * q + 1.5_dp * q * q)
    else if (q < 2.0_dp) then
      w = a * (2.0_dp - q)**3 / 6.0_dp
      dwdr = -0.5_dp * a * hinv * (2.0_dp - q)**2
    else
      w = 0.0_dp
      dwdr = 0.0_dp
    end if
  end subroutine kernel_w_dwdr

end module sph_kernel
