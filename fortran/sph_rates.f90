!> Rate passes over the neighbour list: gather-style, each particle sums over its
!> own row and writes only its own rates, so the result is independent of the
!> thread count.
!>
!> Pair conventions (PHYSICS.md): x_ij = x_i - x_j, h_ij = (h_i + h_j)/2,
!> grad_i W_ij = x_ij / r dW/dr(r, h_ij).
module sph_rates
  use sph_kinds, only: dp, ip, i8
  use sph_kernel, only: kernel_dwdr, kernel_w, kernel_gradient_factors
  use sph_neighbours, only: min_image
  use sph_tensor, only: axes_of_dim
  implicit none
  private
  public :: kinematic_rates, momentum_energy_rate, smoothing_length_rate, summation_density
  public :: body_forces, particle_volumes

contains

  !> Inverse and determinant of a 1x1, 2x2 or 3x3 matrix (inverse undefined if det = 0).
  pure subroutine invert_small(dim, m, inv, det)
    integer, intent(in) :: dim
    real(dp), intent(in) :: m(dim, dim)
    real(dp), intent(out) :: inv(dim, dim), det
    select case (dim)
    case (1)
      det = m(1, 1)
      if (det /= 0.0_dp) inv(1, 1) = 1.0_dp / det
    case (2)
      det = m(1, 1) * m(2, 2) - m(1, 2) * m(2, 1)
      if (det /= 0.0_dp) inv = reshape([m(2, 2), -m(2, 1), -m(1, 2), m(1, 1)], [2, 2]) / det
    case default
      inv(1, 1) = m(2, 2) * m(3, 3) - m(2, 3) * m(3, 2)
      inv(1, 2) = m(1, 3) * m(3, 2) - m(1, 2) * m(3, 3)
      inv(1, 3) = m(1, 2) * m(2, 3) - m(1, 3) * m(2, 2)
      inv(2, 1) = m(2, 3) * m(3, 1) - m(2, 1) * m(3, 3)
      inv(2, 2) = m(1, 1) * m(3, 3) - m(1, 3) * m(3, 1)
      inv(2, 3) = m(1, 3) * m(2, 1) - m(1, 1) * m(2, 3)
      inv(3, 1) = m(2, 1) * m(3, 2) - m(2, 2) * m(3, 1)
      inv(3, 2) = m(1, 2) * m(3, 1) - m(1, 1) * m(3, 2)
      inv(3, 3) = m(1, 1) * m(2, 2) - m(1, 2) * m(2, 1)
      det = m(1, 1) * inv(1, 1) + m(1, 2) * inv(2, 1) + m(1, 3) * inv(3, 1)
      if (det /= 0.0_dp) inv = inv / det
    end select
  end subroutine invert_small

  !> The first pass over the pairs of a step (Fig. 4: kernel gradient
  !> correction, mass, strain rate), in one sweep of each particle's row:
  !> - With kgc, the kernel gradient correction (eq. 21-22): L_i = [sum_j V_j
  !>   x_ji (x) grad_i W_ij]^-1, V_j = m_j/rho_j (dummies at their own density),
  !>   so that L_i grad_i W_ij differentiates linear fields exactly. Where det(M)
  !>   < det_min (free surfaces, isolated particles) L_i = I and the particle is
  !>   counted in n_fallback; a particle without a row gets I uncounted, and
  !>   keep(i) (the active set's sleepers) leaves L_i as it was.
  !> - Mass (eq. 8a), or with ratio_mode 1 or 2 the modified form (eq. 11-13) in its
  !> singularity-free form (PHYSICS.md):
  !>   drho_i/dt = sum_j m_j f_ij v_ij . grad_i W_ij,
  !>   f_ij = (rho_i ln k_i + rho_j) / ((1 + ln k_i) rho_j),
  !> which is exactly 1 (the standard form) where ln k_i = 0 and tends to
  !> rho_i/rho_j (logarithmically) for a large density ratio; k_i, the largest
  !> over the smallest density of i's support, comes from the row itself
  !> (ratio_mode; only at the interfaces of a material pair in the 'auto' mode,
  !> where it reaches the deck's ratio_threshold). With kgc the
  !> gradient is the corrected L_i grad_i W_ij. Dummies (wall > 0) are not
  !> integrated (rate 0); as neighbours they move with their wall and take
  !> rho_j = rho_i; a free-slip one is the mirror image of i across its wall, v_i -
  !> v_i' = 2 ((v_i - v_w).n) n (a frictionless rigid wall is a symmetry plane: a
  !> dummy at rest there passed on half that, and those pairs booked half their
  !> work as the wall's, 38 % of the released energy in the quarter landmine).
  !> Beside soil of its own material (keep_mass) a dummy is the paper's mirror
  !> particle, its own mass with rho_i; beside anything else it images i's
  !> material over its own volume V_j = m_j/rho(j), mass rho_i V_j (dummy_mass).
  !> Soil stays within tens of percent of the wall's density, where the two
  !> agree (and the validated landing and ploughing cases rely on the paper's);
  !> gas and products expand by orders of magnitude, and with its own mass a
  !> dummy beside them stood for rho(j)/rho_i times its cell (over 1000 for
  !> the landmine's products): their density and acceleration ran away.
  !> - With gradient, for the real particles of the materials gradient_of (the
  !>   soil), the velocity gradient (grad v)_ab = sum_j V_j (v_j - v_i)_a (L_i
  !>   grad_i W_ij)_b (eq. 31-32) from the field vg (v with free-slip dummies
  !>   mirrored, sph_walls), into lgrad on the 3D axes (0 elsewhere). A dummy
  !>   moves with its wall, takes rho_j = rho_i and, free-slip, only the normal
  !>   part of the relative velocity. With separation > 0 (&numerics
  !>   grain_separation) such a particle whose real neighbours of its own material
  !>   (images included, dummies not) weigh, as sum_j V_j W_ij, less than
  !>   separation times its own V_i W_ii has lost contact with the continuum:
  !>   separated(i), with a zero gradient. Cohesionless sand carries stress only
  !>   through contacts; its SPH rate alone would keep a lone grain's stress for
  !>   ever (a grain thrown off a collapse kept its landing stress and bounced on
  !>   the floor's dummies).
  !> L_i enters the density rate and the gradient linearly, so both sum the plain
  !> kernel gradient and apply L_i once. One pass instead of three (matrix,
  !> density, gradient) reads each pair's geometry once.
  subroutine kinematic_rates(dim, n, x, v, vg, mass, rho, vol, h, lper, start, list, kgc, det_min, lmat, n_fallback, &
                             keep, ratio_mode, pair, k_threshold, log_k, wall, mat, nmat, keep_mass, &
                             gradient, gradient_of, nreg, &
                             free_slip, image, normal, drho, lgrad, separation, separated, nthreads, phase)
    integer, intent(in) :: dim
    logical, parameter :: dim_is_fixed = .false.
    include 'sph_rates_kinematic_rates_body.f90'
  end subroutine kinematic_rates

  !> kinematic_rates for dim = 3, the constant the compiler unrolls the axis loops for.
  recursive subroutine kinematic_rates_3d(n, x, v, vg, mass, rho, vol, h, lper, start, list, kgc, det_min, lmat, &
                                          n_fallback, keep, ratio_mode, pair, k_threshold, log_k, wall, &
                                          mat, nmat, keep_mass, gradient, &
                                          gradient_of, nreg, free_slip, image, normal, drho, lgrad, separation, &
                                          separated, nthreads, phase)
    integer, parameter :: dim = 3
    logical, parameter :: dim_is_fixed = .true.
    include 'sph_rates_kinematic_rates_body.f90'
  end subroutine kinematic_rates_3d

  !> kinematic_rates for dim = 2 (plane strain), the constant the compiler unrolls the axis loops for.
  recursive subroutine kinematic_rates_2d(n, x, v, vg, mass, rho, vol, h, lper, start, list, kgc, det_min, lmat, &
                                          n_fallback, keep, ratio_mode, pair, k_threshold, log_k, wall, &
                                          mat, nmat, keep_mass, gradient, &
                                          gradient_of, nreg, free_slip, image, normal, drho, lgrad, separation, &
                                          separated, nthreads, phase)
    integer, parameter :: dim = 2
    logical, parameter :: dim_is_fixed = .true.
    include 'sph_rates_kinematic_rates_body.f90'
  end subroutine kinematic_rates_2d

  !> Momentum (eq. 8b, 15 with the dissipative sign of PHYSICS.md) and energy
  !> (eq. 8c in the one form that the momentum conserves):
  !>   dv_i/dt = sum_j m_j [(sigma_i + sigma_j)/(rho_i rho_j) - Pi_ij I] . grad_i W_ij,
  !>   de_i/dt = -1/2 sum_j v_ij . (pair term of dv_i/dt),
  !> with sigma = -p I + S: p from the EOS (soil: -tr sigma/3) and, with
  !> has_stress, the deviator S of the soil stress (0 for gas). With kgc the
  !> gradient is the symmetrised corrected (L_i + L_j)/2 grad_i W_ij,
  !> antisymmetric in i, j, so momentum and energy stay exactly conserved.
  !> A dummy j takes rho_j = rho_i, c_j = c_i and, with mirror, sigma_j = sigma_i
  !> (the paper's rule), else its own (extrapolated) stress, and its mass as in
  !> kinematic_rates; the power of those
  !> pairs on i goes to wall_power(i), so the balance can book it.
  subroutine momentum_energy_rate(dim, n, x, v, mass, rho, vol, p, c, h, lper, alpha, beta, eps_phi, start, list, &
                                  kgc, lmat, has_stress, sigma, wall, mat, nmat, keep_mass, mirror, nreg, &
                                  free_slip, image, normal, standard_form, &
                                  dv, de, phimax, wall_power, nthreads, held, own_energy, phase)
    integer, intent(in) :: dim
    logical, parameter :: dim_is_fixed = .false.
    include 'sph_rates_momentum_energy_rate_body.f90'
  end subroutine momentum_energy_rate

  !> momentum_energy_rate for dim = 3, the constant the compiler unrolls the axis loops for.
  recursive subroutine momentum_energy_rate_3d(n, x, v, mass, rho, vol, p, c, &
      h, lper, alpha, beta, eps_phi, start, list, &
      kgc, lmat, has_stress, sigma, wall, mat, nmat, &
      keep_mass, mirror, nreg, free_slip, image, normal, standard_form, &
      dv, de, phimax, wall_power, nthreads, held, own_energy, phase)
    integer, parameter :: dim = 3
    logical, parameter :: dim_is_fixed = .true.
    include 'sph_rates_momentum_energy_rate_body.f90'
  end subroutine momentum_energy_rate_3d

  !> momentum_energy_rate for dim = 2 (plane strain), the constant the compiler unrolls the axis loops for.
  recursive subroutine momentum_energy_rate_2d(n, x, v, mass, rho, vol, p, c, &
      h, lper, alpha, beta, eps_phi, start, list, &
      kgc, lmat, has_stress, sigma, wall, mat, nmat, &
      keep_mass, mirror, nreg, free_slip, image, normal, standard_form, &
      dv, de, phimax, wall_power, nthreads, held, own_energy, phase)
    integer, parameter :: dim = 2
    logical, parameter :: dim_is_fixed = .true.
    include 'sph_rates_momentum_energy_rate_body.f90'
  end subroutine momentum_energy_rate_2d

  !> The length of the longest neighbour row: the size of the pair passes' row buffers.
  pure integer function longest_row(n, start) result(m)
    integer, intent(in) :: n
    integer(i8), intent(in) :: start(n + 1)
    integer :: i
    m = 0
    do i = 1, n
      m = max(m, int(start(i + 1) - start(i)))
    end do
  end function longest_row

  !> The artificial viscosity (eq. 15) and the density factor of the momentum pass for one
  !> neighbour row of particle i, in one loop without branches that the compiler vectorises
  !> (pair by pair its divisions and its compression test were a chain of latencies and a
  !> branch the processor mispredicts): phi_ij = h_ij v_ij.x_ij / (r^2 + (eps h_ij)^2) and
  !> Pi_ij = (-alpha c_ij phi + beta phi^2) / rho_ij where v_ij.x_ij < 0, both 0 elsewhere;
  !> rr = 1/(rho_i rho_j), or 1/rho_j^2 in the standard form. rho_j and c_j are the pair's
  !> (a dummy's are i's). The same values as the pairwise form.
  subroutine viscosity_row(nrow, rho_i, c_i, alpha, beta, eps_phi, standard_form, r2, h, vdotx, rho_j, c_j, &
                           phi, pi_ij, rr)
    integer, intent(in) :: nrow
    real(dp), intent(in) :: rho_i, c_i, alpha, beta, eps_phi
    logical, intent(in) :: standard_form
    real(dp), intent(in) :: r2(nrow), h(nrow), vdotx(nrow), rho_j(nrow), c_j(nrow)
    real(dp), intent(out) :: phi(nrow), pi_ij(nrow), rr(nrow)
    integer :: k
    do k = 1, nrow
      ! min(v.x, 0): an expanding pair gets phi = 0 and so Pi = 0, which is what the
      ! pairwise test gave it
      phi(k) = h(k) * min(vdotx(k), 0.0_dp) / (r2(k) + (eps_phi * h(k))**2)
      pi_ij(k) = (-alpha * 0.5_dp * (c_i + c_j(k)) * phi(k) + beta * phi(k) * phi(k)) / (0.5_dp * (rho_i + rho_j(k)))
    end do
    if (standard_form) then
      do k = 1, nrow
        rr(k) = 1.0_dp / rho_j(k)**2
      end do
    else
      do k = 1, nrow
        rr(k) = 1.0_dp / (rho_i * rho_j(k))
      end do
    end if
  end subroutine viscosity_row

  !> vol = mass/rho, each particle's volume, for the two pair passes: one division a
  !> particle instead of one or more a pair (the same quotient, so the same results).
  subroutine particle_volumes(n, mass, rho, vol, nthreads)
    integer, intent(in) :: n, nthreads
    real(dp), intent(in) :: mass(n), rho(n)
    real(dp), intent(out) :: vol(n)
    integer :: i
    !$omp parallel do num_threads(nthreads) schedule(static)
    do i = 1, n
      vol(i) = mass(i) / rho(i)
    end do
    !$omp end parallel do
  end subroutine particle_volumes

  !> The mass a dummy of mass m_w and own density rho_w carries in a pair with a
  !> particle of density rho_i: its volume m_w/rho_w of i's material.
  pure real(dp) function dummy_mass(vol_w, rho_i) result(m)
    real(dp), intent(in) :: vol_w, rho_i   !< the dummy's volume m_w/rho_w; i's density
    m = rho_i * vol_w
  end function dummy_mass

  !> R = I - 2 n n on the 3D axes ax, n the unit normal in dim coordinates: a
  !> stress s seen in a mirror across the plane of normal n is R s R.
  pure subroutine reflection33(normal, ax, r)
    real(dp), intent(in) :: normal(:)
    integer, intent(in) :: ax(:)
    real(dp), intent(out) :: r(3, 3)
    real(dp) :: n3(3)
    integer :: a
    n3 = 0.0_dp
    n3(ax) = normal
    r = 0.0_dp
    do a = 1, 3
      r(a, a) = 1.0_dp
      r(:, a) = r(:, a) - 2.0_dp * n3 * n3(a)
    end do
  end subroutine reflection33

  !> s := r s r for a symmetric reflection r (the image's stress across a plane);
  !> work: scratch. The products in matmul's order, without its temporaries.
  pure subroutine reflect33(r, s, work)
    real(dp), intent(in) :: r(3, 3)
    real(dp), intent(inout) :: s(3, 3)
    real(dp), intent(out) :: work(3, 3)
    integer :: a, b
    do b = 1, 3
      do a = 1, 3
        work(a, b) = sum(s(a, :) * r(:, b))
      end do
    end do
    do b = 1, 3
      do a = 1, 3
        s(a, b) = sum(r(a, :) * work(:, b))
      end do
    end do
  end subroutine reflect33

  !> The deviator of a Voigt stress as a full 3x3 matrix.
  pure subroutine deviator33(s6, s33)
    real(dp), intent(in) :: s6(6)
    real(dp), intent(out) :: s33(3, 3)
    real(dp) :: mean
    mean = (s6(1) + s6(2) + s6(3)) * (1.0_dp / 3.0_dp)   ! a product: this runs for every pair
    s33(1, 1) = s6(1) - mean
    s33(2, 2) = s6(2) - mean
    s33(3, 3) = s6(3) - mean
    s33(1, 2) = s6(4)
    s33(2, 1) = s6(4)
    s33(1, 3) = s6(5)
    s33(3, 1) = s6(5)
    s33(2, 3) = s6(6)
    s33(3, 2) = s6(6)
  end subroutine deviator33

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
    !$omp parallel do num_threads(nthreads) schedule(dynamic, 128) private(j, k, d, sum_i)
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

  !> Gravity on the last axis and, in the settle phase, velocity damping, on
  !> the real particles (dummies are not integrated). A weightless material (a gas in
  !> gauge form, whose weight the ambient's pressure gradient carries) takes no gravity.
  subroutine body_forces(dim, n, wall, mat, nmat, weightless, g, damping, v, dv, nthreads)
    integer, intent(in) :: dim, n, nmat, nthreads
    integer(ip), intent(in) :: wall(n), mat(n)
    logical, intent(in) :: weightless(nmat)
    real(dp), intent(in) :: g, damping, v(dim, n)
    real(dp), intent(inout) :: dv(dim, n)
    integer :: i
    !$omp parallel do num_threads(nthreads) schedule(static)
    do i = 1, n
      if (wall(i) /= 0) cycle
      if (.not. weightless(mat(i))) dv(dim, i) = dv(dim, i) - g
      dv(:, i) = dv(:, i) - damping * v(:, i)
    end do
    !$omp end parallel do
  end subroutine body_forces

  !> Eq. 4: dh_i/dt = -(1/dim) (h_i / rho_i) drho_i/dt.
  subroutine smoothing_length_rate(dim, n, h, rho, drho, dh, nthreads)
    integer, intent(in) :: dim, n, nthreads
    real(dp), intent(in) :: h(n), rho(n), drho(n)
    real(dp), intent(out) :: dh(n)
    integer :: i
    !$omp parallel do num_threads(nthreads) schedule(static)
    do i = 1, n
      dh(i) = -(h(i) / (dim * rho(i))) * drho(i)
    end do
    !$omp end parallel do
  end subroutine smoothing_length_rate

end module sph_rates
