!> Dummy-particle walls (Sec. 2.5): their motion, their removal, and the watch
!> for real particles that get inside one.
!>
!> A dummy particle carries wall = its region's index while the wall stands and
!> -index once it is removed (it is then parked out of the neighbour search).
!> Dummies are not integrated: they move with their wall's velocity, which is
!> 0 in the settle phase (t < 0) and the deck's wall_velocity from t = 0 on.
module sph_walls
  use sph_kinds, only: dp, ip, i8
  use sph_deck, only: deck_t, wall_symmetry, wall_no_slip
  use sph_region, only: shape_depth, shape_face, region_is_fixed
  use sph_kernel, only: kernel_w
  use sph_neighbours, only: min_image
  use sph_tensor, only: axes_of_dim, sym6_to_33, m33_to_sym6
  use sph_materials, only: is_soil, is_ambient_gas
  implicit none
  private
  public :: walls_update, walls_crossing, wall_stress_extrapolate, wall_velocity_mirror, walls_contact
  public :: walls_clear_of
  public :: contact_none, contact_frictionless, contact_friction, contact_impulse

  !> &numerics wall_contact: what a wall does to a real particle whose centre reaches its first dummy layer
  integer, parameter :: contact_none = 0, contact_frictionless = 1, contact_friction = 2

