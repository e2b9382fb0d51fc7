!> Symmetry planes by mirror images (ghost particles).
!>
!> A region with wall = 'symmetry' is a pool of particles, not a wall: at the
!> start of every step each real particle within reach of a symmetry plane gets
!> an image across it (and, near two or three planes, across each combination
!> of them), placed in a free slot of the pool; the other slots are parked out
!> of the neighbour search. An image carries its source's state, mirrored
!> (velocity component, stress and KGC matrix reflected), and in a pair it is an
!> ordinary neighbour, so a real particle beside the plane sees exactly what it
!> would see in the whole, symmetric domain. Images are not integrated, do not
!> count in the energy and never enter the output as material (wall > 0 there).
!> A real particle that has drifted across a plane is reflected back (its
!> mirror twin in the whole domain crossed the other way).
!>
!> The reach: the image g of a source s matters to a real particle i when
!> |x_i - x_g| < h_i + h_s, and |x_i - x_g| >= d_s, the distance of s from the
!> plane; so s needs images when d_s < h_s + max_i h_i.
module sph_symmetry
  use sph_kinds, only: dp, ip, i8
  use sph_particles, only: particle_set
  implicit none
  private
  public :: symmetry_planes, symmetry_place, symmetry_sync, symmetry_twins
  public :: sync_state, sync_eos, sync_kgc, sync_dummy_kgc, sync_dummy_stress

  integer, parameter :: sync_state = 1   !< v, rho, e, h, mass, mat, sigma, burn, lit
  integer, parameter :: sync_eos = 2     !< p, c
  integer, parameter :: sync_kgc = 3     !< lmat
  integer, parameter :: sync_dummy_kgc = 4      !< lmat of the fixed dummies behind a plane, from their twins
  integer, parameter :: sync_dummy_stress = 5   !< p, sigma of the fixed dummies behind a plane, from their twins
  real(dp), parameter :: reach_margin = 1.1_dp

  !> The symmetry planes of a scene: axis(k) and coordinate(k), k = 1..nplane
  !> (at most one per axis), and is_image(r) for every region r.
  type, public :: symmetry_planes
    integer :: nplane = 0
    integer :: axis(3) = 0
    real(dp) :: coordinate(3) = 0.0_dp
    logical, allocatable :: is_image(:)
    integer, allocatable :: index_of_id(:)   !< particle index of each id, for the particles' order index_stamp
    integer :: index_stamp = -1              !< the particle_set's order_stamp that index_of_id was made for
    integer :: n_images = 0                  !< images placed this step
    integer :: n_slots = 0                   !< slots of the pool this step (placed or parked)
    integer :: pool = 0                      !< slots of all symmetry regions
    integer :: n_reflected = 0               !< real particles reflected back so far
    !> A fixed dummy behind one or more planes computes its KGC matrix and
    !> extrapolated stress from a neighbourhood the images cover only near the
    !> plane; it takes them instead from its twin, the dummy at its mirror
    !> position in front of the planes (by id; 0 none), mirrored (bits: axes).
    integer, allocatable :: twin_of(:), twin_flip(:)
    integer :: n_twins = 0
    !> this step's images (slots holding one) and the dummies with a twin, in index order:
    !> made by the sync_state call, after the step has reordered the particles, so that the
    !> other syncs of the step visit them alone instead of every particle
    integer, allocatable :: image_slots(:), twin_dummies(:)
    integer :: n_image_slots = 0, n_twin_dummies = 0
  end type symmetry_planes

