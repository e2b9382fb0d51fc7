!> Rate passes over the neighbour list: gather-style, each particle sums over its
!> own row and writes only its own rates, so the result is independent of the
!> thread count.
!>
!> Pair conventions (PHYSICS.md): x_ij = x_i - x_j, h_ij = (h_i + h_j)/2,
!> grad_i W_ij = x_ij / r dW/dr(r, h_ij).
module sph_rates
  use sph_kinds, only: dp, ip, i8
  use sph_kernel, only: kernel_dwdr, kernel_w
  use sph_neighbours, only: min_image
  implicit none
  private
  public :: continuity_rate, gas_momentum_energy_rate, smoothing_length_rate, summation_density

contains

  !> Standard continuity (eq. 8a): drho_i/dt = sum_j m_j v_ij . grad_i W_ij.
  subroutine continuity_rate(dim, n, x, v, mass, h, lper, start, list, drho, nthreads)
    integer, intent(in) :: dim, n, nthreads
    real(dp), intent(in) :: x(dim, n), v(dim, n), mass(n), h(n), lper(3)
    integer(i8), intent(in) :: start(n + 1)
    integer(ip), intent(in) :: list(*)
    real(dp), intent(out) :: drho(n)
    integer :: i, j
    integer(i8) :: k
    real(dp) :: d(dim), r, hij, fac, sum_i

    !$omp parallel do num_threads(nthreads) schedule(static) private(j, k, d, r, hij, fac, sum_i)
    do i = 1, n
      sum_i = 0.0_dp
      do k = start(i), start(i + 1) - 1
        j = list(k)
        d = x(:, i) - x(:, j)
        call min_image(dim, lper, d)
        r = sqrt(sum(d * d))
        hij = 0.5_dp * (h(i) + h(j))
        if (r <= 0.0_dp .or. r >= 2.0_dp * hij) cycle
        fac = kernel_dwdr(dim, r, hij) / r
        sum_i = sum_i + mass(j) * fac * sum((v(:, i) - v(:, j)) * d)
      end do
      drho(i) = sum_i
    end do
    !$omp end parallel do
  end subroutine continuity_rate

  !> Momentum (eq. 8b with sigma = -p I) and energy (eq. 8c) for pressure-only
  !> materials, with Monaghan's artificial viscosity (eq. 14) in its dissipative sign:
  !>   dv_i/dt = -sum_j m_j [ (p_i + p_j)/(rho_i rho_j) + Pi_ij ] grad_i W_ij
  !>   de_i/dt = 1/2 sum_j m_j [ (p_i + p_j)/(rho_i rho_j) + Pi_ij ] v_ij . grad_i W_ij
  !> phimax(i) = max_j |phi_ij|, used by the CFL condition.
  subroutine gas_momentum_energy_rate(dim, n, x, v, mass, rho, p, c, h, lper, alpha, beta, &
                                      eps_phi, start, list, dv, de, phimax, nthreads)
    integer, intent(in) :: dim, n, nthreads
    real(dp), intent(in) :: x(dim, n), v(dim, n), mass(n), rho(n), p(n), c(n), h(n), lper(3)
    real(dp), intent(in) :: alpha, beta, eps_phi
    integer(i8), intent(in) :: start(n + 1)
    integer(ip), intent(in) :: list(*)
    real(dp), intent(out) :: dv(dim, n), de(n), phimax(n)
    integer :: i, j
    integer(i8) :: k
    real(dp) :: d(dim), vij(dim), gradw(dim), acc(dim), r, r2, hij, fac, vdotx, phi, pi_ij
    real(dp) :: pterm, energy, phim

    !$omp parallel do num_threads(nthreads) schedule(static) &
    !$omp private(j, k, d, vij, gradw, acc, r, r2, hij, fac, vdotx, phi, pi_ij, pterm, energy, phim)
    do i = 1, n
      acc = 0.0_dp
      energy = 0.0_dp
      phim = 0.0_dp
      do k = start(i), start(i + 1) - 1
        j = list(k)
        d = x(:, i) - x(:, j)
        call min_image(dim, lper, d)
        r2 = sum(d * d)
        r = sqrt(r2)
        hij = 0.5_dp * (h(i) + h(j))
        if (r <= 0.0_dp .or. r >= 2.0_dp * hij) cycle
        fac = kernel_dwdr(dim, r, hij) / r
        gradw = fac * d
        vij = v(:, i) - v(:, j)
        vdotx = sum(vij * d)
        pi_ij = 0.0_dp
        if (vdotx < 0.0_dp) then
          phi = hij * vdotx / (r2 + (eps_phi * hij)**2)
          pi_ij = (-alpha * 0.5_dp * (c(i) + c(j)) * phi + beta * phi * phi) &
                  / (0.5_dp * (rho(i) + rho(j)))
          phim = max(phim, abs(phi))
        end if
        pterm = mass(j) * ((p(i) + p(j)) / (rho(i) * rho(j)) + pi_ij)
        acc = acc - pterm * gradw
        energy = energy + pterm * sum(vij * gradw)
      end do
      dv(:, i) = acc
      de(i) = 0.5_dp * energy
      phimax(i) = phim
    end do
    !$omp end parallel do
  end subroutine gas_momentum_energy_rate

  !> Summation density rho_i = sum_j m_j W_ij (j = i included). Used to start a
  !> run from a density field consistent with the kernel where the deck's field
  !> jumps (a shock tube): the continuity equation then tracks changes of exactly
  !> this sum, so a light particle next to dense ones cannot be driven negative.
  subroutine summation_density(dim, n, x, mass, h, lper, start, list, rho, nthreads)
    integer, intent(in) :: dim, n, nthreads
    real(dp), intent(in) :: x(dim, n), mass(n), h(n), lper(3)
    integer(i8), intent(in) :: start(n + 1)
    integer(ip), intent(in) :: list(*)
    real(dp), intent(out) :: rho(n)
    integer :: i, j
    integer(i8) :: k
    real(dp) :: d(dim), sum_i
    !$omp parallel do num_threads(nthreads) schedule(static) private(j, k, d, sum_i)
    do i = 1, n
      sum_i = mass(i) * kernel_w(dim, 0.0_dp, h(i))
      do k = start(i), start(i + 1) - 1
        j = list(k)
        d = x(:, i) - x(:, j)
        call min_image(dim, lper, d)
        sum_i = sum_i + mass(j) * kernel_w(dim, sqrt(sum(d * d)), 0.5_dp * (h(i) + h(j)))
      end do
      rho(i) = sum_i
    end do
    !$omp end parallel do
  end subroutine summation_density

  !> Eq. 4: dh_i/dt = -(1/dim) (h_i / rho_i) drho_i/dt.
  subroutine smoothing_length_rate(dim, n, h, rho, drho, dh)
    integer, intent(in) :: dim, n
    real(dp), intent(in) :: h(n), rho(n), drho(n)
    real(dp), intent(out) :: dh(n)
    dh = -(h / (dim * rho)) * drho
  end subroutine smoothing_length_rate

end module sph_rates
