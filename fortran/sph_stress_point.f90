!> Single-point driver of the soil models: element tests (triaxial, oedometer,
!> simple shear, rigid rotation) without particles. Each step is the SPH solver's
!> explicit update for one particle: the stress rate, sigma += dt * rate, then the
!> return map (Drucker-Prager) or the floor (hypoplastic).
!>
!> Mixed control per Voigt component k = (xx, yy, zz, xy, xz, yz): control(k) = 0
!> takes the strain rate from the prescribed velocity gradient, control(k) = 1
!> holds the stress rate of that component at target_rate(k) and solves for its
!> strain rate (Newton, finite-difference Jacobian, each step). The spin always
!> comes from the prescribed gradient, so a solved component changes the strain
!> rate only.
!>
!> params, by model:
!>   1 Drucker-Prager: young, poisson, phi, psi, cohesion, dilatancy_form
!>                     (Pa, -, rad, rad, Pa, 0 paper / 1 Bui et al.)
!>   2 hypoplastic:    c1, c2, c3, c4, p_min[, p_max[, R, m_R, m_T, beta_r, chi]] (-, -, -, -, Pa, Pa;
!>                     p_max 0 or absent: no bound; R > 0: the intergranular strain of
!>                     sph_hypoplastic with those constants, starting from delta = 0)
module sph_stress_point
  use, intrinsic :: ieee_arithmetic, only: ieee_is_finite
  use sph_kinds, only: dp, pi
  use sph_tensor, only: sym6_to_33, strain_spin
  use sph_drucker_prager, only: dp_parameters, dp_stress_rate, dp_return_map
  use sph_hypoplastic, only: hypo_stress_rate, hypo_floor, hypo_igs_stress_rate
  implicit none
  private
  public :: stress_point_drive
  public :: model_drucker_prager, model_hypoplastic, nparams_drucker_prager, nparams_hypoplastic
  public :: sp_ok, sp_bad_model, sp_bad_params, sp_bad_control, sp_no_convergence, sp_not_finite

  integer, parameter :: model_drucker_prager = 1, model_hypoplastic = 2
  integer, parameter :: nparams_drucker_prager = 6, nparams_hypoplastic = 5

  !> status of stress_point_drive
  integer, parameter :: sp_ok = 0
  integer, parameter :: sp_bad_model = 1       !< model not 1 or 2
  integer, parameter :: sp_bad_params = 2      !< too few params, or a value out of range
  integer, parameter :: sp_bad_control = 3     !< control not 0/1, or dt <= 0
  integer, parameter :: sp_no_convergence = 4  !< the mixed-control Newton failed
  integer, parameter :: sp_not_finite = 5      !< a stress became NaN or infinite

  integer, parameter :: newton_max_iter = 60
  real(dp), parameter :: newton_rtol = 1.0e-10_dp   !< residual relative to the rates
  real(dp), parameter :: fd_rel_step = 1.0e-7_dp    !< of the strain-rate magnitude

