!> Dummy-particle walls (Sec. 2.5): their motion, their removal, and the watch
!> for real particles that get inside one.
!>
!> A dummy particle carries wall = its region's index while the wall stands and
!> -index once it is removed (it is then parked out of the neighbour search).
!> Dummies are not integrated: they move with their wall's velocity, which is
!> 0 in the settle phase (t < 0) and the deck's wall_velocity from t = 0 on.
module sph_walls
  use sph_kinds, only: dp, ip
  use sph_deck, only: deck_t
  implicit none
  private
  public :: walls_update, walls_crossing

contains

  !> Set each dummy's velocity for time t and remove the walls whose time has come.
  subroutine walls_update(deck, t, dim, n, wall, v)
    type(deck_t), intent(in) :: deck
    real(dp), intent(in) :: t
    integer, intent(in) :: dim, n
    integer(ip), intent(inout) :: wall(n)
    real(dp), intent(inout) :: v(dim, n)
    integer :: i
    do i = 1, n
      if (wall(i) == 0) cycle
      if (wall(i) > 0) then
        if (t >= deck%regions(wall(i))%wall_remove_time) wall(i) = -wall(i)
      end if
      if (wall(i) > 0 .and. t >= 0.0_dp) then
        v(:, i) = deck%regions(wall(i))%wall_velocity(1:dim)
      else
        v(:, i) = 0.0_dp
      end if
    end do
  end subroutine walls_update

  !> Flag (for good) every real particle inside a standing wall's box, which
  !> moves with the wall, and return how many have ever been flagged.
  subroutine walls_crossing(deck, t, dim, n, x, wall, crossed, n_crossed)
    type(deck_t), intent(in) :: deck
    real(dp), intent(in) :: t
    integer, intent(in) :: dim, n
    real(dp), intent(in) :: x(dim, n)
    integer(ip), intent(in) :: wall(n)
    integer(ip), intent(inout) :: crossed(n)
    integer, intent(out) :: n_crossed
    integer :: i, r
    real(dp) :: shift(dim), tol
    do r = 1, deck%nregion
      associate (reg => deck%regions(r))
        if (reg%wall == 0 .or. t >= reg%wall_remove_time) cycle
        shift = max(t, 0.0_dp) * reg%wall_velocity(1:dim)
        tol = 1.0e-9_dp * reg%spacing
        do i = 1, n
          if (wall(i) /= 0 .or. crossed(i) /= 0) cycle
          if (all(x(:, i) > reg%lo(1:dim) + shift + tol .and. x(:, i) < reg%hi(1:dim) + shift - tol)) crossed(i) = 1
        end do
      end associate
    end do
    n_crossed = count(crossed /= 0)
  end subroutine walls_crossing

end module sph_walls
