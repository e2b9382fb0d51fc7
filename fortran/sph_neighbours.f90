!> Cell-linked list with particles reordered by cell, and the per-particle
!> neighbour list (compressed rows) that every rate pass reuses.
!>
!> Pairs are those with r < grow * (h_i + h_j) = grow * 2 h_ij, symmetric in i, j.
!> Each particle searches as many cells as its own reach grow (h_i + h_max)
!> needs, shortened to grow (h_i + the largest h of the cells within that reach)
!> while that needs fewer cells (cell_hnear), and skips the cells whose largest h
!> cannot make a pair, so the search is exact for any variation of h and the cell
!> size is only a speed choice.
!> Periodic axes use the minimum-image convention, which needs the support to be
!> shorter than half the box.
module sph_neighbours
  use sph_kinds, only: dp, ip, i8
  implicit none
  private
  public :: neighbour_list, neighbours_sort, neighbours_keep_order, neighbours_build, neighbours_free
  public :: min_image, neighbours_bytes, expected_neighbours, list_room

  type :: neighbour_list
    integer :: dim = 0
    integer :: ncell(3) = 1
    integer :: ncells = 0
    real(dp) :: lo(3) = 0.0_dp
    real(dp) :: csize(3) = 1.0_dp
    real(dp) :: lper(3) = 0.0_dp          !< box length on periodic axes, 0 elsewhere
    real(dp) :: grow = 1.0_dp             !< radius factor the cell size was laid for
    integer(ip), allocatable :: cell_of(:)    !< cell of each (sorted) particle, 1-based
    integer(ip), allocatable :: cell_start(:) !< first particle of each cell, ncells+1
    real(dp), allocatable :: cell_hmax(:)     !< largest h in each cell (for pruning)
    !> cell_hnear(c, k): the largest h in the cells within k cells of c along every axis
    !> (k = 1 to the levels the last build made; k = 0 is the scratch of the filter that
    !> makes them); a particle's scan reaches only as far as these allow
    real(dp), allocatable :: cell_hnear(:, :)
    integer(ip), allocatable :: perm(:)       !< sorted index -> previous index
    !> the particles of the cells and each particle's cell, in the particles' own order:
    !> after neighbours_sort the caller reorders its arrays by perm, and member is the identity
    !> and pcell the sorted cell_of; neighbours_keep_order instead leaves the arrays as they
    !> are, and member lists the particles of cell c at cell_start(c):cell_start(c+1)-1
    integer(ip), allocatable :: member(:)
    integer(ip), allocatable :: pcell(:)
    !> the cells' particles' positions and h in cell order, each axis contiguous
    !> (xs(k, a) = x(a, member(k))): the scan reads them without an indirection,
    !> in loops the compiler vectorises
    real(dp), allocatable :: xs(:, :)
    real(dp), allocatable :: hs(:)
    integer(i8), allocatable :: start(:)      !< row starts of the list, n+1
    integer(ip), allocatable :: list(:)       !< neighbour indices
    integer(i8) :: npairs = 0
    integer :: max_count = 0                  !< largest neighbour count of a particle
    integer :: nrows = 0                      !< particles given a row (computed this step)
  end type neighbour_list

  !> the list is allocated with room for an eighth more pairs than it was sized for
  integer, parameter :: list_slack = 8
  !> the most levels of cell_hnear a build makes (a scan reaching farther keeps the global
  !> reach): with cells of at least h_max/2 a reach of 2 h_max spans 4 cells
  integer, parameter :: max_near_levels = 4

