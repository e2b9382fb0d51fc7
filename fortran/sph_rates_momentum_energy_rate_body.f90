! The declarations and body of sph_rates's momentum_energy_rate, included three times in
! sph_rates.f90: by momentum_energy_rate, where dim is an argument, and by
! momentum_energy_rate_3d and momentum_energy_rate_2d, where it is the constant 3 or 2. With
! dim known the compiler unrolls every loop over the axes (and drops the copies of
! runtime-length sections); the results are bitwise the generic code's. Edit the pass here.
! Meson does not track Fortran include files: in a build directory of your own, touch
! sph_rates.f90 after editing this file (pip install . always builds afresh).
    integer, intent(in) :: n, nreg, nthreads
    real(dp), intent(in) :: x(dim, n), v(dim, n), mass(n), rho(n), p(n), c(n), h(n), lper(3)
    !> mass(j)/rho(j), made once a pass by particle_volumes (the dummies' mass reads it)
    real(dp), intent(in) :: vol(n)
    real(dp), intent(in) :: alpha, beta, eps_phi
    logical, intent(in) :: kgc, has_stress, mirror
    real(dp), intent(in) :: lmat(dim, dim, *), sigma(6, *), normal(dim, nreg)
    integer(i8), intent(in) :: start(n + 1)
    integer(ip), intent(in) :: list(*), wall(n), mat(n)
    integer, intent(in) :: nmat
    logical, intent(in) :: keep_mass(nmat)
    logical, intent(in) :: free_slip(nreg)
    logical, intent(in) :: image(nreg)   !< symmetry regions: their images are ordinary neighbours
    !> sigma_i/rho_i^2 + sigma_j/rho_j^2 instead of (sigma_i + sigma_j)/(rho_i rho_j)
    logical, intent(in) :: standard_form
    real(dp), intent(out) :: dv(dim, n), de(n), phimax(n), wall_power(n)
    !> pairs of different materials take the kernel gradient held at its peak (q = 2/3) below
    !> it (Thomas and Couchman 1992), so that they keep repelling at short range; the cubic
    !> spline's fades to zero at q = 0 and lets a dense products particle through the sand
    logical, intent(in), optional :: held
    !> each particle's internal energy takes its own stress's work, -m_j/(rho_i rho_j) sigma_i :
    !> (v_ij (x) grad W) (standard form: sigma_i/rho_i^2), and half the viscosity's, instead of half
    !> of (sigma_i + sigma_j)'s (eq. 8c). Both conserve the total energy exactly; this one sums to
    !> sigma_i : (grad v)_i / rho_i, the particle's own work, where eq. 8c hands a light particle
    !> half of its dense neighbour's p dV
    logical, intent(in), optional :: own_energy
    !> phase(m): 1 a soil, 2 a gas in gauge form (sph_materials's is_ambient_gas), 0 any other. A
    !> soil-gas pair takes the gas's pressure as the soil's stress on both sides: the soil's stress
    !> is effective stress, carried by its grains, which the pore gas does not feel (the sand's
    !> megapascals would fling air 1700 times lighter than it). Equal and opposite, so conservative;
    !> in the symmetric pressure term in either momentum form; never against a wall's dummy.
    integer, intent(in), optional :: phase(nmat)
    integer :: i, j, a, b, ax(dim), kk, nrow, maxrow
    integer(i8) :: k
    ! one row's geometry, per thread (as in kinematic_rates)
    real(dp), allocatable :: row_d(:, :), row_r2(:), row_r(:), row_h(:), row_fac(:)
    real(dp), allocatable :: row_v(:, :), row_vdotx(:), row_rho(:), row_c(:), row_phi(:), row_pi(:), row_rr(:)
    logical, allocatable :: row_dummy(:)
    ! fixed-size locals and explicit loops (see kinematic_rates: no temporaries in the pair loop)
    real(dp) :: d(3), vij(3), gradw(3), g(3), lsum(3, 3), acc(3), f(3), r, r2, hij, fac, pi_ij
    real(dp) :: pterm, energy, phim, power, p_j, si(3, 3), sj(3, 3), spair, m_j, rs(3, 3), rr, rr_i
    real(dp) :: refl(3, 3, nreg)
    logical :: dummy, hold, own
    real(dp) :: fo(3), m_own, de_pair, p_i, p_i_row
    logical :: gauge, gauge_pair, pair_standard
    integer :: phase_of(nmat)
    !> any periodic axis: else the pairs skip min_image's three tests (4 % of a landmine step)
    logical :: periodic

    ! the generic instance hands dim = 2 and 3 to the ones compiled for them
    if (.not. dim_is_fixed) then
      if (dim == 3) then
        call momentum_energy_rate_3d(n, x, v, mass, rho, vol, p, c, &
          h, lper, alpha, beta, eps_phi, start, list, &
          kgc, lmat, has_stress, sigma, wall, mat, nmat, &
          keep_mass, mirror, nreg, free_slip, image, normal, standard_form, &
          dv, de, phimax, wall_power, nthreads, held, own_energy, phase)
        return
      else if (dim == 2) then
        call momentum_energy_rate_2d(n, x, v, mass, rho, vol, p, c, &
          h, lper, alpha, beta, eps_phi, start, list, &
          kgc, lmat, has_stress, sigma, wall, mat, nmat, &
          keep_mass, mirror, nreg, free_slip, image, normal, standard_form, &
          dv, de, phimax, wall_power, nthreads, held, own_energy, phase)
        return
      end if
    end if
    ax = axes_of_dim(dim)
    do a = 1, nreg
      call reflection33(normal(:, a), ax, refl(:, :, a))
    end do
    hold = .false.
    if (present(held)) hold = held
    own = .false.
    if (present(own_energy)) own = own_energy
    phase_of = 0
    if (present(phase)) phase_of = phase
    gauge = any(phase_of == 1) .and. any(phase_of == 2)
    si = 0.0_dp
    sj = 0.0_dp
    d = 0.0_dp
    vij = 0.0_dp
    gradw = 0.0_dp
    g = 0.0_dp
    lsum = 0.0_dp
    acc = 0.0_dp
    f = 0.0_dp
    rs = 0.0_dp
    periodic = any(lper > 0.0_dp)
    maxrow = longest_row(n, start)
    !$omp parallel num_threads(nthreads) &
    !$omp private(i, j, a, b, k, r, r2, hij, fac, pi_ij, pterm, energy, phim, &
    !$omp power, p_j, spair, dummy, fo, m_own, de_pair, m_j, rr, rr_i, kk, nrow, row_d, row_r2, row_r, row_h, row_fac, &
    !$omp p_i, p_i_row, gauge_pair, pair_standard, &
    !$omp row_v, row_vdotx, row_rho, row_c, row_phi, row_pi, row_rr, row_dummy) &
    !$omp firstprivate(si, sj, d, vij, gradw, g, lsum, acc, f, rs)
    allocate (row_d(3, maxrow), row_r2(maxrow), row_r(maxrow), row_h(maxrow), row_fac(maxrow))
    allocate (row_v(3, maxrow), row_vdotx(maxrow), row_rho(maxrow), row_c(maxrow), row_phi(maxrow), &
              row_pi(maxrow), row_rr(maxrow), row_dummy(maxrow))
    !$omp do schedule(dynamic, 128)
    do i = 1, n
      acc = 0.0_dp
      energy = 0.0_dp
      phim = 0.0_dp
      power = 0.0_dp
      nrow = int(start(i + 1) - start(i))
      if (wall(i) /= 0 .or. nrow == 0) then
        ! a dummy has no rates; nor has, from the sums below, a particle without a row (asleep,
        ! a mirror image, parked), which in a landmine's first microseconds is nearly every one
        dv(:, i) = 0.0_dp
        de(i) = 0.0_dp
        phimax(i) = 0.0_dp
        wall_power(i) = 0.0_dp
        cycle
      end if
      if (has_stress) call deviator33(sigma(:, i), si)
      rr_i = 1.0_dp / rho(i)**2
      p_i_row = p(i)
      ! the row in three sweeps: the gathers (geometry, and the relative velocity,
      ! density and sound speed with the dummies' rules); the kernel, the artificial
      ! viscosity and the density factor for the whole row in loops without branches,
      ! which the compiler vectorises (see kinematic_rates); then the forces. The same
      ! values as computing each pair in turn.
      do kk = 1, nrow
        j = list(start(i) + kk - 1)
        d(1:dim) = x(:, i) - x(:, j)
        if (periodic) call min_image(dim, lper, d(1:dim))
        row_d(1:dim, kk) = d(1:dim)
        row_r2(kk) = sum(d(1:dim) * d(1:dim))
        row_h(kk) = 0.5_dp * (h(i) + h(j))
        vij(1:dim) = v(:, i) - v(:, j)
        dummy = wall(j) > 0
        if (dummy) dummy = .not. image(wall(j))
        if (dummy) then
          row_rho(kk) = rho(i)
          row_c(kk) = c(i)
          if (free_slip(wall(j))) vij(1:dim) = 2.0_dp * sum(vij(1:dim) * normal(:, wall(j))) * normal(:, wall(j))
        else
          row_rho(kk) = rho(j)
          row_c(kk) = c(j)
        end if
        row_dummy(kk) = dummy
        row_v(1:dim, kk) = vij(1:dim)
        row_vdotx(kk) = sum(vij(1:dim) * d(1:dim))
      end do
      call kernel_gradient_factors(dim, nrow, row_r2, row_h, row_r, row_fac)
      call viscosity_row(nrow, rho(i), c(i), alpha, beta, eps_phi, standard_form, row_r2, row_h, &
                         row_vdotx, row_rho, row_c, row_phi, row_pi, row_rr)
      do kk = 1, nrow
        k = start(i) + kk - 1
        j = list(k)
        r = row_r(kk)
        hij = row_h(kk)
        if (r <= 0.0_dp .or. r >= 2.0_dp * hij) cycle
        d(1:dim) = row_d(1:dim, kk)
        r2 = row_r2(kk)
        fac = row_fac(kk)
        if (hold) then
          if (mat(j) /= mat(i) .and. r < 2.0_dp / 3.0_dp * hij) &
            fac = kernel_dwdr(dim, 2.0_dp / 3.0_dp * hij, hij) / r
        end if
        gradw(1:dim) = fac * d(1:dim)
        if (kgc) then
          do b = 1, dim
            do a = 1, dim
              lsum(a, b) = lmat(a, b, i) + lmat(a, b, j)
            end do
          end do
          do a = 1, dim
            g(a) = sum(lsum(a, 1:dim) * gradw(1:dim))
          end do
          gradw(1:dim) = 0.5_dp * g(1:dim)
        end if
        vij(1:dim) = row_v(1:dim, kk)
        dummy = row_dummy(kk)
        m_j = mass(j)
        if (dummy) then
          if (mat(j) /= mat(i) .or. .not. keep_mass(mat(i))) m_j = dummy_mass(vol(j), rho(i))
          if (mirror) then
            p_j = p(i)
            if (has_stress) then
              sj = si
              ! a free-slip wall is a symmetry plane: the image's stress is R si R,
              ! R = I - 2 n n, so the shear across the plane changes sign and the
              ! wall exerts no shear traction (sj = si made it a no-slip wall for
              ! the stress: the quarter landmine's axis jet ran at half the speed
              ! of the whole container's)
              if (free_slip(wall(j))) call reflect33(refl(:, :, wall(j)), sj, rs)
            end if
          else
            p_j = p(j)
            if (has_stress) call deviator33(sigma(:, j), sj)
          end if
        else
          p_j = p(j)
          if (has_stress) call deviator33(sigma(:, j), sj)
        end if
        p_i = p_i_row
        gauge_pair = .false.      ! as in kinematic_rates: never against a wall's dummy
        if (gauge .and. .not. dummy) gauge_pair = phase_of(mat(i)) + phase_of(mat(j)) == 3
        if (gauge_pair) then
          if (phase_of(mat(i)) == 2) then
            p_j = p_i
          else
            p_i = p_j
          end if
        end if
        pi_ij = row_pi(kk)
        phim = max(phim, abs(row_phi(kk)))
        rr = row_rr(kk)
        ! a soil-gas pair takes the symmetric form whatever the deck's: the standard form's
        ! p_g/rho_g^2 would hand the gas (and the soil) the sand's 1700 times heavier mass m_j,
        ! as the mass form of the density rate would (kinematic_rates)
        pair_standard = standard_form .and. .not. gauge_pair
        if (standard_form .and. gauge_pair) rr = 1.0_dp / (rho(i) * row_rho(kk))
        if (pair_standard) then
          pterm = m_j * (p_i * rr_i + p_j * rr + pi_ij)
        else
          pterm = m_j * ((p_i + p_j) * rr + pi_ij)
        end if
        f(1:dim) = -pterm * gradw(1:dim)
        if (has_stress .and. .not. gauge_pair) then
          if (standard_form) then
            do a = 1, dim
              do b = 1, dim
                f(a) = f(a) + m_j * (si(ax(a), ax(b)) * rr_i + sj(ax(a), ax(b)) * rr) * gradw(b)
              end do
            end do
          else
            spair = m_j * rr
            do a = 1, dim
              do b = 1, dim
                f(a) = f(a) + spair * (si(ax(a), ax(b)) + sj(ax(a), ax(b))) * gradw(b)
              end do
            end do
          end if
        end if
        acc(1:dim) = acc(1:dim) + f(1:dim)
        if (own) then
          ! the pair force with sigma_j replaced by sigma_i: -1/2 v_ij . fo is i's own-stress work
          if (pair_standard) then
            m_own = m_j * rr_i
          else
            m_own = m_j * rr
          end if
          fo(1:dim) = -(2.0_dp * m_own * p_i + m_j * pi_ij) * gradw(1:dim)
          if (has_stress .and. .not. gauge_pair) then
            do a = 1, dim
              do b = 1, dim
                fo(a) = fo(a) + 2.0_dp * m_own * si(ax(a), ax(b)) * gradw(b)
              end do
            end do
          end if
          de_pair = -0.5_dp * sum(vij(1:dim) * fo(1:dim))
        else
          de_pair = -0.5_dp * sum(vij(1:dim) * f(1:dim))
        end if
        energy = energy + de_pair
        ! the total-energy rate of this pair, m_i (v_i . f + de), is work done by the wall
        if (dummy) power = power + mass(i) * (sum(v(:, i) * f(1:dim)) + de_pair)
      end do
      dv(:, i) = acc(1:dim)
      de(i) = energy
      phimax(i) = phim
      wall_power(i) = power
    end do
    !$omp end do
    deallocate (row_d, row_r2, row_r, row_h, row_fac)
    deallocate (row_v, row_vdotx, row_rho, row_c, row_phi, row_pi, row_rr, row_dummy)
    !$omp end parallel
