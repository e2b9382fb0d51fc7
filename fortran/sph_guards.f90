!> Runtime guards: the checks that stop a run before a broken state spreads.
!>
!> Each guard has its own status (and sphf exit status), so a script can tell
!> them apart. A check returns the first offending particle in the current
!> order (the lowest index, so the answer does not depend on the thread count),
!> how many particles offend, and the offending value.
module sph_guards
  use, intrinsic :: ieee_arithmetic, only: ieee_is_finite
  use sph_kinds, only: dp, ip, i8
  implicit none
  private
  public :: guard_state, guard_name, guard_none, guard_non_finite, guard_density, guard_smoothing, &
            guard_domain, guard_neighbours, guard_time_step

  integer, parameter :: guard_none = 0, guard_non_finite = 10, guard_density = 11, guard_smoothing = 12, &
                        guard_domain = 13, guard_neighbours = 14, guard_time_step = 15

contains

  pure function guard_name(code) result(name)
    integer, intent(in) :: code
    character(len=40) :: name
    select case (code)
    case (guard_non_finite)
      name = 'a non-finite value'
    case (guard_density)
      name = 'a density <= 0'
    case (guard_smoothing)
      name = 'a smoothing length past h_limit'
    case (guard_domain)
      name = 'a particle outside the domain box'
    case (guard_neighbours)
      name = 'a neighbour count past max_neighbours'
    case (guard_time_step)
      name = 'a time step below dt_min'
    case default
      name = 'none'
    end select
  end function guard_name

  !> The particle guards on the state at time n (after the rates): non-finite
  !> values, density, smoothing length, domain box, neighbour count. Real
  !> particles only (wall = 0), except for finiteness. The first guard that
  !> trips wins; code = guard_none when all pass. With nthreads, one parallel
  !> sweep over the particles of list(1:nlist) first tells whether any of them trips
  !> any guard; only then do the serial sweeps below find which guard and which
  !> particle came first. The list may leave out particles whose state has not
  !> changed since they last passed (the active set's frozen sleepers).
  subroutine guard_state(dim, n, x, v, rho, e, h, dv, sigma, has_stress, wall, start, h_limit, check_box, &
                         box_lo, box_hi, max_neighbours, nlist, list, code, first, count_bad, value, nthreads)
    integer, intent(in) :: dim, n, max_neighbours, nlist
    integer(ip), intent(in) :: list(nlist)
    integer, intent(in), optional :: nthreads
    real(dp), intent(in) :: x(dim, n), v(dim, n), rho(n), e(n), h(n), dv(dim, n), sigma(6, n)
    logical, intent(in) :: has_stress, check_box(3)
    integer(ip), intent(in) :: wall(n)
    integer(i8), intent(in) :: start(n + 1)
    real(dp), intent(in) :: h_limit, box_lo(3), box_hi(3)
    integer, intent(out) :: code, first, count_bad
    real(dp), intent(out) :: value
    integer :: i, a, k
    logical :: bad
    code = guard_none
    first = 0
    count_bad = 0
    value = 0.0_dp
    if (present(nthreads)) then
      bad = .false.
      !$omp parallel do num_threads(nthreads) schedule(static) private(i, a) reduction(.or.:bad)
      do k = 1, nlist
        i = list(k)
        if (.not. (all(ieee_is_finite(x(:, i))) .and. all(ieee_is_finite(v(:, i))) .and. ieee_is_finite(rho(i)) &
                   .and. ieee_is_finite(e(i)) .and. ieee_is_finite(h(i)) .and. all(ieee_is_finite(dv(:, i))))) bad = .true.
        if (has_stress) then
          if (.not. all(ieee_is_finite(sigma(:, i)))) bad = .true.
        end if
        if (max_neighbours > 0) then
          if (start(i + 1) - start(i) > max_neighbours) bad = .true.
        end if
        if (wall(i) /= 0) cycle
        if (.not. (rho(i) > 0.0_dp)) bad = .true.
        if (h_limit > 0.0_dp .and. h(i) > h_limit) bad = .true.
        do a = 1, dim
          if (check_box(a) .and. (x(a, i) < box_lo(a) .or. x(a, i) > box_hi(a))) bad = .true.
        end do
      end do
      !$omp end parallel do
      if (.not. bad) return
    end if
    ! non-finite anywhere
    do i = 1, n
      bad = .not. (all(ieee_is_finite(x(:, i))) .and. all(ieee_is_finite(v(:, i))) .and. ieee_is_finite(rho(i)) &
                   .and. ieee_is_finite(e(i)) .and. ieee_is_finite(h(i)) .and. all(ieee_is_finite(dv(:, i))))
      if (has_stress) bad = bad .or. .not. all(ieee_is_finite(sigma(:, i)))
      if (bad) call note(guard_non_finite, i, 0.0_dp)
    end do
    if (code /= guard_none) return
    do i = 1, n
      if (wall(i) /= 0) cycle
      if (.not. (rho(i) > 0.0_dp)) call note(guard_density, i, rho(i))
    end do
    if (code /= guard_none) return
    if (h_limit > 0.0_dp) then
      do i = 1, n
        if (wall(i) /= 0) cycle
        if (h(i) > h_limit) call note(guard_smoothing, i, h(i))
      end do
      if (code /= guard_none) return
    end if
    if (any(check_box)) then
      do i = 1, n
        if (wall(i) /= 0) cycle
        do a = 1, dim
          if (.not. check_box(a)) cycle
          if (x(a, i) < box_lo(a) .or. x(a, i) > box_hi(a)) then
            call note(guard_domain, i, x(a, i))
            exit
          end if
        end do
      end do
      if (code /= guard_none) return
    end if
    if (max_neighbours > 0) then
      do i = 1, n
        if (start(i + 1) - start(i) > max_neighbours) call note(guard_neighbours, i, real(start(i + 1) - start(i), dp))
      end do
    end if
  contains
    subroutine note(c, i, val)
      integer, intent(in) :: c, i
      real(dp), intent(in) :: val
      if (code == guard_none) then
        code = c
        first = i
        value = val
      end if
      count_bad = count_bad + 1
    end subroutine note
  end subroutine guard_state

end module sph_guards
