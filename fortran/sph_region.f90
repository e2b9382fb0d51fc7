!> Region geometry: the shapes a &region fills (an axis-aligned box, or a
!> vertical (annular) cylinder clipped by its box), the lattice of each region,
!> which of its points it keeps, and exact volumes.
!>
!> A region's lattice is its box's: round((hi-lo)/spacing) cells per axis,
!> a point at each cell centre. It keeps the points inside its own shape that
!> no LATER region with cut = T claims (a charge cut out of the sand). A point
!> p belongs to a shape when lo <= p < hi on every axis and, for a cylinder,
!> inner_radius <= |p - centre| < radius in (x, y): half-open, so that two
!> shapes that touch (sand r < R, its container wall R <= r) share no point.
!> Membership is decided on the lattice before any jitter, so the count does
!> not depend on the seed and the count before step 0 is the count filled.
!>
!> Each region's particles share its mass, rho times its net volume (its
!> shape less the shapes that cut it), so a region weighs exactly that however
!> its lattice is clipped. Volumes: a box is its product; box intersected with
!> coaxial annuli is an annulus (inner max, outer min) over a rectangle, whose
!> area is integrated in closed form (the chord of a circle, piece by piece
!> between the points where it crosses the rectangle's edges); non-coaxial
!> cylinders fall back to a Gauss quadrature of the chord length, split at
!> every kink. A cut volume is found by inclusion-exclusion over the cutters.
module sph_region
  use sph_kinds, only: dp, i8, pi
  implicit none
  private
  public :: region_spec, shape_box, shape_cylinder, shape_name
  public :: lattice_cells, lattice_point, in_shape, on_shape, shape_depth, shape_face, shapes_meet
  public :: region_cutters, keeps_point, kept_count, lattice_size, shape_volume, common_volume, net_volume
  public :: max_cut_terms, region_is_fixed

  integer, parameter :: shape_box = 1, shape_cylinder = 2
  !> inclusion-exclusion terms a region's cut volume may take (mutually
  !> overlapping cutters double them each)
  integer, parameter :: max_cut_terms = 65536
  !> Gauss-Legendre nodes per piece of the chord quadrature
  integer, parameter :: gauss_n = 48

  !> One region of lattice particles, validated by the deck reader.
  type :: region_spec
    integer :: shape = shape_box
    real(dp) :: lo(3) = 0.0_dp, hi(3) = 0.0_dp
    ! cylinder: vertical axis through centre (x, y), radii, clipped by lo..hi
    real(dp) :: centre(2) = 0.0_dp
    real(dp) :: radius = 0.0_dp
    real(dp) :: inner_radius = 0.0_dp
    logical :: cut = .false.                !< remove the points of earlier regions inside this shape
    integer :: material = 0
    real(dp) :: spacing = 0.0_dp
    real(dp) :: rho = 0.0_dp
    real(dp) :: e = 0.0_dp
    real(dp) :: v(3) = 0.0_dp
    real(dp) :: h_factor = 1.5_dp
    real(dp) :: jitter = 0.0_dp
    ! walls: a region of dummy particles (Sec. 2.5)
    integer :: wall = 0                     !< 0 real particles, wall_no_slip or wall_free_slip
    real(dp) :: wall_normal(3) = 0.0_dp     !< unit normal into the material (free slip)
    real(dp) :: wall_velocity(3) = 0.0_dp   !< velocity of a moving wall from t = 0 on
    real(dp) :: wall_remove_time = huge(1.0_dp)   !< the wall is taken away at this time
    ! initial soil stress
    logical :: geostatic = .false.
    real(dp) :: surface = 0.0_dp            !< level of the free surface of the geostatic stress
  end type region_spec