contains

  !> Set each dummy's velocity for time t and remove the walls whose time has come.
  subroutine walls_update(deck, t, dim, n, wall, v, nthreads)
    type(deck_t), intent(in) :: deck
    real(dp), intent(in) :: t
    integer, intent(in) :: dim, n, nthreads
    integer(ip), intent(inout) :: wall(n)
    real(dp), intent(inout) :: v(dim, n)
    integer :: i
    !$omp parallel do num_threads(nthreads) schedule(static)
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
    !$omp end parallel do
  end subroutine walls_update

  !> Flag (for good) every real particle that has crossed into a standing wall:
  !> its centre deeper inside the wall's shape (box or cylinder, moving with
  !> the wall) than half a spacing, i.e. at or past the centres of the first
  !> dummy layer. A
  !> particle that merely overlaps the face (an isolated grain resting on the
  !> floor sits a fraction of dx into it) is not counted, but the deepest
  !> penetration of any, in spacings, is returned for the diagnostics.
  !> Returns how many particles have ever been flagged.
  !> list(1:nlist): the particles to look at, when nlist < n (the others must be ones
  !> walls_clear_of has cleared: at rest clear of every wall, which is fixed); all when nlist >= n.
  subroutine walls_crossing(deck, t, dim, n, x, wall, crossed, n_crossed, depth_max, nlist, list, nthreads)
    type(deck_t), intent(in) :: deck
    real(dp), intent(in) :: t
    integer, intent(in) :: dim, n, nlist, nthreads
    real(dp), intent(in) :: x(dim, n)
    integer(ip), intent(in) :: wall(n), list(nlist)
    integer(ip), intent(inout) :: crossed(n)
    integer, intent(out) :: n_crossed
    real(dp), intent(out) :: depth_max
    integer :: i, r, k
    real(dp) :: shift(dim), depth
    depth_max = 0.0_dp
    do r = 1, deck%nregion
      associate (reg => deck%regions(r))
        if (reg%wall == 0 .or. reg%wall == wall_symmetry .or. t >= reg%wall_remove_time) cycle
        shift = max(t, 0.0_dp) * reg%wall_velocity(1:dim)
        ! (a max and per-particle flags: the same on any number of threads)
        !$omp parallel do num_threads(nthreads) schedule(static) private(i, depth) reduction(max:depth_max)
        do k = 1, min(n, nlist)
          i = k
          if (nlist < n) i = list(k)
          if (wall(i) /= 0) cycle
          depth = shape_depth(dim, reg, x(:, i), shift)
          if (depth <= 0.0_dp) cycle
          depth_max = max(depth_max, depth / reg%spacing)
          if (depth > 0.5_dp * reg%spacing) crossed(i) = 1
        end do
        !$omp end parallel do
      end associate
    end do
    n_crossed = count(crossed /= 0)
  end subroutine walls_crossing

  !> Contact: a real particle whose centre has reached the centres of a
  !> standing wall's first dummy layer (half a spacing inside the wall's box or
  !> cylinder, moving with the wall: where walls_crossing would count it) is
  !> put back there, its velocity into the wall (relative to the wall) is taken
  !> away, and with friction its sliding velocity is cut by up to mu times that
  !> (Coulomb's law for an inelastic impulse), mu = tan phi of its material for
  !> soil at a no-slip wall, 0 otherwise. The dummies repel material through its
  !> stress; a grain whose stress has gone to the floor carries none, and without
  !> this it creeps through. Particles with stress stay off the dummies (or press
  !> into the gap between the face and them, and build stress there as before),
  !> so nothing else changes. separated (&numerics grain_separation): a grain
  !> that has lost contact with the continuum is a loose grain of size dx, which
  !> touches a wall when its centre comes within half a spacing of the face:
  !> it is held there (the dummies' weight term alone would let it skate on
  !> them without friction). n_contact: particles put back; work: the change of
  !> their kinetic plus potential energy (<= 0 for a fixed wall), summed in
  !> particle order so that it does not depend on threads.
  !> list(1:nlist): as for walls_crossing (a particle cleared by walls_clear_of touches nothing).
  subroutine walls_contact(deck, mode, t, dim, n, x, v, mass, wall, mat, n_contact, work, nlist, list, nthreads, &
                           separated)
    type(deck_t), intent(in) :: deck
    integer, intent(in) :: mode, dim, n, nlist, nthreads
    real(dp), intent(in) :: t
    real(dp), intent(inout) :: x(dim, n), v(dim, n)
    real(dp), intent(in) :: mass(n)
    integer(ip), intent(in) :: wall(n), mat(n), list(nlist)
    integer, intent(out) :: n_contact
    real(dp), intent(out) :: work
    logical, intent(in), optional :: separated(n)
    integer :: i, r, hits, k
    real(dp) :: shift(dim), depth, normal(dim), vw(dim), mu, ke0, z0, limit, reach
    logical :: weightless
    n_contact = 0
    work = 0.0_dp
    if (mode == contact_none) return
    do r = 1, deck%nregion
      associate (reg => deck%regions(r))
        if (reg%wall == 0 .or. reg%wall == wall_symmetry .or. t >= reg%wall_remove_time) cycle
        shift = max(t, 0.0_dp) * reg%wall_velocity(1:dim)
        ! find first (in parallel, read only) whether anything touches: mostly nothing does
        hits = 0
        !$omp parallel do num_threads(nthreads) schedule(static) private(i, reach) reduction(+:hits)
        do k = 1, min(n, nlist)
          i = k
          if (nlist < n) i = list(k)
          if (wall(i) /= 0) cycle
          reach = contact_limit(i)
          if (shape_depth(dim, reg, x(:, i), shift) > reach) hits = hits + 1
        end do
        !$omp end parallel do
        if (hits == 0) cycle
        vw = 0.0_dp
        if (t >= 0.0_dp) vw = reg%wall_velocity(1:dim)
        ! in particle order, so that the work does not depend on threads (the list is ascending)
        do k = 1, min(n, nlist)
          i = k
          if (nlist < n) i = list(k)
          if (wall(i) /= 0) cycle
          call shape_face(dim, reg, x(:, i), shift, depth, normal)
          limit = contact_limit(i)
          if (depth <= limit) cycle
          n_contact = n_contact + 1
          ke0 = 0.5_dp * mass(i) * sum(v(:, i)**2)
          z0 = x(dim, i)
          x(:, i) = x(:, i) + (depth - limit) * normal
          mu = 0.0_dp
          if (mode == contact_friction .and. reg%wall == wall_no_slip .and. mat(i) > 0) then
            if (is_soil(deck%materials(mat(i)))) mu = tan(deck%materials(mat(i))%phi)
          end if
          call contact_impulse(dim, normal, vw, mu, v(:, i))
          work = work + 0.5_dp * mass(i) * sum(v(:, i)**2) - ke0
          ! (a weightless gas, sph_rates's body_forces, holds no potential energy)
          weightless = .false.
          if (mat(i) > 0) weightless = is_ambient_gas(deck%materials(mat(i)))
          if (.not. weightless) work = work + mass(i) * deck%gravity * (x(dim, i) - z0)
        end do
      end associate
    end do
  contains
    !> How deep particle i's centre may reach into the region r: to the first
    !> dummy layer, or for a separated grain to half a spacing off the face.
    pure real(dp) function contact_limit(i) result(limit)
      integer, intent(in) :: i
      limit = 0.5_dp * deck%regions(r)%spacing
      if (present(separated)) then
        if (separated(i)) limit = -limit
      end if
    end function contact_limit
  end subroutine walls_contact

  !> Whether the particles flagged cleared are clear of every wall that walls_crossing and
  !> walls_contact watch, for good as long as they stay where they are: every such wall is
  !> fixed (no velocity, never removed) and no cleared particle's centre is inside one
  !> (depth <= 0, so that it neither crosses, nor touches, nor adds to the deepest
  !> penetration). The frozen sleepers of the active set, which never move, are such.
  logical function walls_clear_of(deck, dim, n, x, wall, cleared, nthreads) result(clear)
    type(deck_t), intent(in) :: deck
    integer, intent(in) :: dim, n, nthreads
    real(dp), intent(in) :: x(dim, n)
    integer(ip), intent(in) :: wall(n)
    logical, intent(in) :: cleared(n)
    integer :: i, r, inside
    real(dp) :: shift(dim)
    clear = .true.
    shift = 0.0_dp
    do r = 1, deck%nregion
      associate (reg => deck%regions(r))
        if (reg%wall == 0 .or. reg%wall == wall_symmetry) cycle
        if (.not. region_is_fixed(reg)) then
          clear = .false.
          return
        end if
        inside = 0
        !$omp parallel do num_threads(nthreads) schedule(static) reduction(+:inside)
        do i = 1, n
          if (wall(i) /= 0 .or. .not. cleared(i)) cycle
          if (shape_depth(dim, reg, x(:, i), shift) > 0.0_dp) inside = inside + 1
        end do
        !$omp end parallel do
        if (inside > 0) then
          clear = .false.
          return
        end if
      end associate
    end do
  end function walls_clear_of

  !> The velocity v of a particle touching a wall of velocity vw and outward
  !> unit normal n: an inelastic impulse takes away its velocity into the wall
  !> (relative to the wall) and, with friction mu, cuts its sliding speed by
  !> mu times that, down to 0 (Coulomb). A particle leaving the wall keeps v.
  pure subroutine contact_impulse(dim, normal, vw, mu, v)
    integer, intent(in) :: dim
    real(dp), intent(in) :: normal(dim), vw(dim), mu
    real(dp), intent(inout) :: v(dim)
    real(dp) :: vrel(dim), vn, vt
    vrel = v - vw
    vn = dot_product(vrel, normal)
    if (vn >= 0.0_dp) return
    vrel = vrel - vn * normal
    vt = sqrt(sum(vrel**2))
    if (vt > 0.0_dp) vrel = vrel * max(0.0_dp, 1.0_dp - mu * abs(vn) / vt)
    v = vw + vrel
  end subroutine contact_impulse

  !> The velocity of each free-slip dummy: the mirror image across its wall of
  !> the material's velocity beside it, relative to the wall,
  !>   v_d = v_w + R (vbar - v_w),  R = I - 2 n n,
  !> vbar the Shepard average over the dummy's real neighbours (v_w, set by
  !> walls_update, where it has none). A frictionless rigid wall is a symmetry
  !> plane for the material: this is the velocity field continued across it, for
  !> the soil's velocity gradient (whose pair rule keeps the normal part of
  !> v_i - v_d, normal already for a mirror). Continuity and momentum take the
  !> mirror image of i itself in each pair (sph_rates).
  subroutine wall_velocity_mirror(dim, n, x, h, wall, nreg, free_slip, image, normal, lper, start, list, v, nthreads)
    integer, intent(in) :: dim, n, nreg, nthreads
    real(dp), intent(in) :: x(dim, n), h(n), normal(dim, nreg), lper(3)
    integer(ip), intent(in) :: wall(n)
    logical, intent(in) :: free_slip(nreg)
    logical, intent(in) :: image(nreg)   !< symmetry regions: their images are material, not dummies
    integer(i8), intent(in) :: start(n + 1)
    integer(ip), intent(in) :: list(*)
    real(dp), intent(inout) :: v(dim, n)
    integer :: i, j
    integer(i8) :: k
    real(dp) :: d(dim), w, wsum, vsum(dim), rel(dim), nn(dim)
    ! dummies read only real particles' velocities, so the loop has no race
    !$omp parallel do num_threads(nthreads) schedule(dynamic, 128) private(j, k, d, w, wsum, vsum, rel, nn)
    do i = 1, n
      if (wall(i) <= 0) cycle
      if (.not. free_slip(wall(i))) cycle
      wsum = 0.0_dp
      vsum = 0.0_dp
      do k = start(i), start(i + 1) - 1
        j = list(k)
        if (.not. is_material(wall(j), image)) cycle
        d = x(:, i) - x(:, j)
        call min_image(dim, lper, d)
        w = kernel_w(dim, sqrt(sum(d * d)), 0.5_dp * (h(i) + h(j)))
        wsum = wsum + w
        vsum = vsum + w * v(:, j)
      end do
      if (.not. (wsum > 0.0_dp)) cycle
      nn = normal(:, wall(i))
      rel = vsum / wsum - v(:, i)
      v(:, i) = v(:, i) + rel - 2.0_dp * sum(rel * nn) * nn
    end do
    !$omp end parallel do
  end subroutine wall_velocity_mirror

  !> A neighbour that is material for a dummy's averages: a real particle or a
  !> mirror image (symmetry regions), not another dummy nor a parked particle.
  pure logical function is_material(w, image)
    integer(ip), intent(in) :: w
    logical, intent(in) :: image(:)
    is_material = w == 0
    if (w > 0) is_material = image(w)
  end function is_material

  !> The stress a dummy carries when walls 'extrapolate' (after Adami, Hu &
  !> Adams 2012, for a stress tensor): the Shepard average over its real
  !> neighbours f of sigma_f shifted to the dummy's height by the weight,
  !>   sigma_w = sum_f W_wf [sigma_f + rho_f g (z_w - z_f) I] / sum_f W_wf,
  !> and p_w likewise, so that the stress keeps its gravity gradient across the
  !> wall. (The paper's per-pair mirror sigma_j = sigma_i has no gradient there,
  !> so beside a vertical wall it sees half the weight's stress gradient.) A
  !> free-slip wall reflects the shear of its normal, S_nt -> -S_nt, so the
  !> pair sum carries no tangential traction. A dummy without real neighbours
  !> carries no stress.
  subroutine wall_stress_extrapolate(dim, n, x, h, rho, wall, nreg, free_slip, image, normal, g, lper, start, list, &
                                     has_stress, p, sigma, nthreads, keep)
    integer, intent(in) :: dim, n, nreg, nthreads
    real(dp), intent(in) :: x(dim, n), h(n), rho(n), normal(dim, nreg), g, lper(3)
    integer(ip), intent(in) :: wall(n)
    logical, intent(in) :: free_slip(nreg), has_stress
    logical, intent(in) :: image(nreg)   !< symmetry regions: their images are material, not dummies
    integer(i8), intent(in) :: start(n + 1)
    integer(ip), intent(in) :: list(*)
    real(dp), intent(inout) :: p(n), sigma(6, *)
    logical, intent(in), optional :: keep(n)   !< the active set: dummies whose stress stays as it was
    integer :: i, j, ax(dim)
    integer(i8) :: k
    real(dp) :: d(dim), w, wsum, psum, ssum(6), shift, nn(3), s33(3, 3), rr(3, 3)
    ax = axes_of_dim(dim)
    !$omp parallel do num_threads(nthreads) schedule(dynamic, 128) private(j, k, d, w, wsum, psum, ssum, shift, nn, s33, rr)
    do i = 1, n
      if (wall(i) <= 0) cycle
      if (image(wall(i))) cycle
      if (present(keep)) then
        if (keep(i)) cycle
      end if
      wsum = 0.0_dp
      psum = 0.0_dp
      ssum = 0.0_dp
      do k = start(i), start(i + 1) - 1
        j = list(k)
        if (.not. is_material(wall(j), image)) cycle
        d = x(:, i) - x(:, j)
        call min_image(dim, lper, d)
        w = kernel_w(dim, sqrt(sum(d * d)), 0.5_dp * (h(i) + h(j)))
        ! tension-positive: the stress is more compressive below, by rho g per metre
        shift = rho(j) * g * d(dim)
        wsum = wsum + w
        psum = psum + w * (p(j) - shift)
        if (has_stress) then
          ssum = ssum + w * sigma(:, j)
          ssum(1:3) = ssum(1:3) + w * shift
        end if
      end do
      if (wsum > 0.0_dp) then
        p(i) = psum / wsum
        if (has_stress) sigma(:, i) = ssum / wsum
      else
        p(i) = 0.0_dp
        if (has_stress) sigma(:, i) = 0.0_dp
      end if
      if (has_stress .and. free_slip(wall(i))) then
        ! reflection across the wall plane: R = I - 2 n n^T, sigma -> R sigma R
        nn = 0.0_dp
        nn(ax) = normal(:, wall(i))
        s33 = sym6_to_33(sigma(:, i))
        rr = -2.0_dp * spread(nn, 2, 3) * spread(nn, 1, 3)
        rr(1, 1) = rr(1, 1) + 1.0_dp
        rr(2, 2) = rr(2, 2) + 1.0_dp
        rr(3, 3) = rr(3, 3) + 1.0_dp
        s33 = matmul(rr, matmul(s33, rr))
        sigma(:, i) = m33_to_sym6(s33)
      end if
    end do
    !$omp end parallel do
  end subroutine wall_stress_extrapolate

end module sph_walls