contains

  !> Minimum-image displacement on the periodic axes (lper > 0). Positions are
  !> kept inside the box, so |d| < lper and one shift suffices (and avoids the
  !> libm call of anint in the innermost loop).
  pure subroutine min_image(dim, lper, d)
    integer, intent(in) :: dim
    real(dp), intent(in) :: lper(3)
    real(dp), intent(inout) :: d(dim)
    integer :: a
    do a = 1, dim
      if (lper(a) > 0.0_dp) then
        if (d(a) > 0.5_dp * lper(a)) then
          d(a) = d(a) - lper(a)
        else if (d(a) < -0.5_dp * lper(a)) then
          d(a) = d(a) + lper(a)
        end if
      end if
    end do
  end subroutine min_image

  !> keep(k) = 1 where candidate k of a cell makes a pair with the particle at xi of
  !> smoothing length h_i (r < grow (h_i + h_k)), else 0; the axes past the scene's
  !> dim hold 0 in xi and xs, and adding their 0 changes no sum. A plain loop with
  !> explicit shapes, no branch and no indirection: the compiler vectorises it.
  pure subroutine cell_pair_mask(nk, xi, h_i, grow, xs1, xs2, xs3, hs, keep)
    integer, intent(in) :: nk
    real(dp), intent(in) :: xi(3), h_i, grow, xs1(nk), xs2(nk), xs3(nk), hs(nk)
    real(dp), intent(out) :: keep(nk)       !< real: GCC 12 vectorises a select of doubles, not of integers
    integer :: k
    real(dp) :: r2, rad
    do k = 1, nk
      r2 = (xi(1) - xs1(k))**2 + (xi(2) - xs2(k))**2 + (xi(3) - xs3(k))**2
      rad = grow * (h_i + hs(k))
      keep(k) = merge(1.0_dp, 0.0_dp, r2 < rad * rad)
    end do
  end subroutine cell_pair_mask

  !> Lay the cell grid over the particles and compute the counting-sort
  !> permutation nl%perm (new index -> old index). The caller reorders its
  !> arrays by it before calling neighbours_build.
  !>
  !> Cells of 2 h_min (but at least h_max/2, and no more than about two per
  !> particle, so far-flung particles cannot exhaust memory) keep the candidates
  !> of small-h particles close to their true neighbours when h varies.
  !> grow: the h later passed to neighbours_build may exceed this h by that factor.
  !> status: 0 ok, 1 support too long for a periodic box, 2 non-finite position or h.
  !> park: particles taken out of the computation (a removed wall): they sort
  !> into a cell past the grid, which no search visits, so they have no
  !> neighbours and are nobody's neighbour.
  subroutine neighbours_sort(nl, dim, n, x, h, periodic, box_lo, box_hi, grow, nthreads, status, park)
    type(neighbour_list), intent(inout) :: nl
    integer, intent(in) :: dim, n
    real(dp), intent(in) :: x(dim, n), h(n)
    logical, intent(in) :: periodic(3)
    real(dp), intent(in) :: box_lo(3), box_hi(3), grow
    integer, intent(in) :: nthreads
    integer, intent(out) :: status
    logical, intent(in), optional :: park(n)
    real(dp) :: csize, hmin, hmax, xmin(3), span(3), ncell_total, lo3(3), hi3(3)
    integer :: a, i, c, idx(3)
    integer(ip), allocatable :: counts(:)
    integer(ip), allocatable :: old_cell(:)
    logical, allocatable :: live(:)

    status = 0
    nl%dim = dim
    nl%grow = grow
    allocate (live(n))
    live = .true.
    if (present(park)) live = .not. park
    if (.not. any(live)) live = .true.
    ! the extremes of h and of the positions in one parallel sweep (as maxval and minval
    ! would give them: a NaN is passed over; a min or a max is the same on any threads)
    hmax = -huge(1.0_dp)
    hmin = huge(1.0_dp)
    lo3 = huge(1.0_dp)
    hi3 = -huge(1.0_dp)
    !$omp parallel do num_threads(nthreads) schedule(static) private(a) &
    !$omp reduction(max:hmax, hi3) reduction(min:hmin, lo3)
    do i = 1, n
      if (.not. live(i)) cycle
      if (h(i) > hmax) hmax = h(i)
      if (h(i) < hmin) hmin = h(i)
      do a = 1, dim
        if (x(a, i) < lo3(a)) lo3(a) = x(a, i)
        if (x(a, i) > hi3(a)) hi3(a) = x(a, i)
      end do
    end do
    !$omp end parallel do
    if (.not. (hmin > 0.0_dp) .or. .not. (hmax < huge(1.0_dp)) .or. hmax < hmin) then
      status = 2
      return
    end if
    nl%lper = 0.0_dp
    xmin = 0.0_dp
    span = 0.0_dp
    do a = 1, dim
      if (periodic(a)) then
        span(a) = box_hi(a) - box_lo(a)
        xmin(a) = box_lo(a)
        if (2.0_dp * grow * hmax >= 0.5_dp * span(a)) then
          status = 1
          return
        end if
        nl%lper(a) = span(a)
      else
        xmin(a) = lo3(a)
        span(a) = hi3(a) - xmin(a)
        if (.not. (span(a) >= 0.0_dp .and. span(a) < huge(1.0_dp))) then
          status = 2
          return
        end if
      end if
    end do
    csize = grow * max(2.0_dp * hmin, 0.5_dp * hmax)
    do
      ncell_total = 1.0_dp
      do a = 1, dim
        ncell_total = ncell_total * (aint(span(a) / csize) + 1.0_dp)
      end do
      if (ncell_total <= 2.0_dp * n + 64.0_dp) exit
      csize = csize * 1.5_dp
    end do
    nl%ncell = 1
    nl%lo = 0.0_dp
    nl%csize = 1.0_dp
    do a = 1, dim
      nl%lo(a) = xmin(a)
      if (periodic(a)) then
        nl%ncell(a) = max(1, int(span(a) / csize))
        nl%csize(a) = span(a) / nl%ncell(a)
      else
        nl%ncell(a) = int(span(a) / csize) + 1
        nl%csize(a) = csize
      end if
    end do
    nl%ncells = product(nl%ncell)

    if (allocated(nl%cell_of)) then
      if (size(nl%cell_of) /= n) deallocate (nl%cell_of, nl%perm, nl%member, nl%pcell)
    end if
    if (.not. allocated(nl%cell_of)) allocate (nl%cell_of(n), nl%perm(n), nl%member(n), nl%pcell(n))
    if (allocated(nl%cell_start)) then
      if (size(nl%cell_start) /= nl%ncells + 2) deallocate (nl%cell_start, nl%cell_hmax)
    end if
    if (.not. allocated(nl%cell_start)) allocate (nl%cell_start(nl%ncells + 2), nl%cell_hmax(nl%ncells))
    allocate (old_cell(n), counts(nl%ncells + 2))

    !$omp parallel do num_threads(nthreads) schedule(static) private(a, idx)
    do i = 1, n
      idx = 0
      do a = 1, dim
        idx(a) = floor((x(a, i) - nl%lo(a)) / nl%csize(a))
        if (nl%lper(a) > 0.0_dp) then
          idx(a) = modulo(idx(a), nl%ncell(a))
        else
          idx(a) = min(max(idx(a), 0), nl%ncell(a) - 1)
        end if
      end do
      old_cell(i) = 1 + idx(1) + nl%ncell(1) * (idx(2) + nl%ncell(2) * idx(3))
      if (.not. live(i)) old_cell(i) = nl%ncells + 1
    end do
    !$omp end parallel do

    ! stable counting sort: particles keep their relative order inside a cell
    counts = 0
    do i = 1, n
      counts(old_cell(i) + 1) = counts(old_cell(i) + 1) + 1
    end do
    counts(1) = 1
    do c = 2, nl%ncells + 2
      counts(c) = counts(c) + counts(c - 1)
    end do
    nl%cell_start = counts
    do i = 1, n
      c = old_cell(i)
      nl%perm(counts(c)) = i
      nl%cell_of(counts(c)) = c
      counts(c) = counts(c) + 1
    end do
    ! (the caller reorders its arrays by perm: then the cells hold consecutive particles)
    !$omp parallel do num_threads(nthreads) schedule(static)
    do i = 1, n
      nl%member(i) = i
      nl%pcell(i) = nl%cell_of(i)
    end do
    !$omp end parallel do
  end subroutine neighbours_sort

  !> After neighbours_sort, for a caller that does not reorder its arrays this step:
  !> the cells list the particles where they are (member = perm) and each particle
  !> keeps its cell (pcell). The list neighbours_build makes then names the same
  !> pairs in another order, so the sums over them differ by round-off only.
  subroutine neighbours_keep_order(nl, n, nthreads)
    type(neighbour_list), intent(inout) :: nl
    integer, intent(in) :: n, nthreads
    integer :: k
    !$omp parallel do num_threads(nthreads) schedule(static)
    do k = 1, n
      nl%member(k) = nl%perm(k)
      nl%pcell(nl%perm(k)) = nl%cell_of(k)
    end do
    !$omp end parallel do
  end subroutine neighbours_keep_order

  !> Build the neighbour rows (r < grow (h_i + h_j)) for particles sorted by
  !> neighbours_sort (and reordered by its perm, or left in place by
  !> neighbours_keep_order). The rows list neighbours in a fixed cell order, so they
  !> do not depend on the thread count. rowless(i): i is found as a neighbour but
  !> needs no row of its own (a mirror image, whose state is its source's).
  subroutine neighbours_build(nl, dim, n, x, h, grow, nthreads, rowless)
    integer, intent(in) :: dim
    logical, parameter :: dim_is_fixed = .false.
    include 'sph_neighbours_build_body.f90'
  end subroutine neighbours_build

  !> neighbours_build for dim = 3, the constant the compiler unrolls the axis loops for.
  recursive subroutine neighbours_build_3d(nl, n, x, h, grow, nthreads, rowless)
    integer, parameter :: dim = 3
    logical, parameter :: dim_is_fixed = .true.
    include 'sph_neighbours_build_body.f90'
  end subroutine neighbours_build_3d

  !> neighbours_build for dim = 2 (plane strain), the constant the compiler unrolls the axis loops for.
  recursive subroutine neighbours_build_2d(nl, n, x, h, grow, nthreads, rowless)
    integer, parameter :: dim = 2
    logical, parameter :: dim_is_fixed = .true.
    include 'sph_neighbours_build_body.f90'
  end subroutine neighbours_build_2d

  !> Neighbours of a particle inside a lattice of spacing dx with h = h_over_dx dx:
  !> the lattice points closer than the support 2h, less the particle itself.
  pure real(dp) function expected_neighbours(dim, h_over_dx) result(nb)
    integer, intent(in) :: dim
    real(dp), intent(in) :: h_over_dx
    real(dp), parameter :: pi = 3.14159265358979323846_dp
    real(dp) :: r
    r = 2.0_dp * h_over_dx
    select case (dim)
    case (1)
      nb = 2.0_dp * r
    case (2)
      nb = pi * r**2
    case default
      nb = 4.0_dp / 3.0_dp * pi * r**3
    end select
    nb = max(nb - 1.0_dp, 0.0_dp)
  end function expected_neighbours

  !> The length the list is allocated with for npairs pairs: an eighth more, so that a
  !> list rebuilt every step is reallocated only when its pairs grow past that.
  pure integer(i8) function list_room(npairs) result(room)
    integer(i8), intent(in) :: npairs
    room = npairs + npairs / list_slack + 1024
  end function list_room

  !> Peak bytes per particle of the neighbour search with `neighbours` per
  !> particle and `per_cell` particles per cell, from the arrays it allocates
  !> (keep in step with neighbours_sort and neighbours_build): the list with its
  !> eighth of slack (the build writes the rows into it directly; its buffers hold
  !> one round of chunks, not a particle's worth each); cell_of, perm, member, pcell,
  !> the sort's old_cell and live; start; per cell cell_start, cell_hmax, the sort's
  !> counts, and at most max_near_levels levels of cell_hnear with their scratch.
  pure real(dp) function neighbours_bytes(neighbours, per_cell) result(bytes)
    real(dp), intent(in) :: neighbours, per_cell
    integer, parameter :: ib = storage_size(1_ip) / 8, lb = storage_size(1_i8) / 8, rb = storage_size(1.0_dp) / 8
    bytes = (1.0_dp + 1.0_dp / list_slack) * ib * neighbours + real(6 * ib + lb + 4 * rb, dp) &
            + real(2 * ib + (2 + max_near_levels) * rb, dp) / max(per_cell, 1.0_dp)
  end function neighbours_bytes

  subroutine neighbours_free(nl)
    type(neighbour_list), intent(inout) :: nl
    if (allocated(nl%cell_of)) deallocate (nl%cell_of)
    if (allocated(nl%cell_start)) deallocate (nl%cell_start)
    if (allocated(nl%cell_hmax)) deallocate (nl%cell_hmax)
    if (allocated(nl%cell_hnear)) deallocate (nl%cell_hnear)
    if (allocated(nl%perm)) deallocate (nl%perm)
    if (allocated(nl%member)) deallocate (nl%member)
    if (allocated(nl%pcell)) deallocate (nl%pcell)
    if (allocated(nl%start)) deallocate (nl%start)
    if (allocated(nl%list)) deallocate (nl%list)
    if (allocated(nl%xs)) deallocate (nl%xs)
    if (allocated(nl%hs)) deallocate (nl%hs)
    nl%npairs = 0
  end subroutine neighbours_free

end module sph_neighbours
