!> Particles from the deck's regions: each region's lattice, clipped to its
!> shape, less what later regions with cut = T take (see sph_region).
!>
!> Along each axis a box of length L holds round(L/dx) cells, a particle at
!> each centre the region keeps, and each particle weighs rho * (net volume) /
!> (particles kept), so a region's mass is its exact volume (its shape less
!> its cuts) times its density whatever the rounding and the clipping.
module sph_scene
  use sph_kinds, only: dp, ip, i8
  use sph_deck, only: deck_t
  use sph_region, only: lattice_cells, lattice_point, region_cutters, keeps_point, kept_count, net_volume
  use sph_particles, only: particle_set, particles_allocate, particles_allocate_igs
  use sph_materials, only: has_intergranular_strain
  use sph_soil, only: geostatic_stress
  implicit none
  private
  public :: scene_count, scene_fill

contains

  !> Total particle count of the deck's regions: the count scene_fill fills,
  !> by the same test.
  function scene_count(deck) result(n)
    type(deck_t), intent(in) :: deck
    integer(i8) :: n
    integer :: r
    n = 0
    do r = 1, deck%nregion
      n = n + kept_count(deck%dim, deck%nregion, deck%regions, r)
    end do
  end function scene_count

  !> Allocate ps and fill it region by region.
  subroutine scene_fill(deck, ps)
    type(deck_t), intent(in) :: deck
    type(particle_set), intent(inout) :: ps
    integer :: r, nk(3), i1, i2, i3, a, dim, n, k, ncut, terms
    integer, allocatable :: cutters(:)
    integer(i8) :: rng, kept
    real(dp) :: step(3), vol, mass, pos(3)
    dim = deck%dim
    n = int(scene_count(deck))
    call particles_allocate(ps, dim, n)
    ps%has_stress = deck%has_soil
    if (any(has_intergranular_strain(deck%materials))) call particles_allocate_igs(ps)
    allocate (cutters(deck%nregion))
    rng = int(abs(deck%seed), i8) * 7919_i8 + 12345_i8
    rng = modulo(rng, 2147483646_i8) + 1_i8
    k = 0
    do r = 1, deck%nregion
      associate (reg => deck%regions(r))
        call lattice_cells(dim, reg, nk)
        call region_cutters(dim, deck%nregion, deck%regions, r, ncut, cutters)
        step = 1.0_dp
        do a = 1, dim
          step(a) = (reg%hi(a) - reg%lo(a)) / nk(a)
        end do
        call net_volume(dim, deck%nregion, deck%regions, r, vol, terms)
        kept = kept_count(dim, deck%nregion, deck%regions, r)
        mass = reg%rho * vol / real(kept, dp)
        do i3 = 1, nk(3)
          do i2 = 1, nk(2)
            do i1 = 1, nk(1)
              ! membership on the lattice itself, before the jitter: the count is known in advance
              pos = lattice_point(dim, reg, nk, i1, i2, i3)
              if (.not. keeps_point(dim, deck%nregion, deck%regions, r, ncut, cutters, pos(1:dim))) cycle
              k = k + 1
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