contains

  !> The region never moves: no wall velocity and never taken away (a fixed wall, when it is one).
  pure logical function region_is_fixed(reg)
    type(region_spec), intent(in) :: reg
    region_is_fixed = all(reg%wall_velocity == 0.0_dp) .and. reg%wall_remove_time >= huge(1.0_dp)
  end function region_is_fixed

  pure function shape_name(reg) result(name)
    type(region_spec), intent(in) :: reg
    character(len=:), allocatable :: name
    if (reg%shape == shape_cylinder) then
      name = 'cylinder'
    else
      name = 'box'
    end if
  end function shape_name

  ! ------------------------------------------------------------------ lattice

  !> Cells per axis of the region's box (1 on the axes beyond dim).
  pure subroutine lattice_cells(dim, reg, nk)
    integer, intent(in) :: dim
    type(region_spec), intent(in) :: reg
    integer, intent(out) :: nk(3)
    integer :: a
    nk = 1
    do a = 1, dim
      nk(a) = max(1, nint((reg%hi(a) - reg%lo(a)) / reg%spacing))
    end do
  end subroutine lattice_cells

  !> The centre of cell (i1, i2, i3) of the region's lattice (the axes beyond dim: unused).
  pure function lattice_point(dim, reg, nk, i1, i2, i3) result(pos)
    integer, intent(in) :: dim, nk(3), i1, i2, i3
    type(region_spec), intent(in) :: reg
    real(dp) :: pos(3), step(3)
    integer :: a
    step = 1.0_dp
    do a = 1, dim
      step(a) = (reg%hi(a) - reg%lo(a)) / nk(a)
    end do
    pos = reg%lo + ([i1, i2, i3] - 0.5_dp) * step
  end function lattice_point

  !> Lattice points of the box, as a real (it may pass the integer range).
  pure real(dp) function lattice_size(dim, reg) result(n)
    integer, intent(in) :: dim
    type(region_spec), intent(in) :: reg
    integer :: a
    n = 1.0_dp
    do a = 1, dim
      n = n * max(1.0_dp, anint((reg%hi(a) - reg%lo(a)) / reg%spacing))
    end do
  end function lattice_size

  ! ------------------------------------------------------------------ membership

  !> p inside the shape: lo <= p < hi, inner_radius <= r < radius (half-open).
  pure logical function in_shape(dim, reg, p)
    integer, intent(in) :: dim
    type(region_spec), intent(in) :: reg
    real(dp), intent(in) :: p(dim)
    real(dp) :: r2
    in_shape = all(p >= reg%lo(1:dim)) .and. all(p < reg%hi(1:dim))
    if (.not. in_shape .or. reg%shape /= shape_cylinder) return
    r2 = (p(1) - reg%centre(1))**2 + (p(2) - reg%centre(2))**2
    in_shape = r2 < reg%radius**2 .and. r2 >= reg%inner_radius**2
  end function in_shape

  !> p inside the shape or on its boundary (a detonation point on a face counts).
  pure logical function on_shape(dim, reg, p)
    integer, intent(in) :: dim
    type(region_spec), intent(in) :: reg
    real(dp), intent(in) :: p(dim)
    real(dp) :: r2
    on_shape = all(p >= reg%lo(1:dim)) .and. all(p <= reg%hi(1:dim))
    if (.not. on_shape .or. reg%shape /= shape_cylinder) return
    r2 = (p(1) - reg%centre(1))**2 + (p(2) - reg%centre(2))**2
    on_shape = r2 <= reg%radius**2 .and. r2 >= reg%inner_radius**2
  end function on_shape

  !> How deep p lies inside the shape moved by shift (distance to its nearest
  !> face; <= 0 outside). The wall-crossing watch.
  pure real(dp) function shape_depth(dim, reg, p, shift) result(depth)
    integer, intent(in) :: dim
    type(region_spec), intent(in) :: reg
    real(dp), intent(in) :: p(dim), shift(dim)
    ! shape_face's depth without its normal: this runs for every particle and wall each
    ! step (twice: the contact's test and the crossing watch), the normal only on contact.
    ! Keep its faces in step with shape_face's. (One routine of face distances for both
    ! was tried: 8.9-9.1 % of a late 4.17 mm step in the integration phase against 7.8 %.)
    integer :: a
    real(dp) :: r
    depth = huge(1.0_dp)
    do a = 1, dim
      depth = min(depth, p(a) - reg%lo(a) - shift(a), reg%hi(a) + shift(a) - p(a))
    end do
    if (reg%shape /= shape_cylinder .or. dim < 2) return
    r = sqrt((p(1) - reg%centre(1) - shift(1))**2 + (p(2) - reg%centre(2) - shift(2))**2)
    depth = min(depth, reg%radius - r)
    if (reg%inner_radius > 0.0_dp) depth = min(depth, r - reg%inner_radius)
  end function shape_depth

  !> How deep p is inside the region's shape (negative outside), shifted by shift,
  !> and the unit normal of the nearest face, out of the shape: p + depth * normal
  !> is on that face.
  pure subroutine shape_face(dim, reg, p, shift, depth, normal)
    integer, intent(in) :: dim
    type(region_spec), intent(in) :: reg
    real(dp), intent(in) :: p(dim), shift(dim)
    real(dp), intent(out) :: depth, normal(dim)
    integer :: a
    real(dp) :: d, r, radial(3)
    depth = huge(1.0_dp)
    normal = 0.0_dp
    do a = 1, dim
      d = p(a) - reg%lo(a) - shift(a)
      if (d < depth) then
        depth = d
        normal = 0.0_dp
        normal(a) = -1.0_dp
      end if
      d = reg%hi(a) + shift(a) - p(a)
      if (d < depth) then
        depth = d
        normal = 0.0_dp
        normal(a) = 1.0_dp
      end if
    end do
    if (reg%shape /= shape_cylinder .or. dim < 2) return
    radial = 0.0_dp
    radial(1) = p(1) - reg%centre(1) - shift(1)
    radial(2) = p(2) - reg%centre(2) - shift(2)
    r = sqrt(radial(1)**2 + radial(2)**2)
    if (r > 0.0_dp) radial = radial / r
    if (reg%radius - r < depth) then
      depth = reg%radius - r
      normal = radial(1:dim)
    end if
    if (reg%inner_radius > 0.0_dp .and. r - reg%inner_radius < depth) then
      depth = r - reg%inner_radius
      normal = -radial(1:dim)
    end if
  end subroutine shape_face

  !> The boxes of a and b overlap with a positive volume.
  pure logical function boxes_meet(dim, a, b)
    integer, intent(in) :: dim
    type(region_spec), intent(in) :: a, b
    boxes_meet = all(min(a%hi(1:dim), b%hi(1:dim)) > max(a%lo(1:dim), b%lo(1:dim)))
  end function boxes_meet

  !> The shapes of a and b overlap by more than a tolerance of round-off
  !> (1e-9 of the smaller volume): shapes that touch do not meet.
  pure logical function shapes_meet(dim, a, b)
    integer, intent(in) :: dim
    type(region_spec), intent(in) :: a, b
    real(dp) :: v
    shapes_meet = .false.
    if (.not. boxes_meet(dim, a, b)) return
    v = common_volume(dim, 2, [a, b])
    shapes_meet = v > 1.0e-9_dp * min(shape_volume(dim, a), shape_volume(dim, b))
  end function shapes_meet

  ! ------------------------------------------------------------------ cuts and counts

  !> The later regions with cut = T whose boxes overlap region r's: the only
  !> ones that can take its points.
  pure subroutine region_cutters(dim, nreg, regions, r, ncut, cutters)
    integer, intent(in) :: dim, nreg, r
    type(region_spec), intent(in) :: regions(nreg)
    integer, intent(out) :: ncut, cutters(nreg)
    integer :: s
    ncut = 0
    cutters = 0
    do s = r + 1, nreg
      if (.not. regions(s)%cut) cycle
      if (.not. boxes_meet(dim, regions(r), regions(s))) cycle
      ncut = ncut + 1
      cutters(ncut) = s
    end do
  end subroutine region_cutters

  !> Region r keeps its lattice point p: inside its shape and in no cutter's.
  pure logical function keeps_point(dim, nreg, regions, r, ncut, cutters, p) result(keep)
    integer, intent(in) :: dim, nreg, r, ncut, cutters(nreg)
    type(region_spec), intent(in) :: regions(nreg)
    real(dp), intent(in) :: p(dim)
    integer :: j
    keep = in_shape(dim, regions(r), p)
    if (.not. keep) return
    do j = 1, ncut
      if (in_shape(dim, regions(cutters(j)), p)) then
        keep = .false.
        return
      end if
    end do
  end function keeps_point

  !> The number of particles region r holds (the same test as the fill).
  pure integer(i8) function kept_count(dim, nreg, regions, r) result(n)
    integer, intent(in) :: dim, nreg, r
    type(region_spec), intent(in) :: regions(nreg)
    integer :: nk(3), i1, i2, i3, ncut, cutters(nreg)
    real(dp) :: pos(3)
    call lattice_cells(dim, regions(r), nk)
    call region_cutters(dim, nreg, regions, r, ncut, cutters)
    if (regions(r)%shape == shape_box .and. ncut == 0) then
      ! every cell centre lies inside its own box
      n = int(nk(1), i8) * nk(2) * nk(3)
      return
    end if
    n = 0
    do i3 = 1, nk(3)
      do i2 = 1, nk(2)
        do i1 = 1, nk(1)
          pos = lattice_point(dim, regions(r), nk, i1, i2, i3)
          if (keeps_point(dim, nreg, regions, r, ncut, cutters, pos(1:dim))) n = n + 1
        end do
      end do
    end do
  end function kept_count

  ! ------------------------------------------------------------------ volumes

  pure real(dp) function shape_volume(dim, reg) result(v)
    integer, intent(in) :: dim
    type(region_spec), intent(in) :: reg
    v = common_volume(dim, 1, [reg])
  end function shape_volume

  !> Net volume of region r: its shape less the union of its cutters, by
  !> inclusion-exclusion (a subset whose shapes do not meet adds nothing, nor
  !> does any larger one, so separate cutters cost one term each). terms: how
  !> many were taken; above max_cut_terms the result is not complete and the
  !> deck is refused.
  pure subroutine net_volume(dim, nreg, regions, r, volume, terms)
    integer, intent(in) :: dim, nreg, r
    type(region_spec), intent(in) :: regions(nreg)
    real(dp), intent(out) :: volume
    integer, intent(out) :: terms
    integer :: ncut, cutters(nreg)
    type(region_spec) :: chosen(nreg)
    call region_cutters(dim, nreg, regions, r, ncut, cutters)
    chosen(1) = regions(r)
    volume = common_volume(dim, 1, chosen(1:1))
    terms = 1
    if (ncut > 0) call subtract_cuts(dim, nreg, regions, ncut, cutters, chosen, 1, 1, -1.0_dp, volume, terms)
  end subroutine net_volume

  !> Add sign * |chosen(1:m) and cutter j| to volume for every cutter j >= next
  !> whose shape meets them, and the terms that extend it.
  pure recursive subroutine subtract_cuts(dim, nreg, regions, ncut, cutters, chosen, m, next, sign, volume, terms)
    integer, intent(in) :: dim, nreg, ncut, cutters(nreg), m, next
    type(region_spec), intent(in) :: regions(nreg)
    type(region_spec), intent(inout) :: chosen(nreg)
    real(dp), intent(in) :: sign
    real(dp), intent(inout) :: volume
    integer, intent(inout) :: terms
    integer :: j
    real(dp) :: v
    do j = next, ncut
      if (terms > max_cut_terms) return
      chosen(m + 1) = regions(cutters(j))
      v = common_volume(dim, m + 1, chosen(1:m + 1))
      terms = terms + 1
      if (v <= 0.0_dp) cycle
      volume = volume + sign * v
      call subtract_cuts(dim, nreg, regions, ncut, cutters, chosen, m + 1, j + 1, -sign, volume, terms)
    end do
  end subroutine subtract_cuts

  !> Volume of the intersection of the shapes.
  pure real(dp) function common_volume(dim, m, shapes) result(v)
    integer, intent(in) :: dim, m
    type(region_spec), intent(in) :: shapes(m)
    real(dp) :: lo(3), hi(3), ri, ro, cx(m), cy(m), rin(m), rout(m)
    integer :: a, k, ncyl
    logical :: coaxial
    lo = shapes(1)%lo
    hi = shapes(1)%hi
    do k = 2, m
      lo = max(lo, shapes(k)%lo)
      hi = min(hi, shapes(k)%hi)
    end do
    v = 0.0_dp
    if (any(hi(1:dim) <= lo(1:dim))) return
    ncyl = 0
    coaxial = .true.
    ri = 0.0_dp
    ro = huge(1.0_dp)
    do k = 1, m
      if (shapes(k)%shape /= shape_cylinder) cycle
      ncyl = ncyl + 1
      cx(ncyl) = shapes(k)%centre(1)
      cy(ncyl) = shapes(k)%centre(2)
      rin(ncyl) = shapes(k)%inner_radius
      rout(ncyl) = shapes(k)%radius
      if (cx(ncyl) /= cx(1) .or. cy(ncyl) /= cy(1)) coaxial = .false.
      ri = max(ri, rin(ncyl))
      ro = min(ro, rout(ncyl))
    end do
    if (ncyl == 0 .or. dim < 3) then
      v = 1.0_dp
      do a = 1, dim
        v = v * (hi(a) - lo(a))
      end do
    else if (coaxial) then
      if (ro <= ri) return
      v = (hi(3) - lo(3)) * annulus_rect_area(lo(1) - cx(1), hi(1) - cx(1), lo(2) - cy(1), hi(2) - cy(1), ri, ro)
    else
      v = (hi(3) - lo(3)) * section_area(lo(1), hi(1), lo(2), hi(2), ncyl, cx(1:ncyl), cy(1:ncyl), &
                                         rin(1:ncyl), rout(1:ncyl))
    end if
  end function common_volume

  !> Area of the rectangle [x0, x1] x [y0, y1] inside the annulus ri <= r < ro
  !> centred at the origin, in closed form.
  pure real(dp) function annulus_rect_area(x0, x1, y0, y1, ri, ro) result(area)
    real(dp), intent(in) :: x0, x1, y0, y1, ri, ro
    area = disc_rect_area(x0, x1, y0, y1, ro)
    if (ri > 0.0_dp) area = area - disc_rect_area(x0, x1, y0, y1, ri)
    area = max(area, 0.0_dp)
  end function annulus_rect_area

  !> Area of the rectangle [x0, x1] x [y0, y1] inside the disc of radius rr
  !> centred at the origin: the integral over x of the chord's part inside
  !> [y0, y1], split where the circle crosses y = y0 and y = y1. On each piece
  !> each end of the chord is either an edge (a constant) or the circle
  !> (+-s, s = sqrt(rr^2 - x^2), whose integral is known), so each piece is exact.
  pure real(dp) function disc_rect_area(x0, x1, y0, y1, rr) result(area)
    real(dp), intent(in) :: x0, x1, y0, y1, rr
    real(dp) :: a, b, cuts(6), u, w, mid, s, q, y
    integer :: ncut, k, e
    area = 0.0_dp
    a = max(x0, -rr)
    b = min(x1, rr)
    if (b <= a .or. y1 <= y0) return
    ncut = 2
    cuts(1) = a
    cuts(2) = b
    do e = 1, 2
      y = merge(y0, y1, e == 1)
      if (abs(y) >= rr) cycle
      q = sqrt(rr * rr - y * y)
      call add_inside(q, a, b, ncut, cuts)
      call add_inside(-q, a, b, ncut, cuts)
    end do
    call sort(cuts(1:ncut))
    do k = 1, ncut - 1
      u = cuts(k)
      w = cuts(k + 1)
      if (w <= u) cycle
      mid = 0.5_dp * (u + w)
      s = sqrt(max(rr * rr - mid * mid, 0.0_dp))
      if (min(y1, s) <= max(y0, -s)) cycle
      if (y1 < s) then
        area = area + y1 * (w - u)
      else
        area = area + (chord_integral(w, rr) - chord_integral(u, rr))
      end if
      if (y0 > -s) then
        area = area - y0 * (w - u)
      else
        area = area + (chord_integral(w, rr) - chord_integral(u, rr))
      end if
    end do
  end function disc_rect_area

  !> The integral of sqrt(rr^2 - x^2) from 0 to x, |x| <= rr.
  pure real(dp) function chord_integral(x, rr) result(f)
    real(dp), intent(in) :: x, rr
    f = 0.5_dp * (x * sqrt(max(rr * rr - x * x, 0.0_dp)) + rr * rr * asin(max(-1.0_dp, min(1.0_dp, x / rr))))
  end function chord_integral

  !> Append x to the list when it lies strictly between a and b.
  pure subroutine add_inside(x, a, b, n, list)
    real(dp), intent(in) :: x, a, b
    integer, intent(inout) :: n
    real(dp), intent(inout) :: list(:)
    if (x > a .and. x < b) then
      n = n + 1
      list(n) = x
    end if
  end subroutine add_inside

  !> Area of the rectangle [x0, x1] x [y0, y1] inside every annulus k (centre
  !> (cx, cy), rin <= r < rout) when they are not coaxial: the length of the
  !> vertical section integrated over x by Gauss-Legendre on each piece
  !> between kinks (circle extremes, circles crossing the edges or each other),
  !> mapped by x = u + (w - u)(1 - cos theta)/2 so that the square-root ends of
  !> each piece become smooth.
  pure real(dp) function section_area(x0, x1, y0, y1, m, cx, cy, rin, rout) result(area)
    real(dp), intent(in) :: x0, x1, y0, y1
    integer, intent(in) :: m
    real(dp), intent(in) :: cx(m), cy(m), rin(m), rout(m)
    real(dp) :: kinks(2 + 8 * m + 8 * m * m), t(gauss_n), wt(gauss_n), u, w, x, theta, piece
    real(dp) :: ra, rb, q, d, aa, hh, px, y
    integer :: nk, k, j, i, ia, ib, e
    nk = 2
    kinks(1) = x0
    kinks(2) = x1
    do k = 1, m
      do ia = 1, 2
        ra = merge(rout(k), rin(k), ia == 1)
        if (ra <= 0.0_dp) cycle
        call add_inside(cx(k) - ra, x0, x1, nk, kinks)
        call add_inside(cx(k) + ra, x0, x1, nk, kinks)
        do e = 1, 2
          ! where the circle crosses the edges y = y0, y = y1
          y = merge(y0, y1, e == 1)
          if (abs(y - cy(k)) >= ra) cycle
          q = sqrt(ra * ra - (y - cy(k))**2)
          call add_inside(cx(k) - q, x0, x1, nk, kinks)
          call add_inside(cx(k) + q, x0, x1, nk, kinks)
        end do
      end do
    end do
    ! where two circles cross
    do k = 1, m
      do j = k + 1, m
        d = sqrt((cx(j) - cx(k))**2 + (cy(j) - cy(k))**2)
        do ia = 1, 2
          ra = merge(rout(k), rin(k), ia == 1)
          do ib = 1, 2
            rb = merge(rout(j), rin(j), ib == 1)
            if (ra <= 0.0_dp .or. rb <= 0.0_dp) cycle
            if (d <= 0.0_dp .or. d >= ra + rb .or. d <= abs(ra - rb)) cycle
            aa = (ra * ra - rb * rb + d * d) / (2.0_dp * d)
            hh = sqrt(max(ra * ra - aa * aa, 0.0_dp))
            px = cx(k) + aa * (cx(j) - cx(k)) / d
            call add_inside(px + hh * (cy(j) - cy(k)) / d, x0, x1, nk, kinks)
            call add_inside(px - hh * (cy(j) - cy(k)) / d, x0, x1, nk, kinks)
          end do
        end do
      end do
    end do
    call sort(kinks(1:nk))
    call gauss_legendre(t, wt)
    area = 0.0_dp
    do k = 1, nk - 1
      u = kinks(k)
      w = kinks(k + 1)
      if (w <= u) cycle
      piece = 0.0_dp
      do i = 1, gauss_n
        theta = 0.5_dp * pi * (t(i) + 1.0_dp)
        x = u + 0.5_dp * (w - u) * (1.0_dp - cos(theta))
        piece = piece + wt(i) * section_length(x, y0, y1, m, cx, cy, rin, rout) * sin(theta)
      end do
      ! dx = (w - u)/2 sin(theta) dtheta, dtheta = pi/2 dt
      area = area + piece * 0.25_dp * pi * (w - u)
    end do
  end function section_area

  !> Length of the vertical section at x: [y0, y1] inside every annulus.
  pure real(dp) function section_length(x, y0, y1, m, cx, cy, rin, rout) result(length)
    real(dp), intent(in) :: x, y0, y1
    integer, intent(in) :: m
    real(dp), intent(in) :: cx(m), cy(m), rin(m), rout(m)
    real(dp) :: lo_y(m + 1), hi_y(m + 1), nlo(m + 1), nhi(m + 1), so, si, dx
    integer :: n, nn, k, i
    length = 0.0_dp
    n = 1
    lo_y(1) = y0
    hi_y(1) = y1
    do k = 1, m
      dx = x - cx(k)
      if (abs(dx) >= rout(k)) return
      so = sqrt(rout(k)**2 - dx * dx)
      lo_y(1:n) = max(lo_y(1:n), cy(k) - so)
      hi_y(1:n) = min(hi_y(1:n), cy(k) + so)
      if (abs(dx) < rin(k)) then
        ! take the hole (cy - si, cy + si) out of each interval: each may split in two
        si = sqrt(rin(k)**2 - dx * dx)
        nn = 0
        do i = 1, n
          if (min(hi_y(i), cy(k) - si) > lo_y(i)) then
            nn = nn + 1
            nlo(nn) = lo_y(i)
            nhi(nn) = min(hi_y(i), cy(k) - si)
          end if
          if (hi_y(i) > max(lo_y(i), cy(k) + si)) then
            nn = nn + 1
            nlo(nn) = max(lo_y(i), cy(k) + si)
            nhi(nn) = hi_y(i)
          end if
        end do
        n = nn
        lo_y(1:n) = nlo(1:n)
        hi_y(1:n) = nhi(1:n)
      end if
    end do
    do i = 1, n
      length = length + max(0.0_dp, hi_y(i) - lo_y(i))
    end do
  end function section_length

  !> Nodes and weights of Gauss-Legendre quadrature on (-1, 1), by Newton's method.
  pure subroutine gauss_legendre(t, w)
    real(dp), intent(out) :: t(gauss_n), w(gauss_n)
    integer :: i, k, it
    real(dp) :: x, p0, p1, p2, dp1
    do i = 1, gauss_n
      x = cos(pi * (i - 0.25_dp) / (gauss_n + 0.5_dp))
      do it = 1, 100
        p0 = 1.0_dp
        p1 = x
        do k = 2, gauss_n
          p2 = ((2 * k - 1) * x * p1 - (k - 1) * p0) / k
          p0 = p1
          p1 = p2
        end do
        dp1 = gauss_n * (x * p1 - p0) / (x * x - 1.0_dp)
        if (abs(p1 / dp1) < 4.0_dp * epsilon(1.0_dp)) exit
        x = x - p1 / dp1
      end do
      t(i) = x
      w(i) = 2.0_dp / ((1.0_dp - x * x) * dp1 * dp1)
    end do
  end subroutine gauss_legendre

  !> Insertion sort of a few numbers.
  pure subroutine sort(x)
    real(dp), intent(inout) :: x(:)
    integer :: i, j
    real(dp) :: key
    do i = 2, size(x)
      key = x(i)
      j = i - 1
      do while (j >= 1)
        if (x(j) <= key) exit
        x(j + 1) = x(j)
        j = j - 1
      end do
      x(j + 1) = key
    end do
  end subroutine sort

end module sph_region
