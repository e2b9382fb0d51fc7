! The declarations and body of sph_rates's kgc_matrices, included twice in sph_rates.f90: by
! kgc_matrices, where dim is an argument, and by kgc_matrices_3d, where dim is the constant 3.
! With dim known the compiler unrolls every loop over the axes (and drops the copies of
! runtime-length sections); the 3D results are bitwise the generic code's. Edit the pass here.
! Meson does not track Fortran include files: in a build directory of your own, touch
! sph_rates.f90 after editing this file (pip install . always builds afresh).
    integer, intent(in) :: n, nthreads
    real(dp), intent(in) :: x(dim, n), mass(n), rho(n), h(n), lper(3), det_min
    integer(i8), intent(in) :: start(n + 1)
    integer(ip), intent(in) :: list(*)
    real(dp), intent(inout) :: lmat(dim, dim, n)
    integer, intent(out) :: n_fallback
    logical, intent(in), optional :: keep(n)
    integer :: i, j, a, b
    integer(i8) :: k
    real(dp) :: d(dim), r, hij, fac, m(dim, dim), det
    ! the generic instance hands dim = 3 to the one compiled for it
    if (.not. dim_is_fixed) then
      if (dim == 3) then
        call kgc_matrices_3d(n, x, mass, rho, h, lper, start, &
          list, det_min, lmat, n_fallback, nthreads, keep)
        return
      end if
    end if
    n_fallback = 0
    !$omp parallel do num_threads(nthreads) schedule(dynamic, 128) private(j, k, a, b, d, r, hij, fac, m, det) &
    !$omp reduction(+:n_fallback)
    do i = 1, n
      m = 0.0_dp
      if (present(keep)) then
        if (keep(i)) cycle
      end if
      if (start(i + 1) == start(i)) then
        ! no row (parked, or a mirror image that takes its source's): not a fallback
        lmat(:, :, i) = 0.0_dp
        do a = 1, dim
          lmat(a, a, i) = 1.0_dp
        end do
        cycle
      end if
      do k = start(i), start(i + 1) - 1
        j = list(k)
        d = x(:, i) - x(:, j)
        call min_image(dim, lper, d)
        r = sqrt(sum(d * d))
        hij = 0.5_dp * (h(i) + h(j))
        if (r <= 0.0_dp .or. r >= 2.0_dp * hij) cycle
        fac = mass(j) / rho(j) * kernel_dwdr(dim, r, hij) / r
        do b = 1, dim
          do a = 1, dim
            m(a, b) = m(a, b) - fac * d(a) * d(b)     ! x_ji = -x_ij
          end do
        end do
      end do
      call invert_small(dim, m, lmat(:, :, i), det)
      if (.not. (det >= det_min)) then
        n_fallback = n_fallback + 1
        lmat(:, :, i) = 0.0_dp
        do a = 1, dim
          lmat(a, a, i) = 1.0_dp
        end do
      end if
    end do
    !$omp end parallel do