contains

  !> Drive one stress point through nstep explicit steps of size dt.
  !> sigma_out(:, 1) = sigma0, sigma_out(:, n+1) after step n; eps_out likewise the
  !> accumulated strain sum(dt * epsdot) (tensor components); event(n) what step n's
  !> correction did (Drucker-Prager: 0 none, 1 apex, 2 scaled; hypoplastic: 1 floored).
  !> nstep_done: steps completed; after a failure the remaining columns repeat the
  !> last good state.
  pure subroutine stress_point_drive(model, params, nparams, sigma0, nstep, dt, lgrad, control, &
                                     target_rate, sigma_out, eps_out, event, nstep_done, status)
    integer, intent(in) :: model, nparams, nstep
    real(dp), intent(in) :: params(nparams), sigma0(6), dt, lgrad(3, 3, nstep), target_rate(6)
    integer, intent(in) :: control(6)
    real(dp), intent(out) :: sigma_out(6, nstep + 1), eps_out(6, nstep + 1)
    integer, intent(out) :: event(nstep), nstep_done, status
    real(dp) :: bulk, shear, alpha_phi, k_c, a_psi, c(4), p_min, p_max, igs(5)
    real(dp) :: sig(6), eps_acc(6), epsp(6), w(3, 3), x(6), eps(6), rate(6), dlt(6), ddlt(6)
    integer :: idx(6), nu, n, k, mapped
    logical :: floored

    sigma_out = spread(sigma0, 2, nstep + 1)
    eps_out = 0.0_dp
    event = 0
    nstep_done = 0

    status = sp_ok
    if (dt <= 0.0_dp .or. any(control /= 0 .and. control /= 1)) status = sp_bad_control
    if (status == sp_ok) call model_constants(model, params, nparams, bulk, shear, alpha_phi, k_c, &
                                              a_psi, c, p_min, p_max, igs, status)
    if (status /= sp_ok) return

    nu = 0
    do k = 1, 6
      if (control(k) == 1) then
        nu = nu + 1
        idx(nu) = k
      end if
    end do

    sig = sigma0
    dlt = 0.0_dp
    eps_acc = 0.0_dp
    do n = 1, nstep
      call strain_spin(lgrad(:, :, n), epsp, w)
      eps = epsp
      if (nu > 0) then
        ! the previous step's solution is the better guess on a smooth path
        if (n > 1) eps(idx(1:nu)) = x(1:nu)
        x(1:nu) = eps(idx(1:nu))
        call solve_mixed(sig, eps, w, x(1:nu), status)
        if (status /= sp_ok) exit
        eps(idx(1:nu)) = x(1:nu)
      end if
      if (igs(1) > 0.0_dp) then
        call hypo_igs_stress_rate(sig, dlt, sym6_to_33(eps) + w, c(1), c(2), c(3), c(4), p_max, igs, rate, ddlt)
        dlt = dlt + dt * ddlt
      else
        call rate_of(sig, sym6_to_33(eps) + w, rate)
      end if
      sig = sig + dt * rate
      eps_acc = eps_acc + dt * eps
      if (model == model_drucker_prager) then
        call dp_return_map(sig, alpha_phi, k_c, mapped)
        event(n) = mapped
      else
        call hypo_floor(sig, p_min, floored)
        event(n) = merge(1, 0, floored)
      end if
      if (.not. all(ieee_is_finite(sig))) then
        status = sp_not_finite
        exit
      end if
      sigma_out(:, n + 1) = sig
      eps_out(:, n + 1) = eps_acc
      nstep_done = n
    end do
    do n = nstep_done + 2, nstep + 1
      sigma_out(:, n) = sigma_out(:, nstep_done + 1)
      eps_out(:, n) = eps_out(:, nstep_done + 1)
    end do

  contains

    !> The model's stress rate (Jaumann terms included) at (s, L).
    pure subroutine rate_of(s, l, r)
      real(dp), intent(in) :: s(6), l(3, 3)
      real(dp), intent(out) :: r(6)
      real(dp) :: dd(6)
      if (model == model_drucker_prager) then
        call dp_stress_rate(s, l, bulk, shear, alpha_phi, k_c, a_psi, r)
      else if (igs(1) > 0.0_dp) then
        call hypo_igs_stress_rate(s, dlt, l, c(1), c(2), c(3), c(4), p_max, igs, r, dd)
      else
        call hypo_stress_rate(s, l, c(1), c(2), c(3), c(4), p_max, r)
      end if
    end subroutine rate_of

    !> Residual of the stress-controlled components at unknown strain rates y.
    pure subroutine residual(s, e, wspin, y, res, rscale)
      real(dp), intent(in) :: s(6), e(6), wspin(3, 3), y(:)
      real(dp), intent(out) :: res(size(y)), rscale
      real(dp) :: ee(6), r(6)
      ee = e
      ee(idx(1:size(y))) = y
      call rate_of(s, sym6_to_33(ee) + wspin, r)
      res = r(idx(1:size(y))) - target_rate(idx(1:size(y)))
      rscale = max(maxval(abs(r)), maxval(abs(target_rate(idx(1:size(y))))), tiny(1.0_dp))
    end subroutine residual

    !> Newton with a forward-difference Jacobian and step halving; the rates are
    !> piecewise smooth (elastic/plastic, the hypoplastic norm), so the halving
    !> keeps it from cycling across a kink.
    pure subroutine solve_mixed(s, e, wspin, y, st)
      real(dp), intent(in) :: s(6), e(6), wspin(3, 3)
      real(dp), intent(inout) :: y(:)
      integer, intent(out) :: st
      real(dp) :: res(size(y)), res_try(size(y)), jac(size(y), size(y)), dy(size(y)), y_try(size(y))
      real(dp) :: rscale, rs, h, t, emag, e2(6), tol
      integer :: it, l, half
      logical :: ok
      st = sp_ok
      call residual(s, e, wspin, y, res, rscale)
      do it = 1, newton_max_iter
        e2 = e
        e2(idx(1:size(y))) = y
        ! a rate-independent law is homogeneous in the strain rate, so at a zero
        ! strain rate any step gives the same difference quotient: take 1/s
        emag = maxval(abs(e2))
        if (emag <= 0.0_dp) emag = 1.0_dp
        h = fd_rel_step * emag
        do l = 1, size(y)
          y_try = y
          y_try(l) = y_try(l) + h
          call residual(s, e, wspin, y_try, res_try, rs)
          jac(:, l) = (res_try - res) / h
        end do
        ! the rates may cancel to nothing (at peak strength), so the tolerance
        ! is set by the size of the terms: stiffness times strain rate
        tol = newton_rtol * max(rscale, maxval(abs(jac)) * emag)
        if (maxval(abs(res)) <= tol) return
        call solve_dense(jac, -res, dy, ok)
        if (.not. ok) exit
        t = 1.0_dp
        do half = 1, 30
          y_try = y + t * dy
          call residual(s, e, wspin, y_try, res_try, rs)
          if (maxval(abs(res_try)) < maxval(abs(res))) exit
          t = 0.5_dp * t
        end do
        y = y_try
        res = res_try
        rscale = rs
      end do
      st = sp_no_convergence
    end subroutine solve_mixed

  end subroutine stress_point_drive

  !> Check the model and its params (count and ranges) and derive its constants.
  pure subroutine model_constants(model, params, nparams, bulk, shear, alpha_phi, k_c, a_psi, c, &
                                  p_min, p_max, igs, st)
    integer, intent(in) :: model, nparams
    real(dp), intent(in) :: params(nparams)
    real(dp), intent(out) :: bulk, shear, alpha_phi, k_c, a_psi, c(4), p_min, p_max, igs(5)
    integer, intent(out) :: st
    integer :: form
    st = sp_ok
    bulk = 0; shear = 0; alpha_phi = 0; k_c = 0; a_psi = 0; c = 0; p_min = 0; p_max = 0; igs = 0
    select case (model)
    case (model_drucker_prager)
      if (nparams < nparams_drucker_prager) then
        st = sp_bad_params
        return
      end if
      form = nint(params(6))
      ! phi = 0 needs cohesion, or the cone is a point
      if (params(1) <= 0.0_dp .or. params(2) <= -1.0_dp .or. params(2) >= 0.5_dp &
          .or. params(3) < 0.0_dp .or. params(3) >= 0.5_dp * pi .or. params(4) < 0.0_dp &
          .or. params(4) >= 0.5_dp * pi .or. params(5) < 0.0_dp .or. (form /= 0 .and. form /= 1) &
          .or. (params(3) <= 0.0_dp .and. params(5) <= 0.0_dp)) then
        st = sp_bad_params
        return
      end if
      call dp_parameters(params(1), params(2), params(3), params(4), params(5), form, &
                         bulk, shear, alpha_phi, k_c, a_psi)
    case (model_hypoplastic)
      if (nparams < nparams_hypoplastic) then
        st = sp_bad_params
        return
      end if
      if (.not. all(ieee_is_finite(params(1:5))) .or. params(5) <= 0.0_dp) then
        st = sp_bad_params
        return
      end if
      c = params(1:4)
      p_min = params(5)
      if (nparams > nparams_hypoplastic) then
        if (.not. (ieee_is_finite(params(6)) .and. params(6) >= 0.0_dp)) then
          st = sp_bad_params
          return
        end if
        p_max = params(6)
      end if
      if (nparams > nparams_hypoplastic + 1) then
        ! the intergranular strain: all five constants, in the deck's ranges
        if (nparams < nparams_hypoplastic + 6) then
          st = sp_bad_params
          return
        end if
        igs = params(7:11)
        if (.not. (all(ieee_is_finite(igs)) .and. igs(1) >= 0.0_dp .and. igs(3) >= 1.0_dp .and. &
                   igs(2) >= igs(3) .and. igs(4) > 0.0_dp .and. igs(5) > 0.0_dp)) then
          st = sp_bad_params
          return
        end if
      end if
    case default
      st = sp_bad_model
    end select
  end subroutine model_constants

  !> Gaussian elimination with partial pivoting for the small Newton systems;
  !> ok = .false. for a (numerically) singular matrix.
  pure subroutine solve_dense(a_in, b_in, x, ok)
    real(dp), intent(in) :: a_in(:, :), b_in(:)
    real(dp), intent(out) :: x(size(b_in))
    logical, intent(out) :: ok
    real(dp) :: a(size(b_in), size(b_in)), b(size(b_in)), row(size(b_in)), tmp, amax
    integer :: n, i, k, p
    n = size(b_in)
    a = a_in
    b = b_in
    x = 0.0_dp
    amax = maxval(abs(a))
    ok = amax > 0.0_dp
    if (.not. ok) return
    do k = 1, n
      p = k - 1 + maxloc(abs(a(k:n, k)), 1)
      if (abs(a(p, k)) <= 1.0e-14_dp * amax) then
        ok = .false.
        return
      end if
      if (p /= k) then
        row = a(k, :)
        a(k, :) = a(p, :)
        a(p, :) = row
        tmp = b(k)
        b(k) = b(p)
        b(p) = tmp
      end if
      do i = k + 1, n
        tmp = a(i, k) / a(k, k)
        a(i, k:n) = a(i, k:n) - tmp * a(k, k:n)
        b(i) = b(i) - tmp * b(k)
      end do
    end do
    do k = n, 1, -1
      x(k) = (b(k) - sum(a(k, k + 1:n) * x(k + 1:n))) / a(k, k)
    end do
  end subroutine solve_dense

end module sph_stress_point