contains

  !> Place this step's images: reflect back real particles that crossed a
  !> plane, then give every real particle within reach its images. status 3
  !> with a message when the pool is too small.
  subroutine symmetry_place(sym, ps, nthreads, status, message)
    type(symmetry_planes), intent(inout) :: sym
    type(particle_set), intent(inout) :: ps
    integer, intent(in) :: nthreads
    integer, intent(out) :: status
    character(len=*), intent(out) :: message
    integer :: i, k, a, slot, combo, nslot, mask, nref, off
    integer, allocatable :: slots(:)
    real(dp) :: hmax, dist, tile, box_lo(3), box_hi(3)
    ! per plane: the largest h of the real particles near it, on tiles of side tile
    ! over its two in-plane axes (the products' h is large only near the charge)
    integer :: lat(2, 3), ntile(2, 3)
    real(dp) :: lat_lo(2, 3)
    real(dp), allocatable :: tile_h(:, :, :)
    status = 0
    message = ''
    if (sym%nplane == 0) return
    ! reflect back the real particles that have drifted across a plane
    nref = 0
    !$omp parallel do num_threads(nthreads) schedule(static) private(k, a) reduction(+:nref)
    do i = 1, ps%n
      if (ps%wall(i) /= 0) cycle
      do k = 1, sym%nplane
        a = sym%axis(k)
        if (ps%x(a, i) < sym%coordinate(k)) then
          ps%x(a, i) = 2.0_dp * sym%coordinate(k) - ps%x(a, i)
          ps%v(a, i) = -ps%v(a, i)
          ps%dv(a, i) = -ps%dv(a, i)
          if (ps%has_stress) then
            call reflect_voigt(ps%sigma(:, i), axis3(ps%dim, a))
            call reflect_voigt(ps%dsigma(:, i), axis3(ps%dim, a))
          end if
          if (ps%has_igs) then
            call reflect_voigt(ps%igs(:, i), axis3(ps%dim, a))
            call reflect_voigt(ps%digs(:, i), axis3(ps%dim, a))
          end if
          nref = nref + 1
        end if
      end do
    end do
    !$omp end parallel do
    sym%n_reflected = sym%n_reflected + nref
    ! the free slots: every particle of a symmetry region, in index order
    allocate (slots(sym%pool))
    nslot = 0
    do i = 1, ps%n
      if (ps%wall(i) == 0) cycle
      if (.not. sym%is_image(abs(ps%wall(i)))) cycle
      nslot = nslot + 1
      slots(nslot) = i
      ps%wall(i) = -abs(ps%wall(i))     ! parked unless it becomes an image
      ps%image_src(i) = 0
      ps%image_flip(i) = 0
    end do
    ! hmax over real particles and walls (a wall dummy may read an image too), and their
    ! bounding box, which the tiles span, in one sweep (min and max: the same on any threads)
    hmax = 0.0_dp
    box_lo = huge(1.0_dp)
    box_hi = -huge(1.0_dp)
    !$omp parallel do num_threads(nthreads) schedule(static) private(a) &
    !$omp reduction(max:hmax, box_hi) reduction(min:box_lo)
    do i = 1, ps%n
      if (.not. consumer(i)) cycle
      hmax = max(hmax, ps%h(i))
      do a = 1, ps%dim
        box_lo(a) = min(box_lo(a), ps%x(a, i))
        box_hi(a) = max(box_hi(a), ps%x(a, i))
      end do
    end do
    !$omp end parallel do
    call tile_hmax()
    ! which planes each real particle is near (in parallel; iwork is free scratch here),
    ! then its images' first slot in index order (serial, one add a particle), then the
    ! images placed (in parallel): the slots are those of one serial pass
    !$omp parallel do num_threads(nthreads) schedule(static) private(k, dist, mask)
    do i = 1, ps%n
      ps%iwork(i) = 0
      if (ps%wall(i) /= 0) cycle
      mask = 0
      do k = 1, sym%nplane
        dist = ps%x(sym%axis(k), i) - sym%coordinate(k)
        ! beyond the reach of the largest h the tiles need not be asked (local_hmax <= hmax)
        if (dist >= reach_margin * (ps%h(i) + hmax)) cycle
        ! 10 % over the reach: h grows in the predictor after the search
        if (dist < reach_margin * (ps%h(i) + local_hmax(k, i))) mask = ior(mask, ishft(1, k - 1))
      end do
      ps%iwork(i) = mask
    end do
    !$omp end parallel do
    slot = 0
    do i = 1, ps%n
      if (ps%iwork(i) == 0) cycle
      mask = ps%iwork(i)
      ps%iwork(i) = mask + 8 * slot               ! the planes in 3 bits, the slot before the first above
      slot = slot + 2**popcnt(mask) - 1           ! every non-empty combination of those planes
    end do
    !$omp parallel do num_threads(nthreads) schedule(static) private(mask, off, combo)
    do i = 1, ps%n
      if (ps%iwork(i) == 0) cycle
      mask = iand(ps%iwork(i), 7)
      off = ps%iwork(i) / 8
      do combo = 1, 2**sym%nplane - 1
        if (iand(combo, mask) /= combo) cycle
        off = off + 1
        if (off <= nslot) call place_image(slots(off), i, combo)
      end do
    end do
    !$omp end parallel do
    sym%n_images = slot
    sym%n_slots = nslot
    if (slot > nslot) then
      status = 3
      write (message, '(a, i0, a, i0, a)') 'symmetry planes: ', slot, ' images are needed this step but the '// &
        'symmetry regions hold ', nslot, ' particles; expected deeper symmetry regions (wall = ''symmetry'')'
    end if
  contains
    !> tile_h(:, :, k): the largest h of the particles an image across plane k can
    !> serve (real ones and fixed dummies closer than 2.2 hmax to it), per tile of
    !> side 2.2 hmax over the plane's in-plane axes. A consumer i of an image of s
    !> is closer than h_i + h_s <= 2.2 hmax to it, so across the plane it lies in
    !> s's tile or a neighbouring one.
    subroutine tile_hmax()
      integer :: j, b, m, kk, t(2)
      tile = 2.0_dp * reach_margin * hmax
      do kk = 1, sym%nplane
        m = 0
        lat(:, kk) = 0
        do b = 1, ps%dim
          if (b == sym%axis(kk)) cycle
          m = m + 1
          lat(m, kk) = b
        end do
        ntile(:, kk) = 1
        lat_lo(:, kk) = 0.0_dp
        do b = 1, m
          lat_lo(b, kk) = box_lo(lat(b, kk))
          if (box_hi(lat(b, kk)) >= box_lo(lat(b, kk))) &
            ntile(b, kk) = min(1024, int((box_hi(lat(b, kk)) - box_lo(lat(b, kk))) / tile) + 1)
        end do
      end do
      allocate (tile_h(maxval(ntile(1, 1:sym%nplane)), maxval(ntile(2, 1:sym%nplane)), sym%nplane))
      tile_h = 0.0_dp
      ! every plane in one sweep (a max: the same on any number of threads)
      !$omp parallel do num_threads(nthreads) schedule(static) private(t, kk) reduction(max:tile_h)
      do j = 1, ps%n
        if (.not. consumer(j)) cycle
        do kk = 1, sym%nplane
          if (ps%x(sym%axis(kk), j) - sym%coordinate(kk) >= tile) cycle
          t = tile_of(kk, j)
          tile_h(t(1), t(2), kk) = max(tile_h(t(1), t(2), kk), ps%h(j))
        end do
      end do
      !$omp end parallel do
    end subroutine tile_hmax
    !> A particle that may read an image: real, or a dummy of a wall (not a pool slot).
    logical function consumer(j)
      integer, intent(in) :: j
      consumer = ps%wall(j) == 0
      if (ps%wall(j) > 0) consumer = .not. sym%is_image(ps%wall(j))
    end function consumer
    function tile_of(k, j) result(t)
      integer, intent(in) :: k, j
      integer :: t(2), b
      t = 1
      do b = 1, 2
        if (lat(b, k) == 0) cycle
        t(b) = min(ntile(b, k), max(1, int((ps%x(lat(b, k), j) - lat_lo(b, k)) / tile) + 1))
      end do
    end function tile_of
    real(dp) function local_hmax(k, j)
      integer, intent(in) :: k, j
      integer :: t(2), lo(2), hi(2)
      t = tile_of(k, j)
      lo = max(1, t - 1)
      hi = min(ntile(:, k), t + 1)
      local_hmax = maxval(tile_h(lo(1):hi(1), lo(2):hi(2), k))
    end function local_hmax
    subroutine place_image(g, s, combo)
      integer, intent(in) :: g, s, combo
      integer :: kk
      ps%wall(g) = abs(ps%wall(g))
      ps%image_src(g) = ps%id(s)
      ps%image_flip(g) = 0
      ps%x(:, g) = ps%x(:, s)
      do kk = 1, sym%nplane
        if (btest(combo, kk - 1)) then
          ps%x(sym%axis(kk), g) = 2.0_dp * sym%coordinate(kk) - ps%x(sym%axis(kk), s)
          ps%image_flip(g) = ibset(ps%image_flip(g), sym%axis(kk) - 1)   ! solver axis
        end if
      end do
      ps%h(g) = ps%h(s)
      ps%dh(g) = ps%dh(s)      ! the neighbour list is built for the predicted h
      ps%mat(g) = ps%mat(s)
      ps%mass(g) = ps%mass(s)
    end subroutine place_image
  end subroutine symmetry_place

  !> Copy the source's state to each image (what = sync_state, sync_eos or
  !> sync_kgc), mirrored on the flipped axes; or a twin's to each dummy behind a plane
  !> (sync_dummy_kgc, sync_dummy_stress). sync_state comes first in a step: it maps ids to
  !> indices (again only when the particles have changed places) and lists the images and
  !> the twinned dummies for the rest.
  subroutine symmetry_sync(sym, ps, what, nthreads)
    type(symmetry_planes), intent(inout) :: sym
    type(particle_set), intent(inout) :: ps
    integer, intent(in) :: what, nthreads
    integer :: g, s, a, b, flip, m
    if (sym%nplane == 0) return
    if (what == sync_state) then
      ! (a scatter over every particle: made again only when they have changed places)
      if (sym%index_stamp /= ps%order_stamp) call map_ids()
      call list_targets()
      ! the stamp is a shortcut, not the proof: a writer of ps%id that did not move the stamp
      ! would hand an image the wrong source, so the map is checked on this step's targets (a
      ! compare each) and made again if it does not hold
      if (.not. map_holds()) call map_ids()
    end if
    if (what == sync_dummy_kgc .or. what == sync_dummy_stress) then
      call sync_twins()
      return
    end if
    ! each image writes only its own state and reads its source's
    !$omp parallel do num_threads(nthreads) schedule(static) private(g, s, a, b, flip)
    do m = 1, sym%n_image_slots
      g = sym%image_slots(m)
      s = sym%index_of_id(ps%image_src(g))
      flip = ps%image_flip(g)
      select case (what)
      case (sync_state)
        ps%v(:, g) = ps%v(:, s)
        do a = 1, ps%dim
          if (btest(flip, a - 1)) ps%v(a, g) = -ps%v(a, g)
        end do
        ps%rho(g) = ps%rho(s)
        ps%e(g) = ps%e(s)
        ps%h(g) = ps%h(s)
        ps%mass(g) = ps%mass(s)
        ps%mat(g) = ps%mat(s)
        ps%burn(g) = ps%burn(s)
        ps%lit(g) = ps%lit(s)
        if (ps%has_stress) then
          ps%sigma(:, g) = ps%sigma(:, s)
          do a = 1, ps%dim
            if (btest(flip, a - 1)) call reflect_voigt(ps%sigma(:, g), axis3(ps%dim, a))
          end do
        end if
      case (sync_eos)
        ps%p(g) = ps%p(s)
        ps%c(g) = ps%c(s)
      case (sync_kgc)
        do b = 1, ps%dim
          do a = 1, ps%dim
            ps%lmat(a, b, g) = ps%lmat(a, b, s) * sign_of(flip, a) * sign_of(flip, b)
          end do
        end do
      end select
    end do
    !$omp end parallel do
  contains
    !> -1 on a flipped axis (the flip bits passed in: an internal procedure called in a
    !> parallel loop sees the host's variables, not the thread's copies)
    pure real(dp) function sign_of(bits, a)
      integer, intent(in) :: bits, a
      sign_of = merge(-1.0_dp, 1.0_dp, btest(bits, a - 1))
    end function sign_of
    subroutine map_ids()
      integer :: gm
      !$omp parallel do num_threads(nthreads) schedule(static)
      do gm = 1, ps%n
        sym%index_of_id(ps%id(gm)) = gm
      end do
      !$omp end parallel do
      sym%index_stamp = ps%order_stamp
    end subroutine map_ids
    !> Every listed image's source and every twinned dummy's twin is where the map says.
    logical function map_holds() result(holds)
      integer :: mm, id_src, at_src
      holds = .true.
      !$omp parallel do num_threads(nthreads) schedule(static) private(id_src, at_src) reduction(.and.:holds)
      do mm = 1, sym%n_image_slots + sym%n_twin_dummies
        if (mm <= sym%n_image_slots) then
          id_src = ps%image_src(sym%image_slots(mm))
        else
          id_src = sym%twin_of(ps%id(sym%twin_dummies(mm - sym%n_image_slots)))
        end if
        at_src = sym%index_of_id(id_src)
        if (at_src < 1 .or. at_src > ps%n) then
          holds = .false.
        else
          holds = holds .and. ps%id(at_src) == id_src
        end if
      end do
      !$omp end parallel do
    end function map_holds
    !> The images (a slot holding one: wall > 0, a source) and the dummies with a twin, in
    !> index order (one serial sweep of two integers a particle; the syncs it spares read as
    !> much each).
    subroutine list_targets()
      integer :: gl, ni, nt
      ! at most the pool's slots (counted by symmetry_place, which comes first) and the twinned dummies
      if (allocated(sym%image_slots)) then
        if (size(sym%image_slots) /= sym%n_slots) deallocate (sym%image_slots)
      end if
      if (.not. allocated(sym%image_slots)) allocate (sym%image_slots(sym%n_slots))
      if (allocated(sym%twin_dummies)) then
        if (size(sym%twin_dummies) /= sym%n_twins) deallocate (sym%twin_dummies)
      end if
      if (.not. allocated(sym%twin_dummies)) allocate (sym%twin_dummies(sym%n_twins))
      ni = 0
      nt = 0
      do gl = 1, ps%n
        if (ps%wall(gl) <= 0) cycle
        if (ps%image_src(gl) /= 0) then
          ni = ni + 1
          sym%image_slots(ni) = gl
        else if (sym%n_twins > 0) then
          if (sym%twin_of(ps%id(gl)) /= 0) then
            nt = nt + 1
            sym%twin_dummies(nt) = gl
          end if
        end if
      end do
      sym%n_image_slots = ni
      sym%n_twin_dummies = nt
    end subroutine list_targets
    subroutine sync_twins()
      integer :: gt, st, at, bt, ft, mt
      if (sym%n_twins == 0) return
      !$omp parallel do num_threads(nthreads) schedule(static) private(gt, st, at, bt, ft)
      do mt = 1, sym%n_twin_dummies
        gt = sym%twin_dummies(mt)
        st = sym%index_of_id(sym%twin_of(ps%id(gt)))
        ft = sym%twin_flip(ps%id(gt))
        if (what == sync_dummy_kgc) then
          do bt = 1, ps%dim
            do at = 1, ps%dim
              ps%lmat(at, bt, gt) = ps%lmat(at, bt, st) * sign_of(ft, at) * sign_of(ft, bt)
            end do
          end do
        else
          ps%p(gt) = ps%p(st)
          if (ps%has_stress) then
            ps%sigma(:, gt) = ps%sigma(:, st)
            do at = 1, ps%dim
              if (btest(ft, at - 1)) call reflect_voigt(ps%sigma(:, gt), axis3(ps%dim, at))
            end do
          end if
        end if
      end do
      !$omp end parallel do
    end subroutine sync_twins
  end subroutine symmetry_sync

  !> Pair each fixed dummy behind a plane with its twin in front (see
  !> symmetry_planes): the dummy at the mirror position across every plane it is
  !> behind, found by sorting the lattice positions (to a thousandth of the
  !> smallest spacing). fixed(r): region r's dummies never move.
  subroutine symmetry_twins(sym, ps, nreg, fixed, tol)
    type(symmetry_planes), intent(inout) :: sym
    type(particle_set), intent(in) :: ps
    integer, intent(in) :: nreg
    logical, intent(in) :: fixed(nreg)
    real(dp), intent(in) :: tol
    integer :: i, k, a, m, nd, lo, hi, mid, flip
    integer(i8), allocatable :: keys(:), order_keys(:)
    integer, allocatable :: idx(:), order(:)
    real(dp) :: y(3)
    integer(i8) :: key
    if (sym%nplane == 0) return
    allocate (sym%twin_of(ps%n), sym%twin_flip(ps%n), source=0)
    ! the fixed dummies, keyed by their rounded positions
    nd = 0
    do i = 1, ps%n
      if (ps%wall(i) <= 0) cycle
      if (sym%is_image(ps%wall(i)) .or. .not. fixed(ps%wall(i))) cycle
      nd = nd + 1
    end do
    if (nd == 0) return
    allocate (keys(nd), idx(nd))
    m = 0
    do i = 1, ps%n
      if (ps%wall(i) <= 0) cycle
      if (sym%is_image(ps%wall(i)) .or. .not. fixed(ps%wall(i))) cycle
      m = m + 1
      y = 0.0_dp
      y(1:ps%dim) = ps%x(:, i)
      keys(m) = position_key(y, tol)
      idx(m) = i
    end do
    allocate (order(nd))
    call sort_keys(keys, order)
    order_keys = keys(order)
    do m = 1, nd
      i = idx(m)
      flip = 0
      y = 0.0_dp
      y(1:ps%dim) = ps%x(:, i)
      do k = 1, sym%nplane
        a = sym%axis(k)
        if (y(a) < sym%coordinate(k)) then
          y(a) = 2.0_dp * sym%coordinate(k) - y(a)
          flip = ibset(flip, a - 1)
        end if
      end do
      if (flip == 0) cycle
      key = position_key(y, tol)
      ! binary search for the key
      lo = 1
      hi = nd
      do while (lo < hi)
        mid = (lo + hi) / 2
        if (order_keys(mid) < key) then
          lo = mid + 1
        else
          hi = mid
        end if
      end do
      if (order_keys(lo) /= key) cycle
      sym%twin_of(ps%id(i)) = int(ps%id(idx(order(lo))))
      sym%twin_flip(ps%id(i)) = flip
      sym%n_twins = sym%n_twins + 1
    end do
  contains
    !> Positions rounded to tol, packed 21 bits an axis (|x| < 2**20 tol).
    pure integer(i8) function position_key(y, tol) result(key)
      real(dp), intent(in) :: y(3), tol
      integer :: aa
      key = 0_i8
      do aa = 1, 3
        key = ior(ishft(key, 21), int(nint(y(aa) / tol) + 2**20, i8))
      end do
    end function position_key
  end subroutine symmetry_twins

  !> order: the permutation that sorts keys ascending (merge sort, stable).
  subroutine sort_keys(keys, order)
    integer(i8), intent(in) :: keys(:)
    integer, intent(out) :: order(:)
    integer, allocatable :: tmp(:)
    integer :: n, width, i, l, r, e, a, b, k
    n = size(keys)
    order = [(i, i = 1, n)]
    allocate (tmp(n))
    width = 1
    do while (width < n)
      do l = 1, n, 2 * width
        r = min(l + width, n + 1)
        e = min(l + 2 * width, n + 1)
        a = l
        b = r
        do k = l, e - 1
          if (a < r .and. (b >= e .or. keys(order(a)) <= keys(order(min(b, n))))) then
            tmp(k) = order(a)
            a = a + 1
          else
            tmp(k) = order(b)
            b = b + 1
          end if
        end do
      end do
      order = tmp
      width = 2 * width
    end do
  end subroutine sort_keys

  !> The 3D axis of solver coordinate a (1D: z; 2D: x, z).
  pure integer function axis3(dim, a)
    integer, intent(in) :: dim, a
    select case (dim)
    case (1)
      axis3 = 3
    case (2)
      axis3 = merge(1, 3, a == 1)
    case default
      axis3 = a
    end select
  end function axis3

  !> A Voigt tensor (xx yy zz xy xz yz) seen in a mirror across the plane
  !> normal to 3D axis a: the shear components with one index a change sign.
  pure subroutine reflect_voigt(s, a)
    real(dp), intent(inout) :: s(6)
    integer, intent(in) :: a
    select case (a)
    case (1)
      s(4) = -s(4)
      s(5) = -s(5)
    case (2)
      s(4) = -s(4)
      s(6) = -s(6)
    case (3)
      s(5) = -s(5)
      s(6) = -s(6)
    end select
  end subroutine reflect_voigt

end module sph_symmetry
