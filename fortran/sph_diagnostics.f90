!> Global diagnostics (energies, momentum, maxima) and per-phase wall-clock timers.
!> Sums run serially in particle order so they do not depend on the thread count.
module sph_diagnostics
  use sph_kinds, only: dp, ip
  implicit none
  private
  public :: energy_sums, phase_timers, timer_start, timer_stop, phase_names, nphase
  public :: ph_neighbours, ph_eos, ph_continuity, ph_stress, ph_momentum, ph_integrate, ph_output, ph_other

  integer, parameter :: nphase = 8
  integer, parameter :: ph_neighbours = 1, ph_eos = 2, ph_continuity = 3, ph_momentum = 4, &
                        ph_integrate = 5, ph_output = 6, ph_other = 7, ph_stress = 8
  character(len=12), parameter :: phase_names(nphase) = [character(len=12) :: &
    'neighbours', 'eos', 'continuity', 'momentum', 'integrate', 'output', 'other', 'stress']

  type :: phase_timers
    real(dp) :: seconds(nphase) = 0.0_dp
    real(dp) :: started = 0.0_dp
  end type phase_timers

contains

  !> Kinetic, internal and gravitational potential energy, linear momentum and
  !> the largest pressure of the real particles (wall = 0; dummies are the
  !> boundary, not material). g_vertical acts on the last coordinate.
  !> weightless(mat): the materials gravity does not act on (sph_rates's body_forces), which hold
  !> no potential energy.
  subroutine energy_sums(dim, n, mass, v, e, x, p, wall, mat, nmat, weightless, g_vertical, kinetic, internal, &
                         potential, momentum, pmax)
    integer, intent(in) :: dim, n, nmat
    real(dp), intent(in) :: mass(n), v(dim, n), e(n), x(dim, n), p(n), g_vertical
    integer(ip), intent(in) :: wall(n), mat(n)
    logical, intent(in) :: weightless(nmat)
    real(dp), intent(out) :: kinetic, internal, potential, momentum(3), pmax
    integer :: i
    kinetic = 0.0_dp
    internal = 0.0_dp
    potential = 0.0_dp
    momentum = 0.0_dp
    pmax = -huge(1.0_dp)
    do i = 1, n
      if (wall(i) /= 0) cycle
      kinetic = kinetic + 0.5_dp * mass(i) * sum(v(:, i)**2)
      internal = internal + mass(i) * e(i)
      if (.not. weightless(mat(i))) potential = potential + mass(i) * g_vertical * x(dim, i)
      momentum(1:dim) = momentum(1:dim) + mass(i) * v(:, i)
      pmax = max(pmax, p(i))
    end do
  end subroutine energy_sums

  subroutine timer_start(tm)
    use omp_lib, only: omp_get_wtime
    type(phase_timers), intent(inout) :: tm
    tm%started = omp_get_wtime()
  end subroutine timer_start

  !> Book the time since the last start (or stop) to phase ph and restart.
  subroutine timer_stop(tm, ph)
    use omp_lib, only: omp_get_wtime
    type(phase_timers), intent(inout) :: tm
    integer, intent(in) :: ph
    real(dp) :: now
    now = omp_get_wtime()
    tm%seconds(ph) = tm%seconds(ph) + (now - tm%started)
    tm%started = now
  end subroutine timer_stop

end module sph_diagnostics
