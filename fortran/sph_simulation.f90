!> The driver: a run's whole state and the main step, which follows the
!> paper's flowchart (Fig. 4) one phase per line of single_step.
module sph_simulation
  use, intrinsic :: ieee_arithmetic, only: ieee_is_finite
  use omp_lib, only: omp_get_num_procs, omp_get_wtime
  use sph_kinds, only: dp, ip, i8
  use sph_deck, only: deck_t, max_message, wall_free_slip, wall_symmetry, read_deck, deck_difference
  use sph_symmetry, only: symmetry_planes, symmetry_place, symmetry_sync, symmetry_twins, sync_state, sync_eos, &
                          sync_kgc, sync_dummy_kgc, sync_dummy_stress
  use sph_particles, only: particle_set, particles_permute
  use sph_region, only: region_is_fixed
  use sph_neighbours, only: neighbour_list, neighbours_sort, neighbours_keep_order, neighbours_build
  use sph_materials, only: materials_eos, is_soil, is_ambient_gas, pair_phase
  use sph_rates, only: kinematic_rates, momentum_energy_rate, smoothing_length_rate, summation_density, particle_volumes, &
                       body_forces
  use sph_soil, only: soil_stress_rate, soil_stress_advance, soil_admissible, soil_release_separated
  use sph_walls, only: walls_update, walls_crossing, wall_stress_extrapolate, wall_velocity_mirror, walls_contact, &
                       walls_clear_of, contact_none, contact_frictionless, contact_friction
  use sph_guards, only: guard_state, guard_name, guard_none, guard_time_step
  use sph_integrate, only: leapfrog_predict_listed, leapfrog_correct_listed, leapfrog_drift_listed, cfl_time_step, &
                           density_time_step, &
                           density_floor, igs_advance
  use sph_scene, only: scene_fill, scene_count
  use sph_burn, only: burn_lighting_times, burn_update
  use sph_diagnostics, only: energy_sums, phase_timers, timer_start, timer_stop, phase_names, nphase, &
                             ph_neighbours, ph_eos, ph_continuity, ph_stress, ph_momentum, ph_integrate, ph_output
  use sph_io, only: io_file, io_create, io_write_frame, io_add_diagnostics, io_close, io_set_real, ndiag, &
                    io_write_fault, io_set_attribute, io_write_checkpoint, io_read_run, io_open_restart, io_resume
  use sph_signals, only: signal_pending
  use sph_strings, only: itoa, rtoa
  implicit none
  private
  public :: simulation, simulation_init, simulation_advance, simulation_finish, single_step
  public :: simulation_checkpoint, simulation_restart_deck

  !> The run's scalars a checkpoint holds besides the particle arrays (pack_state
  !> and unpack_state keep the order). Everything else a step reads is either in
  !> the particle arrays or recomputed before use within the step.
  integer, parameter :: nstate = 32
  character(len=24), parameter :: state_names(nstate) = [character(len=24) :: &
    'step', 't', 'dt', 'dt_prev', 'dt_cfl', 'next_frame', 'chemical', 'wall_work', 'damping_work', 'total0', &
    'energy_error', 'max_abs_energy_error', 'dt_first', 'stress_rate_max', 'wall_depth', 'n_crossed', 'n_lit', &
    'n_dt_over_cfl', 'n_h_capped', 'particle_steps', 'wall_seconds', 'restarts', 'n_substepped', 'max_substeps', &
    'dt_by', 'asleep_ready', 'contact_work', 'n_contact', 'kinetic_peak', 'rest_since', 'computed_steps', &
    'pair_steps']
  !> the checkpoint also holds the phase timers, so that a restarted run's seconds_* sum
  !> over its parts as wall_seconds does (older checkpoints lack them: they start at 0)
  integer, parameter :: ncheckpoint = nstate + nphase

  type :: simulation
    type(deck_t) :: deck
    type(particle_set) :: ps
    type(neighbour_list) :: nl
    type(io_file) :: out
    type(phase_timers) :: timers
    integer :: nthreads = 1
    integer :: step = 0
    real(dp) :: t = 0.0_dp
    real(dp) :: dt = 0.0_dp, dt_prev = 0.0_dp, dt_cfl = 0.0_dp
    real(dp) :: next_frame = 0.0_dp
    real(dp) :: lper(3) = 0.0_dp, box_lo(3) = 0.0_dp
    logical :: done = .false.
    logical :: write_output = .true.
    ! energy bookkeeping
    real(dp) :: kinetic = 0.0_dp, internal = 0.0_dp, potential = 0.0_dp
    real(dp) :: chemical = 0.0_dp, wall_work = 0.0_dp
    real(dp) :: total0 = 0.0_dp, energy_error = 0.0_dp, max_abs_energy_error = 0.0_dp
    real(dp) :: momentum(3) = 0.0_dp, pmax = 0.0_dp
    real(dp) :: damping_work = 0.0_dp
    real(dp) :: contact_work = 0.0_dp      !< energy the wall contact took (kinetic + potential), J
    real(dp) :: kinetic_peak = 0.0_dp      !< largest kinetic energy from t = 0 on, J (for &run rest_fraction)
    real(dp) :: rest_since = -1.0_dp       !< time from which the kinetic energy has stayed below rest_fraction
                                           !< of its peak; -1 while it has not
    logical :: at_rest = .false.           !< it has stayed there for rest_time: the run stops
    real(dp) :: dt_first = 0.0_dp          !< the first step, for the default dt_min guard
    real(dp) :: stress_rate_max = 0.0_dp   !< largest |dsigma|/|sigma| of a hypoplastic particle, 1/s
    ! walls, from the deck's regions: free slip and normal of each (unused for real regions)
    integer :: nreg = 1
    logical, allocatable :: free_slip(:)
    real(dp), allocatable :: wall_normal(:, :)
    ! counters
    integer :: n_crossed = 0               !< real particles that ever crossed into a wall
    integer :: n_contact = 0               !< real particles the wall contact put back on a first dummy layer this step
    integer :: n_separated = 0             !< soil particles separated from the continuum this step (stress-free)
    logical, allocatable :: separated(:)   !< which, from the stress rates to the stress update of a step
    integer :: contact_mode = 0            !< &numerics wall_contact as contact_none, _frictionless, _friction
    real(dp) :: wall_depth = 0.0_dp        !< deepest reach of a real particle into a wall this step, in dx
    integer :: n_mapped = 0                !< soil stresses the return mapping changed this step
    integer :: n_floored = 0               !< hypoplastic stresses floored this step
    integer :: n_density_floored = 0       !< densities at their material's floor this step
    integer :: n_substepped = 0            !< hypoplastic stresses integrated in substeps this step
    integer :: dt_by = 0                   !< what set dt: 1 waves (CFL), 2 hypoplastic stress rate, 3 density
                                           !< rate, 4 detonation front, 5 the deck's fixed dt, 6 a frame or t_end
    integer :: max_substeps = 0            !< the most substeps one took this step
    real(dp), allocatable :: lgrad(:, :, :)   !< soil velocity gradient of the step, for the substeps
    type(symmetry_planes) :: sym           !< symmetry planes by mirror images (wall = 'symmetry' regions)
    logical, allocatable :: image(:)       !< per region: a symmetry region (its particles are images)
    logical :: has_density_floor = .false.
    logical :: has_free_slip = .false.     !< any free-slip wall: its dummies mirror the velocity beside them
    real(dp), allocatable :: v_mirror(:, :)   !< v with free-slip dummies mirrored, for the soil's velocity gradient
                                              !< (3 reals a particle beyond bytes_per_particle, soil with free slip only)
    real(dp), allocatable :: rho_min(:)    !< density floor of each material (0: none)
    logical, allocatable :: keep_mass(:)   !< soil: a dummy of its own material keeps its mass in a pair
    logical, allocatable :: soil_material(:)   !< the materials with a stress (whose velocity gradient is made)
    integer :: n_pressure_floor = 0        !< particles at the pressure floor this step
    integer :: n_sound_floor = 0           !< particles whose c^2 came out negative this step
    integer :: n_lit = 0                   !< explosive particles lit so far
    integer :: n_kgc_fallback = 0          !< particles whose KGC matrix was ill-conditioned this step
    integer(i8) :: n_h_capped = 0          !< particle-steps whose h was capped by h_max
    integer :: n_dt_over_cfl = 0           !< steps whose fixed dt exceeded the CFL limit
    integer(i8) :: particle_steps = 0
    integer(i8) :: computed_steps = 0      !< particle-steps with a row: what the rate passes computed
    integer(i8) :: pair_steps = 0          !< neighbour pairs (list entries) summed over the steps
    real(dp) :: wall_start = 0.0_dp
    ! checkpoints
    logical :: frame_written = .false.     !< this step wrote a frame
    integer :: checkpoint_step = -1        !< step of the newest checkpoint this session wrote
    real(dp) :: checkpoint_time = 0.0_dp   !< and its wall-clock time (omp_get_wtime)
    integer :: restarts = 0                !< times this run has been restarted
    ! the active set (&numerics active_set)
    logical :: asleep_ready = .false.      !< the soil at rest has been put to sleep (first step with t >= 0)
    integer :: asleep_steps = 0            !< steps completed since (from 2 on a sleeper's state is frozen)
    logical :: any_frozen = .false.        !< ps%frozen may hold a .true.
    !> the particles the leapfrog advances, in order: all but the frozen sleepers (mark_frozen)
    integer(ip), allocatable :: moving(:)
    integer :: n_moving = 0
    !> the walls' watch (walls_contact, walls_crossing) may look at sim%moving alone: the frozen
    !> sleepers are clear of every wall, which is fixed (walls_clear_of, asked once a process)
    logical :: walls_skip_frozen = .false.
    logical :: walls_asked = .false.
    integer :: n_asleep = 0                !< particles not computed this step (counted for the diagnostics)
  end type simulation

contains

  !> Build the scene of a validated deck, open the output. threads <= 0 takes
  !> the deck's value (0 there: every core). restart: the output of this run
  !> (deck from simulation_restart_deck), continued from its newest checkpoint
  !> instead of created (status 5 when the checkpoint does not fit the scene).
  subroutine simulation_init(sim, deck, threads, status, message, restart)
    type(simulation), intent(inout) :: sim
    type(deck_t), intent(in) :: deck
    integer, intent(in) :: threads
    integer, intent(out) :: status
    character(len=max_message), intent(out) :: message
    character(len=*), intent(in), optional :: restart
    integer :: a

    status = 0
    message = ''
    sim%deck = deck
    sim%nthreads = threads
    if (sim%nthreads <= 0) sim%nthreads = deck%threads
    if (sim%nthreads <= 0) sim%nthreads = omp_get_num_procs()
    if (deck%nregion < 1) then
      status = 1
      message = trim(deck%file)//': &region: expected at least one &region group'
      return
    end if
    call scene_fill(deck, sim%ps)
    sim%ps%active_set = deck%active_set
    sim%nreg = max(deck%nregion, 1)
    allocate (sim%free_slip(sim%nreg), sim%wall_normal(deck%dim, sim%nreg))
    sim%free_slip = .false.
    sim%wall_normal = 0.0_dp
    do a = 1, deck%nregion
      sim%free_slip(a) = deck%regions(a)%wall == wall_free_slip
      sim%wall_normal(:, a) = deck%regions(a)%wall_normal(1:deck%dim)
    end do
    sim%has_free_slip = any(sim%free_slip)
    select case (deck%wall_contact)
    case ('friction')
      sim%contact_mode = contact_friction
    case ('frictionless')
      sim%contact_mode = contact_frictionless
    case default
      sim%contact_mode = contact_none
    end select
    call init_symmetry(sim, status, message)
    if (status /= 0) return
    if (sim%has_free_slip .and. sim%ps%has_stress) allocate (sim%v_mirror(deck%dim, sim%ps%n))
    if (sim%ps%has_stress) allocate (sim%lgrad(3, 3, sim%ps%n))
    if (sim%ps%has_stress .and. deck%grain_separation > 0.0_dp) allocate (sim%separated(sim%ps%n))
    if (sim%ps%has_stress) call soil_admissible(sim%ps%n, sim%ps%mat, sim%ps%wall, deck%nmat, deck%materials, &
                                                sim%ps%sigma, sim%n_mapped, sim%n_floored, sim%nthreads)
    allocate (sim%soil_material(deck%nmat), sim%keep_mass(deck%nmat))
    do a = 1, deck%nmat
      sim%soil_material(a) = is_soil(deck%materials(a))
    end do
    sim%keep_mass = sim%soil_material
    allocate (sim%rho_min(deck%nmat))
    sim%rho_min = deck%materials(1:deck%nmat)%rho_min
    sim%has_density_floor = any(sim%rho_min > 0.0_dp)
    if (deck%has_detonation) then
      call burn_lighting_times(deck%dim, sim%ps%n, sim%ps%x, sim%ps%mat, deck%nmat, deck%materials, deck%det_plane, &
                               deck%det_npoints, deck%det_points(:, 1:deck%det_npoints), deck%det_normal, &
                               deck%det_time, deck%det_velocity, sim%ps%t_light)
    end if
    sim%lper = 0.0_dp
    sim%box_lo = deck%domain_lo
    do a = 1, deck%dim
      if (deck%periodic(a)) sim%lper(a) = deck%domain_hi(a) - deck%domain_lo(a)
    end do
    sim%t = -deck%settle_time
    sim%step = 0
    sim%dt_prev = 0.0_dp
    sim%next_frame = sim%t
    sim%done = .false.
    sim%wall_start = omp_get_wtime()
    sim%checkpoint_time = sim%wall_start
    sim%checkpoint_step = -1
    if (present(restart)) then
      sim%write_output = .true.
      call resume(sim, restart, status, message)
    else if (sim%write_output) then
      call io_create(sim%out, trim(deck%output_path), deck%xdmf, deck%dim, sim%ps%n, deck%text, &
                     trim(deck%title), status, message)
    end if
  end subroutine simulation_init

  !> The deck a restart of the run in run_path continues with: the one stored
  !> in the run's output, or (deck_path /= '') the given one, which must agree
  !> with it in everything but the keys deck_difference lets change; its output
  !> is run_path. status 2: a deck refused or differing, 5: the file cannot be
  !> restarted (missing, not a pysph_f run, no complete checkpoint).
  subroutine simulation_restart_deck(run_path, deck_path, deck, status, message)
    character(len=*), intent(in) :: run_path, deck_path
    type(deck_t), intent(out) :: deck
    integer, intent(out) :: status
    character(len=max_message), intent(out) :: message
    type(deck_t) :: stored
    character(len=:), allocatable :: text, what
    real(dp) :: step, t
    call io_read_run(run_path, text, step, t, status, message)
    if (status /= 0) return
    call read_deck(run_path//' (the run''s deck)', stored, status, message, text=text)
    if (status /= 0) then
      status = 5
      message = trim(message)//'; expected the deck stored in the run to read as it did when the run began'
      return
    end if
    if (len_trim(deck_path) == 0) then
      deck = stored
    else
      call read_deck(deck_path, deck, status, message)
      if (status /= 0) then
        status = 2
        return
      end if
      what = deck_difference(stored, deck)
      if (len(what) > 0) then
        status = 2
        message = trim(deck_path)//': '//what//'; the run is '//trim(run_path)
        return
      end if
    end if
    deck%output_path = run_path
  end subroutine simulation_restart_deck

  !> Put the newest checkpoint of the run in path in place of the scene just
  !> built, and reopen the output after it (see io_resume).
  subroutine resume(sim, path, status, message)
    type(simulation), intent(inout) :: sim
    character(len=*), intent(in) :: path
    integer, intent(out) :: status
    character(len=max_message), intent(out) :: message
    real(dp) :: values(ncheckpoint)
    real(dp), allocatable :: mass0(:)
    integer(ip), allocatable :: mat0(:)
    logical, allocatable :: seen(:)
    logical :: eos_read
    integer :: i, k, n_floor, n_c_floor
    associate (ps => sim%ps)
      ! the scene in input order: a checkpoint of this run holds the same particles in another order
      allocate (mass0, source=ps%mass)
      allocate (mat0, source=ps%mat)
      call io_open_restart(sim%out, path, sim%deck%xdmf, ps, checkpoint_names(), values, status, message, &
                           optional_from=nstate + 1, eos_read=eos_read)
      if (status /= 0) then
        call io_close(sim%out)
        return
      end if
      allocate (seen(ps%n))
      seen = .false.
      do i = 1, ps%n
        k = ps%id(i)
        if (k >= 1 .and. k <= ps%n) then
          ! a symmetry pool slot carries the mass and material of the image it last was
          if (.not. seen(k) .and. ((ps%mass(i) == mass0(k) .and. ps%mat(i) == mat0(k)) .or. &
                                   is_pool(ps%wall(i)))) then
            seen(k) = .true.
            cycle
          end if
        end if
        status = 5
        message = trim(path)//': /checkpoint: particle '//itoa(k)//' at position '//itoa(i)//' is not one the '// &
                  'deck makes (its id, mass or material differ); expected the checkpoint of this deck''s run'
        call io_close(sim%out)
        return
      end do
    end associate
    call unpack_state(sim, values(1:nstate))
    ! the EOS leaves the frozen sleepers' p and c as they are: a checkpoint from before they
    ! were kept in it gets them from the EOS again (a sleeping dummy's p is then its stress's)
    if (sim%ps%active_set .and. .not. eos_read) then
      call materials_eos(sim%deck%nmat, sim%deck%materials, sim%ps%n, sim%ps%mat, sim%ps%rho, sim%ps%e, &
                         sim%ps%burn, sim%ps%sigma, sim%ps%p, sim%ps%c, n_floor, n_c_floor, sim%nthreads)
    end if
    sim%timers%seconds = values(nstate + 1:)
    sim%checkpoint_step = sim%step
    sim%restarts = sim%restarts + 1
    call io_resume(sim%out)
    ! the deck it continues with (the stored one, or one that may change only what deck_difference allows)
    call io_set_attribute(sim%out, 'deck', sim%deck%text)
    call io_set_attribute(sim%out, 'title', trim(sim%deck%title))
    call io_set_real(sim%out, 'restarts', real(sim%restarts, dp))
  contains
    pure logical function is_pool(w)
      integer(ip), intent(in) :: w
      is_pool = .false.
      if (w /= 0) is_pool = sim%sym%is_image(abs(w))
    end function is_pool
  end subroutine resume

  !> Write a checkpoint of the run as it stands between two steps (a no-op
  !> without output, or when this step's checkpoint is already written).
  subroutine simulation_checkpoint(sim, status, message)
    type(simulation), intent(inout) :: sim
    integer, intent(out) :: status
    character(len=max_message), intent(out) :: message
    real(dp) :: values(ncheckpoint)
    status = 0
    message = ''
    if (.not. sim%write_output .or. sim%out%fid < 0) return
    if (sim%checkpoint_step == sim%step) return
    call pack_state(sim, values(1:nstate))
    values(nstate + 1:) = sim%timers%seconds
    call io_write_checkpoint(sim%out, sim%ps, checkpoint_names(), values, status, message)
    if (status /= 0) return
    sim%checkpoint_step = sim%step
    sim%checkpoint_time = omp_get_wtime()
  end subroutine simulation_checkpoint

  !> A checkpoint is due after a step that wrote every checkpoint_every-th
  !> frame, or checkpoint_wall seconds after the last one.
  logical function checkpoint_due(sim) result(due)
    type(simulation), intent(in) :: sim
    due = .false.
    if (.not. sim%write_output .or. sim%done) return
    associate (every => sim%deck%checkpoint_every, wall => sim%deck%checkpoint_wall)
      if (sim%frame_written .and. every > 0) due = mod(sim%out%nframes, every) == 0
      if (wall > 0.0_dp) due = due .or. omp_get_wtime() - sim%checkpoint_time >= wall
    end associate
  end function checkpoint_due

  !> The names of the checkpoint's scalars: the state, then the phase timers.
  pure function checkpoint_names() result(names)
    character(len=24) :: names(ncheckpoint)
    integer :: k
    names(1:nstate) = state_names
    do k = 1, nphase
      names(nstate + k) = 'seconds_'//trim(phase_names(k))
    end do
  end function checkpoint_names

  subroutine pack_state(sim, values)
    type(simulation), intent(in) :: sim
    real(dp), intent(out) :: values(nstate)
    values = [real(sim%step, dp), sim%t, sim%dt, sim%dt_prev, sim%dt_cfl, sim%next_frame, sim%chemical, &
              sim%wall_work, sim%damping_work, sim%total0, sim%energy_error, sim%max_abs_energy_error, &
              sim%dt_first, sim%stress_rate_max, sim%wall_depth, real(sim%n_crossed, dp), real(sim%n_lit, dp), &
              real(sim%n_dt_over_cfl, dp), real(sim%n_h_capped, dp), real(sim%particle_steps, dp), &
              omp_get_wtime() - sim%wall_start, real(sim%restarts, dp), real(sim%n_substepped, dp), &
              real(sim%max_substeps, dp), real(sim%dt_by, dp), &
              merge(real(max(sim%asleep_steps, 1), dp), 0.0_dp, sim%asleep_ready), &
              sim%contact_work, real(sim%n_contact, dp), sim%kinetic_peak, sim%rest_since, &
              real(sim%computed_steps, dp), real(sim%pair_steps, dp)]
  end subroutine pack_state

  subroutine unpack_state(sim, values)
    type(simulation), intent(inout) :: sim
    real(dp), intent(in) :: values(nstate)
    sim%step = nint(values(1))
    sim%t = values(2)
    sim%dt = values(3)
    sim%dt_prev = values(4)
    sim%dt_cfl = values(5)
    sim%next_frame = values(6)
    sim%chemical = values(7)
    sim%wall_work = values(8)
    sim%damping_work = values(9)
    sim%total0 = values(10)
    sim%energy_error = values(11)
    sim%max_abs_energy_error = values(12)
    sim%dt_first = values(13)
    sim%stress_rate_max = values(14)
    sim%wall_depth = values(15)
    sim%n_crossed = nint(values(16))
    sim%n_lit = nint(values(17))
    sim%n_dt_over_cfl = nint(values(18))
    sim%n_h_capped = int(values(19), i8)
    sim%particle_steps = int(values(20), i8)
    sim%wall_start = omp_get_wtime() - values(21)
    sim%restarts = nint(values(22))
    sim%n_substepped = nint(values(23))   ! counts of the last step, written in the next row
    sim%max_substeps = nint(values(24))
    sim%dt_by = nint(values(25))
    sim%asleep_ready = values(26) /= 0.0_dp
    sim%asleep_steps = nint(values(26))   ! steps since the soil fell asleep (checkpoints before it: 1)
    sim%contact_work = values(27)
    sim%n_contact = nint(values(28))   ! of the last step, written in the next row
    sim%kinetic_peak = values(29)
    sim%rest_since = values(30)
    sim%computed_steps = int(values(31), i8)
    sim%pair_steps = int(values(32), i8)
    sim%done = .false.
  end subroutine unpack_state

  !> Advance by up to max_steps steps (0: no limit) or max_seconds of wall time
  !> (0: no limit), stopping at the end of the run or when a signal is pending.
  !> Checkpoints are written here when due (checkpoint_due).
  subroutine simulation_advance(sim, max_steps, max_seconds, status, message)
    type(simulation), intent(inout) :: sim
    integer, intent(in) :: max_steps
    real(dp), intent(in) :: max_seconds
    integer, intent(out) :: status
    character(len=max_message), intent(out) :: message
    integer :: k
    real(dp) :: t0
    status = 0
    message = ''
    t0 = omp_get_wtime()
    k = 0
    do while (.not. sim%done)
      call single_step(sim, status, message)
      if (status /= 0) return
      k = k + 1
      if (checkpoint_due(sim)) then
        call simulation_checkpoint(sim, status, message)
        if (status /= 0) return
      end if
      ! SIGINT or SIGTERM (sph_signals): stop between two steps; the caller checkpoints
      if (signal_pending() /= 0) exit
      if (max_steps > 0 .and. k >= max_steps) exit
      if (max_seconds > 0.0_dp .and. omp_get_wtime() - t0 >= max_seconds) exit
    end do
  end subroutine simulation_advance

  !> One step: rates at time n, then the leapfrog update to n+1 (Fig. 4).
  subroutine single_step(sim, status, message)
    type(simulation), intent(inout) :: sim
    integer, intent(out) :: status
    character(len=max_message), intent(out) :: message
    integer :: imin, ratio_mode
    logical :: sleeping
    real(dp) :: dt_rho, dt_wave, dt_before_front, work

    status = 0
    message = ''
    sim%frame_written = .false.
    associate (ps => sim%ps, d => sim%deck, nt => sim%nthreads)
      call timer_start(sim%timers)

      ! symmetry planes: reflect back what crossed them, place this step's mirror images
      call symmetry_place(sim%sym, ps, nt, status, message)
      if (status /= 0) return
      ! walls: dummies take their wall's velocity; removed walls leave the computation
      if (d%has_walls) call walls_update(d, sim%t, ps%dim, ps%n, ps%wall, ps%v, nt)

      ! search neighbours (particles reordered by cell); the sleeping soil gets no rows
      sleeping = d%active_set .and. sim%asleep_ready
      call find_neighbours(sim, sleeping, status, message)
      if (status /= 0) return
      ! the active set: from the first step at t >= 0 the soil at rest sleeps until a disturbance reaches it
      if (d%active_set .and. .not. sim%asleep_ready .and. sim%t >= 0.0_dp) then
        call fall_asleep(sim)
        sim%asleep_ready = .true.
      end if
      call mark_frozen(sim)
      if (sim%step == 0 .and. d%initial_density == 'summation') then
        call summation_density(ps%dim, ps%n, ps%x, ps%mass, ps%h, sim%lper, sim%nl%start, sim%nl%list, ps%rho, nt)
      end if
      call timer_stop(sim%timers, ph_neighbours)

      ! predict v, rho, e, h (and the soil stress, kept admissible) to time n
      ! (the frozen sleepers left out: it would change none of their bits; and the symmetry pool, see mark_frozen)
      associate (nm => sim%n_moving, moving => sim%moving)
        call leapfrog_predict_listed(ps%dim, ps%n, ps%v, ps%v_half, ps%dv, sim%dt_prev, nm, moving, nt)
        call leapfrog_predict_listed(1, ps%n, ps%rho, ps%rho_half, ps%drho, sim%dt_prev, nm, moving, nt)
        if (sim%has_density_floor) call clamp_density(sim)
        call leapfrog_predict_listed(1, ps%n, ps%e, ps%e_half, ps%de, sim%dt_prev, nm, moving, nt)
        call leapfrog_predict_listed(1, ps%n, ps%h, ps%h_half, ps%dh, sim%dt_prev, nm, moving, nt)
        if (ps%has_stress) call leapfrog_predict_listed(6, ps%n, ps%sigma, ps%sigma_half, ps%dsigma, sim%dt_prev, &
                                                        nm, moving, nt)
      end associate
      if (ps%has_stress) then
        call soil_admissible(ps%n, ps%mat, ps%wall, d%nmat, d%materials, ps%sigma, sim%n_mapped, sim%n_floored, nt, &
                             skip=ps%frozen)
      end if
      call timer_stop(sim%timers, ph_integrate)

      ! detonation: light the explosive the front has reached (adds E0)
      if (d%has_detonation) then
        call burn_update(ps%n, sim%t, ps%mat, ps%wall, d%nmat, d%materials, ps%t_light, ps%h, ps%rho, d%det_ramp, &
                         d%det_velocity, d%det_beta_burn, ps%lit, ps%e, ps%e_half, ps%mass, sim%chemical, ps%burn, &
                         sim%n_lit)
      end if

      ! the images take their sources' (predicted, lit) state
      call symmetry_sync(sim%sym, ps, sync_state, nt)

      ! equation of state (soil: p = -tr sigma/3 and its wave speed)
      call materials_eos(d%nmat, d%materials, ps%n, ps%mat, ps%rho, ps%e, ps%burn, ps%sigma, ps%p, ps%c, &
                         sim%n_pressure_floor, sim%n_sound_floor, nt, skip=ps%frozen)
      call timer_stop(sim%timers, ph_eos)

      ! the images take their sources' EOS (the EOS leaves them alone) before the dummies beside
      ! them read their p below
      call symmetry_sync(sim%sym, ps, sync_eos, nt)
      ! walls: the stress of the dummies, extrapolated from the material beside them
      ! (a sleeping dummy keeps the stress it had)
      if (d%has_walls .and. d%wall_stress == 'extrapolate') then
        call wall_stress_extrapolate(ps%dim, ps%n, ps%x, ps%h, ps%rho, ps%wall, sim%nreg, sim%free_slip, sim%image, &
                                     sim%wall_normal, d%gravity, sim%lper, sim%nl%start, sim%nl%list, &
                                     ps%has_stress, ps%p, ps%sigma, nt, keep=sleeping .and. ps%wake == 0)
      end if
      ! the dummies behind a plane take their twins' stress (the extrapolation leaves the images alone)
      if (d%has_walls .and. d%wall_stress == 'extrapolate') call symmetry_sync(sim%sym, ps, sync_dummy_stress, nt)

      ! kernel gradient correction (eq. 21-22) where the deck asks for it, mass (eq. 8a, or eq.
      ! 11-13 at high density ratios) and the soil's velocity gradient (eq. 31-32), in one pass
      ! (ln k_i, the density ratio over a particle's support, is made by the pass from its row)
      ! ratio_mode: 0 the standard form, 1 the modified form everywhere, 2 at the pairs' interfaces
      ratio_mode = 0
      if (d%continuity == 'auto') then
        if (d%nmat > 1) ratio_mode = 2
      else if (d%continuity /= 'standard') then
        ratio_mode = 1
      end if
      if (ps%has_stress .and. sim%has_free_slip) then
        ! the velocity gradient sees each free-slip dummy carry the mirror image of the velocity beside it
        sim%v_mirror = ps%v
        call wall_velocity_mirror(ps%dim, ps%n, ps%x, ps%h, ps%wall, sim%nreg, sim%free_slip, sim%image, sim%wall_normal, &
                                  sim%lper, sim%nl%start, sim%nl%list, sim%v_mirror, nt)
        call kinematics(sim%v_mirror)
      else
        call kinematics(ps%v)
      end if
      if (d%kgc) then
        call symmetry_sync(sim%sym, ps, sync_kgc, nt)
        call symmetry_sync(sim%sym, ps, sync_dummy_kgc, nt)
      end if
      ! a density at its material's floor may not fall further
      if (sim%has_density_floor) call density_floor(ps%n, ps%mat, ps%wall, d%nmat, sim%rho_min, ps%rho, ps%drho, &
                                                    sim%n_density_floored)
      call smoothing_length_rate(ps%dim, ps%n, ps%h, ps%rho, ps%drho, ps%dh, nt)
      call timer_stop(sim%timers, ph_continuity)

      ! soil: the constitutive stress rate with its Jaumann terms
      if (ps%has_stress) then
        ! an unallocated array (no grain separation, no intergranular strain) is an absent argument (F2008)
        call soil_stress_rate(ps%n, ps%mat, ps%wall, d%nmat, d%materials, sim%lgrad, ps%sigma, ps%dsigma, &
                              sim%stress_rate_max, nt, separated=sim%separated, igs=ps%igs, digs=ps%digs, &
                              skip=ps%frozen)
        call timer_stop(sim%timers, ph_stress)
      end if
      ! a grain separated from the continuum keeps its density and size: both are continuum measures, and a
      ! grain flying off would see its density fall and its h grow with it
      if (allocated(sim%separated)) then
        where (sim%separated)
          ps%drho = 0.0_dp
          ps%dh = 0.0_dp
        end where
      end if

      ! momentum and energy with artificial viscosity, eq. 8b, 8c, 14; gravity
      ! the volumes again: density_floor may have raised rho since the first pass (ps%work: scratch)
      call particle_volumes(ps%n, ps%mass, ps%rho, ps%work, nt)
      call momentum_energy_rate(ps%dim, ps%n, ps%x, ps%v, ps%mass, ps%rho, ps%work, ps%p, ps%c, ps%h, sim%lper, &
                                d%alpha, d%beta, d%eps_phi, sim%nl%start, sim%nl%list, d%kgc, ps%lmat, &
                                ps%has_stress, ps%sigma, ps%wall, ps%mat, d%nmat, sim%keep_mass, &
                                d%wall_stress == 'mirror', sim%nreg, &
                                sim%free_slip, sim%image, sim%wall_normal, d%momentum_form == 'standard', &
                                ps%dv, ps%de, ps%phimax, ps%wall_power, nt, held=d%interface_repel, &
                                own_energy=d%energy_form == 'own_stress', phase=pair_phase(d%materials))
      if (d%gravity /= 0.0_dp .or. sim%t < 0.0_dp) call body_forces(ps%dim, ps%n, ps%wall, ps%mat, d%nmat, &
                                                                 is_ambient_gas(d%materials), d%gravity, &
                                                                 settle_damping(sim), ps%v, ps%dv, nt)
      ! the sleeping soil does not move: its rates are 0 (gravity stays balanced by its geostatic stress)
      if (sim%asleep_ready) call sleeping_rates_zero(sim)
      call timer_stop(sim%timers, ph_momentum)

      ! guards on the state at time n: stop before a broken state spreads
      call check_guards(sim, status, message)
      if (status /= 0) return

      ! diagnostics and output at time n
      call record(sim)
      if (.not. ieee_is_finite(sim%kinetic + sim%internal)) then
        status = 3
        message = 'non-finite energy at step '//itoa(sim%step)//'; the run has become unstable'
        return
      end if
      call timer_stop(sim%timers, ph_output)
      if (sim%done) return

      ! time step: CFL (eq. 20) or fixed, landing exactly on frames and t_end
      call cfl_time_step(ps%dim, ps%n, ps%h, ps%c, ps%v, ps%phimax, ps%wall, d%alpha, d%beta, d%cfl, sim%dt_cfl, imin, nt)
      sim%dt_by = 1
      ! a hypoplastic stress may change by at most a fraction C of itself a step
      ! (unless it integrates its law in substeps, soil_stress_advance)
      if (ps%has_stress .and. sim%stress_rate_max > 0.0_dp .and. .not. d%stress_substeps) then
        if (d%cfl / sim%stress_rate_max < sim%dt_cfl) sim%dt_by = 2
        sim%dt_cfl = min(sim%dt_cfl, d%cfl / sim%stress_rate_max)
      end if
      dt_wave = sim%dt_cfl
      ! and so may a density
      call density_time_step(ps%n, ps%rho, ps%drho, ps%wall, d%cfl, dt_rho, nt)
      if (dt_rho < sim%dt_cfl) sim%dt_by = 3
      sim%dt_cfl = min(sim%dt_cfl, dt_rho)
      ! the detonation front is a signal too: it may not skip particles
      if (d%has_detonation) then
        dt_before_front = sim%dt_cfl
        call limit_by_front(sim)
        if (sim%dt_cfl < dt_before_front) sim%dt_by = 4
      end if
      if (d%dt > 0.0_dp) then
        sim%dt_by = 5
        sim%dt = d%dt
        if (sim%dt > sim%dt_cfl) then
          ! refused when above the wave (CFL) limit at C = 1; above the density or stress-rate limits it is counted
          if (sim%step == 0 .and. sim%dt > dt_wave / d%cfl) then
            status = 2
            message = trim(d%file)//': &run: dt = '//rtoa(d%dt)//' is far above the stability limit '// &
                      rtoa(dt_wave / d%cfl)//' s (CFL number 1 at t = 0); expected dt <= '//rtoa(dt_wave)
            return
          end if
          sim%n_dt_over_cfl = sim%n_dt_over_cfl + 1
        end if
      else
        sim%dt = sim%dt_cfl
      end if
      call land_on_events(sim)
      if (sim%step == 0) sim%dt_first = sim%dt
      if (sim%dt < merge(d%dt_min, 1.0e-6_dp * sim%dt_first, d%dt_min > 0.0_dp) .and. &
          sim%next_frame - sim%t > 1.0e-6_dp * sim%dt_first .and. d%t_end - sim%t > 1.0e-6_dp * sim%dt_first) then
        call stop_by_guard(sim, guard_time_step, max(imin, 1), 1, sim%dt, status, message)
        return
      end if
      call book_external_work(sim)

      ! leapfrog update to n+1/2 (v, rho, e, h, sigma) and n+1 (x)
      associate (nm => sim%n_moving, moving => sim%moving)
        call leapfrog_correct_listed(ps%dim, ps%n, ps%v, ps%v_half, ps%dv, sim%dt_prev, sim%dt, nm, moving, nt)
        call leapfrog_correct_listed(1, ps%n, ps%rho, ps%rho_half, ps%drho, sim%dt_prev, sim%dt, nm, moving, nt)
        if (sim%has_density_floor) call clamp_density(sim)
        call leapfrog_correct_listed(1, ps%n, ps%e, ps%e_half, ps%de, sim%dt_prev, sim%dt, nm, moving, nt)
        call leapfrog_correct_listed(1, ps%n, ps%h, ps%h_half, ps%dh, sim%dt_prev, sim%dt, nm, moving, nt)
        if (ps%has_stress) then
          if (d%stress_substeps) then
            call soil_stress_advance(ps%n, ps%mat, ps%wall, d%nmat, d%materials, sim%lgrad, ps%sigma, ps%sigma_half, &
                                     ps%dsigma, 0.5_dp * (sim%dt_prev + sim%dt), d%cfl, sim%n_substepped, &
                                     sim%max_substeps, nt, nm, moving)
          else
            call leapfrog_correct_listed(6, ps%n, ps%sigma, ps%sigma_half, ps%dsigma, sim%dt_prev, sim%dt, nm, moving, nt)
          end if
        end if
      end associate
      if (ps%has_stress) then
        ! the intergranular strain, a state variable at time n: forward over the step
        if (ps%has_igs) call igs_advance(6 * ps%n, ps%igs, ps%digs, sim%dt, nt)
        call soil_admissible(ps%n, ps%mat, ps%wall, d%nmat, d%materials, ps%sigma, sim%n_mapped, sim%n_floored, nt, &
                             skip=ps%frozen)
        if (allocated(sim%separated)) call soil_release_separated(ps%n, ps%mat, d%nmat, d%materials, sim%separated, &
                                                                  ps%sigma, sim%n_separated, nt)
      end if
      if (d%h_max > 0.0_dp) call cap_smoothing_length(sim)
      call leapfrog_drift_listed(ps%dim, ps%n, ps%x, ps%v, sim%dt, sim%box_lo, sim%lper, sim%n_moving, sim%moving, nt)
      ! walls: what reached the first dummy layer is put back there (grains without stress, which the dummies cannot push)
      ! (the frozen sleepers left out where they are clear of the walls: mark_frozen)
      associate (nw => merge(sim%n_moving, ps%n, sim%walls_skip_frozen), moving => sim%moving)
        if (d%has_walls .and. allocated(sim%separated)) then
          ! and a grain separated from the continuum is held half a spacing off the face, with friction
          call walls_contact(d, sim%contact_mode, sim%t + sim%dt, ps%dim, ps%n, ps%x, ps%v, ps%mass, ps%wall, &
                             ps%mat, sim%n_contact, work, nw, moving, nt, separated=sim%separated)
          sim%contact_work = sim%contact_work + work
        else if (d%has_walls) then
          call walls_contact(d, sim%contact_mode, sim%t + sim%dt, ps%dim, ps%n, ps%x, ps%v, ps%mass, ps%wall, &
                             ps%mat, sim%n_contact, work, nw, moving, nt)
          sim%contact_work = sim%contact_work + work
        end if
        if (d%has_walls) call walls_crossing(d, sim%t + sim%dt, ps%dim, ps%n, ps%x, ps%wall, ps%crossed, &
                                             sim%n_crossed, sim%wall_depth, nw, moving, nt)
      end associate
      ! the active set: what moves wakes the soil within its support for the next step
      if (sim%asleep_ready) call wake_neighbours(sim)
      call timer_stop(sim%timers, ph_integrate)

      sim%t = sim%t + sim%dt
      sim%dt_prev = sim%dt
      sim%step = sim%step + 1
      if (sim%asleep_ready) sim%asleep_steps = min(sim%asleep_steps + 1, huge(1) - 1)
      sim%particle_steps = sim%particle_steps + ps%n
      sim%computed_steps = sim%computed_steps + sim%nl%nrows
      sim%pair_steps = sim%pair_steps + sim%nl%npairs
    end associate
  contains
    !> kinematic_rates with vf the velocity field of the soil's gradient (v, or v
    !> with free-slip dummies mirrored); with &numerics grain_separation
    !> (sim%separated allocated) it also tells which soil particles have lost
    !> contact with the continuum. A sleeper has no row, so it would count as
    !> separated: it is not (its rates are zero either way).
    subroutine kinematics(vf)
      real(dp), intent(in) :: vf(:, :)
      real(dp) :: no_gradient(3, 3, 1)
      logical :: no_separated(1)
      associate (ps => sim%ps, d => sim%deck)
        call particle_volumes(ps%n, ps%mass, ps%rho, ps%work, sim%nthreads)   ! ps%work: scratch, this pass's volumes
        if (allocated(sim%separated)) then
          call kinematic_rates(ps%dim, ps%n, ps%x, ps%v, vf, ps%mass, ps%rho, ps%work, ps%h, sim%lper, &
                               sim%nl%start, sim%nl%list, d%kgc, d%kgc_det_min, ps%lmat, sim%n_kgc_fallback, &
                               sleeping .and. ps%wake == 0, ratio_mode, d%modified_pair, d%ratio_threshold, &
                               ps%log_k, ps%wall, ps%mat, d%nmat, &
                               sim%keep_mass, .true., sim%soil_material, sim%nreg, sim%free_slip, sim%image, &
                               sim%wall_normal, ps%drho, sim%lgrad, d%grain_separation, sim%separated, sim%nthreads, &
                               phase=pair_phase(d%materials))
          if (sleeping) then
            where (ps%wake == 0_ip) sim%separated = .false.
          end if
        else if (ps%has_stress) then
          call kinematic_rates(ps%dim, ps%n, ps%x, ps%v, vf, ps%mass, ps%rho, ps%work, ps%h, sim%lper, &
                               sim%nl%start, sim%nl%list, d%kgc, d%kgc_det_min, ps%lmat, sim%n_kgc_fallback, &
                               sleeping .and. ps%wake == 0, ratio_mode, d%modified_pair, d%ratio_threshold, &
                               ps%log_k, ps%wall, ps%mat, d%nmat, &
                               sim%keep_mass, .true., sim%soil_material, sim%nreg, sim%free_slip, sim%image, &
                               sim%wall_normal, ps%drho, sim%lgrad, 0.0_dp, no_separated, sim%nthreads, &
                               phase=pair_phase(d%materials))
        else
          call kinematic_rates(ps%dim, ps%n, ps%x, ps%v, vf, ps%mass, ps%rho, ps%work, ps%h, sim%lper, &
                               sim%nl%start, sim%nl%list, d%kgc, d%kgc_det_min, ps%lmat, sim%n_kgc_fallback, &
                               sleeping .and. ps%wake == 0, ratio_mode, d%modified_pair, d%ratio_threshold, &
                               ps%log_k, ps%wall, ps%mat, d%nmat, &
                               sim%keep_mass, .false., sim%soil_material, sim%nreg, sim%free_slip, sim%image, &
                               sim%wall_normal, ps%drho, no_gradient, 0.0_dp, no_separated, sim%nthreads, &
                               phase=pair_phase(d%materials))
        end if
      end associate
    end subroutine kinematics
  end subroutine single_step

  !> The particle guards (sph_guards) on the state at time n.
  subroutine check_guards(sim, status, message)
    type(simulation), intent(inout) :: sim
    integer, intent(out) :: status
    character(len=max_message), intent(out) :: message
    integer :: code, first, nbad, a
    real(dp) :: value
    logical :: check_box(3)
    status = 0
    message = ''
    associate (ps => sim%ps, d => sim%deck)
      check_box = .false.
      if (d%has_domain) then
        do a = 1, d%dim
          check_box(a) = .not. d%periodic(a)
        end do
      end if
      call guard_state(ps%dim, ps%n, ps%x, ps%v, ps%rho, ps%e, ps%h, ps%dv, ps%sigma, ps%has_stress, ps%wall, &
                       sim%nl%start, d%h_limit, check_box, d%domain_lo, d%domain_hi, d%max_neighbours, &
                       sim%n_moving, sim%moving, code, first, nbad, value, nthreads=sim%nthreads)
      if (code /= guard_none) call stop_by_guard(sim, code, first, nbad, value, status, message)
    end associate
  end subroutine check_guards

  !> Stop the run: status = the guard's code, a message naming step, time, the
  !> first offending particle (input id, material, position) and the value, and
  !> in the output the frame of this step and the offending particles (/fault).
  subroutine stop_by_guard(sim, code, first, nbad, value, status, message)
    type(simulation), intent(inout) :: sim
    integer, intent(in) :: code, first, nbad
    real(dp), intent(in) :: value
    integer, intent(out) :: status
    character(len=max_message), intent(out) :: message
    integer :: a, k, m
    character(len=:), allocatable :: pos
    integer(ip), allocatable :: ids(:), mats(:)
    real(dp), allocatable :: xs(:, :)
    associate (ps => sim%ps, d => sim%deck)
      pos = ''
      do a = 1, ps%dim
        pos = pos//trim(rtoa(ps%x(a, first)))
        if (a < ps%dim) pos = pos//', '
      end do
      status = code
      message = 'step '//itoa(sim%step)//', t = '//trim(rtoa(sim%t))//' s: '//trim(guard_name(code))// &
                ' at particle '//itoa(int(ps%id(first)))//' (material '''//trim(d%materials(ps%mat(first))%name)// &
                ''', x = ('//pos//')): '//trim(rtoa(value))//'; '//itoa(nbad)//' particle(s) offend; the frame '// &
                'of this step and the offending particles are in '//trim(d%output_path)//' (/fault)'
      if (sim%write_output) then
        call io_write_frame(sim%out, sim%step, sim%t, ps)
        m = min(nbad, 1000)
        allocate (ids(m), mats(m), xs(ps%dim, m))
        ids = ps%id(first)
        mats = ps%mat(first)
        xs = spread(ps%x(:, first), 2, m)
        ! the first offender is listed; with code /= dt, the others are those the guard names again
        k = 1
        if (code /= guard_time_step .and. m > 1) call offenders(code, first, ids, mats, xs, k)
        call io_write_fault(sim%out, code, guard_name(code), sim%step, sim%t, value, ids(1:k), xs(:, 1:k), mats(1:k))
      end if
    end associate
  contains
    subroutine offenders(c, i0, ids, mats, xs, k)
      integer, intent(in) :: c, i0
      integer(ip), intent(inout) :: ids(:), mats(:)
      real(dp), intent(inout) :: xs(:, :)
      integer, intent(inout) :: k
      integer :: i, c2, f2, nb2
      real(dp) :: v2
      associate (ps => sim%ps, d => sim%deck)
        k = 0
        do i = i0, ps%n
          if (k >= size(ids)) exit
          ! the same guard on particle i alone
          call guard_state(ps%dim, 1, ps%x(:, i:i), ps%v(:, i:i), ps%rho(i:i), ps%e(i:i), ps%h(i:i), &
                           ps%dv(:, i:i), ps%sigma(:, i:i), ps%has_stress, ps%wall(i:i), &
                           [0_i8, sim%nl%start(i + 1) - sim%nl%start(i)], d%h_limit, guard_box(), d%domain_lo, &
                           d%domain_hi, d%max_neighbours, 1, [1_ip], c2, f2, nb2, v2)
          if (c2 == c) then
            k = k + 1
            ids(k) = ps%id(i)
            mats(k) = ps%mat(i)
            xs(:, k) = ps%x(:, i)
          end if
        end do
      end associate
    end subroutine offenders
    function guard_box() result(check_box)
      logical :: check_box(3)
      integer :: a
      check_box = .false.
      if (sim%deck%has_domain) then
        do a = 1, sim%deck%dim
          check_box(a) = .not. sim%deck%periodic(a)
        end do
      end if
    end function guard_box
  end subroutine stop_by_guard

  !> The symmetry planes of the deck's wall = 'symmetry' regions: the plane is
  !> the box's face on the side its normal points to; one plane per axis.
  subroutine init_symmetry(sim, status, message)
    type(simulation), intent(inout) :: sim
    integer, intent(out) :: status
    character(len=max_message), intent(out) :: message
    integer :: r, a, k
    real(dp) :: c
    status = 0
    message = ''
    allocate (sim%image(sim%nreg))
    sim%image = .false.
    associate (d => sim%deck, sym => sim%sym)
      allocate (sym%is_image(sim%nreg))
      sym%is_image = .false.
      do r = 1, d%nregion
        if (d%regions(r)%wall /= wall_symmetry) cycle
        sim%image(r) = .true.
        sym%is_image(r) = .true.
        a = maxloc(abs(d%regions(r)%wall_normal(1:d%dim)), 1)
        if (d%regions(r)%wall_normal(a) > 0.0_dp) then
          c = d%regions(r)%hi(a)
        else
          c = d%regions(r)%lo(a)
        end if
        k = findloc(sym%axis(1:sym%nplane), a, 1)
        if (k == 0) then
          sym%nplane = sym%nplane + 1
          sym%axis(sym%nplane) = a
          sym%coordinate(sym%nplane) = c
        else if (abs(sym%coordinate(k) - c) > 1.0e-12_dp * max(1.0_dp, abs(c))) then
          status = 2
          message = trim(d%file)//': &region #'//itoa(r)//': wall = ''symmetry'': a second symmetry plane on '// &
                    'axis '//itoa(a)//' at '//trim(rtoa(c))//'; expected one plane per axis (the first is at '// &
                    trim(rtoa(sym%coordinate(k)))//')'
          return
        end if
      end do
      if (sym%nplane > 0) then
        ! the planes mirror the material on the side the normals point to
        do k = 1, sym%nplane
          do r = 1, d%nregion
            if (.not. sym%is_image(r)) cycle
            a = maxloc(abs(d%regions(r)%wall_normal(1:d%dim)), 1)
            if (a == sym%axis(k) .and. d%regions(r)%wall_normal(a) < 0.0_dp) then
              status = 2
              message = trim(d%file)//': &region #'//itoa(r)//': wall = ''symmetry'' with a negative normal; '// &
                        'expected the material on the + side of every symmetry plane (wall_normal = +1 on its axis)'
              return
            end if
          end do
        end do
        sym%pool = count(sim%ps%wall > 0 .and. sym%is_image(max(sim%ps%wall, 1_ip)))
        allocate (sym%index_of_id(sim%ps%n))
        block
          logical :: fixed(sim%nreg)
          real(dp) :: tol
          fixed = .false.
          tol = huge(1.0_dp)
          do r = 1, d%nregion
            fixed(r) = region_is_fixed(d%regions(r))
            tol = min(tol, 1.0e-3_dp * d%regions(r)%spacing)
          end do
          call symmetry_twins(sym, sim%ps, sim%nreg, fixed, tol)
        end block
      end if
    end associate
  end subroutine init_symmetry

  !> The half-step densities kept at their floor (the rate was cut at time n,
  !> but the half step before it may already lie below).
  subroutine clamp_density(sim)
    type(simulation), intent(inout) :: sim
    integer :: i, k
    associate (ps => sim%ps)
      ! over the particles the leapfrog moves (sim%moving): a frozen sleeper's density has not
      ! changed since it was last clamped
      !$omp parallel do num_threads(sim%nthreads) schedule(static) private(i)
      do k = 1, sim%n_moving
        i = sim%moving(k)
        if (ps%wall(i) /= 0 .or. sim%rho_min(ps%mat(i)) <= 0.0_dp) cycle
        ps%rho(i) = max(ps%rho(i), sim%rho_min(ps%mat(i)))
      end do
      !$omp end parallel do
    end associate
  end subroutine clamp_density

  !> The damping rate of the settle phase (t < 0), 0 after it.
  pure real(dp) function settle_damping(sim)
    type(simulation), intent(in) :: sim
    settle_damping = 0.0_dp
    if (sim%t < 0.0_dp) settle_damping = sim%deck%settle_damping
  end function settle_damping

  !> Work of the walls and of the settle damping over the coming step, from
  !> their power at time n, summed serially so it does not depend on threads.
  !> The walls' power is summed over sim%moving, in order: a frozen sleeper's is
  !> +0 (it has no row), which would change no bit of the sum.
  subroutine book_external_work(sim)
    type(simulation), intent(inout) :: sim
    integer :: i, k
    real(dp) :: power, rate
    associate (ps => sim%ps)
      if (sim%deck%has_walls) then
        power = 0.0_dp
        do k = 1, sim%n_moving
          i = sim%moving(k)
          if (ps%wall(i) == 0) power = power + ps%wall_power(i)
        end do
        sim%wall_work = sim%wall_work + sim%dt * power
      end if
      rate = settle_damping(sim)
      if (rate > 0.0_dp) then
        power = 0.0_dp
        do i = 1, ps%n
          if (ps%wall(i) == 0) power = power - rate * ps%mass(i) * sum(ps%v(:, i)**2)
        end do
        sim%damping_work = sim%damping_work + sim%dt * power
      end if
    end associate
  end subroutine book_external_work

  !> Sort by cell and build the list for the h that the predictor will give.
  subroutine find_neighbours(sim, sleeping, status, message)
    type(simulation), intent(inout) :: sim
    logical, intent(in) :: sleeping        !< the active set: sleeping particles get no rows
    integer, intent(out) :: status
    character(len=max_message), intent(out) :: message
    real(dp) :: grow, g
    integer :: i
    associate (ps => sim%ps)
      ! the cell size must cover the predicted h, which may have grown (a max: the same on any
      ! number of threads)
      grow = 1.0_dp
      !$omp parallel do num_threads(sim%nthreads) schedule(static) private(g) reduction(max:grow)
      do i = 1, ps%n
        g = 1.0_dp + 0.5_dp * sim%dt_prev * ps%dh(i) / ps%h(i)
        if (g > grow) grow = g      ! (as maxval: a NaN is passed over)
      end do
      !$omp end parallel do
      grow = grow * (1.0_dp + 1.0e-9_dp)
      if (sim%deck%has_walls) then
        call neighbours_sort(sim%nl, ps%dim, ps%n, ps%x, ps%h, sim%deck%periodic, sim%deck%domain_lo, &
                             sim%deck%domain_hi, grow, sim%nthreads, status, park=ps%wall < 0)
      else
        call neighbours_sort(sim%nl, ps%dim, ps%n, ps%x, ps%h, sim%deck%periodic, sim%deck%domain_lo, &
                             sim%deck%domain_hi, grow, sim%nthreads, status)
      end if
      if (status == 1) then
        message = 'step '//itoa(sim%step)//': the kernel support 2h reached half the periodic box; '// &
                  'expected a box longer than 4 h_max on every periodic axis (&run domain_lo/domain_hi)'
        return
      else if (status /= 0) then
        message = 'step '//itoa(sim%step)//': a position or smoothing length is not finite'
        return
      end if
      ! the arrays follow the cells every sort_every steps (counted from step 0, so a restart
      ! keeps the order); in between the cells list the particles where they are
      if (mod(sim%step, sim%deck%sort_every) == 0) then
        call particles_permute(ps, sim%nl%perm, sim%nthreads)
      else
        call neighbours_keep_order(sim%nl, ps%n, sim%nthreads)
      end if
      ! list for the predicted h (exact criterion r < h_i + h_j)
      !$omp parallel do num_threads(sim%nthreads) schedule(static)
      do i = 1, ps%n
        ps%h_half(i) = ps%h(i) + 0.5_dp * sim%dt_prev * ps%dh(i)
      end do
      !$omp end parallel do
      if (sim%sym%nplane > 0 .or. sleeping) then
        ! mirror images are neighbours, but need no rows: nothing is computed for them; nor for sleepers
        call neighbours_build(sim%nl, ps%dim, ps%n, ps%x, ps%h_half, 1.0_dp, sim%nthreads, &
                              rowless=(ps%image_src /= 0 .and. ps%wall > 0) .or. (sleeping .and. ps%wake == 0))
      else
        call neighbours_build(sim%nl, ps%dim, ps%n, ps%x, ps%h_half, 1.0_dp, sim%nthreads)
      end if
    end associate
  end subroutine find_neighbours

  !> While explosive remains unlit, dt <= C h / D over the unlit particles, so the
  !> programmed front crosses at most a fraction C of a smoothing length a step.
  !> The active set begins (first step at t >= 0, every particle with its
  !> row): soil at rest, real or a fixed dummy, falls asleep, and so does a gas in gauge
  !> form at its ambient state (at rest, rho0, e = 0: it exerts nothing and carries no weight);
  !> everything else stays awake, and what moves (or is neither: the charge) wakes what sleeps
  !> within its support. Mirror images and their pool never sleep. Called
  !> before the step's leapfrog prediction.
  subroutine fall_asleep(sim)
    type(simulation), intent(inout) :: sim
    integer :: i
    logical :: can_sleep, ambient
    associate (ps => sim%ps, d => sim%deck)
      do i = 1, ps%n
        associate (m => d%materials(ps%mat(i)))
          ambient = is_ambient_gas(m) .and. ps%wall(i) == 0
          if (ambient) ambient = all(ps%v(:, i) == 0.0_dp) .and. ps%e(i) == 0.0_dp .and. ps%rho(i) == m%rho0
          can_sleep = (is_soil(m) .and. ps%wall(i) >= 0) .or. ambient
          if (can_sleep .and. ps%wall(i) > 0) then
            can_sleep = .not. sim%image(ps%wall(i))
            if (can_sleep) can_sleep = region_is_fixed(d%regions(ps%wall(i)))
          end if
          ps%wake(i) = merge(0_ip, 1_ip, can_sleep)
          if (.not. is_soil(m) .and. .not. ambient .and. ps%wall(i) == 0) ps%wake(i) = 2_ip
        end associate
      end do
    end associate
    call wake_neighbours(sim)
    ! asleep is at rest: after a settle phase what is left of its motion (below wake_speed) would
    ! otherwise carry it along at constant speed, with no rate to stop it
    associate (ps => sim%ps)
      do i = 1, ps%n
        if (ps%wake(i) /= 0_ip) cycle
        ps%v(:, i) = 0.0_dp
        ps%dv(:, i) = 0.0_dp
      end do
    end associate
  end subroutine fall_asleep

  !> Mark what moves faster than wake_speed as waking (2, for good), then wake
  !> (0 -> 1, for good) every particle in the row of one that is waking. The rows
  !> are this step's; one kernel support a step outruns every wave the CFL step
  !> resolves. Serial: many rows may name the same sleeper.
  subroutine wake_neighbours(sim)
    type(simulation), intent(inout) :: sim
    integer :: i, j
    integer(ip) :: state
    integer(i8) :: k
    real(dp) :: v2
    associate (ps => sim%ps, nl => sim%nl)
      v2 = sim%deck%wake_speed**2
      !$omp parallel do num_threads(sim%nthreads) schedule(static)
      do i = 1, ps%n
        if (ps%wake(i) /= 2_ip) then
          if (sum(ps%v(:, i)**2) > v2) ps%wake(i) = 2_ip
        end if
      end do
      !$omp end parallel do
      ! every writer writes the same 1 over a 0, so the order does not matter (atomic: no torn access)
      !$omp parallel do num_threads(sim%nthreads) schedule(dynamic, 512) private(k, j, state)
      do i = 1, ps%n
        if (ps%wake(i) /= 2_ip) cycle
        do k = nl%start(i), nl%start(i + 1) - 1
          j = nl%list(k)
          !$omp atomic read
          state = ps%wake(j)
          if (state == 0_ip) then
            !$omp atomic write
            ps%wake(j) = 1_ip
          end if
        end do
      end do
      !$omp end parallel do
    end associate
  end subroutine wake_neighbours

  !> ps%frozen: the particles the EOS and the soil's per-particle updates leave as
  !> they are this step, to the bit the same as computing them again.
  !> - A sleeper from the second step after it fell asleep on: its rates are 0 from
  !>   that step on (sleeping_rates_zero), so from the end of the next its v, rho,
  !>   e, h and sigma stay what they are (the leapfrog adds 0, its stress is already
  !>   admissible) and its p and c are those of the step before. (The first step
  !>   asleep still predicts with the rates of the step before.)
  !> - A symmetry image: it takes its source's state, p and c (symmetry_sync). (Not
  !>   a parked slot of the pool: out of the computation, but its p is in the frames.)
  !> sim%moving(1:n_moving): the particles the leapfrog advances once the sleepers are
  !> frozen: all but the frozen sleepers (whose every bit it would leave as it is) and the
  !> slots of the symmetry pool. An image's state at time n is its source's (symmetry_sync
  !> after the prediction), its position and h are placed afresh at the start of every step
  !> (symmetry_place), and it has no row: what the leapfrog would make of it is read by
  !> nothing before it is overwritten. A parked slot is out of the computation.
  subroutine mark_frozen(sim)
    type(simulation), intent(inout) :: sim
    integer :: i, k
    logical :: sleepers, slot
    associate (ps => sim%ps)
      if (allocated(sim%moving)) then
        if (size(sim%moving) /= ps%n) deallocate (sim%moving)
      end if
      if (.not. allocated(sim%moving)) allocate (sim%moving(ps%n))
      sleepers = sim%asleep_ready .and. sim%asleep_steps >= 2
      if (.not. sleepers) then
        ! every particle (the leapfrog then takes the whole arrays)
        !$omp parallel do num_threads(sim%nthreads) schedule(static)
        do i = 1, ps%n
          sim%moving(i) = int(i, ip)
        end do
        !$omp end parallel do
        sim%n_moving = ps%n
      end if
      if (.not. sleepers .and. sim%sym%nplane == 0) then
        if (sim%any_frozen) ps%frozen = .false.
        sim%any_frozen = .false.
        return
      end if
      !$omp parallel do num_threads(sim%nthreads) schedule(static) private(slot)
      do i = 1, ps%n
        slot = .false.
        if (ps%wall(i) > 0) slot = sim%image(ps%wall(i))
        ps%frozen(i) = slot .or. (sleepers .and. ps%wake(i) == 0_ip)
      end do
      !$omp end parallel do
      sim%any_frozen = .true.
      if (.not. sleepers) return
      k = 0
      do i = 1, ps%n
        if (ps%frozen(i)) cycle
        if (ps%wall(i) < 0) then
          if (sim%image(-ps%wall(i))) cycle     ! a parked slot of the pool
        end if
        k = k + 1
        sim%moving(k) = int(i, ip)
      end do
      sim%n_moving = k
      if (.not. sim%walls_asked) then
        ! the frozen set only shrinks and never moves: one look tells for good
        sim%walls_skip_frozen = sim%deck%has_walls
        if (sim%walls_skip_frozen) sim%walls_skip_frozen = &
          walls_clear_of(sim%deck, ps%dim, ps%n, ps%x, ps%wall, ps%frozen, sim%nthreads)
        sim%walls_asked = .true.
      end if
    end associate
  end subroutine mark_frozen

  !> The rates of the sleeping particles are 0: they were computed in the
  !> step that put them to sleep, and gravity is added to every real particle.
  subroutine sleeping_rates_zero(sim)
    type(simulation), intent(inout) :: sim
    integer :: i
    associate (ps => sim%ps)
      !$omp parallel do num_threads(sim%nthreads) schedule(static)
      do i = 1, ps%n
        if (ps%wake(i) /= 0_ip) cycle
        ps%dv(:, i) = 0.0_dp      ! (gravity was added to every real particle)
        ps%dh(i) = 0.0_dp
        ! a frozen sleeper's other rates are 0 already: the passes gave it no row (0) or
        ! skipped it (soil_stress_rate), and this loop zeroed them in the steps before
        if (ps%frozen(i)) cycle
        ps%drho(i) = 0.0_dp
        ps%de(i) = 0.0_dp
        ps%wall_power(i) = 0.0_dp
        if (ps%has_stress) ps%dsigma(:, i) = 0.0_dp
        if (ps%has_igs) ps%digs(:, i) = 0.0_dp
        if (allocated(sim%lgrad)) sim%lgrad(:, :, i) = 0.0_dp
      end do
      !$omp end parallel do
    end associate
  end subroutine sleeping_rates_zero

  !> &run h_max: a smoothing length may not grow past it (counted).
  subroutine cap_smoothing_length(sim)
    type(simulation), intent(inout) :: sim
    integer :: i, capped
    capped = 0
    associate (ps => sim%ps, h_max => sim%deck%h_max)
      !$omp parallel do num_threads(sim%nthreads) schedule(static) reduction(+:capped)
      do i = 1, ps%n
        if (ps%h(i) > h_max) then
          capped = capped + 1
          ps%h(i) = h_max
        end if
      end do
      !$omp end parallel do
    end associate
    sim%n_h_capped = sim%n_h_capped + capped
  end subroutine cap_smoothing_length

  subroutine limit_by_front(sim)
    type(simulation), intent(inout) :: sim
    integer :: i
    real(dp) :: speed, dt
    associate (ps => sim%ps, d => sim%deck)
      dt = sim%dt_cfl
      !$omp parallel do num_threads(sim%nthreads) schedule(static) private(speed) reduction(min:dt)
      do i = 1, ps%n
        if (ps%lit(i) /= 0 .or. ps%t_light(i) >= huge(1.0_dp)) cycle
        speed = d%materials(ps%mat(i))%d
        if (d%det_velocity > 0.0_dp) speed = d%det_velocity
        dt = min(dt, d%cfl * ps%h(i) / speed)
      end do
      !$omp end parallel do
      sim%dt_cfl = dt
    end associate
  end subroutine limit_by_front

  !> Shorten dt so that frames and t_end fall exactly on a step.
  subroutine land_on_events(sim)
    type(simulation), intent(inout) :: sim
    real(dp) :: target, remaining
    target = min(sim%next_frame, sim%deck%t_end)
    remaining = target - sim%t
    if (remaining <= sim%dt * (1.0_dp + 1.0e-6_dp)) then
      if (remaining < sim%dt) sim%dt_by = 6
      sim%dt = remaining
    else if (sim%deck%dt <= 0.0_dp .and. remaining < 2.0_dp * sim%dt) then
      sim%dt = 0.5_dp * remaining    ! two even steps rather than a sliver
      sim%dt_by = 6
    end if
  end subroutine land_on_events

  !> Energies at time n, a diagnostics row, a frame when one is due, and the stop test.
  subroutine record(sim)
    type(simulation), intent(inout) :: sim
    real(dp) :: row(ndiag), total, scale
    logical :: at_end, frame_due
    associate (ps => sim%ps)
      call energy_sums(ps%dim, ps%n, ps%mass, ps%v, ps%e, ps%x, ps%p, ps%wall, ps%mat, sim%deck%nmat, &
                       is_ambient_gas(sim%deck%materials), sim%deck%gravity, sim%kinetic, &
                       sim%internal, sim%potential, sim%momentum, sim%pmax)
      total = sim%kinetic + sim%internal + sim%potential - sim%chemical - sim%wall_work - sim%damping_work &
              - sim%contact_work
      if (sim%step == 0) sim%total0 = total
      scale = max(abs(sim%total0), sim%kinetic + sim%internal, tiny(1.0_dp))
      sim%energy_error = (total - sim%total0) / scale
      sim%max_abs_energy_error = max(sim%max_abs_energy_error, abs(sim%energy_error))
      at_end = sim%t >= sim%deck%t_end * (1.0_dp - 1.0e-12_dp)
      if (sim%deck%max_steps > 0) at_end = at_end .or. sim%step >= sim%deck%max_steps
      if (sim%t >= 0.0_dp) sim%kinetic_peak = max(sim%kinetic_peak, sim%kinetic)
      if (sim%deck%rest_fraction > 0.0_dp) then
        call update_rest(sim)
        at_end = at_end .or. sim%at_rest
      end if
      frame_due = sim%t >= sim%next_frame - 1.0e-9_dp * max(sim%dt_prev, tiny(1.0_dp)) .or. at_end
      if (mod(sim%step, sim%deck%diag_every) == 0 .or. frame_due) then
        sim%n_asleep = 0
        if (sim%asleep_ready) sim%n_asleep = count(ps%wake == 0_ip)
        row = [real(sim%step, dp), sim%t, sim%dt_prev, sim%kinetic, sim%internal, sim%potential, sim%chemical, &
               sim%wall_work, total, sim%energy_error, sim%pmax, sim%momentum(1), sim%momentum(2), &
               sim%momentum(3), real(sim%n_pressure_floor, dp), real(sim%n_sound_floor, dp), &
               real(sim%n_lit, dp), real(sim%n_kgc_fallback, dp), omp_get_wtime() - sim%wall_start, &
               sim%damping_work, real(sim%n_crossed, dp), sim%wall_depth, real(sim%n_mapped, dp), &
               real(sim%n_floored, dp), real(sim%n_density_floored, dp), real(sim%n_substepped, dp), &
               real(sim%max_substeps, dp), real(sim%dt_by, dp), real(sim%n_asleep, dp), &
               real(sim%n_contact, dp), sim%contact_work, real(sim%n_separated, dp)]
        if (sim%write_output) call io_add_diagnostics(sim%out, row)
      end if
      if (frame_due) then
        if (sim%write_output) call io_write_frame(sim%out, sim%step, sim%t, ps)
        sim%frame_written = .true.
        do while (sim%next_frame <= sim%t + 1.0e-9_dp * max(sim%dt_prev, tiny(1.0_dp)))
          sim%next_frame = sim%next_frame + sim%deck%output_interval
        end do
      end if
      sim%done = at_end
    end associate
  end subroutine record

  !> &run rest_fraction: the kinetic energy has stayed below rest_fraction of
  !> its peak (from t = 0 on, after any settle phase) for rest_time. Only a
  !> dip that lasts counts: an elastic ringing passes through zero kinetic
  !> energy twice a period. The peak is tracked in every run, so a restart
  !> that switches the test on measures against the run's own peak; its hold
  !> is counted from the restart.
  subroutine update_rest(sim)
    type(simulation), intent(inout) :: sim
    sim%at_rest = .false.
    if (sim%t < 0.0_dp) return
    if (sim%kinetic_peak > 0.0_dp .and. sim%kinetic < sim%deck%rest_fraction * sim%kinetic_peak) then
      if (sim%rest_since < 0.0_dp) sim%rest_since = sim%t
      sim%at_rest = sim%t - sim%rest_since >= sim%deck%rest_time * (1.0_dp - 1.0e-12_dp)
    else
      sim%rest_since = -1.0_dp
    end if
  end subroutine update_rest

  !> Store the run's summary (timers, counters) and close the output.
  subroutine simulation_finish(sim)
    type(simulation), intent(inout) :: sim
    integer :: k
    real(dp) :: wall
    if (.not. sim%write_output) return
    if (sim%out%fid < 0) return
    wall = omp_get_wtime() - sim%wall_start
    call io_set_real(sim%out, 'wall_seconds', wall)
    call io_set_real(sim%out, 'steps', real(sim%step, dp))
    call io_set_real(sim%out, 'threads', real(sim%nthreads, dp))
    call io_set_real(sim%out, 'particle_steps', real(sim%particle_steps, dp))
    ! what the rate passes computed (particles with a row; pairs in the list), and the scene's own
    ! particles (real and dummies in the computation; not mirror images, not the parked pool)
    call io_set_real(sim%out, 'computed_particle_steps', real(sim%computed_steps, dp))
    call io_set_real(sim%out, 'pair_steps', real(sim%pair_steps, dp))
    call io_set_real(sim%out, 'scene_particles', real(count(sim%ps%wall >= 0 .and. sim%ps%image_src == 0), dp))
    call io_set_real(sim%out, 'max_abs_energy_error', sim%max_abs_energy_error)
    ! the kinetic energy's peak from t = 0 on, and with &run rest_fraction the time from which the run was
    ! at rest (-1: it was not when it stopped)
    call io_set_real(sim%out, 'kinetic_peak', sim%kinetic_peak)
    if (sim%deck%rest_fraction > 0.0_dp) call io_set_real(sim%out, 'rest_since', merge(sim%rest_since, -1.0_dp, &
                                                                                         sim%at_rest))
    call io_set_real(sim%out, 'steps_dt_over_cfl', real(sim%n_dt_over_cfl, dp))
    call io_set_real(sim%out, 'h_capped_particle_steps', real(sim%n_h_capped, dp))
    call io_set_real(sim%out, 'mean_neighbours', real(sim%nl%npairs, dp) / max(sim%ps%n, 1))
    do k = 1, nphase
      call io_set_real(sim%out, 'seconds_'//trim(phase_names(k)), sim%timers%seconds(k))
    end do
    call io_close(sim%out)
  end subroutine simulation_finish

end module sph_simulation
