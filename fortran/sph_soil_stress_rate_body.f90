! The declarations and body of sph_soil's soil_stress_rate, included twice in sph_soil.f90: by
! soil_stress_rate, where dim is an argument, and by soil_stress_rate_3d, where dim is the constant 3.
! With dim known the compiler unrolls every loop over the axes (and drops the copies of
! runtime-length sections); the 3D results are bitwise the generic code's. Edit the pass here.
! Meson does not track Fortran include files: in a build directory of your own, touch
! sph_soil.f90 after editing this file (pip install . always builds afresh).
    integer, intent(in) :: n, nmat, nreg, nthreads
    real(dp), intent(in) :: x(dim, n), v(dim, n), mass(n), rho(n), h(n), lper(3)
    integer(ip), intent(in) :: mat(n), wall(n)
    type(material_t), intent(in) :: mats(nmat)
    logical, intent(in) :: free_slip(nreg), kgc
    logical, intent(in) :: image(nreg)   !< symmetry regions: their images are ordinary neighbours
    real(dp), intent(in) :: normal(dim, nreg)
    integer(i8), intent(in) :: start(n + 1)
    integer(ip), intent(in) :: list(*)
    real(dp), intent(in) :: lmat(dim, dim, *), sigma(6, n)
    real(dp), intent(out) :: dsigma(6, n), rate_max
    real(dp), intent(out) :: lgrad(3, 3, n)   !< the velocity gradient, for soil_stress_advance
    real(dp), intent(in), optional :: separation
    logical, intent(out), optional :: separated(n)
    integer :: i, j, a, b, ax(dim), model
    integer(i8) :: k
    ! fixed-size locals and explicit loops: a runtime-size temporary in the pair
    ! loop is a malloc per pair, which serialises the threads
    real(dp) :: d(3), gradw(3), vji(3), r, hij, vol, lg(3, 3), contact, threshold
    logical :: test
    ! the generic instance hands dim = 3 to the one compiled for it
    if (.not. dim_is_fixed) then
      if (dim == 3) then
        call soil_stress_rate_3d(n, x, v, mass, rho, h, mat, &
          wall, nmat, mats, nreg, free_slip, image, normal, &
          lper, start, list, kgc, lmat, sigma, dsigma, &
          rate_max, lgrad, nthreads, separation, separated)
        return
      end if
    end if
    ax = axes_of_dim(dim)
    threshold = 0.0_dp
    if (present(separation)) threshold = separation
    test = threshold > 0.0_dp .and. present(separated)
    if (present(separated)) separated = .false.
    rate_max = 0.0_dp
    d = 0.0_dp
    gradw = 0.0_dp
    vji = 0.0_dp
    !$omp parallel do num_threads(nthreads) schedule(dynamic, 128) &
    !$omp private(j, a, b, model, k, r, hij, vol, lg, contact) firstprivate(d, gradw, vji) reduction(max:rate_max)
    do i = 1, n
      dsigma(:, i) = 0.0_dp
      lgrad(:, :, i) = 0.0_dp
      if (wall(i) /= 0) cycle
      model = mats(mat(i))%model
      if (model /= model_drucker_prager .and. model /= model_hypoplastic) cycle
      lg = 0.0_dp
      contact = 0.0_dp
      do k = start(i), start(i + 1) - 1
        j = list(k)
        d(1:dim) = x(:, i) - x(:, j)
        call min_image(dim, lper, d(1:dim))
        r = sqrt(sum(d(1:dim) * d(1:dim)))
        hij = 0.5_dp * (h(i) + h(j))
        if (r <= 0.0_dp .or. r >= 2.0_dp * hij) cycle
        if (test .and. mat(j) == mat(i)) then
          ! real sand, or its mirror image across a symmetry plane; not the dummies of a wall
          if (wall(j) == 0) then
            contact = contact + mass(j) / rho(j) * kernel_w(dim, r, hij)
          else if (wall(j) > 0) then
            if (image(wall(j))) contact = contact + mass(j) / rho(j) * kernel_w(dim, r, hij)
          end if
        end if
        gradw(1:dim) = kernel_dwdr(dim, r, hij) / r * d(1:dim)
        if (kgc) call corrected_gradient(dim, lmat(:, :, i), gradw)
        if (wall(j) > 0 .and. .not. image(max(wall(j), 1_ip))) then
          vol = mass(j) / rho(i)
          vji(1:dim) = v(:, i) - v(:, j)
          if (free_slip(wall(j))) vji(1:dim) = sum(vji(1:dim) * normal(:, wall(j))) * normal(:, wall(j))
          vji(1:dim) = -vji(1:dim)
        else
          vol = mass(j) / rho(j)
          vji(1:dim) = v(:, j) - v(:, i)
        end if
        do b = 1, dim
          do a = 1, dim
            lg(ax(a), ax(b)) = lg(ax(a), ax(b)) + vol * vji(a) * gradw(b)
          end do
        end do
      end do
      if (test) then
        separated(i) = contact < threshold * mass(i) / rho(i) * kernel_w(dim, 0.0_dp, h(i))
        if (separated(i)) cycle
      end if
      lgrad(:, :, i) = lg
      associate (m => mats(mat(i)))
        if (model == model_drucker_prager) then
          call dp_stress_rate(sigma(:, i), lg, m%bulk, m%shear, m%alpha_phi, m%k_c, m%a_psi, dsigma(:, i))
        else
          call hypo_stress_rate(sigma(:, i), lg, m%hypo(1), m%hypo(2), m%hypo(3), m%hypo(4), m%p_max, &
                                dsigma(:, i))
          rate_max = max(rate_max, voigt_norm(dsigma(:, i)) / max(voigt_norm(sigma(:, i)), tiny(1.0_dp)))
        end if
      end associate
    end do
    !$omp end parallel do
