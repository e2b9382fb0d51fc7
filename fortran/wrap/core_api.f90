!> The f2py layer, pysph_f._core: plain arrays and scalars in and out, C kinds,
!> no derived types. Arrays are (component, particle), so numpy hands over
!> C-ordered (particle, component) arrays as Fortran-ordered views, no copy.
!> Long calls are threadsafe: they release the GIL.
module core_api
  use, intrinsic :: iso_c_binding, only: c_double, c_int
  implicit none

contains

  !> Validate a deck: status 0, the particle count, the estimated peak memory
  !> of the run (bytes) and the limit it was checked against (bytes, -1: none
  !> known); or status /= 0 and why (the estimate and limit as far as they got).
  subroutine deck_check(path, status, message, nparticles, memory_bytes, memory_limit)
    use sph_deck, only: deck_t, read_deck, max_message
    use sph_scene, only: scene_count
    character(len=*), intent(in) :: path
    integer(c_int), intent(out) :: status
    character(len=2048), intent(out) :: message
    real(c_double), intent(out) :: nparticles, memory_bytes, memory_limit
    type(deck_t) :: deck
    character(len=max_message) :: msg
    integer :: st
    call read_deck(path, deck, st, msg)
    status = st
    message = msg
    nparticles = 0
    if (st == 0) nparticles = real(scene_count(deck), c_double)
    memory_bytes = deck%memory_bytes
    memory_limit = deck%memory_available
  end subroutine deck_check

  !> The particles a valid deck's regions make, before step 0 (no run, no
  !> output): positions, masses, materials and the region (1-based) of each,
  !> in input order. n and dim as deck_check gave them.
  subroutine deck_scene(path, dim, n, x, m, mat, region, status, message)
    use sph_deck, only: deck_t, read_deck, max_message
    use sph_scene, only: scene_fill
    use sph_region, only: kept_count
    use sph_particles, only: particle_set
    character(len=*), intent(in) :: path
    integer(c_int), intent(in) :: dim, n
    real(c_double), intent(out) :: x(dim, n), m(n)
    integer(c_int), intent(out) :: mat(n), region(n)
    integer(c_int), intent(out) :: status
    character(len=2048), intent(out) :: message
    type(deck_t) :: deck
    type(particle_set) :: ps
    character(len=max_message) :: msg
    integer :: st, r, k, c
    x = 0
    m = 0
    mat = 0
    region = 0
    call read_deck(path, deck, st, msg)
    status = st
    message = msg
    if (st /= 0) return
    if (deck%dim /= dim) then
      status = 1
      message = 'deck_scene: dim does not match the deck''s'
      return
    end if
    call scene_fill(deck, ps)
    if (ps%n /= n) then
      status = 1
      message = 'deck_scene: n does not match the deck''s particle count'
      return
    end if
    x = ps%x
    m = ps%mass
    mat = ps%mat
    ! regions fill one after another, in input order
    k = 0
    do r = 1, deck%nregion
      c = int(kept_count(deck%dim, deck%nregion, deck%regions, r))
      region(k + 1:k + c) = r
      k = k + c
    end do
  end subroutine deck_scene

  !> Each region of a valid deck as the fill will make it, without filling:
  !> its particle count, its net volume (its shape less what later regions cut,
  !> m3) and its mass (kg, rho times the net volume). nreg from deck_region_count.
  subroutine deck_regions(path, nreg, count, volume, mass, status, message)
    use sph_deck, only: deck_t, read_deck, max_message
    use sph_region, only: kept_count, net_volume
    character(len=*), intent(in) :: path
    integer(c_int), intent(in) :: nreg
    real(c_double), intent(out) :: count(nreg), volume(nreg), mass(nreg)
    integer(c_int), intent(out) :: status
    character(len=2048), intent(out) :: message
    type(deck_t) :: deck
    character(len=max_message) :: msg
    integer :: st, r, terms
    real(kind(1.0d0)) :: v
    count = 0
    volume = 0
    mass = 0
    call read_deck(path, deck, st, msg)
    status = st
    message = msg
    if (st /= 0) return
    if (deck%nregion /= nreg) then
      status = 1
      message = 'deck_regions: nreg does not match the deck''s &region groups'
      return
    end if
    do r = 1, nreg
      count(r) = real(kept_count(deck%dim, deck%nregion, deck%regions, r), c_double)
      call net_volume(deck%dim, deck%nregion, deck%regions, r, v, terms)
      volume(r) = v
      mass(r) = deck%regions(r)%rho * v
    end do
  end subroutine deck_regions

  !> The deck documentation printed by sphf --help.
  subroutine deck_help_text(text)
    use sph_deck, only: deck_help
    character(len=32768), intent(out) :: text
    character(len=:), allocatable :: help
    call deck_help(help)
    text = help
  end subroutine deck_help_text

  !> Open a run from a deck. threads <= 0: the deck's value; output_path '': the deck's.
  !> status: 0 open, 2 deck refused, 4 the run could not start (output not writable), as sphf exits.
  subroutine sim_open(path, threads, output_path, status, message, n, dim)
    use sph_deck, only: deck_t, read_deck, max_message
    use sph_session, only: active, active_open
    use sph_simulation, only: simulation_init, simulation_finish
    character(len=*), intent(in) :: path, output_path
    integer(c_int), intent(in) :: threads
    integer(c_int), intent(out) :: status, n, dim
    character(len=2048), intent(out) :: message
    type(deck_t) :: deck
    character(len=max_message) :: msg
    integer :: st
    !f2py threadsafe
    n = 0
    dim = 0
    if (active_open) then
      call simulation_finish(active)
      active_open = .false.
    end if
    if (allocated(active)) deallocate (active)
    call read_deck(path, deck, st, msg)
    if (st /= 0) then
      st = 2
    else
      if (len_trim(output_path) > 0) deck%output_path = output_path
      allocate (active)
      call simulation_init(active, deck, int(threads), st, msg)
      if (st == 0) then
        active_open = .true.
        n = active%ps%n
        dim = active%ps%dim
      else
        st = 4
      end if
    end if
    status = st
    message = msg
  end subroutine sim_open

  !> Open a run for its restart: the run whose output is run_path, continued
  !> from its newest checkpoint into the same file. deck_path '': the deck
  !> stored in the run; else that deck, which must agree with the run's but for
  !> the keys a restart may change. status: 0 open, 2 deck refused or differing,
  !> 5 the file cannot be restarted (no checkpoint, not a pysph_f run), as sphf exits.
  subroutine sim_restart(run_path, deck_path, threads, status, message, n, dim, step)
    use sph_deck, only: deck_t, max_message
    use sph_session, only: active, active_open
    use sph_simulation, only: simulation_init, simulation_finish, simulation_restart_deck
    character(len=*), intent(in) :: run_path, deck_path
    integer(c_int), intent(in) :: threads
    integer(c_int), intent(out) :: status, n, dim, step
    character(len=2048), intent(out) :: message
    type(deck_t) :: deck
    character(len=max_message) :: msg
    integer :: st
    !f2py threadsafe
    n = 0
    dim = 0
    step = 0
    if (active_open) then
      call simulation_finish(active)
      active_open = .false.
    end if
    if (allocated(active)) deallocate (active)
    call simulation_restart_deck(trim(run_path), trim(deck_path), deck, st, msg)
    if (st == 0) then
      allocate (active)
      call simulation_init(active, deck, int(threads), st, msg, restart=trim(run_path))
      if (st == 0) then
        active_open = .true.
        n = active%ps%n
        dim = active%ps%dim
        step = active%step
      else if (st /= 5) then
        st = 4
      end if
    end if
    status = st
    message = msg
  end subroutine sim_restart

  !> Write a checkpoint of the open run now (it stands between two steps
  !> whenever sim_advance has returned); step: the step it holds.
  subroutine sim_checkpoint(status, message, step)
    use sph_deck, only: max_message
    use sph_session, only: active, active_open
    use sph_simulation, only: simulation_checkpoint
    integer(c_int), intent(out) :: status, step
    character(len=2048), intent(out) :: message
    character(len=max_message) :: msg
    integer :: st
    !f2py threadsafe
    step = 0
    if (.not. active_open) then
      status = 1
      message = 'no run is open; call sim_open first'
      return
    end if
    call simulation_checkpoint(active, st, msg)
    status = st
    message = msg
    step = active%step
  end subroutine sim_checkpoint

  !> Advance the open run by up to max_steps (0: any) or max_seconds (0: any).
  subroutine sim_advance(max_steps, max_seconds, status, message)
    use sph_deck, only: max_message
    use sph_session, only: active, active_open
    use sph_simulation, only: simulation_advance
    integer(c_int), intent(in) :: max_steps
    real(c_double), intent(in) :: max_seconds
    integer(c_int), intent(out) :: status
    character(len=2048), intent(out) :: message
    character(len=max_message) :: msg
    integer :: st
    !f2py threadsafe
    if (.not. active_open) then
      status = 1
      message = 'no run is open; call sim_open first'
      return
    end if
    call simulation_advance(active, int(max_steps), real(max_seconds, kind(1.0d0)), st, msg)
    status = st
    message = msg
  end subroutine sim_advance

  !> Progress of the open run.
  subroutine sim_status(step, t, dt, t_end, done, particle_steps, energy_error, threads)
    use sph_session, only: active, active_open
    integer(c_int), intent(out) :: step, done, threads
    real(c_double), intent(out) :: t, dt, t_end, particle_steps, energy_error
    step = 0
    t = 0
    dt = 0
    t_end = 0
    done = 1
    particle_steps = 0
    energy_error = 0
    threads = 0
    if (.not. active_open) return
    step = active%step
    t = active%t
    dt = active%dt_prev
    t_end = active%deck%t_end
    done = merge(1, 0, active%done)
    particle_steps = real(active%particle_steps, c_double)
    energy_error = active%energy_error
    threads = active%nthreads
  end subroutine sim_status

  !> Fields of the open run at its current time, in input (id) order. The symmetry pool's slots
  !> (mirror images, parked slots) are placed and synced afresh at the start of each step and
  !> not advanced by it: they hold their sources' state of the step's start.
  subroutine sim_fields(dim, n, x, v, rho, p, e, h, m, mat)
    use sph_session, only: active, active_open
    integer(c_int), intent(in) :: dim, n
    real(c_double), intent(out) :: x(dim, n), v(dim, n), rho(n), p(n), e(n), h(n), m(n)
    integer(c_int), intent(out) :: mat(n)
    integer :: i, k
    if (.not. active_open) return
    if (active%ps%n /= n .or. active%ps%dim /= dim) return
    do i = 1, n
      k = active%ps%id(i)
      x(:, k) = active%ps%x(:, i)
      v(:, k) = active%ps%v(:, i)
      rho(k) = active%ps%rho(i)
      p(k) = active%ps%p(i)
      e(k) = active%ps%e(i)
      h(k) = active%ps%h(i)
      m(k) = active%ps%mass(i)
      mat(k) = active%ps%mat(i)
    end do
  end subroutine sim_fields

  !> Write the run's summary and close its output.
  subroutine sim_close()
    use sph_session, only: active, active_open
    use sph_simulation, only: simulation_finish
    if (active_open) call simulation_finish(active)
    active_open = .false.
    if (allocated(active)) deallocate (active)
  end subroutine sim_close

  !> Cubic-spline kernel W and dW/dr at distances r for smoothing length h.
  subroutine kernel_values(dim, m, r, h, w, dwdr)
    use sph_kernel, only: kernel_w_dwdr
    integer(c_int), intent(in) :: dim, m
    real(c_double), intent(in) :: r(m), h
    real(c_double), intent(out) :: w(m), dwdr(m)
    integer :: i
    do i = 1, m
      call kernel_w_dwdr(int(dim), r(i), h, w(i), dwdr(i))
    end do
  end subroutine kernel_values

  !> The rate passes' kernel for one neighbour row (kernel_gradient_factors), from squared
  !> distances r2 and pair smoothing lengths h: distances r and factors fac = dW/dr / r;
  !> fac_pairwise: kernel_dwdr(dim, r, h) / r pair by pair where 0 < r < 2h, else 0, the
  !> form the passes had before, which fac must equal to the bit.
  subroutine kernel_gradient_row(dim, m, r2, h, r, fac, fac_pairwise)
    use sph_kernel, only: kernel_gradient_factors, kernel_dwdr
    integer(c_int), intent(in) :: dim, m
    real(c_double), intent(in) :: r2(m), h(m)
    real(c_double), intent(out) :: r(m), fac(m), fac_pairwise(m)
    integer :: i
    call kernel_gradient_factors(int(dim), int(m), r2, h, r, fac)
    do i = 1, m
      fac_pairwise(i) = 0.0_c_double
      if (r(i) > 0.0_c_double .and. r(i) < 2.0_c_double * h(i)) fac_pairwise(i) = kernel_dwdr(int(dim), r(i), h(i)) / r(i)
    end do
  end subroutine kernel_gradient_row

  !> Neighbour rows of particles (x, h), in input order: counts(i) neighbours of
  !> particle i (1-based indices) in pairs(start_i : start_i + counts(i) - 1), rows
  !> stored one after another. status 1: more than maxpairs; 2: support too long
  !> for a periodic box. prior_pairs >= 0: build into a list left by an earlier build
  !> of that many pairs (its room: that count and an eighth), as a run's later steps
  !> do; < 0: a fresh list, as the first step.
  subroutine neighbour_rows(dim, n, x, h, periodic, lo, hi, maxpairs, threads, prior_pairs, counts, pairs, &
                            npairs, status)
    use sph_neighbours, only: neighbour_list, neighbours_sort, neighbours_build, neighbours_free, list_room
    integer(c_int), intent(in) :: dim, n, maxpairs, threads, prior_pairs
    real(c_double), intent(in) :: x(dim, n), h(n), lo(3), hi(3)
    integer(c_int), intent(in) :: periodic(3)
    integer(c_int), intent(out) :: counts(n), pairs(maxpairs), npairs, status
    type(neighbour_list) :: nl
    real(c_double), allocatable :: xs(:, :), hs(:)
    integer, allocatable :: inverse(:)
    integer :: i, j, st, pos
    integer(kind=8) :: k
    !f2py threadsafe
    call neighbours_sort(nl, int(dim), int(n), x, h, periodic /= 0, lo, hi, 1.0d0, int(threads), st)
    status = 0
    npairs = 0
    counts = 0
    if (st /= 0) then
      status = 2
      return
    end if
    allocate (xs(dim, n), hs(n), inverse(n))
    do i = 1, n
      xs(:, i) = x(:, nl%perm(i))
      hs(i) = h(nl%perm(i))
      inverse(nl%perm(i)) = i
    end do
    if (prior_pairs >= 0) then
      nl%npairs = prior_pairs
      allocate (nl%list(list_room(int(prior_pairs, kind=8))))
    end if
    call neighbours_build(nl, int(dim), int(n), xs, hs, 1.0d0, int(threads))
    if (nl%npairs > maxpairs) then
      status = 1
      npairs = int(nl%npairs)
      return
    end if
    pos = 0
    do j = 1, n
      i = inverse(j)
      counts(j) = int(nl%start(i + 1) - nl%start(i))
      do k = nl%start(i), nl%start(i + 1) - 1
        pos = pos + 1
        pairs(pos) = nl%perm(nl%list(k))
      end do
    end do
    npairs = pos
    call neighbours_free(nl)
  end subroutine neighbour_rows

  !> Rates of an ideal gas: continuity, momentum, energy (with viscosity) and
  !> smoothing length, for particles given in any order, returned in that order.
  !> standard /= 0: the momentum pair term p_i/rho_i^2 + p_j/rho_j^2 (else the paper's).
  !> mat: a material index per particle (one EOS for all; it tells pairs of different
  !> materials apart); held /= 0: those pairs take the kernel gradient held below q = 2/3.
  !> own_energy /= 0: &numerics energy_form = 'own_stress' (else the paper's eq. 8c).
  subroutine gas_rates(dim, n, x, v, rho, e, h, m, gamma, alpha, beta, eps_phi, kgc, threads, standard, &
                       mat, held, own_energy, drho, dv, de, dh, p, status)
    use sph_neighbours, only: neighbour_list, neighbours_sort, neighbours_build
    use sph_rates, only: kinematic_rates, momentum_energy_rate, smoothing_length_rate, particle_volumes
    use sph_eos, only: ideal_gas_pressure, ideal_gas_sound_speed
    integer(c_int), intent(in) :: dim, n, threads, kgc, standard, held, own_energy
    integer(c_int), intent(in) :: mat(n)
    real(c_double), intent(in) :: x(dim, n), v(dim, n), rho(n), e(n), h(n), m(n)
    real(c_double), intent(in) :: gamma, alpha, beta, eps_phi
    real(c_double), intent(out) :: drho(n), dv(dim, n), de(n), dh(n), p(n)
    integer(c_int), intent(out) :: status
    type(neighbour_list) :: nl
    real(c_double), allocatable :: xs(:, :), vs(:, :), rs(:), es(:), hs(:), ms(:), ps(:), cs(:), vols(:)
    real(c_double), allocatable :: drs(:), dvs(:, :), des(:), dhs(:), phim(:), lmat(:, :, :), power(:)
    real(c_double) :: lper(3), no_normal(dim, 1), no_sigma(6, 1), no_gradient(3, 3, 1)
    integer(c_int), allocatable :: no_wall(:), mats(:)
    logical, allocatable :: no_keep(:)
    logical :: no_separated(1)
    integer :: i, k, st, nfall
    !f2py threadsafe
    call neighbours_sort(nl, int(dim), int(n), x, h, [.false., .false., .false.], [0d0, 0d0, 0d0], &
                         [0d0, 0d0, 0d0], 1.0d0, int(threads), st)
    status = st
    if (st /= 0) return
    allocate (xs(dim, n), vs(dim, n), rs(n), es(n), hs(n), ms(n), ps(n), cs(n))
    allocate (drs(n), dvs(dim, n), des(n), dhs(n), phim(n))
    do i = 1, n
      k = nl%perm(i)
      xs(:, i) = x(:, k)
      vs(:, i) = v(:, k)
      rs(i) = rho(k)
      es(i) = e(k)
      hs(i) = h(k)
      ms(i) = m(k)
    end do
    call neighbours_build(nl, int(dim), int(n), xs, hs, 1.0d0, int(threads))
    ps = ideal_gas_pressure(gamma, rs, es)
    cs = ideal_gas_sound_speed(gamma, rs, ps)
    lper = 0
    allocate (lmat(dim, dim, n))
    des = 0    ! no density ratios here: the standard form; des is overwritten by the momentum pass
    allocate (no_wall(n), power(n), mats(n), no_keep(n))
    no_wall = 0
    no_keep = .false.
    do i = 1, n
      mats(i) = mat(nl%perm(i))
    end do
    no_normal = 0
    no_sigma = 0
    allocate (vols(n))
    call particle_volumes(int(n), ms, rs, vols, int(threads))
    call kinematic_rates(int(dim), int(n), xs, vs, vs, ms, rs, vols, hs, lper, nl%start, nl%list, kgc /= 0, 0.1d0, lmat, &
                         nfall, no_keep, 0, reshape([.false.], [1, 1]), 0d0, des, no_wall, no_wall, 1, &
                         [.false.], .false., [.false.], 1, &
                         [.false.], [.false.], no_normal, drs, no_gradient, 0d0, no_separated, int(threads))
    call smoothing_length_rate(int(dim), int(n), hs, rs, drs, dhs, int(threads))
    call momentum_energy_rate(int(dim), int(n), xs, vs, ms, rs, vols, ps, cs, hs, lper, alpha, beta, eps_phi, &
                              nl%start, nl%list, kgc /= 0, lmat, .false., no_sigma, no_wall, mats, &
                              int(maxval([1, mats])), [(.false., i = 1, maxval([1, mats]))], &
                              .true., 1, [.false.], [.false.], &
                              no_normal, standard /= 0, dvs, des, phim, power, int(threads), held=held /= 0, &
                              own_energy=own_energy /= 0)
    do i = 1, n
      k = nl%perm(i)
      drho(k) = drs(i)
      dv(:, k) = dvs(:, i)
      de(k) = des(i)
      dh(k) = dhs(i)
      p(k) = ps(i)
    end do
  end subroutine gas_rates

  !> The first pass of a step (sph_rates' kinematic_rates) over one soil material
  !> in free space, for particles in any order: the velocity gradient on the 3D
  !> axes (lgrad(a, b, i) = d v_a / d x_b), the standard density rate, and with
  !> kgc /= 0 the corrected gradient; nfall counts the KGC fallbacks.
  subroutine kinematic_fields(dim, n, x, v, rho, h, m, kgc, threads, lgrad, drho, nfall, status)
    use sph_neighbours, only: neighbour_list, neighbours_sort, neighbours_build
    use sph_rates, only: kinematic_rates, particle_volumes
    integer(c_int), intent(in) :: dim, n, kgc, threads
    real(c_double), intent(in) :: x(dim, n), v(dim, n), rho(n), h(n), m(n)
    real(c_double), intent(out) :: lgrad(3, 3, n), drho(n)
    integer(c_int), intent(out) :: nfall, status
    type(neighbour_list) :: nl
    real(c_double), allocatable :: xs(:, :), vs(:, :), rs(:), hs(:), ms(:), drs(:), lks(:), lmat(:, :, :), lgs(:, :, :)
    real(c_double), allocatable :: vols(:)
    integer(c_int), allocatable :: no_wall(:), mats(:)
    logical, allocatable :: no_keep(:)
    real(c_double) :: lper(3), no_normal(dim, 1)
    logical :: no_separated(1)
    integer :: i, k, st, nf
    !f2py threadsafe
    call neighbours_sort(nl, int(dim), int(n), x, h, [.false., .false., .false.], [0d0, 0d0, 0d0], &
                         [0d0, 0d0, 0d0], 1.0d0, int(threads), st)
    status = st
    if (st /= 0) return
    allocate (xs(dim, n), vs(dim, n), rs(n), hs(n), ms(n), drs(n), lks(n), lmat(dim, dim, n), lgs(3, 3, n))
    do i = 1, n
      k = nl%perm(i)
      xs(:, i) = x(:, k)
      vs(:, i) = v(:, k)
      rs(i) = rho(k)
      hs(i) = h(k)
      ms(i) = m(k)
    end do
    call neighbours_build(nl, int(dim), int(n), xs, hs, 1.0d0, int(threads))
    lper = 0
    lks = 0
    no_normal = 0
    allocate (no_wall(n), mats(n), no_keep(n))
    no_wall = 0
    mats = 1
    no_keep = .false.
    allocate (vols(n))
    call particle_volumes(int(n), ms, rs, vols, int(threads))
    call kinematic_rates(int(dim), int(n), xs, vs, vs, ms, rs, vols, hs, lper, nl%start, nl%list, kgc /= 0, 0.1d0, lmat, &
                         nf, no_keep, 0, reshape([.false.], [1, 1]), 0d0, lks, no_wall, mats, 1, &
                         [.true.], .true., [.true.], 1, &
                         [.false.], [.false.], no_normal, drs, lgs, 0d0, no_separated, int(threads))
    nfall = nf
    do i = 1, n
      k = nl%perm(i)
      lgrad(:, :, k) = lgs(:, :, i)
      drho(k) = drs(i)
    end do
  end subroutine kinematic_fields

  !> Density rate by the standard (mode 0), modified everywhere (1) or modified
  !> at interfaces (2) continuity equation, for particles in any order.
  !> pair(a, b) /= 0: materials a and b may use the modified form (mode 2).
  !> phase(a): 1 a soil, 2 a gas in gauge form, 0 any other (the soil-gas pair rules; all 0: none).
  subroutine continuity_rates(dim, n, x, v, rho, h, m, mat, mode, ratio_threshold, nm, pair, threads, phase, drho, &
                              log_k, status)
    use sph_neighbours, only: neighbour_list, neighbours_sort, neighbours_build
    use sph_rates, only: kinematic_rates, particle_volumes
    integer(c_int), intent(in) :: dim, n, mode, threads, nm
    real(c_double), intent(in) :: x(dim, n), v(dim, n), rho(n), h(n), m(n), ratio_threshold
    integer(c_int), intent(in) :: mat(n), pair(nm, nm), phase(nm)
    real(c_double), intent(out) :: drho(n), log_k(n)
    integer(c_int), intent(out) :: status
    type(neighbour_list) :: nl
    real(c_double), allocatable :: xs(:, :), vs(:, :), rs(:), hs(:), ms(:), drs(:), lks(:), lmat(:, :, :), vols(:)
    integer(c_int), allocatable :: mats(:), no_wall(:)
    real(c_double) :: lper(3), no_normal(dim, 1), no_gradient(3, 3, 1)
    logical, allocatable :: no_keep(:), no_material(:)
    logical :: no_separated(1)
    integer :: i, k, st, nfall
    !f2py threadsafe
    call neighbours_sort(nl, int(dim), int(n), x, h, [.false., .false., .false.], [0d0, 0d0, 0d0], &
                         [0d0, 0d0, 0d0], 1.0d0, int(threads), st)
    status = st
    if (st /= 0) return
    allocate (xs(dim, n), vs(dim, n), rs(n), hs(n), ms(n), drs(n), lks(n), mats(n))
    do i = 1, n
      k = nl%perm(i)
      xs(:, i) = x(:, k)
      vs(:, i) = v(:, k)
      rs(i) = rho(k)
      hs(i) = h(k)
      ms(i) = m(k)
      mats(i) = mat(k)
    end do
    call neighbours_build(nl, int(dim), int(n), xs, hs, 1.0d0, int(threads))
    lper = 0
    lks = 0
    allocate (lmat(dim, dim, 1))
    if (any(mat < 1 .or. mat > nm)) then
      status = 3
      return
    end if
    allocate (no_wall(n), no_material(nm))
    no_material = .false.
    no_wall = 0
    no_normal = 0
    allocate (no_keep(n))
    no_keep = .false.
    allocate (vols(n))
    call particle_volumes(int(n), ms, rs, vols, int(threads))
    ! ln k_i made by the pass from each row (mode 1 everywhere, 2 at the pairs' interfaces), as in a step
    call kinematic_rates(int(dim), int(n), xs, vs, vs, ms, rs, vols, hs, lper, nl%start, nl%list, .false., 0.1d0, lmat, &
                         nfall, no_keep, int(mode), pair /= 0, ratio_threshold, lks, no_wall, mats, int(nm), &
                         no_material, .false., no_material, 1, &
                         [.false.], [.false.], no_normal, drs, no_gradient, 0d0, no_separated, int(threads), &
                         phase=int(phase))
    do i = 1, n
      drho(nl%perm(i)) = drs(i)
      log_k(nl%perm(i)) = lks(i)
    end do
  end subroutine continuity_rates

  !> The KGC matrices (eq. 22, the inverse of eq. 21's moment matrix) of particles in any order,
  !> some of them a wall's dummies (wall(i) = 1: a fixed no-slip wall, 0: a real particle), with
  !> the soil-gas pair rules of phase(a) (1 a soil, 2 a gas in gauge form, 0 any other; all 0:
  !> none). status: 0, or 3 for a material outside 1..nm or a wall other than 0 and 1.
  subroutine kgc_matrices(dim, n, x, rho, h, m, mat, wall, nm, phase, threads, lmat, status)
    use sph_neighbours, only: neighbour_list, neighbours_sort, neighbours_build
    use sph_rates, only: kinematic_rates, particle_volumes
    integer(c_int), intent(in) :: dim, n, nm, threads
    real(c_double), intent(in) :: x(dim, n), rho(n), h(n), m(n)
    integer(c_int), intent(in) :: mat(n), wall(n), phase(nm)
    real(c_double), intent(out) :: lmat(dim, dim, n)
    integer(c_int), intent(out) :: status
    type(neighbour_list) :: nl
    real(c_double), allocatable :: xs(:, :), vs(:, :), rs(:), hs(:), ms(:), drs(:), lks(:), lms(:, :, :), vols(:)
    integer(c_int), allocatable :: mats(:), walls(:)
    real(c_double) :: lper(3), no_normal(dim, 1), no_gradient(3, 3, 1)
    logical, allocatable :: no_keep(:), no_material(:), no_pair(:, :)
    logical :: no_separated(1)
    integer :: i, k, st, nfall
    !f2py threadsafe
    lmat = 0
    status = 3
    if (any(mat < 1 .or. mat > nm) .or. any(wall < 0 .or. wall > 1)) return
    call neighbours_sort(nl, int(dim), int(n), x, h, [.false., .false., .false.], [0d0, 0d0, 0d0], &
                         [0d0, 0d0, 0d0], 1.0d0, int(threads), st)
    status = st
    if (st /= 0) return
    allocate (xs(dim, n), vs(dim, n), rs(n), hs(n), ms(n), drs(n), lks(n), mats(n), walls(n), lms(dim, dim, n))
    do i = 1, n
      k = nl%perm(i)
      xs(:, i) = x(:, k)
      rs(i) = rho(k)
      hs(i) = h(k)
      ms(i) = m(k)
      mats(i) = mat(k)
      walls(i) = wall(k)
    end do
    vs = 0
    call neighbours_build(nl, int(dim), int(n), xs, hs, 1.0d0, int(threads))
    lper = 0
    lks = 0
    no_normal = 0
    allocate (no_keep(n), no_material(nm), no_pair(nm, nm), vols(n))
    no_keep = .false.
    no_pair = .false.
    no_material = .false.
    call particle_volumes(int(n), ms, rs, vols, int(threads))
    call kinematic_rates(int(dim), int(n), xs, vs, vs, ms, rs, vols, hs, lper, nl%start, nl%list, .true., 0.1d0, lms, &
                         nfall, no_keep, 0, no_pair, 0d0, lks, walls, mats, int(nm), &
                         no_material, .false., no_material, 1, &
                         [.false.], [.false.], no_normal, drs, no_gradient, 0d0, no_separated, int(threads), &
                         phase=int(phase))
    do i = 1, n
      lmat(:, :, nl%perm(i)) = lms(:, :, i)
    end do
  end subroutine kgc_matrices

  !> JWL pressure and squared sound speed (analytic) at states (rho, e).
  subroutine jwl_values(m, rho, e, rho0, a, b, r1, r2, w, p, c2)
    use sph_eos, only: jwl_pressure, jwl_sound_speed_squared
    integer(c_int), intent(in) :: m
    real(c_double), intent(in) :: rho(m), e(m), rho0, a, b, r1, r2, w
    real(c_double), intent(out) :: p(m), c2(m)
    p = jwl_pressure(rho0, a, b, r1, r2, w, rho, e)
    c2 = jwl_sound_speed_squared(rho0, a, b, r1, r2, w, rho, e, p)
  end subroutine jwl_values

  !> Gauge pressure and sound speed of an ideal gas in an atmosphere (p_amb at rho_amb) at states
  !> (rho, e), by the solver's own EOS dispatch (sph_materials's materials_eos); n_floor counts the
  !> states whose absolute pressure is not positive.
  subroutine ambient_gas_values(m, rho, e, gamma, p_amb, rho_amb, p, c, n_floor)
    use sph_kinds, only: dp, ip
    use sph_materials, only: material_t, model_ideal_gas, materials_eos
    integer(c_int), intent(in) :: m
    real(c_double), intent(in) :: rho(m), e(m), gamma, p_amb, rho_amb
    real(c_double), intent(out) :: p(m), c(m)
    integer(c_int), intent(out) :: n_floor
    type(material_t) :: gas(1)
    integer(ip) :: mat(m)
    real(dp) :: burn(m), sigma(6, m)
    integer :: n_c_floor, nf
    gas(1)%model = model_ideal_gas
    gas(1)%gamma = gamma
    gas(1)%p_ambient = p_amb
    gas(1)%rho0 = rho_amb
    mat = 1
    burn = 0.0_dp
    sigma = 0.0_dp
    call materials_eos(1, gas, m, mat, rho, e, burn, sigma, p, c, nf, n_c_floor, 1)
    n_floor = nf
  end subroutine ambient_gas_values

  !> The wall contact of one particle (sph_walls): its velocity v after touching
  !> a wall of velocity vw and outward unit normal at friction mu.
  subroutine wall_contact_impulse(dim, normal, vw, mu, v)
    use sph_walls, only: contact_impulse
    integer(c_int), intent(in) :: dim
    real(c_double), intent(in) :: normal(dim), vw(dim), mu
    real(c_double), intent(inout) :: v(dim)
    call contact_impulse(dim, normal, vw, mu, v)
  end subroutine wall_contact_impulse

end module core_api
