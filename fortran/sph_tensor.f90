!> Symmetric second-order tensors in Voigt-6 storage, s = (xx, yy, zz, xy, xz, yz)
!> on the 3D axes (x, y, z), z vertical. Off-diagonal entries are the tensor
!> values, stored once (not engineering strains), so every contraction counts
!> them twice. Pure helpers shared by the soil models.
module sph_tensor
  use sph_kinds, only: dp, pi
  implicit none
  private
  public :: axes_of_dim
  public :: trace6, deviator6, j2_6, ddot6, norm6, sym6_to_33, m33_to_sym6, &
            strain_spin, jaumann_rate, eigenvalues6, spectral_radius6, identity6, deviator_eigenvalues6

  !> Voigt positions of the index pairs, and the pairs of each Voigt position.
  integer, parameter :: voigt_row(6) = [1, 2, 3, 1, 1, 2]
  integer, parameter :: voigt_col(6) = [1, 2, 3, 2, 3, 3]
  !> Weights of a double contraction: off-diagonals appear twice in the full tensor.
  real(dp), parameter :: wgt(6) = [1.0_dp, 1.0_dp, 1.0_dp, 2.0_dp, 2.0_dp, 2.0_dp]
  real(dp), parameter :: identity6(6) = [1.0_dp, 1.0_dp, 1.0_dp, 0.0_dp, 0.0_dp, 0.0_dp]

contains

  !> tr(s).
  pure function trace6(s) result(t)
    real(dp), intent(in) :: s(6)
    real(dp) :: t
    t = s(1) + s(2) + s(3)
  end function trace6

  !> s - tr(s) I / 3.
  pure function deviator6(s) result(d)
    real(dp), intent(in) :: s(6)
    real(dp) :: d(6)
    d = s - trace6(s) / 3.0_dp * identity6
  end function deviator6

  !> a:b = a_ij b_ij over the full tensors.
  pure function ddot6(a, b) result(c)
    real(dp), intent(in) :: a(6), b(6)
    real(dp) :: c
    c = sum(wgt * a * b)
  end function ddot6

  !> Frobenius norm sqrt(a:a).
  pure function norm6(a) result(c)
    real(dp), intent(in) :: a(6)
    real(dp) :: c
    c = sqrt(ddot6(a, a))
  end function norm6

  !> J2 = S:S / 2 of the deviator S of s.
  pure function j2_6(s) result(j2)
    real(dp), intent(in) :: s(6)
    real(dp) :: j2, d(6)
    d = deviator6(s)
    j2 = 0.5_dp * ddot6(d, d)
  end function j2_6

  !> The 3D axes that the dim coordinates stand for: z in 1D, (x, z) in 2D
  !> (plane strain), (x, y, z) in 3D.
  pure function axes_of_dim(dim) result(ax)
    integer, intent(in) :: dim
    integer :: ax(dim)
    select case (dim)
    case (1)
      ax = [3]
    case (2)
      ax = [1, 3]
    case default
      ax = [1, 2, 3]
    end select
  end function axes_of_dim

  !> Full 3x3 matrix of a Voigt-6 tensor.
  pure function sym6_to_33(s) result(m)
    real(dp), intent(in) :: s(6)
    real(dp) :: m(3, 3)
    integer :: k
    do k = 1, 6
      m(voigt_row(k), voigt_col(k)) = s(k)
      m(voigt_col(k), voigt_row(k)) = s(k)
    end do
  end function sym6_to_33

  !> Voigt-6 of the symmetric part (m + m^T)/2 of a 3x3 matrix.
  pure function m33_to_sym6(m) result(s)
    real(dp), intent(in) :: m(3, 3)
    real(dp) :: s(6)
    integer :: k
    do k = 1, 6
      s(k) = 0.5_dp * (m(voigt_row(k), voigt_col(k)) + m(voigt_col(k), voigt_row(k)))
    end do
  end function m33_to_sym6

  !> Strain rate eps6 = (L + L^T)/2 and spin w33 = (L - L^T)/2 of the velocity
  !> gradient L(a, b) = dv_a/dx_b.
  pure subroutine strain_spin(lgrad, eps6, w33)
    real(dp), intent(in) :: lgrad(3, 3)
    real(dp), intent(out) :: eps6(6), w33(3, 3)
    eps6 = m33_to_sym6(lgrad)
    w33 = 0.5_dp * (lgrad - transpose(lgrad))
  end subroutine strain_spin

  !> Jaumann terms s.w^T + w.s^T (= w.s - s.w for a skew w): for a rigid spin
  !> v = W x they alone give ds/dt = W s - s W, i.e. s(t) = R s0 R^T.
  pure function jaumann_rate(s6, w33) result(r6)
    real(dp), intent(in) :: s6(6), w33(3, 3)
    real(dp) :: r6(6), s(3, 3), a(3, 3)
    s = sym6_to_33(s6)
    a = matmul(s, transpose(w33))
    r6 = m33_to_sym6(a + transpose(a))
  end function jaumann_rate

  !> Eigenvalues of a symmetric tensor, descending, in closed form from its
  !> invariants (Lode angle; deviator_eigenvalues6), so no iteration and no branch on the input.
  pure function eigenvalues6(s) result(lam)
    real(dp), intent(in) :: s(6)
    real(dp) :: lam(3), m, d(3)
    call deviator_eigenvalues6(s, m, d)
    lam = m + d
  end function eigenvalues6

  !> The mean m = tr(s)/3 of a symmetric tensor and the eigenvalues d of its deviator,
  !> descending, in closed form from the deviator's invariants J2 and J3 (the Lode angle):
  !> one decomposition gives the spectrum of every tensor a s + b m I, a + b d.
  pure subroutine deviator_eigenvalues6(s, m, d)
    real(dp), intent(in) :: s(6)
    real(dp), intent(out) :: m, d(3)
    real(dp) :: dev(6), j2, j3, r, c3, theta
    m = trace6(s) / 3.0_dp
    dev = deviator6(s)
    j2 = 0.5_dp * ddot6(dev, dev)
    if (j2 <= tiny(1.0_dp)) then
      d = 0.0_dp
      return
    end if
    ! J3 = det(S)
    j3 = dev(1) * (dev(2) * dev(3) - dev(6) * dev(6)) - dev(4) * (dev(4) * dev(3) - dev(6) * dev(5)) &
         + dev(5) * (dev(4) * dev(6) - dev(2) * dev(5))
    r = sqrt(j2 / 3.0_dp)
    c3 = 1.5_dp * sqrt(3.0_dp) * j3 / (j2 * sqrt(j2))
    c3 = max(-1.0_dp, min(1.0_dp, c3))     ! round-off can step outside [-1, 1]
    theta = acos(c3) / 3.0_dp
    d(1) = 2.0_dp * r * cos(theta)
    d(2) = 2.0_dp * r * cos(theta - 2.0_dp * pi / 3.0_dp)
    d(3) = 2.0_dp * r * cos(theta + 2.0_dp * pi / 3.0_dp)
  end subroutine deviator_eigenvalues6

  !> Largest eigenvalue magnitude: the spectral norm of a symmetric tensor.
  pure function spectral_radius6(s) result(r)
    real(dp), intent(in) :: s(6)
    real(dp) :: r
    r = maxval(abs(eigenvalues6(s)))
  end function spectral_radius6

end module sph_tensor
