! The declarations and body of sph_rates's kinematic_rates, included three times in
! sph_rates.f90: by kinematic_rates, where dim is an argument, and by kinematic_rates_3d and
! kinematic_rates_2d, where it is the constant 3 or 2. With dim known the compiler unrolls
! every loop over the axes (and drops the copies of runtime-length sections); the results
! are bitwise the generic code's. Edit the pass here. Meson does not track Fortran include
! files: in a build directory of your own, touch sph_rates.f90 after editing this file (pip
! install . always builds afresh).
    integer, intent(in) :: n, nmat, nreg, nthreads
    real(dp), intent(in) :: x(dim, n), v(dim, n), vg(dim, n), mass(n), rho(n), h(n), lper(3)
    !> mass(j)/rho(j), made once a pass by particle_volumes: the pairs read it instead of dividing
    real(dp), intent(in) :: vol(n)
    integer(i8), intent(in) :: start(n + 1)
    integer(ip), intent(in) :: list(*), wall(n), mat(n)
    logical, intent(in) :: kgc, keep(n), gradient
    real(dp), intent(in) :: det_min
    !> ln k_i of the modified continuity, k_i = rho_max / rho_min over the support of i (i
    !> included): untouched, with the standard form for every particle (ratio_mode 0); made
    !> here from each real particle's row (1); or kept 0 (the standard form) unless i's support
    !> holds materials a and b of a pair (pair(a, b)) and k_i reaches k_threshold (2). 0 for a
    !> particle without a row and for a dummy (modes 1 and 2)
    integer, intent(in) :: ratio_mode
    logical, intent(in) :: pair(nmat, nmat)
    real(dp), intent(in) :: k_threshold
    real(dp), intent(inout) :: log_k(n)
    real(dp), intent(inout) :: lmat(dim, dim, *)
    integer, intent(out) :: n_fallback
    logical, intent(in) :: keep_mass(nmat), gradient_of(nmat)
    logical, intent(in) :: free_slip(nreg), image(nreg)
    real(dp), intent(in) :: normal(dim, nreg)
    real(dp), intent(out) :: drho(n)
    real(dp), intent(inout) :: lgrad(3, 3, *)
    real(dp), intent(in) :: separation
    logical, intent(inout) :: separated(*)
    !> phase(m): 1 a soil, 2 a gas in gauge form, 0 any other (as in momentum_energy_rate). A soil
    !> particle leaves its gas neighbours out of its moment matrix, density rate, velocity
    !> gradient and ln k_i (its kinematics are its grains'; the pore gas is not the soil's
    !> continuum), and a gas particle takes a soil neighbour's term of its density rate in the
    !> volume form rho_i V_j v_ij . grad W: the mass form hands it the sand's 1700 times heavier
    !> mass. A pair with a wall's dummy on either end keeps the ordinary terms.
    integer, intent(in), optional :: phase(nmat)
    integer :: phase_of(nmat)
    logical :: gauge, gauge_pair, soil_i
    integer :: i, j, a, b, c, ax(dim), kk, nrow, maxrow
    integer(i8) :: k
    ! one row's geometry, per thread (see the loops over kk below)
    real(dp), allocatable :: row_d(:, :), row_r2(:), row_r(:), row_h(:), row_fac(:)
    ! fixed-size locals and explicit loops: a runtime-size temporary in the pair
    ! loop is a malloc per pair, which serialises the threads
    real(dp) :: d(3), vij(3), vji(3), r, hij, fac, f, w, rho_j, m_j, vol_j, contact, det, s_rho, rmin, rmax
    real(dp) :: mom(3, 3), lin(3, 3), t_rho(3, 3), g_v(3, 3), lg(3, 3)
    logical :: real_i, grad_i, dummy, test, modified_i, mixed
    !> any periodic axis: else the pairs skip min_image's three tests (4 % of a landmine step)
    logical :: periodic
    ! the generic instance hands dim = 2 and 3 to the ones compiled for them
    if (.not. dim_is_fixed) then
      if (dim == 3) then
        call kinematic_rates_3d(n, x, v, vg, mass, rho, vol, h, &
          lper, start, list, kgc, det_min, lmat, n_fallback, &
          keep, ratio_mode, pair, k_threshold, log_k, wall, mat, nmat, keep_mass, &
          gradient, gradient_of, nreg, free_slip, image, normal, drho, &
          lgrad, separation, separated, nthreads, phase)
        return
      else if (dim == 2) then
        call kinematic_rates_2d(n, x, v, vg, mass, rho, vol, h, &
          lper, start, list, kgc, det_min, lmat, n_fallback, &
          keep, ratio_mode, pair, k_threshold, log_k, wall, mat, nmat, keep_mass, &
          gradient, gradient_of, nreg, free_slip, image, normal, drho, &
          lgrad, separation, separated, nthreads, phase)
        return
      end if
    end if
    ax = axes_of_dim(dim)
    test = gradient .and. separation > 0.0_dp
    n_fallback = 0
    d = 0.0_dp
    vij = 0.0_dp
    vji = 0.0_dp
    lin = 0.0_dp
    periodic = any(lper > 0.0_dp)
    phase_of = 0
    if (present(phase)) phase_of = phase
    gauge = any(phase_of == 1) .and. any(phase_of == 2)
    maxrow = longest_row(n, start)
    !$omp parallel num_threads(nthreads) &
    !$omp private(i, j, a, b, c, k, r, hij, fac, f, w, rho_j, m_j, vol_j, contact, det, s_rho, mom, t_rho, g_v, lg, &
    !$omp real_i, grad_i, dummy, modified_i, kk, nrow, row_d, row_r2, row_r, row_h, row_fac, rmin, rmax, mixed, &
    !$omp gauge_pair, soil_i) &
    !$omp firstprivate(d, vij, vji, lin) &
    !$omp reduction(+:n_fallback)
    allocate (row_d(3, maxrow), row_r2(maxrow), row_r(maxrow), row_h(maxrow), row_fac(maxrow))
    !$omp do schedule(dynamic, 128)
    do i = 1, n
      real_i = wall(i) == 0
      grad_i = .false.
      if (gradient) then
        grad_i = real_i .and. gradient_of(mat(i))
        lgrad(:, :, i) = 0.0_dp
        if (test) separated(i) = .false.
      end if
      drho(i) = 0.0_dp
      nrow = int(start(i + 1) - start(i))
      if (ratio_mode /= 0 .and. real_i .and. nrow > 0) then
        ! ln k_i from the row, while it is in cache (a pass of its own once: 2 % of a late landmine
        ! step); only a real particle's mass equation reads it
        rmin = rho(i)
        rmax = rho(i)
        mixed = .false.
        soil_i = .false.
        if (gauge) soil_i = phase_of(mat(i)) == 1
        do kk = 1, nrow
          j = list(start(i) + kk - 1)
          ! a soil leaves its gas neighbours out of its mass equation, and so out of its k_i
          if (soil_i) then
            if (phase_of(mat(j)) == 2) then
              if (wall(j) <= 0) cycle        ! a real gas particle (or parked: not a dummy)
              if (image(wall(j))) cycle
            end if
          end if
          rmin = min(rmin, rho(j))
          rmax = max(rmax, rho(j))
          if (mat(j) /= mat(i)) then
            if (pair(mat(i), mat(j))) mixed = .true.
          end if
        end do
        log_k(i) = log(rmax / rmin)
        if (ratio_mode == 2 .and. (.not. mixed .or. rmax < k_threshold * rmin)) log_k(i) = 0.0_dp
      else if (ratio_mode /= 0) then
        log_k(i) = 0.0_dp      ! a dummy, or no row
      end if
      modified_i = ratio_mode /= 0
      if (modified_i) modified_i = log_k(i) /= 0.0_dp
      if (nrow == 0) then
        ! no row (asleep, a mirror image, parked): what the sums below give it, without them
        ! (in a landmine's first microseconds nearly every particle is such): a sleeper keeps
        ! its matrix, the others take the identity, not a fallback; the empty sums are 0
        if (kgc .and. .not. keep(i)) then
          lmat(:, :, i) = 0.0_dp
          do a = 1, dim
            lmat(a, a, i) = 1.0_dp
          end do
        end if
        if (grad_i .and. test) separated(i) = 0.0_dp < separation * mass(i) / rho(i) * kernel_w(dim, 0.0_dp, h(i))
        cycle
      end if
      mom = 0.0_dp
      t_rho = 0.0_dp
      g_v = 0.0_dp
      s_rho = 0.0_dp
      contact = 0.0_dp
      ! the row's geometry first: the gathers of x and h, then the kernel for the whole
      ! row in one loop without branches, which the compiler vectorises, and then the
      ! sums; the same values as computing each pair in turn
      do kk = 1, nrow
        j = list(start(i) + kk - 1)
        d(1:dim) = x(:, i) - x(:, j)
        if (periodic) call min_image(dim, lper, d(1:dim))
        row_d(1:dim, kk) = d(1:dim)
        row_r2(kk) = sum(d(1:dim) * d(1:dim))
        row_h(kk) = 0.5_dp * (h(i) + h(j))
      end do
      call kernel_gradient_factors(dim, nrow, row_r2, row_h, row_r, row_fac)
      do kk = 1, nrow
        k = start(i) + kk - 1
        j = list(k)
        r = row_r(kk)
        hij = row_h(kk)
        if (r <= 0.0_dp .or. r >= 2.0_dp * hij) cycle
        d(1:dim) = row_d(1:dim, kk)
        fac = row_fac(kk)
        dummy = wall(j) > 0
        if (dummy) dummy = .not. image(wall(j))
        ! the soil-gas rules hold between real particles (and images), never for a wall's
        ! dummy on either side: the pair is exempt from both ends alike
        gauge_pair = .false.
        if (gauge .and. real_i .and. .not. dummy) gauge_pair = phase_of(mat(i)) + phase_of(mat(j)) == 3
        if (gauge_pair .and. phase_of(mat(i)) == 1) cycle
        ! the moment matrix of eq. 21 (every neighbour, dummies at their own density)
        if (kgc) then
          w = vol(j) * fac
          do b = 1, dim
            do a = 1, dim
              mom(a, b) = mom(a, b) - w * d(a) * d(b)     ! x_ji = -x_ij
            end do
          end do
        end if
        if (.not. real_i) cycle
        ! mass (eq. 8a or 11-13), with the dummies' pair rule above
        vij(1:dim) = v(:, i) - v(:, j)
        rho_j = rho(j)
        m_j = mass(j)
        if (dummy) then
          rho_j = rho(i)
          if (mat(j) /= mat(i) .or. .not. keep_mass(mat(i))) m_j = dummy_mass(vol(j), rho(i))
          if (free_slip(wall(j))) vij(1:dim) = 2.0_dp * sum(vij(1:dim) * normal(:, wall(j))) * normal(:, wall(j))
        end if
        ! with ln k_i = 0 the factor is rho_j / rho_j, exactly 1: no division
        f = 1.0_dp
        if (modified_i) f = (rho(i) * log_k(i) + rho_j) / ((1.0_dp + log_k(i)) * rho_j)
        if (gauge_pair) f = rho(i) / rho_j
        w = m_j * f * fac
        if (kgc) then
          do b = 1, dim
            do a = 1, dim
              t_rho(a, b) = t_rho(a, b) + w * vij(a) * d(b)
            end do
          end do
        else
          s_rho = s_rho + w * sum(vij(1:dim) * d(1:dim))
        end if
        if (.not. grad_i) cycle
        ! the velocity gradient of the soil (eq. 31-32) from vg; a dummy takes rho_i and,
        ! free-slip, only the normal part of the relative velocity
        if (test .and. mat(j) == mat(i)) then
          ! real sand, or its mirror image across a symmetry plane; not the dummies of a wall
          if (.not. dummy) contact = contact + vol(j) * kernel_w(dim, r, hij)
        end if
        if (dummy) then
          vol_j = mass(j) / rho(i)
          vji(1:dim) = vg(:, i) - vg(:, j)
          if (free_slip(wall(j))) vji(1:dim) = sum(vji(1:dim) * normal(:, wall(j))) * normal(:, wall(j))
          vji(1:dim) = -vji(1:dim)
        else
          vol_j = vol(j)
          vji(1:dim) = vg(:, j) - vg(:, i)
        end if
        do c = 1, dim
          do a = 1, dim
            g_v(a, c) = g_v(a, c) + vol_j * vji(a) * (fac * d(c))
          end do
        end do
      end do
      ! L_i enters every sum linearly: it is applied once, here, not in every pair
      if (kgc) then
        if (keep(i)) then
          ! the active set: a sleeper keeps its matrix (its awake neighbours use it)
          lin(1:dim, 1:dim) = lmat(:, :, i)
        else
          call invert_small(dim, mom(1:dim, 1:dim), lin(1:dim, 1:dim), det)
          if (.not. (det >= det_min)) then
            n_fallback = n_fallback + 1
            lin = 0.0_dp
            do a = 1, dim
              lin(a, a) = 1.0_dp
            end do
          end if
          lmat(:, :, i) = lin(1:dim, 1:dim)
        end if
      end if
      if (.not. real_i) cycle
      if (kgc) then
        ! v_ij . (L_i g) = sum_ab L_ab v_ij,a g_b
        s_rho = 0.0_dp
        do b = 1, dim
          do a = 1, dim
            s_rho = s_rho + lin(a, b) * t_rho(a, b)
          end do
        end do
      end if
      drho(i) = s_rho
      if (.not. grad_i) cycle
      if (test) then
        separated(i) = contact < separation * mass(i) / rho(i) * kernel_w(dim, 0.0_dp, h(i))
        if (separated(i)) cycle
      end if
      ! (grad v)_ab = sum_j V_j (v_j - v_i)_a (L_i g)_b = sum_c G_ac L_bc
      lg = 0.0_dp
      do b = 1, dim
        do a = 1, dim
          if (kgc) then
            do c = 1, dim
              lg(ax(a), ax(b)) = lg(ax(a), ax(b)) + g_v(a, c) * lin(b, c)
            end do
          else
            lg(ax(a), ax(b)) = g_v(a, b)
          end if
        end do
      end do
      lgrad(:, :, i) = lg
    end do
    !$omp end do
    deallocate (row_d, row_r2, row_r, row_h, row_fac)
    !$omp end parallel
