!> The f2py layer of the soil point models (pysph_f._core.soil_api): plain arrays
!> and scalars, C kinds. Stresses are Voigt-6 (xx, yy, zz, xy, xz, yz), tension
!> positive; point arrays are (component, point) and velocity gradients
!> lgrad(a, b, point) = dv_a/dx_b, so numpy (point, ...) arrays must be handed
!> over with the point axis last (pysph_f.soil does this).
module soil_api
  use, intrinsic :: iso_c_binding, only: c_double, c_int
  implicit none

contains

  !> The single-point driver (sph_stress_point): see pysph_f.soil.drive.
  subroutine stress_point_drive(model, params, nparams, sigma0, nstep, dt, lgrad, control, &
                                target_rate, sigma_out, eps_out, event, nstep_done, status)
    use sph_stress_point, only: drive => stress_point_drive
    integer(c_int), intent(in) :: model, nparams, nstep
    real(c_double), intent(in) :: params(nparams), sigma0(6), dt, lgrad(3, 3, nstep), target_rate(6)
    integer(c_int), intent(in) :: control(6)
    real(c_double), intent(out) :: sigma_out(6, nstep + 1), eps_out(6, nstep + 1)
    integer(c_int), intent(out) :: event(nstep), nstep_done, status
    !f2py threadsafe
    call drive(model, params, nparams, sigma0, nstep, dt, lgrad, control, target_rate, &
               sigma_out, eps_out, event, nstep_done, status)
  end subroutine stress_point_drive

  !> The solver's stress update of n hypoplastic points to the half step
  !> (sph_soil.soil_stress_advance): from sigma_half over w with the rate taken at
  !> sigma_now and the gradient frozen; substeps(i) = 1 is the plain leapfrog.
  subroutine hypo_advance(n, sigma_half, sigma_now, lgrad, c1, c2, c3, c4, p_min, p_max, w, courant, sigma_out, &
                          substeps)
    use sph_materials, only: material_t, model_hypoplastic
    use sph_soil, only: soil_stress_advance
    use sph_hypoplastic, only: point_rate => hypo_stress_rate
    use sph_kinds, only: ip
    integer(c_int), intent(in) :: n
    real(c_double), intent(in) :: sigma_half(6, n), sigma_now(6, n), lgrad(3, 3, n), c1, c2, c3, c4, p_min, p_max, &
                                  w, courant
    real(c_double), intent(out) :: sigma_out(6, n)
    integer(c_int), intent(out) :: substeps(n)
    type(material_t) :: mats(1)
    integer(ip) :: mat(1), wall(1)
    real(c_double) :: rate(6, 1), s(6, 1)
    integer :: i, n_sub, m_max
    mats(1)%model = model_hypoplastic
    mats(1)%hypo = [c1, c2, c3, c4]
    mats(1)%p_min = p_min
    mats(1)%p_max = p_max
    mat = 1
    wall = 0
    do i = 1, n
      call point_rate(sigma_now(:, i), lgrad(:, :, i), c1, c2, c3, c4, p_max, rate(:, 1))
      s(:, 1) = sigma_now(:, i)
      call soil_stress_advance(1, mat, wall, 1, mats, lgrad(:, :, i:i), s, sigma_half(:, i:i), rate, w, courant, &
                               n_sub, m_max, 1, 1, [1_ip])
      sigma_out(:, i) = s(:, 1)
      substeps(i) = max(m_max, 1)
    end do
  end subroutine hypo_advance

  !> Drucker-Prager moduli and cone constants (angles in radians).
  subroutine dp_parameters(young, poisson, phi, psi, cohesion, dilatancy_form, bulk, shear, &
                           alpha_phi, k_c, a_psi)
    use sph_drucker_prager, only: params => dp_parameters
    real(c_double), intent(in) :: young, poisson, phi, psi, cohesion
    integer(c_int), intent(in) :: dilatancy_form
    real(c_double), intent(out) :: bulk, shear, alpha_phi, k_c, a_psi
    call params(young, poisson, phi, psi, cohesion, int(dilatancy_form), bulk, shear, alpha_phi, k_c, a_psi)
  end subroutine dp_parameters

  !> Drucker-Prager stress rates of n points.
  subroutine dp_stress_rate(n, sigma, lgrad, bulk, shear, alpha_phi, k_c, a_psi, rate)
    use sph_drucker_prager, only: point_rate => dp_stress_rate
    integer(c_int), intent(in) :: n
    real(c_double), intent(in) :: sigma(6, n), lgrad(3, 3, n), bulk, shear, alpha_phi, k_c, a_psi
    real(c_double), intent(out) :: rate(6, n)
    integer :: i
    do i = 1, n
      call point_rate(sigma(:, i), lgrad(:, :, i), bulk, shear, alpha_phi, k_c, a_psi, rate(:, i))
    end do
  end subroutine dp_stress_rate

  !> Return mapping of n points: the mapped stresses and what was done (0, 1 apex, 2 scaled).
  subroutine dp_return_map(n, sigma, alpha_phi, k_c, sigma_mapped, mapped)
    use sph_drucker_prager, only: point_map => dp_return_map
    integer(c_int), intent(in) :: n
    real(c_double), intent(in) :: sigma(6, n), alpha_phi, k_c
    real(c_double), intent(out) :: sigma_mapped(6, n)
    integer(c_int), intent(out) :: mapped(n)
    integer :: i, m
    do i = 1, n
      sigma_mapped(:, i) = sigma(:, i)
      call point_map(sigma_mapped(:, i), alpha_phi, k_c, m)
      mapped(i) = m
    end do
  end subroutine dp_return_map

  !> Yield function f = sqrt(J2) + alpha_phi I1 - k_c of n points.
  subroutine dp_yield(n, sigma, alpha_phi, k_c, f)
    use sph_drucker_prager, only: point_yield => dp_yield
    integer(c_int), intent(in) :: n
    real(c_double), intent(in) :: sigma(6, n), alpha_phi, k_c
    real(c_double), intent(out) :: f(n)
    integer :: i
    do i = 1, n
      f(i) = point_yield(sigma(:, i), alpha_phi, k_c)
    end do
  end subroutine dp_yield

  !> Drucker-Prager CFL sound speed of n points.
  subroutine dp_wave_speed(n, sigma, rho, bulk, shear, alpha_phi, k_c, a_psi, c)
    use sph_drucker_prager, only: point_speed => dp_wave_speed
    integer(c_int), intent(in) :: n
    real(c_double), intent(in) :: sigma(6, n), rho, bulk, shear, alpha_phi, k_c, a_psi
    real(c_double), intent(out) :: c(n)
    integer :: i
    do i = 1, n
      c(i) = point_speed(sigma(:, i), rho, bulk, shear, alpha_phi, k_c, a_psi)
    end do
  end subroutine dp_wave_speed

  !> Hypoplastic stress rates of n points (p_max: the stiffness bound, 0 none).
  subroutine hypo_stress_rate(n, sigma, lgrad, c1, c2, c3, c4, p_max, rate)
    use sph_hypoplastic, only: point_rate => hypo_stress_rate
    integer(c_int), intent(in) :: n
    real(c_double), intent(in) :: sigma(6, n), lgrad(3, 3, n), c1, c2, c3, c4, p_max
    real(c_double), intent(out) :: rate(6, n)
    integer :: i
    do i = 1, n
      call point_rate(sigma(:, i), lgrad(:, :, i), c1, c2, c3, c4, p_max, rate(:, i))
    end do
  end subroutine hypo_stress_rate

  !> Hypoplastic stress rate with the intergranular strain delta, and delta's own
  !> rate, of n points; igs = R, m_R, m_T, beta_r, chi.
  subroutine hypo_igs_stress_rate(n, sigma, delta, lgrad, c1, c2, c3, c4, p_max, igs, rate, ddelta)
    use sph_hypoplastic, only: point_rate => hypo_igs_stress_rate
    integer(c_int), intent(in) :: n
    real(c_double), intent(in) :: sigma(6, n), delta(6, n), lgrad(3, 3, n), c1, c2, c3, c4, p_max, igs(5)
    real(c_double), intent(out) :: rate(6, n), ddelta(6, n)
    integer :: i
    do i = 1, n
      call point_rate(sigma(:, i), delta(:, i), lgrad(:, :, i), c1, c2, c3, c4, p_max, igs, rate(:, i), &
                      ddelta(:, i))
    end do
  end subroutine hypo_igs_stress_rate

  !> Hypoplastic floor of n points: the floored stresses and which were floored (1).
  subroutine hypo_floor(n, sigma, p_min, sigma_floored, floored)
    use sph_hypoplastic, only: point_floor => hypo_floor
    integer(c_int), intent(in) :: n
    real(c_double), intent(in) :: sigma(6, n), p_min
    real(c_double), intent(out) :: sigma_floored(6, n)
    integer(c_int), intent(out) :: floored(n)
    integer :: i
    logical :: fl
    do i = 1, n
      sigma_floored(:, i) = sigma(:, i)
      call point_floor(sigma_floored(:, i), p_min, fl)
      floored(i) = merge(1_c_int, 0_c_int, fl)
    end do
  end subroutine hypo_floor

  !> Hypoplastic CFL sound speed (tangent-stiffness bound) of n points.
  !> igs: the intergranular strain constants (R = igs(1) = 0: none), whose m_R and m_T
  !> raise the bound as in the solver (hypo_igs_wave_factor).
  subroutine hypo_wave_speed(n, sigma, rho, c1, c2, c3, c4, p_max, igs, c)
    use sph_hypoplastic, only: point_speed => hypo_wave_speed, hypo_igs_wave_factor
    integer(c_int), intent(in) :: n
    real(c_double), intent(in) :: sigma(6, n), rho, c1, c2, c3, c4, p_max, igs(5)
    real(c_double), intent(out) :: c(n)
    integer :: i
    do i = 1, n
      if (igs(1) > 0.0_c_double) then
        c(i) = point_speed(sigma(:, i), rho, c1, c2, c3, c4, p_max, hypo_igs_wave_factor(igs))
      else
        c(i) = point_speed(sigma(:, i), rho, c1, c2, c3, c4, p_max)
      end if
    end do
  end subroutine hypo_wave_speed

  !> Jaumann terms sigma.w^T + w.sigma^T of n points, w the spin of lgrad.
  subroutine jaumann_terms(n, sigma, lgrad, rate)
    use sph_tensor, only: strain_spin, jaumann_rate
    integer(c_int), intent(in) :: n
    real(c_double), intent(in) :: sigma(6, n), lgrad(3, 3, n)
    real(c_double), intent(out) :: rate(6, n)
    real(c_double) :: eps(6), w(3, 3)
    integer :: i
    do i = 1, n
      call strain_spin(lgrad(:, :, i), eps, w)
      rate(:, i) = jaumann_rate(sigma(:, i), w)
    end do
  end subroutine jaumann_terms

end module soil_api
