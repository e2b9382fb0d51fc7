!> sphf: run a pysph_f input deck, or continue a run from its checkpoint.
!>   sphf [--threads N] [--output FILE] [--check] [--quiet] DECK
!>   sphf --restart RUN.h5 [--threads N] [--quiet] [DECK]
!> Exit status: 0 success, 1 usage, 2 deck rejected (or, on a restart, differing
!> from the run's), 3 run stopped by an error, 4 output could not be written,
!> 5 the file cannot be restarted (no checkpoint, not a pysph_f run), 10-15
!> stopped by a runtime guard (sph_guards: 10 non-finite value, 11 density <= 0,
!> 12 h past h_limit, 13 outside the domain box, 14 too many neighbours, 15 time
!> step below dt_min), 20 stopped by SIGINT or SIGTERM with a checkpoint written.
program sphf
  use, intrinsic :: iso_fortran_env, only: error_unit, output_unit
  use omp_lib, only: omp_get_wtime
  use sph_kinds, only: dp
  use sph_deck, only: deck_t, read_deck, deck_help, max_message, bytes_text
  use sph_scene, only: scene_count
  use sph_strings, only: itoa, rtoa
  use sph_simulation, only: simulation, simulation_init, simulation_advance, simulation_finish, &
                            simulation_checkpoint, simulation_restart_deck
  use sph_signals, only: signals_install, signal_pending, signal_name
  implicit none

  character(len=*), parameter :: version = '0.1.0'
  type(deck_t) :: deck
  type(simulation) :: sim
  character(len=max_message) :: message
  character(len=1024) :: arg, deck_path, output_override, restart_path
  character(len=:), allocatable :: help
  integer :: i, nargs, status, threads, step0
  logical :: check_only, quiet
  real(dp) :: wall0, wall, rate, eta, t0, steps0, computed0

  deck_path = ''
  output_override = ''
  restart_path = ''
  threads = 0
  check_only = .false.
  quiet = .false.
  nargs = command_argument_count()
  i = 1
  do while (i <= nargs)
    call get_command_argument(i, arg)
    select case (trim(arg))
    case ('-h', '--help')
      call print_usage(output_unit)
      call deck_help(help)
      write (output_unit, '(a)') 'Deck groups and keys (key, type, unit, default, meaning):'
      write (output_unit, '(a)') help
      stop
    case ('--version')
      write (output_unit, '(a)') 'sphf (pysph_f) '//version
      stop
    case ('--threads', '-t')
      i = i + 1
      call get_command_argument(i, arg)
      read (arg, *, iostat=status) threads
      if (status /= 0 .or. threads < 1) call usage_error('--threads takes a whole number >= 1')
    case ('--output', '-o')
      i = i + 1
      call get_command_argument(i, output_override)
      if (len_trim(output_override) == 0) call usage_error('--output takes a file name')
    case ('--check')
      check_only = .true.
    case ('--restart')
      i = i + 1
      call get_command_argument(i, restart_path)
      if (len_trim(restart_path) == 0) call usage_error('--restart takes the HDF5 output of a run')
    case ('--quiet', '-q')
      quiet = .true.
    case default
      if (arg(1:1) == '-') call usage_error('unknown option '//trim(arg))
      if (len_trim(deck_path) > 0) call usage_error('only one deck is taken')
      deck_path = arg
    end select
    i = i + 1
  end do
  if (len_trim(restart_path) > 0) then
    if (len_trim(output_override) > 0) call usage_error('--output with --restart: a restart writes into the '// &
                                                         'run''s own file')
    if (check_only) call usage_error('--check with --restart: check the deck alone')
    call simulation_restart_deck(trim(restart_path), trim(deck_path), deck, status, message)
    if (status /= 0) then
      write (error_unit, '(a)') 'sphf: error: '//trim(message)
      if (status == 2) stop 2, quiet=.true.
      stop 5, quiet=.true.
    end if
  else
    if (len_trim(deck_path) == 0) call usage_error('no deck given')
    call read_deck(trim(deck_path), deck, status, message)
    if (status /= 0) then
      write (error_unit, '(a)') 'sphf: error: '//trim(message)
      stop 2, quiet=.true.
    end if
  end if
  if (len_trim(output_override) > 0) deck%output_path = output_override
  if (check_only) then
    write (output_unit, '(a,i0,a)') 'sphf: '//trim(deck_path)//' is valid (', scene_count(deck), ' particles, '// &
      size_text()//')'
    stop
  end if
  ! the size of the run, before anything is allocated
  if (.not. quiet) write (error_unit, '(a,i0,a)') 'sphf: ', scene_count(deck), ' particles, '//size_text()

  if (len_trim(restart_path) > 0) then
    call simulation_init(sim, deck, threads, status, message, restart=trim(restart_path))
  else
    call simulation_init(sim, deck, threads, status, message)
  end if
  if (status /= 0) then
    write (error_unit, '(a)') 'sphf: error: '//trim(message)
    if (status == 5) stop 5, quiet=.true.
    stop 4, quiet=.true.
  end if
  if (.not. quiet) write (error_unit, '(a,i0,a,i0,a)') 'sphf: ', sim%ps%n, ' particles, ', sim%nthreads, &
    ' threads, output '//trim(deck%output_path)
  if (.not. quiet .and. len_trim(restart_path) > 0) write (error_unit, '(a)') &
    'sphf: restarted from the checkpoint at step '//itoa(sim%step)//', t = '//trim(rtoa(sim%t))//' s'
  ! from here SIGINT and SIGTERM stop the run between two steps with a checkpoint (status 20)
  call signals_install()
  wall0 = omp_get_wtime()
  ! what this session does (a restart begins part way)
  step0 = sim%step
  steps0 = real(sim%particle_steps, dp)
  computed0 = real(sim%computed_steps, dp)
  t0 = sim%t
  do while (.not. sim%done)
    call simulation_advance(sim, 0, max(deck%progress_seconds, 0.2_dp), status, message)
    if (status /= 0) then
      call simulation_finish(sim)
      write (error_unit, '(a)') 'sphf: error: '//trim(message)
      select case (status)
      case (2)
        stop 2, quiet=.true.
      case (10)
        stop 10, quiet=.true.
      case (11)
        stop 11, quiet=.true.
      case (12)
        stop 12, quiet=.true.
      case (13)
        stop 13, quiet=.true.
      case (14)
        stop 14, quiet=.true.
      case (15)
        stop 15, quiet=.true.
      case (4)
        stop 4, quiet=.true.
      case default
        stop 3, quiet=.true.
      end select
    end if
    if (signal_pending() /= 0 .and. .not. sim%done) then
      call simulation_checkpoint(sim, status, message)
      call simulation_finish(sim)
      if (status /= 0) then
        write (error_unit, '(a)') 'sphf: error: stopped by '//signal_name(signal_pending())// &
          ' but the checkpoint could not be written: '//trim(message)
        stop 4, quiet=.true.
      end if
      write (error_unit, '(a)') 'sphf: stopped by '//signal_name(signal_pending())//' at step '//itoa(sim%step)// &
        ', t = '//trim(rtoa(sim%t))//' s; checkpoint written to '//trim(deck%output_path)//'; continue with: '// &
        'sphf --restart '//trim(deck%output_path)
      stop 20, quiet=.true.
    end if
    wall = omp_get_wtime() - wall0
    if (.not. quiet .and. deck%progress_seconds > 0.0_dp) then
      rate = (real(sim%particle_steps, dp) - steps0) / max(wall, 1.0e-9_dp)
      eta = wall * (deck%t_end - sim%t) / max(sim%t - t0, tiny(1.0_dp))
      write (error_unit, '(a,i8,a,es10.3,a,es9.2,a,es9.2,a,f8.1,a)') 'step', sim%step, '  t', sim%t, &
        '  dt', sim%dt_prev, '  ', rate, ' particle-steps/s  ETA', eta, ' s'
    end if
  end do
  wall = omp_get_wtime() - wall0
  if (sim%n_dt_over_cfl > 0) write (error_unit, '(a,i0,a)') 'sphf: warning: the fixed dt exceeded the CFL limit in ', &
    sim%n_dt_over_cfl, ' steps'
  call simulation_finish(sim)
  if (.not. quiet) write (error_unit, '(a,i0,a,f0.2,a,f0.3,a,f0.3,a,es9.2)') 'sphf: done, ', sim%step - step0, &
    ' steps in ', wall, ' s (', 1.0e6_dp * wall * sim%nthreads / max(real(sim%particle_steps, dp) - steps0, 1.0_dp), &
    ' core-us per particle-step held, ', &
    1.0e6_dp * wall * sim%nthreads / max(real(sim%computed_steps, dp) - computed0, 1.0_dp), &
    ' per particle-step computed), max |energy error| ', sim%max_abs_energy_error

contains

  !> The deck's memory estimate and the limit it passed, for the first lines.
  function size_text() result(text)
    character(len=:), allocatable :: text
    text = 'estimated peak memory '//bytes_text(deck%memory_bytes)
    if (deck%nparticles > 0.0_dp) text = text//', '//itoa(nint(deck%memory_bytes / deck%nparticles))// &
      ' bytes per particle'
    if (deck%memory_available > 0.0_dp) then
      text = text//', of '//bytes_text(deck%memory_available)
      if (deck%memory_limit > 0.0_dp) then
        text = text//' (&run memory_limit)'
      else
        text = text//' available'
      end if
    end if
  end function size_text

  subroutine print_usage(u)
    integer, intent(in) :: u
    write (u, '(a)') 'usage: sphf [--threads N] [--output FILE] [--check] [--quiet] DECK'
    write (u, '(a)') '       sphf --restart RUN.h5 [--threads N] [--quiet] [DECK]'
    write (u, '(a)') ''
    write (u, '(a)') 'Runs the pysph_f SPH solver on a Fortran namelist deck and writes one HDF5 file'
    write (u, '(a)') '(with an XDMF sidecar for ParaView). Progress lines go to stderr.'
    write (u, '(a)') ''
    write (u, '(a)') '  --threads N   OpenMP threads (default: &run threads, else every core)'
    write (u, '(a)') '  --output FILE HDF5 output file (default: &output path)'
    write (u, '(a)') '  --check       validate the deck, print the particle count and memory estimate, exit'
    write (u, '(a)') '  --restart RUN.h5  continue the run whose output is RUN.h5 from its newest checkpoint,'
    write (u, '(a)') '                writing on into RUN.h5 (the frames after that checkpoint are written again);'
    write (u, '(a)') '                with DECK, the deck must agree with the run''s but for threads, title, t_end,'
    write (u, '(a)') '                max_steps, rest_fraction, rest_time, memory_limit, the guards'
    write (u, '(a)') '                &numerics max_neighbours and h_limit, and &output path, progress, xdmf,'
    write (u, '(a)') '                checkpoint_*'
    write (u, '(a)') '  --quiet       no progress lines'
    write (u, '(a)') '  --version     print the version'
    write (u, '(a)') ''
    write (u, '(a)') 'Exit status: 0 success, 1 usage error, 2 deck rejected (or differing from the run''s'
    write (u, '(a)') 'on a restart), 3 run stopped by an error, 4 output not writable, 5 file cannot be'
    write (u, '(a)') 'restarted (no checkpoint), 10-15 a runtime guard stopped the run, 20 stopped by SIGINT'
    write (u, '(a)') 'or SIGTERM with a checkpoint written (continue with --restart; a second signal kills).'
    write (u, '(a)') ''
  end subroutine print_usage

  subroutine usage_error(what)
    character(len=*), intent(in) :: what
    write (error_unit, '(a)') 'sphf: '//what//'; see sphf --help'
    stop 1, quiet=.true.
  end subroutine usage_error

end program sphf
