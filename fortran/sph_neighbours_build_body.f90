! The declarations and body of sph_neighbours's neighbours_build, included three times in
! sph_neighbours.f90: by neighbours_build, where dim is an argument, and by
! neighbours_build_3d and neighbours_build_2d, where it is the constant 3 or 2. With dim
! known the compiler unrolls every loop over the axes (and drops the copies of
! runtime-length sections); the results are bitwise the generic code's. Edit the pass here.
! Meson does not track Fortran include files: in a build directory of your own, touch
! sph_neighbours.f90 after editing this file (pip install . always builds afresh).
    type(neighbour_list), intent(inout) :: nl
    integer, intent(in) :: n, nthreads
    real(dp), intent(in) :: x(dim, n), h(n), grow
    logical, intent(in), optional :: rowless(n)
    !> particles a chunk, and chunks a round for each thread (a round's rows are buffered)
    integer, parameter :: chunk = 512, chunks_per_thread = 8
    integer(ip), allocatable :: buf(:)
    integer, allocatable :: mine(:)         !< the chunks a thread scanned this round
    integer(i8), allocatable :: mine_at(:)  !< where each begins in its buffer
    integer(i8) :: used, row0
    integer :: i, c, k, m, nmine, round, nchunks, per_round, i0, i1
    logical :: overflow
    real(dp) :: hmax
    logical :: periodic_any   !< any periodic axis: else the candidates skip min_image's tests
    !> each scan reaches grow (h_i + the largest h of the cells near it), not grow (h_i + h_max):
    !> cell_hnear made, and no periodic axis (whose full-span scans visit the cells in another order)
    logical :: local_reach
    integer :: near_levels    !< levels of cell_hnear made
    real(dp) :: cmin          !< the smallest cell side
    real(dp), allocatable :: keep(:)        !< 1 for a cell's candidates that make a pair with the particle, else 0

    ! the generic instance hands dim = 2 and 3 to the ones compiled for them
    if (.not. dim_is_fixed) then
      if (dim == 3) then
        call neighbours_build_3d(nl, n, x, h, grow, nthreads, rowless)
        return
      else if (dim == 2) then
        call neighbours_build_2d(nl, n, x, h, grow, nthreads, rowless)
        return
      end if
    end if
    if (allocated(nl%xs)) then
      if (size(nl%xs, 1) /= n) deallocate (nl%xs, nl%hs)
    end if
    if (.not. allocated(nl%xs)) then
      allocate (nl%xs(n, 3), nl%hs(n))
      nl%xs(:, dim + 1:) = 0.0_dp
    end if
    !$omp parallel do num_threads(nthreads) schedule(static) private(k)
    do c = 1, nl%ncells
      nl%cell_hmax(c) = -huge(1.0_dp)
      do k = nl%cell_start(c), nl%cell_start(c + 1) - 1
        nl%cell_hmax(c) = max(nl%cell_hmax(c), h(nl%member(k)))
        nl%xs(k, 1:dim) = x(:, nl%member(k))
        nl%hs(k) = h(nl%member(k))
      end do
    end do
    !$omp end parallel do
    hmax = maxval(h)
    periodic_any = any(nl%lper > 0.0_dp)
    call near_hmax()
    ! the particles the rate passes compute: those with a row (in the grid, not rowless)
    if (present(rowless)) then
      nl%nrows = count(nl%pcell(1:n) <= nl%ncells .and. .not. rowless)
    else
      nl%nrows = count(nl%pcell(1:n) <= nl%ncells)
    end if

    ! The rows go straight into the list, in rounds of chunks of consecutive particles:
    ! each thread scans the chunks it takes into a buffer of its own (a round's worth),
    ! one thread turns the round's counts into row starts, and each thread copies its
    ! chunks to their place. The list is the only full-size array, so the peak is one
    ! list, not the two that buffering every row until the end held (half the landmine's
    ! resident set at 4.17 mm). When the rows outgrow the list, the rounds go on
    ! counting only, and a second scan writes the rows into a list of the size counted
    ! (the first build, and one whose pairs grew past the slack).
    if (allocated(nl%start)) then
      if (size(nl%start) /= n + 1) deallocate (nl%start)
    end if
    if (.not. allocated(nl%start)) allocate (nl%start(n + 1))
    if (allocated(nl%list)) then
      ! far more room than the last build needed: start again from its size
      if (size(nl%list, kind=i8) > 2 * nl%npairs + 1024) deallocate (nl%list)
    end if
    if (.not. allocated(nl%list)) allocate (nl%list(list_room(nl%npairs)))
    nl%start(1) = 1
    nl%max_count = 0
    overflow = .false.
    nchunks = (n + chunk - 1) / chunk
    per_round = chunks_per_thread * max(nthreads, 1)
    !$omp parallel num_threads(nthreads) private(buf, used, row0, mine, mine_at, nmine, round, m, i, i0, i1, keep)
    allocate (buf(1024), mine(per_round), mine_at(per_round), keep(64))
    do round = 0, (nchunks - 1) / per_round
      used = 0
      nmine = 0
      !$omp do schedule(dynamic, 1)
      do m = round * per_round + 1, min((round + 1) * per_round, nchunks)
        nmine = nmine + 1
        mine(nmine) = m
        mine_at(nmine) = used
        do i = (m - 1) * chunk + 1, min(m * chunk, n)
          row0 = used
          if (nl%pcell(i) <= nl%ncells) then
            if (.not. present(rowless)) then
              call scan_particle(i, buf, used, keep)
            else if (.not. rowless(i)) then
              call scan_particle(i, buf, used, keep)
            end if
          end if
          nl%start(i + 1) = used - row0    ! the count, until the starts are summed
        end do
      end do
      !$omp end do
      !$omp single
      do i = round * per_round * chunk + 1, min((round + 1) * per_round * chunk, n)
        nl%max_count = max(nl%max_count, int(nl%start(i + 1)))
        nl%start(i + 1) = nl%start(i) + nl%start(i + 1)
      end do
      if (nl%start(min((round + 1) * per_round * chunk, n) + 1) - 1 > size(nl%list, kind=i8)) overflow = .true.
      !$omp end single
      if (.not. overflow) then
        do m = 1, nmine
          i0 = (mine(m) - 1) * chunk + 1
          i1 = min(mine(m) * chunk, n)
          nl%list(nl%start(i0):nl%start(i1 + 1) - 1) = &
            buf(mine_at(m) + 1:mine_at(m) + nl%start(i1 + 1) - nl%start(i0))
        end do
      end if
      !$omp barrier
    end do
    deallocate (buf, mine, mine_at, keep)
    !$omp end parallel
    nl%npairs = nl%start(n + 1) - 1
    if (overflow) then
      deallocate (nl%list)
      allocate (nl%list(list_room(nl%npairs)))
      ! the starts are known: each particle scans its row again and copies it to its place
      !$omp parallel num_threads(nthreads) private(buf, used, keep)
      allocate (buf(1024), keep(64))
      !$omp do schedule(static, chunk)
      do i = 1, n
        if (nl%start(i + 1) == nl%start(i)) cycle
        used = 0
        call scan_particle(i, buf, used, keep)
        nl%list(nl%start(i):nl%start(i + 1) - 1) = buf(1:used)
      end do
      !$omp end do
      deallocate (buf, keep)
      !$omp end parallel
    end if

  contains

    !> Append the neighbours of particle i to buf (growing it): the cells within
    !> its reach grow (h_i + h_max), less those farther than grow (h_i + the
    !> cell's largest h), in a fixed order. Each axis's candidate cells and their
    !> squared gaps to the particle are computed once, not once per cell visited:
    !> with a few large-h particles (the products) the reach spans 7 cells a side,
    !> 343 cells, of which the cells' own test rejects most.
    subroutine scan_particle(i, buf, used, keep)
      integer, intent(in) :: i
      integer(ip), allocatable, intent(inout) :: buf(:)
      integer(i8), intent(inout) :: used
      real(dp), allocatable, intent(inout) :: keep(:)
      integer :: idx(3), first(3), ncand(3), m1, m2, m3, cell, a, rem, reach_cells, base2, base3, run0, run1
      integer :: k_near, k_next
      real(dp) :: rad, reach, reach2, g3, g23, xi(3), h_i

      xi = 0.0_dp
      xi(1:dim) = x(:, i)
      h_i = h(i)
      rem = nl%pcell(i) - 1
      idx(1) = mod(rem, nl%ncell(1))
      rem = rem / nl%ncell(1)
      idx(2) = mod(rem, nl%ncell(2))
      idx(3) = rem / nl%ncell(2)
      reach = grow * (h_i + hmax)
      if (local_reach) then
        ! Every cell a pair can come from lies within k = ceil(reach / cmin) cells along each
        ! axis, and the largest h there is cell_hnear(., k): the reach that h allows is enough,
        ! and it may allow a smaller k again. The cells it leaves out are cells the test below
        ! would reject, so the row is the same, candidate for candidate.
        k_near = ceiling(reach / cmin)
        do while (k_near >= 1 .and. k_near <= near_levels)
          reach = grow * (h_i + nl%cell_hnear(nl%pcell(i), k_near))
          k_next = ceiling(reach / cmin)
          if (k_next >= k_near) exit
          k_near = k_next
        end do
      end if
      first = 0
      ncand = 1
      do a = 1, dim
        reach_cells = ceiling(reach / nl%csize(a))
        if (nl%lper(a) > 0.0_dp) then
          if (2 * reach_cells + 1 >= nl%ncell(a)) then
            first(a) = 0
            ncand(a) = nl%ncell(a)
          else
            first(a) = idx(a) - reach_cells
            ncand(a) = 2 * reach_cells + 1
          end if
        else
          first(a) = max(0, idx(a) - reach_cells)
          ncand(a) = min(nl%ncell(a) - 1, idx(a) + reach_cells) - first(a) + 1
        end if
      end do
      block
        integer :: cell_axis(0:maxval(ncand) - 1, 3)
        real(dp) :: gap_axis(0:maxval(ncand) - 1, 3)
        do a = 1, 3
          do m1 = 0, ncand(a) - 1
            call axis_candidate(a, m1, first(a), i, cell_axis(m1, a), gap_axis(m1, a))
          end do
        end do
        ! a plane or a row of cells farther than the reach holds no pair (the cells' own test
        ! below would reject each of them: this skips the visit, not a pair)
        reach2 = reach * reach
        do m3 = 0, ncand(3) - 1
          g3 = gap_axis(m3, 3)
          if (g3 >= reach2) cycle
          base3 = 1 + nl%ncell(1) * nl%ncell(2) * cell_axis(m3, 3)
          do m2 = 0, ncand(2) - 1
            g23 = g3 + gap_axis(m2, 2)
            if (g23 >= reach2) cycle
            base2 = base3 + nl%ncell(1) * cell_axis(m2, 2)
            ! consecutive cells of a row that pass the test are one run of the
            ! cell-ordered arrays: each run is tested and appended at once
            run0 = -1
            do m1 = 0, ncand(1) - 1
              cell = base2 + cell_axis(m1, 1)
              rad = grow * (h_i + nl%cell_hmax(cell))
              if (g23 + gap_axis(m1, 1) >= rad * rad) then
                if (run0 > 0) call append_run(i, xi, h_i, run0, run1, buf, used, keep)
                run0 = -1
              else if (run0 > 0 .and. cell == run1 + 1) then
                run1 = cell
              else
                if (run0 > 0) call append_run(i, xi, h_i, run0, run1, buf, used, keep)
                run0 = cell
                run1 = cell
              end if
            end do
            if (run0 > 0) call append_run(i, xi, h_i, run0, run1, buf, used, keep)
          end do
        end do
      end block
    end subroutine scan_particle

    !> Test the candidates of cells c0 to c1 (consecutive, so one run of the cell-ordered
    !> arrays) against particle i at xi of smoothing length h_i and append its pairs to buf.
    subroutine append_run(i, xi, h_i, c0, c1, buf, used, keep)
      integer, intent(in) :: i, c0, c1
      real(dp), intent(in) :: xi(3), h_i
      integer(ip), allocatable, intent(inout) :: buf(:)
      integer(i8), intent(inout) :: used
      real(dp), allocatable, intent(inout) :: keep(:)
      integer(ip), allocatable :: grown(:)
      integer :: kc, k0, k1, j, a
      real(dp) :: d(3), r2, rad
      k0 = nl%cell_start(c0)
      k1 = nl%cell_start(c1 + 1) - 1
      if (k1 < k0) return
      ! room for the whole run first, so that the rows need no branch: each
      ! candidate is written, and kept by advancing `used` only for a pair
      if (used + (k1 - k0 + 1) > size(buf, kind=i8)) then
        allocate (grown(size(buf) + size(buf) / 2 + 1024 + (k1 - k0 + 1)))
        grown(1:size(buf)) = buf
        call move_alloc(grown, buf)
      end if
      if (k1 - k0 + 1 > size(keep)) then
        deallocate (keep)
        allocate (keep(2 * (k1 - k0 + 1)))
      end if
      if (periodic_any) then
        do kc = k0, k1
          d(1:dim) = xi(1:dim) - nl%xs(kc, 1:dim)
          call min_image(dim, nl%lper, d(1:dim))
          r2 = 0.0_dp
          do a = 1, dim
            r2 = r2 + d(a) * d(a)
          end do
          rad = grow * (h_i + nl%hs(kc))
          keep(kc - k0 + 1) = merge(1.0_dp, 0.0_dp, r2 < rad * rad)
        end do
      else
        call cell_pair_mask(k1 - k0 + 1, xi, h_i, grow, nl%xs(k0:k1, 1), nl%xs(k0:k1, 2), nl%xs(k0:k1, 3), &
                            nl%hs(k0:k1), keep)
      end if
      if (nl%pcell(i) >= c0 .and. nl%pcell(i) <= c1) then
        ! the run holds the particle's own cell: it is not its own neighbour
        do kc = k0, k1
          j = nl%member(kc)
          buf(used + 1) = j
          used = used + merge(1, 0, keep(kc - k0 + 1) > 0.0_dp .and. j /= i)
        end do
      else
        do kc = k0, k1
          buf(used + 1) = nl%member(kc)
          used = used + int(keep(kc - k0 + 1))
        end do
      end if
    end subroutine append_run

    !> cell_hnear(:, 1:near_levels) from cell_hmax: level k is level k - 1 (cell_hmax for
    !> k = 1) with each cell given the largest value of the 3^dim cells around it, one axis
    !> at a time (the grid's edges clip; a max is exact, so any thread order gives the same).
    !> Levels up to the farthest reach any particle needs, grow 2 h_max; none, and the global
    !> reach, if that is more than max_near_levels or an axis is periodic.
    subroutine near_hmax()
      integer :: lev, a, ia, ib_, ic, nx(3), stride(3), c0, step_a, i_a, at(3)
      cmin = minval(nl%csize(1:dim))
      near_levels = ceiling(2.0_dp * grow * hmax / cmin)
      local_reach = .not. periodic_any .and. near_levels <= max_near_levels .and. near_levels >= 1
      if (.not. local_reach) then
        near_levels = 0
        return
      end if
      ! column 0 is the filter's scratch
      if (allocated(nl%cell_hnear)) then
        if (size(nl%cell_hnear, 1) /= nl%ncells .or. ubound(nl%cell_hnear, 2) < near_levels) &
          deallocate (nl%cell_hnear)
      end if
      if (.not. allocated(nl%cell_hnear)) allocate (nl%cell_hnear(nl%ncells, 0:near_levels))
      nx = nl%ncell
      stride = [1, nx(1), nx(1) * nx(2)]
      do lev = 1, near_levels
        if (lev == 1) then
          nl%cell_hnear(:, 0) = nl%cell_hmax(1:nl%ncells)
        else
          nl%cell_hnear(:, 0) = nl%cell_hnear(:, lev - 1)
        end if
        do a = 1, dim
          ! along axis a: level lev from the scratch, then back into the scratch for the next axis
          step_a = stride(a)
          !$omp parallel do num_threads(nthreads) schedule(static) private(ia, ib_, c0, i_a, at)
          do ic = 0, nx(3) - 1
            do ib_ = 0, nx(2) - 1
              do ia = 0, nx(1) - 1
                c0 = 1 + ia + nx(1) * (ib_ + nx(2) * ic)
                at = [ia, ib_, ic]
                i_a = at(a)
                nl%cell_hnear(c0, lev) = nl%cell_hnear(c0, 0)
                if (i_a > 0) nl%cell_hnear(c0, lev) = max(nl%cell_hnear(c0, lev), nl%cell_hnear(c0 - step_a, 0))
                if (i_a < nx(a) - 1) &
                  nl%cell_hnear(c0, lev) = max(nl%cell_hnear(c0, lev), nl%cell_hnear(c0 + step_a, 0))
              end do
            end do
          end do
          !$omp end parallel do
          if (a < dim) nl%cell_hnear(:, 0) = nl%cell_hnear(:, lev)
        end do
      end do
    end subroutine near_hmax

    !> Cell index along axis a of candidate m around particle i (wrapped on
    !> periodic axes) and the squared gap between the particle and that slab
    !> (0 and 0 on the axes past dim).
    subroutine axis_candidate(a, m, first_a, this, cell_a, gap_sq)
      integer, intent(in) :: a, m, first_a, this
      integer, intent(out) :: cell_a
      real(dp), intent(out) :: gap_sq
      real(dp) :: dist, g
      cell_a = 0
      gap_sq = 0.0_dp
      if (a > dim) return
      cell_a = first_a + m
      if (nl%lper(a) > 0.0_dp) cell_a = modulo(cell_a, nl%ncell(a))
      dist = x(a, this) - (nl%lo(a) + (cell_a + 0.5_dp) * nl%csize(a))
      if (nl%lper(a) > 0.0_dp) then
        if (dist > 0.5_dp * nl%lper(a)) then
          dist = dist - nl%lper(a)
        else if (dist < -0.5_dp * nl%lper(a)) then
          dist = dist + nl%lper(a)
        end if
      end if
      g = max(0.0_dp, abs(dist) - 0.5_dp * nl%csize(a))
      gap_sq = g * g
    end subroutine axis_candidate

