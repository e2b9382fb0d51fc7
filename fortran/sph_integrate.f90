!> Leapfrog time integration (eq. 16-19) in the predictor form of Liu & Liu,
!> generalised to a variable step, and the CFL limit (eq. 20).
!>
!> A quantity q (v, rho, e, h) lives at half steps, x at integer steps:
!>   predict:  q_n       = q_{n-1/2} + dt_{n-1}/2 * (dq/dt)_{n-1}
!>   correct:  q_{n+1/2} = q_{n-1/2} + (dt_{n-1} + dt_n)/2 * (dq/dt)_n
!>   drift:    x_{n+1}   = x_n + dt_n * v_{n+1/2}
!> With dt_{-1} = 0 the first step is the usual half-step start, and with a fixed
!> dt the scheme is exactly eq. 16-19.
module sph_integrate
  use sph_kinds, only: dp, ip
  implicit none
  private
  public :: density_time_step, density_floor, leapfrog_predict, leapfrog_correct, leapfrog_drift, cfl_time_step, igs_advance
  public :: leapfrog_predict_listed, leapfrog_correct_listed, leapfrog_drift_listed

contains

  !> Save q_{n-1/2} into q_half and predict q to time n.
  subroutine leapfrog_predict(m, q, q_half, dq, dt_prev, nthreads)
    integer, intent(in) :: m, nthreads
    real(dp), intent(inout) :: q(m)
    real(dp), intent(out) :: q_half(m)
    real(dp), intent(in) :: dq(m), dt_prev
    integer :: i
    !$omp parallel do num_threads(nthreads) schedule(static)
    do i = 1, m
      q_half(i) = q(i)
      q(i) = q(i) + 0.5_dp * dt_prev * dq(i)
    end do
    !$omp end parallel do
  end subroutine leapfrog_predict

  !> q_{n+1/2} = q_{n-1/2} + (dt_prev + dt)/2 * dq.
  subroutine leapfrog_correct(m, q, q_half, dq, dt_prev, dt, nthreads)
    integer, intent(in) :: m, nthreads
    real(dp), intent(out) :: q(m)
    real(dp), intent(in) :: q_half(m), dq(m), dt_prev, dt
    integer :: i
    real(dp) :: w
    w = 0.5_dp * (dt_prev + dt)
    !$omp parallel do num_threads(nthreads) schedule(static)
    do i = 1, m
      q(i) = q_half(i) + w * dq(i)
    end do
    !$omp end parallel do
  end subroutine leapfrog_correct

  !> leapfrog_predict, leapfrog_correct and leapfrog_drift for the particles of a list
  !> only, q holding ncomp components a particle: the same arithmetic on each, so the same
  !> bits. For the particles left out the sweeps would change nothing (the active set's
  !> frozen sleepers: their rates are 0 and q_half = q already), and in a landmine's first
  !> microseconds they are most of the particles, whose arrays the whole sweeps stream
  !> through memory on both threads for nothing. A list of all n particles (nlist = n, list
  !> then unread) takes the whole-array sweeps.
  subroutine leapfrog_predict_listed(ncomp, n, q, q_half, dq, dt_prev, nlist, list, nthreads)
    integer, intent(in) :: ncomp, n, nlist, nthreads
    real(dp), intent(inout) :: q(ncomp, n), q_half(ncomp, n)
    real(dp), intent(in) :: dq(ncomp, n), dt_prev
    integer(ip), intent(in) :: list(nlist)
    integer :: k, i, a
    if (nlist >= n) then
      call leapfrog_predict(ncomp * n, q, q_half, dq, dt_prev, nthreads)
      return
    end if
    !$omp parallel do num_threads(nthreads) schedule(static) private(i, a)
    do k = 1, nlist
      i = list(k)
      do a = 1, ncomp
        q_half(a, i) = q(a, i)
        q(a, i) = q(a, i) + 0.5_dp * dt_prev * dq(a, i)
      end do
    end do
    !$omp end parallel do
  end subroutine leapfrog_predict_listed

  subroutine leapfrog_correct_listed(ncomp, n, q, q_half, dq, dt_prev, dt, nlist, list, nthreads)
    integer, intent(in) :: ncomp, n, nlist, nthreads
    real(dp), intent(inout) :: q(ncomp, n)
    real(dp), intent(in) :: q_half(ncomp, n), dq(ncomp, n), dt_prev, dt
    integer(ip), intent(in) :: list(nlist)
    integer :: k, i, a
    real(dp) :: w
    if (nlist >= n) then
      call leapfrog_correct(ncomp * n, q, q_half, dq, dt_prev, dt, nthreads)
      return
    end if
    w = 0.5_dp * (dt_prev + dt)
    !$omp parallel do num_threads(nthreads) schedule(static) private(i, a)
    do k = 1, nlist
      i = list(k)
      do a = 1, ncomp
        q(a, i) = q_half(a, i) + w * dq(a, i)
      end do
    end do
    !$omp end parallel do
  end subroutine leapfrog_correct_listed

  subroutine leapfrog_drift_listed(dim, n, x, v, dt, lo, lper, nlist, list, nthreads)
    integer, intent(in) :: dim, n, nlist, nthreads
    real(dp), intent(inout) :: x(dim, n)
    real(dp), intent(in) :: v(dim, n), dt, lo(3), lper(3)
    integer(ip), intent(in) :: list(nlist)
    integer :: k, i, a
    if (nlist >= n) then
      call leapfrog_drift(dim, n, x, v, dt, lo, lper, nthreads)
      return
    end if
    !$omp parallel do num_threads(nthreads) schedule(static) private(i, a)
    do k = 1, nlist
      i = list(k)
      do a = 1, dim
        x(a, i) = x(a, i) + dt * v(a, i)
        if (lper(a) > 0.0_dp) x(a, i) = lo(a) + modulo(x(a, i) - lo(a), lper(a))
      end do
    end do
    !$omp end parallel do
  end subroutine leapfrog_drift_listed

  !> q_{n+1} = q_n + dt dq_n: a state variable kept at whole steps (the hypoplastic
  !> intergranular strain), first order, which is all a strain memory needs.
  subroutine igs_advance(m, q, dq, dt, nthreads)
    integer, intent(in) :: m, nthreads
    real(dp), intent(inout) :: q(m)
    real(dp), intent(in) :: dq(m), dt
    integer :: i
    !$omp parallel do num_threads(nthreads) schedule(static)
    do i = 1, m
      q(i) = q(i) + dt * dq(i)
    end do
    !$omp end parallel do
  end subroutine igs_advance

  !> x_{n+1} = x_n + dt v_{n+1/2}, wrapped into [lo, lo + lper) on periodic axes.
  subroutine leapfrog_drift(dim, n, x, v, dt, lo, lper, nthreads)
    integer, intent(in) :: dim, n, nthreads
    real(dp), intent(inout) :: x(dim, n)
    real(dp), intent(in) :: v(dim, n), dt, lo(3), lper(3)
    integer :: i, a
    !$omp parallel do num_threads(nthreads) schedule(static) private(a)
    do i = 1, n
      do a = 1, dim
        x(a, i) = x(a, i) + dt * v(a, i)
        if (lper(a) > 0.0_dp) x(a, i) = lo(a) + modulo(x(a, i) - lo(a), lper(a))
      end do
    end do
    !$omp end parallel do
  end subroutine leapfrog_drift

  !> dt = C min_i h_i / (c_i + |v_i| + 1.2 (alpha c_i + beta phimax_i)).
  !> imin is the particle that sets it, the first of equal minima (a minimum is
  !> exact, so both are thread-independent).
  subroutine cfl_time_step(dim, n, h, c, v, phimax, wall, alpha, beta, courant, dt, imin, nthreads)
    integer, intent(in) :: dim, n, nthreads
    real(dp), intent(in) :: h(n), c(n), v(dim, n), phimax(n), alpha, beta, courant
    integer(ip), intent(in) :: wall(n)   !< parked particles (wall < 0) are out of the computation
    real(dp), intent(out) :: dt
    integer, intent(out) :: imin
    integer :: i, imin_mine
    real(dp) :: s, dti, dt_mine
    dt = huge(1.0_dp)
    imin = 0
    !$omp parallel num_threads(nthreads) private(s, dti, dt_mine, imin_mine)
    dt_mine = huge(1.0_dp)
    imin_mine = 0
    !$omp do schedule(static)
    do i = 1, n
      if (wall(i) < 0) cycle
      s = c(i) + sqrt(sum(v(:, i)**2)) + 1.2_dp * (alpha * c(i) + beta * phimax(i))
      if (s > 0.0_dp) then
        dti = courant * h(i) / s
        if (dti < dt_mine) then
          dt_mine = dti
          imin_mine = i
        end if
      end if
    end do
    !$omp end do
    !$omp critical (cfl_minimum)
    if (imin_mine > 0) then
      if (dt_mine < dt .or. (dt_mine == dt .and. imin_mine < imin)) then
        dt = dt_mine
        imin = imin_mine
      end if
    end if
    !$omp end critical (cfl_minimum)
    !$omp end parallel
  end subroutine cfl_time_step

  !> The density floor of each material (rho_min, 0: none): a real particle's
  !> density is kept at or above it, and at the floor it stops falling (its rate
  !> is cut, so its smoothing length stops growing too). A products particle
  !> vented alone into sand takes its continuity rate from the sand's masses,
  !> not its own, and its density would reach zero in finite time, every rate of
  !> it growing as 1/rho. Mass and the energy balance are untouched (the pair
  !> sums conserve momentum and energy whatever rho is). n_floored: particles at
  !> the floor.
  pure subroutine density_floor(n, mat, wall, nmat, rho_min, rho, drho, n_floored)
    integer, intent(in) :: n, nmat
    integer(ip), intent(in) :: mat(n), wall(n)
    real(dp), intent(in) :: rho_min(nmat)
    real(dp), intent(inout) :: rho(n), drho(n)
    integer, intent(out) :: n_floored
    integer :: i
    real(dp) :: floor_i
    n_floored = 0
    do i = 1, n
      if (wall(i) /= 0) cycle
      floor_i = rho_min(mat(i))
      if (floor_i <= 0.0_dp .or. .not. (rho(i) <= floor_i)) cycle
      rho(i) = floor_i
      drho(i) = max(drho(i), 0.0_dp)
      n_floored = n_floored + 1
    end do
  end subroutine density_floor

  !> dt = C min_i rho_i / |drho_i/dt| over the real particles: a density may
  !> change by at most a fraction C of itself a step. The CFL step bounds this
  !> where neighbours weigh alike; a light particle among heavy ones (expanding
  !> products vented into sand) takes its rate from their masses, and one step of
  !> the CFL length carried such a density below zero (the landmine at 12.5 mm).
  subroutine density_time_step(n, rho, drho, wall, courant, dt, nthreads)
    integer, intent(in) :: n, nthreads
    real(dp), intent(in) :: rho(n), drho(n), courant
    integer(ip), intent(in) :: wall(n)
    real(dp), intent(out) :: dt
    integer :: i
    dt = huge(1.0_dp)
    !$omp parallel do num_threads(nthreads) schedule(static) reduction(min:dt)
    do i = 1, n
      if (wall(i) /= 0 .or. .not. (rho(i) > 0.0_dp .and. abs(drho(i)) > 0.0_dp)) cycle
      dt = min(dt, courant * rho(i) / abs(drho(i)))
    end do
    !$omp end parallel do
  end subroutine density_time_step

end module sph_integrate
