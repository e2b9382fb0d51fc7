! The declarations and body of sph_rates's continuity_rate, included twice in sph_rates.f90: by
! continuity_rate, where dim is an argument, and by continuity_rate_3d, where dim is the constant 3.
! With dim known the compiler unrolls every loop over the axes (and drops the copies of
! runtime-length sections); the 3D results are bitwise the generic code's. Edit the pass here.
! Meson does not track Fortran include files: in a build directory of your own, touch
! sph_rates.f90 after editing this file (pip install . always builds afresh).
    integer, intent(in) :: n, nreg, nthreads
    real(dp), intent(in) :: x(dim, n), v(dim, n), mass(n), rho(n), h(n), log_k(n), lper(3)
    logical, intent(in) :: modified, kgc
    integer(i8), intent(in) :: start(n + 1)
    integer(ip), intent(in) :: list(*), wall(n), mat(n)
    integer, intent(in) :: nmat
    logical, intent(in) :: keep_mass(nmat)
    real(dp), intent(in) :: lmat(dim, dim, *), normal(dim, nreg)
    logical, intent(in) :: free_slip(nreg)
    logical, intent(in) :: image(nreg)   !< symmetry regions: their images are ordinary neighbours
    real(dp), intent(out) :: drho(n)
    integer :: i, j
    integer(i8) :: k
    real(dp) :: d(3), vij(3), r, hij, fac, f, sum_i, rho_j, m_j
    ! the generic instance hands dim = 3 to the one compiled for it
    if (.not. dim_is_fixed) then
      if (dim == 3) then
        call continuity_rate_3d(n, x, v, mass, rho, h, log_k, &
          modified, lper, start, list, kgc, lmat, wall, &
          mat, nmat, keep_mass, nreg, free_slip, image, normal, &
          drho, nthreads)
        return
      end if
    end if
    ! fixed-size locals and explicit loops: a runtime-size temporary in the pair
    ! loop (matmul(lmat(:, :, i), d)) is a malloc per pair, which serialises the threads
    d = 0.0_dp
    vij = 0.0_dp
    !$omp parallel do num_threads(nthreads) schedule(dynamic, 128) &
    !$omp private(j, k, r, hij, fac, f, sum_i, rho_j, m_j) firstprivate(d, vij)
    do i = 1, n
      sum_i = 0.0_dp
      if (wall(i) /= 0) then
        drho(i) = 0.0_dp
        cycle
      end if
      do k = start(i), start(i + 1) - 1
        j = list(k)
        d(1:dim) = x(:, i) - x(:, j)
        call min_image(dim, lper, d(1:dim))
        r = sqrt(sum(d(1:dim) * d(1:dim)))
        hij = 0.5_dp * (h(i) + h(j))
        if (r <= 0.0_dp .or. r >= 2.0_dp * hij) cycle
        fac = kernel_dwdr(dim, r, hij) / r
        vij(1:dim) = v(:, i) - v(:, j)
        rho_j = rho(j)
        m_j = mass(j)
        if (wall(j) > 0 .and. .not. image(max(wall(j), 1_ip))) then
          rho_j = rho(i)
          if (mat(j) /= mat(i) .or. .not. keep_mass(mat(i))) m_j = dummy_mass(mass(j), rho(j), rho(i))
          if (free_slip(wall(j))) vij(1:dim) = 2.0_dp * sum(vij(1:dim) * normal(:, wall(j))) * normal(:, wall(j))
        end if
        f = 1.0_dp
        if (modified) f = (rho(i) * log_k(i) + rho_j) / ((1.0_dp + log_k(i)) * rho_j)
        if (kgc) call corrected_gradient(dim, lmat(:, :, i), d)
        sum_i = sum_i + m_j * f * fac * sum(vij(1:dim) * d(1:dim))
      end do
      drho(i) = sum_i
    end do
    !$omp end parallel do
