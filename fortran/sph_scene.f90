!> Particles from the deck's regions: lattices filling each box exactly.
!>
!> Along each axis a box of length L holds round(L/dx) particles at cell
!> centres, and each particle weighs rho * volume / count, so a region's mass is
!> its exact volume times its density whatever the rounding.
module sph_scene
  use sph_kinds, only: dp, ip, i8
  use sph_deck, only: deck_t, region_spec
  use sph_particles, only: particle_set, particles_allocate
  use sph_soil, only: geostatic_stress
  implicit none
  private
  public :: scene_count, scene_fill, region_counts

contains

  pure subroutine region_counts(dim, reg, nk)
    integer, intent(in) :: dim
    type(region_spec), intent(in) :: reg
    integer, intent(out) :: nk(3)
    integer :: a
    nk = 1
    do a = 1, dim
      nk(a) = max(1, nint((reg%hi(a) - reg%lo(a)) / reg%spacing))
    end do
  end subroutine region_counts

  !> Total particle count of the deck's regions.
  function scene_count(deck) result(n)
    type(deck_t), intent(in) :: deck
    integer(i8) :: n
    integer :: r, nk(3)
    n = 0
    do r = 1, deck%nregion
      call region_counts(deck%dim, deck%regions(r), nk)
      n = n + int(nk(1), i8) * nk(2) * nk(3)
    end do
  end function scene_count

  !> Allocate ps and fill it region by region.
  subroutine scene_fill(deck, ps)
    type(deck_t), intent(in) :: deck
    type(particle_set), intent(inout) :: ps
    integer :: r, nk(3), i1, i2, i3, a, dim, n, k
    integer(i8) :: rng
    real(dp) :: step(3), vol, mass, pos(3)
    dim = deck%dim
    n = int(scene_count(deck))
    call particles_allocate(ps, dim, n)
    ps%has_stress = deck%has_soil
    rng = int(abs(deck%seed), i8) * 7919_i8 + 12345_i8
    rng = modulo(rng, 2147483646_i8) + 1_i8
    k = 0
    do r = 1, deck%nregion
      associate (reg => deck%regions(r))
        call region_counts(dim, reg, nk)
        step = 1.0_dp
        vol = 1.0_dp
        do a = 1, dim
          step(a) = (reg%hi(a) - reg%lo(a)) / nk(a)
          vol = vol * (reg%hi(a) - reg%lo(a))
        end do
        mass = reg%rho * vol / (real(nk(1), dp) * nk(2) * nk(3))
        do i3 = 1, nk(3)
          do i2 = 1, nk(2)
            do i1 = 1, nk(1)
              k = k + 1
              pos = reg%lo + ([i1, i2, i3] - 0.5_dp) * step
              if (reg%jitter > 0.0_dp) then
                do a = 1, dim
                  pos(a) = pos(a) + reg%jitter * step(a) * (2.0_dp * uniform(rng) - 1.0_dp)
                end do
              end if
              ps%x(:, k) = pos(1:dim)
              ps%v(:, k) = reg%v(1:dim)
              ps%rho(k) = reg%rho
              ps%e(k) = reg%e
              ps%h(k) = reg%h_factor * reg%spacing
              ps%mass(k) = mass
              ps%mat(k) = reg%material
              ps%id(k) = k
              if (reg%wall /= 0) ps%wall(k) = int(r, ip)
              if (reg%geostatic) ps%sigma(:, k) = geostatic_stress(reg%rho, deck%gravity, &
                                                    deck%materials(reg%material)%k0, reg%surface, pos(dim))
            end do
          end do
        end do
      end associate
    end do
  end subroutine scene_fill

  !> Park-Miller minimal standard generator: portable and reproducible.
  function uniform(state) result(u)
    integer(i8), intent(inout) :: state
    real(dp) :: u
    state = modulo(16807_i8 * state, 2147483647_i8)
    u = real(state, dp) / 2147483647.0_dp
  end function uniform

end module sph_scene
