!> Cell-linked list with particles reordered by cell, and the per-particle
!> neighbour list (compressed rows) that every rate pass reuses.
!>
!> Pairs are those with r < grow * (h_i + h_j) = grow * 2 h_ij, symmetric in i, j.
!> The cell size is the largest such radius, so all neighbours sit in the 3**dim
!> surrounding cells. Periodic axes use the minimum-image convention, which needs
!> the support to be shorter than half the box.
module sph_neighbours
  use sph_kinds, only: dp, ip, i8
  implicit none
  private
  public :: neighbour_list, neighbours_sort, neighbours_build, neighbours_free
  public :: min_image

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
    integer(ip), allocatable :: perm(:)       !< sorted index -> previous index
    integer(i8), allocatable :: start(:)      !< row starts of the list, n+1
    integer(ip), allocatable :: list(:)       !< neighbour indices
    integer(i8) :: npairs = 0
    integer :: max_count = 0                  !< largest neighbour count of a particle
  end type neighbour_list

contains

  !> Minimum-image displacement on the periodic axes (lper > 0).
  pure subroutine min_image(dim, lper, d)
    integer, intent(in) :: dim
    real(dp), intent(in) :: lper(3)
    real(dp), intent(inout) :: d(dim)
    integer :: a
    do a = 1, dim
      if (lper(a) > 0.0_dp) d(a) = d(a) - lper(a) * anint(d(a) / lper(a))
    end do
  end subroutine min_image

  !> Lay the cell grid over the particles and compute the counting-sort
  !> permutation nl%perm (new index -> old index). The caller reorders its
  !> arrays by it before calling neighbours_build.
  !> status: 0 ok, 1 support too long for a periodic box, 2 non-finite position.
  subroutine neighbours_sort(nl, dim, n, x, h, periodic, box_lo, box_hi, grow, nthreads, status)
    type(neighbour_list), intent(inout) :: nl
    integer, intent(in) :: dim, n
    real(dp), intent(in) :: x(dim, n), h(n)
    logical, intent(in) :: periodic(3)
    real(dp), intent(in) :: box_lo(3), box_hi(3), grow
    integer, intent(in) :: nthreads
    integer, intent(out) :: status
    real(dp) :: radius, xmin(3), xmax(3), span
    integer :: a, i, c, idx(3)
    integer(ip), allocatable :: counts(:)
    integer(ip), allocatable :: old_cell(:)

    status = 0
    nl%dim = dim
    nl%grow = grow
    radius = 2.0_dp * grow * maxval(h)
    if (.not. (radius > 0.0_dp) .or. radius > huge(1.0_dp)) then
      status = 2
      return
    end if
    nl%ncell = 1
    nl%lo = 0.0_dp
    nl%csize = 1.0_dp
    nl%lper = 0.0_dp
    do a = 1, dim
      if (periodic(a)) then
        span = box_hi(a) - box_lo(a)
        if (radius >= 0.5_dp * span) then
          status = 1
          return
        end if
        nl%lo(a) = box_lo(a)
        nl%ncell(a) = max(1, int(span / radius))
        nl%csize(a) = span / nl%ncell(a)
        nl%lper(a) = span
      else
        xmin(a) = minval(x(a, :))
        xmax(a) = maxval(x(a, :))
        if (.not. (xmax(a) - xmin(a) >= 0.0_dp) .or. xmax(a) - xmin(a) > huge(1.0_dp)) then
          status = 2
          return
        end if
        nl%lo(a) = xmin(a)
        ! cap the grid so a few far-flung particles cannot blow up memory
        nl%ncell(a) = max(1, min(int((xmax(a) - xmin(a)) / radius) + 1, 1 + 4 * n))
        nl%csize(a) = max(radius, (xmax(a) - xmin(a)) / nl%ncell(a) * (1.0_dp + 1.0e-12_dp))
      end if
    end do
    nl%ncells = product(nl%ncell)

    if (allocated(nl%cell_of)) then
      if (size(nl%cell_of) /= n) deallocate (nl%cell_of, nl%perm)
    end if
    if (.not. allocated(nl%cell_of)) allocate (nl%cell_of(n), nl%perm(n))
    if (allocated(nl%cell_start)) then
      if (size(nl%cell_start) /= nl%ncells + 1) deallocate (nl%cell_start)
    end if
    if (.not. allocated(nl%cell_start)) allocate (nl%cell_start(nl%ncells + 1))
    allocate (old_cell(n), counts(nl%ncells + 1))

    !$omp parallel do num_threads(nthreads) private(a, idx)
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
    end do
    !$omp end parallel do

    ! stable counting sort: particles keep their relative order inside a cell
    counts = 0
    do i = 1, n
      counts(old_cell(i) + 1) = counts(old_cell(i) + 1) + 1
    end do
    counts(1) = 1
    do c = 2, nl%ncells + 1
      counts(c) = counts(c) + counts(c - 1)
    end do
    nl%cell_start = counts
    do i = 1, n
      c = old_cell(i)
      nl%perm(counts(c)) = i
      nl%cell_of(counts(c)) = c
      counts(c) = counts(c) + 1
    end do
  end subroutine neighbours_sort

  !> Candidate cells along one axis around cell index c (0-based), deduplicated.
  pure subroutine axis_cells(c, ncell, periodic, cand, k)
    integer, intent(in) :: c, ncell
    logical, intent(in) :: periodic
    integer, intent(out) :: cand(3), k
    integer :: o, cc, m
    logical :: seen
    k = 0
    do o = -1, 1
      cc = c + o
      if (periodic) then
        cc = modulo(cc, ncell)
      else if (cc < 0 .or. cc >= ncell) then
        cycle
      end if
      seen = .false.
      do m = 1, k
        if (cand(m) == cc) seen = .true.
      end do
      if (.not. seen) then
        k = k + 1
        cand(k) = cc
      end if
    end do
  end subroutine axis_cells

  !> Build the neighbour rows (r < grow (h_i + h_j)) for particles already sorted
  !> by neighbours_sort, whose cell size must cover that radius.
  subroutine neighbours_build(nl, dim, n, x, h, grow, nthreads)
    type(neighbour_list), intent(inout) :: nl
    integer, intent(in) :: dim, n, nthreads
    real(dp), intent(in) :: x(dim, n), h(n), grow
    integer(ip), allocatable :: counts(:)
    integer :: i, k

    allocate (counts(n))
    !$omp parallel do num_threads(nthreads) schedule(static)
    do i = 1, n
      call scan_particle(i, .false., counts(i))
    end do
    !$omp end parallel do

    if (allocated(nl%start)) then
      if (size(nl%start) /= n + 1) deallocate (nl%start)
    end if
    if (.not. allocated(nl%start)) allocate (nl%start(n + 1))
    nl%start(1) = 1
    do i = 1, n
      nl%start(i + 1) = nl%start(i) + counts(i)
    end do
    nl%npairs = nl%start(n + 1) - 1
    nl%max_count = 0
    if (n > 0) nl%max_count = maxval(counts)
    if (allocated(nl%list)) then
      if (size(nl%list, kind=i8) < nl%npairs .or. size(nl%list, kind=i8) > 2 * nl%npairs + 1024) &
        deallocate (nl%list)
    end if
    if (.not. allocated(nl%list)) allocate (nl%list(max(nl%npairs + nl%npairs / 8, 1_i8)))

    !$omp parallel do num_threads(nthreads) schedule(static) private(k)
    do i = 1, n
      call scan_particle(i, .true., k)
    end do
    !$omp end parallel do

  contains

    !> Count (store = false) or store the neighbours of particle i.
    subroutine scan_particle(i, store, count)
      integer, intent(in) :: i
      logical, intent(in) :: store
      integer(ip), intent(out) :: count
      integer :: idx(3), cx(3), cy(3), cz(3), kx, ky, kz, ix, iy, iz, cell, j, a, rem
      integer(i8) :: pos
      real(dp) :: d(3), r2, rad

      rem = nl%cell_of(i) - 1
      idx(1) = mod(rem, nl%ncell(1))
      rem = rem / nl%ncell(1)
      idx(2) = mod(rem, nl%ncell(2))
      idx(3) = rem / nl%ncell(2)
      call axis_cells(idx(1), nl%ncell(1), nl%lper(1) > 0.0_dp, cx, kx)
      call axis_cells(idx(2), nl%ncell(2), nl%lper(2) > 0.0_dp, cy, ky)
      call axis_cells(idx(3), nl%ncell(3), nl%lper(3) > 0.0_dp, cz, kz)
      count = 0
      if (store) pos = nl%start(i)
      do iz = 1, kz
        do iy = 1, ky
          do ix = 1, kx
            cell = 1 + cx(ix) + nl%ncell(1) * (cy(iy) + nl%ncell(2) * cz(iz))
            do j = nl%cell_start(cell), nl%cell_start(cell + 1) - 1
              if (j == i) cycle
              d = 0.0_dp
              d(1:dim) = x(:, i) - x(:, j)
              call min_image(dim, nl%lper, d(1:dim))
              r2 = 0.0_dp
              do a = 1, dim
                r2 = r2 + d(a) * d(a)
              end do
              rad = grow * (h(i) + h(j))
              if (r2 < rad * rad) then
                count = count + 1
                if (store) then
                  nl%list(pos) = j
                  pos = pos + 1
                end if
              end if
            end do
          end do
        end do
      end do
    end subroutine scan_particle

  end subroutine neighbours_build

  subroutine neighbours_free(nl)
    type(neighbour_list), intent(inout) :: nl
    if (allocated(nl%cell_of)) deallocate (nl%cell_of)
    if (allocated(nl%cell_start)) deallocate (nl%cell_start)
    if (allocated(nl%perm)) deallocate (nl%perm)
    if (allocated(nl%start)) deallocate (nl%start)
    if (allocated(nl%list)) deallocate (nl%list)
    nl%npairs = 0
  end subroutine neighbours_free

end module sph_neighbours
