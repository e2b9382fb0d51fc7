!> Soil over the particle set: the stress rate from the SPH velocity gradient
!> (eq. 31-32, made by sph_rates' kinematic_rates) through each particle's constitutive model, the admissibility
!> step after each stress update (return mapping, hypoplastic floor) and the
!> geostatic initial stress.
!>
!> Stress is a 3D tensor in every dim (Voigt xx yy zz xy xz yz): in 2D the plane
!> is (x, z) and plane strain keeps sigma_yy; in 1D the axis is z.
module sph_soil
  use sph_kinds, only: dp, ip
  use sph_materials, only: material_t, model_drucker_prager, model_hypoplastic, has_intergranular_strain
  use sph_drucker_prager, only: dp_stress_rate, dp_return_map
  use sph_hypoplastic, only: hypo_stress_rate, hypo_floor, hypo_igs_stress_rate
  implicit none
  private
  public :: soil_stress_rate, soil_stress_advance, soil_admissible, soil_release_separated, geostatic_stress

contains

  !> dsigma_i/dt of every real soil particle (0 elsewhere): its model with its
  !> Jaumann terms at the velocity gradient lgrad (on the 3D axes) that
  !> sph_rates' kinematic_rates made (eq. 31-32, with the corrected gradient under
  !> kgc). A particle separated from the continuum (separated, there) gets no rate.
  !> rate_max: the largest relative stress rate |dsigma|/|sigma| of a hypoplastic
  !> particle. Its stiffness is proportional to its stress, so a step longer than
  !> a fraction of 1/rate_max lets a floored particle that hits the floor (or a
  !> wall, or other sand) compress far past the stress that would stop it.
  !> igs, digs: the intergranular strain and its rate (given together, and needed
  !> where a hypoplastic material has it; digs is 0 where no law made it).
  subroutine soil_stress_rate(n, mat, wall, nmat, mats, lgrad, sigma, dsigma, rate_max, nthreads, separated, &
                              igs, digs, skip)
    integer, intent(in) :: n, nmat, nthreads
    integer(ip), intent(in) :: mat(n), wall(n)
    type(material_t), intent(in) :: mats(nmat)
    real(dp), intent(in) :: lgrad(3, 3, n), sigma(6, n)
    real(dp), intent(inout) :: dsigma(6, n)         !< out, except where skip keeps it
    real(dp), intent(out) :: rate_max
    logical, intent(in), optional :: separated(n)
    real(dp), intent(in), optional :: igs(6, n)
    real(dp), intent(inout), optional :: digs(6, n)  !< out, except where skip keeps it
    logical, intent(in), optional :: skip(n)        !< particles left as they are (rates already 0)
    integer :: i, model
    logical :: with_igs
    with_igs = present(igs) .and. present(digs)
    rate_max = 0.0_dp
    !$omp parallel do num_threads(nthreads) schedule(dynamic, 128) private(model) reduction(max:rate_max)
    do i = 1, n
      if (present(skip)) then
        if (skip(i)) cycle
      end if
      dsigma(:, i) = 0.0_dp
      if (with_igs) digs(:, i) = 0.0_dp
      if (wall(i) /= 0) cycle
      model = mats(mat(i))%model
      if (model /= model_drucker_prager .and. model /= model_hypoplastic) cycle
      if (present(separated)) then
        if (separated(i)) cycle
      end if
      associate (m => mats(mat(i)))
        if (model == model_drucker_prager) then
          call dp_stress_rate(sigma(:, i), lgrad(:, :, i), m%bulk, m%shear, m%alpha_phi, m%k_c, m%a_psi, &
                              dsigma(:, i))
        else if (with_igs .and. has_intergranular_strain(m)) then
          call hypo_igs_stress_rate(sigma(:, i), igs(:, i), lgrad(:, :, i), m%hypo(1), m%hypo(2), m%hypo(3), &
                                    m%hypo(4), m%p_max, m%igs, dsigma(:, i), digs(:, i))
          rate_max = max(rate_max, voigt_norm(dsigma(:, i)) / max(voigt_norm(sigma(:, i)), tiny(1.0_dp)))
        else
          call hypo_stress_rate(sigma(:, i), lgrad(:, :, i), m%hypo(1), m%hypo(2), m%hypo(3), m%hypo(4), &
                                m%p_max, dsigma(:, i))
          rate_max = max(rate_max, voigt_norm(dsigma(:, i)) / max(voigt_norm(sigma(:, i)), tiny(1.0_dp)))
        end if
      end associate
    end do
    !$omp end parallel do
  end subroutine soil_stress_rate

  !> The stress update to the half step n+1/2, sigma_half holding sigma_{n-1/2}
  !> and sigma sigma_n: the leapfrog sigma_{n+1/2} = sigma_{n-1/2} + w dsigma_n,
  !> w = (dt_{n-1} + dt_n)/2, except for a hypoplastic particle whose relative
  !> rate r = |dsigma|/|sigma| would change its stress by more than a fraction
  !> courant over w. Its law is homogeneous of degree 1 in the stress (stiffness
  !> follows stress), so such a step is the explicit integration of
  !> dsigma/dt = A(L) sigma with w |A| > courant: it overshoots (a floored grain
  !> landing on sand compresses far past the stress that would stop it). Such a
  !> particle integrates its own law instead, from sigma_{n-1/2} over w with
  !> its velocity gradient L_n frozen, in m = ceil(w r/courant) midpoint (RK2)
  !> substeps, floored after each; dsigma becomes the secant rate of the step,
  !> for the next predictor. The global step then needs no stress-rate limit
  !> (the CFL from the tangent stiffness still bounds the waves).
  !> n_sub: particles substepped; m_max: the most substeps any took (capped at
  !> max_substeps, beyond which the step is taken in max_substeps).
  !> list(1:nlist): only these particles (the others' stress stays as it is: the active set's
  !> frozen sleepers, whose rate is 0 and whose sigma_half, a scratch of the step, is not theirs).
  subroutine soil_stress_advance(n, mat, wall, nmat, mats, lgrad, sigma, sigma_half, dsigma, w, courant, &
                                 n_sub, m_max, nthreads, nlist, list)
    integer, intent(in) :: n, nmat, nthreads
    integer(ip), intent(in) :: mat(n), wall(n)
    type(material_t), intent(in) :: mats(nmat)
    real(dp), intent(in) :: lgrad(3, 3, n), sigma_half(6, n), w, courant
    real(dp), intent(inout) :: sigma(6, n), dsigma(6, n)
    integer, intent(out) :: n_sub, m_max
    integer, intent(in) :: nlist
    integer(ip), intent(in) :: list(nlist)
    integer, parameter :: max_substeps = 10000
    integer :: i, k, m, kk
    real(dp) :: r, tau, s(6), s_mid(6), rate(6)
    logical :: floored
    n_sub = 0
    m_max = 0
    !$omp parallel do num_threads(nthreads) schedule(dynamic, 256) private(i, k, m, r, tau, s, s_mid, rate, floored) &
    !$omp reduction(+:n_sub) reduction(max:m_max)
    do kk = 1, nlist
      i = list(kk)
      m = 1
      if (wall(i) == 0 .and. mats(mat(i))%model == model_hypoplastic) then
        r = voigt_norm(dsigma(:, i)) / max(voigt_norm(sigma(:, i)), tiny(1.0_dp))
        if (w * r > courant) m = min(ceiling(w * r / courant), max_substeps)
      end if
      if (m == 1) then
        sigma(:, i) = sigma_half(:, i) + w * dsigma(:, i)
        cycle
      end if
      associate (c => mats(mat(i))%hypo, p_min => mats(mat(i))%p_min, p_max => mats(mat(i))%p_max)
        tau = w / m
        s = sigma_half(:, i)
        call hypo_floor(s, p_min, floored)
        do k = 1, m
          call hypo_stress_rate(s, lgrad(:, :, i), c(1), c(2), c(3), c(4), p_max, rate)
          s_mid = s + 0.5_dp * tau * rate
          call hypo_floor(s_mid, p_min, floored)
          call hypo_stress_rate(s_mid, lgrad(:, :, i), c(1), c(2), c(3), c(4), p_max, rate)
          s = s + tau * rate
          call hypo_floor(s, p_min, floored)
        end do
      end associate
      sigma(:, i) = s
      dsigma(:, i) = (s - sigma_half(:, i)) / w
      n_sub = n_sub + 1
      m_max = max(m_max, m)
    end do
    !$omp end parallel do
  end subroutine soil_stress_advance

  pure real(dp) function voigt_norm(s)
    real(dp), intent(in) :: s(6)
    voigt_norm = sqrt(s(1)**2 + s(2)**2 + s(3)**2 + 2.0_dp * (s(4)**2 + s(5)**2 + s(6)**2))
  end function voigt_norm

  !> After a stress update: Drucker-Prager return mapping (eq. 33-34) and the
  !> hypoplastic isotropic floor. Counts the particles each one touched.
  subroutine soil_admissible(n, mat, wall, nmat, mats, sigma, n_mapped, n_floored, nthreads, skip)
    integer, intent(in) :: n, nmat, nthreads
    integer(ip), intent(in) :: mat(n), wall(n)
    type(material_t), intent(in) :: mats(nmat)
    real(dp), intent(inout) :: sigma(6, n)
    integer, intent(out) :: n_mapped, n_floored
    logical, intent(in), optional :: skip(n)   !< particles left as they are (their stress made admissible before)
    integer :: i, mapped
    logical :: floored
    n_mapped = 0
    n_floored = 0
    !$omp parallel do num_threads(nthreads) schedule(static) private(mapped, floored) &
    !$omp reduction(+:n_mapped, n_floored)
    do i = 1, n
      if (wall(i) /= 0) cycle
      if (present(skip)) then
        if (skip(i)) cycle
      end if
      associate (m => mats(mat(i)))
        select case (m%model)
        case (model_drucker_prager)
          call dp_return_map(sigma(:, i), m%alpha_phi, m%k_c, mapped)
          if (mapped /= 0) n_mapped = n_mapped + 1
        case (model_hypoplastic)
          call hypo_floor(sigma(:, i), m%p_min, floored)
          if (floored) n_floored = n_floored + 1
        end select
      end associate
    end do
    !$omp end parallel do
  end subroutine soil_admissible

  !> The particles soil_stress_rate found separated from the continuum carry
  !> no stress: zero for Drucker-Prager (admissible whatever the cohesion), the
  !> isotropic floor for hypoplastic sand (so that it re-stiffens when it
  !> lands). Counted in n_released.
  subroutine soil_release_separated(n, mat, nmat, mats, separated, sigma, n_released, nthreads)
    integer, intent(in) :: n, nmat, nthreads
    integer(ip), intent(in) :: mat(n)
    type(material_t), intent(in) :: mats(nmat)
    logical, intent(in) :: separated(n)
    real(dp), intent(inout) :: sigma(6, n)
    integer, intent(out) :: n_released
    integer :: i
    logical :: floored
    n_released = 0
    !$omp parallel do num_threads(nthreads) schedule(static) private(floored) reduction(+:n_released)
    do i = 1, n
      if (.not. separated(i)) cycle
      n_released = n_released + 1
      sigma(:, i) = 0.0_dp
      if (mats(mat(i))%model == model_hypoplastic) call hypo_floor(sigma(:, i), mats(mat(i))%p_min, floored)
    end do
    !$omp end parallel do
  end subroutine soil_release_separated

  !> Geostatic stress at height z under a free surface at z_surface:
  !> sigma_zz = -rho g (z_surface - z), sigma_xx = sigma_yy = K0 sigma_zz, no shear.
  pure function geostatic_stress(rho, g, k0, z_surface, z) result(s)
    real(dp), intent(in) :: rho, g, k0, z_surface, z
    real(dp) :: s(6)
    s = 0.0_dp
    s(3) = -rho * g * max(z_surface - z, 0.0_dp)
    s(1) = k0 * s(3)
    s(2) = k0 * s(3)
  end function geostatic_stress

end module sph_soil
