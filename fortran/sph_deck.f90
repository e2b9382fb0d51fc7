!> The input deck: Fortran namelist groups, their documentation and validation.
!>
!> One table (keys, filled by init_keys) lists every group and key with its type, unit, default
!> and meaning; it drives both `sphf --help` and the unknown-key check, so the two
!> cannot disagree. Reading is three steps: a lexical pre-scan that finds every
!> group and key in the file (unknown names are reported precisely), the namelist
!> reads themselves, then value and consistency checks. Every failure returns
!> status /= 0 and one message naming the file, group, key and what was expected.
module sph_deck
  use, intrinsic :: ieee_arithmetic, only: ieee_is_finite
  use sph_kinds, only: dp, i8
  use sph_materials, only: material_t, model_id, model_jwl, model_drucker_prager, model_ideal_gas, model_hypoplastic, is_soil
  use sph_drucker_prager, only: dp_parameters
  use sph_eos, only: jwl_cj_density
  use sph_strings, only: itoa, rtoa
  use sph_memory, only: bytes_per_particle, available_memory
  use sph_region, only: region_spec, shape_box, shape_cylinder, shape_name, on_shape, shapes_meet, lattice_size, &
                        kept_count, net_volume, max_cut_terms, region_cutters, shape_volume
  implicit none
  private
  public :: deck_t, region_spec, read_deck, deck_help, unset_real, max_message, bytes_text, count_text
  public :: deck_difference

  integer, parameter :: max_message = 2048
  integer, parameter :: canon_len = 1024, canon_records = 256   !< the namelist write-back of one group
  integer, parameter :: max_groups = 256
  integer, parameter :: max_keys = 4096
  real(dp), parameter :: max_run_steps = 1.0e9_dp   !< longer runs must say so with &run max_steps
  real(dp), parameter :: max_frames = 1.0e6_dp      !< output frames of a run
  real(dp), parameter :: unset_real = -huge(1.0_dp)
  integer, parameter :: unset_int = -huge(0)
  character(len=*), parameter :: models_known = "'ideal_gas', 'jwl', 'drucker_prager' or 'hypoplastic'"

  integer, parameter, public :: wall_no_slip = 1, wall_free_slip = 2, wall_symmetry = 3

  !> Everything a run needs from its deck, validated.
  type :: deck_t
    character(len=512) :: file = ''
    character(len=128) :: title = ''
    integer :: dim = 0
    real(dp) :: t_end = 0.0_dp
    real(dp) :: dt = 0.0_dp            !< fixed step, 0 = CFL
    real(dp) :: cfl = 0.2_dp
    integer :: threads = 0             !< 0 = all cores
    integer :: seed = 1
    integer :: max_steps = 0           !< 0 = no limit
    real(dp) :: rest_fraction = 0.0_dp !< stop at rest: kinetic energy below this fraction of its peak ...; 0 = off
    real(dp) :: rest_time = 0.0_dp     !< ... for this long (s), counted from t = 0 on
    real(dp) :: dt_min = 0.0_dp        !< guard: stop when dt falls below; 0 = 1e-6 of the first step
    real(dp) :: h_limit = 0.0_dp       !< guard: stop when a real particle's h exceeds it; 0 = none
    integer :: max_neighbours = 1000   !< guard: stop when a particle has more neighbours; 0 = none
    logical :: periodic(3) = .false.
    real(dp) :: domain_lo(3) = 0.0_dp, domain_hi(3) = 0.0_dp
    logical :: has_domain = .false.
    real(dp) :: gravity = 0.0_dp       !< acts downwards on the last axis
    real(dp) :: settle_time = 0.0_dp   !< length of the settle phase before t = 0
    real(dp) :: settle_damping = 0.0_dp   !< velocity damping rate in the settle phase, 1/s
    logical :: has_soil = .false., has_walls = .false.
    real(dp) :: memory_limit = 0.0_dp  !< bytes the run may take; 0 = the machine's MemAvailable
    ! output
    character(len=512) :: output_path = 'run.h5'
    real(dp) :: output_interval = 0.0_dp
    integer :: diag_every = 1
    real(dp) :: progress_seconds = 2.0_dp
    logical :: xdmf = .true.
    integer :: checkpoint_every = 1        !< a checkpoint after every this many frames; 0 = none at frames
    real(dp) :: checkpoint_wall = 0.0_dp   !< and one this many wall seconds after the last; 0 = off
    ! numerics
    real(dp) :: alpha = 1.0_dp, beta = 2.0_dp, eps_phi = 0.1_dp
    real(dp) :: h_max = 0.0_dp         !< 0 = no cap
    character(len=16) :: continuity = 'auto'
    real(dp) :: ratio_threshold = 10.0_dp
    character(len=80) :: modified_pairs(16) = ''   !< material pairs of the modified form ('' : every pair)
    logical, allocatable :: modified_pair(:, :)    !< (nmat, nmat): the pairs where the modified form may apply
    logical :: kgc = .false.
    real(dp) :: kgc_det_min = 0.1_dp
    logical :: stress_substeps = .false.
    logical :: active_set = .false.        !< soil no disturbance has reached is not computed
    logical :: interface_repel = .false.   !< pairs of different materials: kernel gradient held below q = 2/3
    character(len=16) :: wall_contact = 'friction'   !< what a wall does to a particle past its face
    real(dp) :: grain_separation = 0.0_dp  !< soil: separated below this many neighbours' kernel weight; 0 = off
    real(dp) :: wake_speed = 1.0e-3_dp     !< m/s: a soil particle faster than this wakes its neighbours
    integer :: sort_every = 1              !< the particles are reordered by cell every this many steps
    character(len=16) :: initial_density = 'deck'
    character(len=16) :: wall_stress = 'extrapolate'
    character(len=16) :: momentum_form = 'paper'
    character(len=16) :: energy_form = 'paper'
    ! detonation (programmed burn)
    logical :: has_detonation = .false.
    logical :: det_plane = .false.
    integer :: det_npoints = 0
    real(dp) :: det_points(3, 16) = 0.0_dp
    real(dp) :: det_normal(3) = 0.0_dp
    real(dp) :: det_time = 0.0_dp
    real(dp) :: det_velocity = 0.0_dp   !< 0: each material's D
    real(dp) :: det_ramp = 0.0_dp       !< burn-fraction ramp in smoothing lengths, 0 = off
    logical :: det_beta_burn = .false.  !< also burn by compression (F = max(F1, F2))
    ! tables
    integer :: nmat = 0, nregion = 0
    type(material_t), allocatable :: materials(:)
    type(region_spec), allocatable :: regions(:)
    character(len=:), allocatable :: text  !< the deck file itself, stored with the output
    !> every key of every group as read (defaults filled in), one per line: group tab key tab value;
    !> what a restart compares with the run's own deck (deck_difference)
    character(len=:), allocatable :: canonical
    ! the size of the run, estimated before it starts
    real(dp) :: nparticles = 0.0_dp        !< particles of all regions
    real(dp) :: memory_bytes = 0.0_dp      !< estimated peak memory of the particle data, bytes
    real(dp) :: memory_available = -1.0_dp !< the limit it was checked against; -1: none known
  end type deck_t

  type :: key_doc
    character(len=12) :: group
    character(len=16) :: key
    character(len=12) :: kind
    character(len=8) :: unit
    character(len=24) :: default
    character(len=160) :: meaning
  end type key_doc

  type(key_doc), allocatable, save :: keys(:)

  !> The records of an internal file: one group (or one key of it) to read.
  type :: records_t
    character(len=:), allocatable :: line(:)
  end type records_t

contains

  ! ------------------------------------------------------------------ key table

  subroutine init_keys()
    if (allocated(keys)) return
    allocate (keys(0))
    call k('run', 'dim', 'integer', '-', 'required', 'space dimension: 1, 2 (plane, coordinates x z) or 3')
    call k('run', 't_end', 'real', 's', 'required', 'end time of the run, > 0')
    call k('run', 'dt', 'real', 's', '0 (CFL)', 'fixed time step; 0 takes the CFL step each step')
    call k('run', 'cfl', 'real', '-', '0.2', 'Courant number C of dt = C h/(c + |v| + 1.2(alpha c + beta phi)), 0 < C <= 1')
    call k('run', 'threads', 'integer', '-', '0 (all)', 'OpenMP threads; 0 uses every core; --threads overrides')
    call k('run', 'seed', 'integer', '-', '1', 'seed of the lattice jitter (deterministic)')
    call k('run', 'max_steps', 'integer', '-', '0 (none)', 'stop after this many steps even before t_end')
    call k('run', 'rest_fraction', 'real', '-', '0 (off)', 'stop at rest, before t_end: once the kinetic energy '// &
           'has stayed below this fraction of its peak (from t = 0 on) for rest_time')
    call k('run', 'rest_time', 'real', 's', 'required with rest_fraction', 'how long the kinetic energy must '// &
           'stay below rest_fraction of its peak; > 0 (several periods of the slowest elastic ringing)')
    call k('run', 'dt_min', 'real', 's', '1e-6 dt_0', 'guard: stop (status 15) when the time step falls below')
    call k('run', 'periodic', 'logical(3)', '-', 'F F F', 'periodic axes; a periodic axis needs domain_lo and domain_hi')
    call k('run', 'domain_lo', 'real(3)', 'm', 'unset', 'lower corner of the domain box (needed on periodic axes)')
    call k('run', 'domain_hi', 'real(3)', 'm', 'unset', 'upper corner of the domain box')
    call k('run', 'gravity', 'real', 'm/s2', '0', 'gravity, acting downwards along the last axis (z; 9.81)')
    call k('run', 'settle_time', 'real', 's', '0', 'settle phase before t = 0: gravity on, walls fixed, '// &
           'velocities damped; frames carry t < 0')
    call k('run', 'settle_damping', 'real', '1/s', '0', 'damping rate of the settle phase: dv/dt -= rate * v')
    call k('run', 'title', 'string', '-', "''", 'free text stored with the output')
    call k('run', 'memory_limit', 'real', 'bytes', '0 (machine)', 'refuse the deck when the estimated peak '// &
           'memory exceeds this; 0 uses MemAvailable of /proc/meminfo')
    call k('output', 'path', 'string', '-', "'run.h5'", 'HDF5 output file (an XDMF sidecar .xmf is written beside it)')
    call k('output', 'interval', 'real', 's', 't_end/10', 'simulated time between frames; frames at t = 0 and t_end always')
    call k('output', 'diag_every', 'integer', '-', '1', 'steps between rows of /diagnostics')
    call k('output', 'progress', 'real', 's', '2', 'wall seconds between progress lines on stderr; 0 = none')
    call k('output', 'xdmf', 'logical', '-', 'T', 'write the XDMF sidecar for ParaView')
    call k('output', 'checkpoint_every', 'integer', '-', '1', 'a checkpoint (for sphf --restart) after '// &
           'every this many frames; 0 = none at frames')
    call k('output', 'checkpoint_wall', 'real', 's', '0 (off)', 'also a checkpoint after the first step '// &
           'ending this many wall-clock seconds after the last one')
    call k('numerics', 'alpha', 'real', '-', '1', 'Monaghan viscosity, linear term (eq. 14)')
    call k('numerics', 'beta', 'real', '-', '2', 'Monaghan viscosity, quadratic term (eq. 14); the paper uses 10 for detonation')
    call k('numerics', 'eps_phi', 'real', '-', '0.1', 'phi_ij = h v.x/(r^2 + (eps_phi h)^2)')
    call k('numerics', 'h_max', 'real', 'm', '0 (none)', 'cap on the smoothing length')
    call k('numerics', 'h_limit', 'real', 'm', '0 (none)', 'guard: stop (status 12) when an h exceeds it')
    call k('numerics', 'max_neighbours', 'integer', '-', '1000', 'guard: stop (status 14) when a particle has '// &
           'more neighbours; 0 = none')
    call k('numerics', 'continuity', 'string', '-', "'auto'", &
           "'standard' (eq. 8a), 'modified' (eq. 11-13, everywhere) or 'auto' (modified where materials meet)")
    call k('numerics', 'modified_pairs', 'string(16)', '-', "'' (all)", &
           "material pairs where the modified form may apply, 'a b' each (e.g. 'sand c4'); unset: every pair")
    call k('numerics', 'ratio_threshold', 'real', '-', '10', &
           "auto: particles at a material interface whose support spans a density ratio >= this")
    call k('numerics', 'kgc', 'logical', '-', 'F', 'kernel gradient correction (eq. 21-22) in every rate pass')
    call k('numerics', 'kgc_det_min', 'real', '-', '0.1', 'below this det of the KGC moment the gradient is left '// &
           'uncorrected (counted)')
    call k('numerics', 'stress_substeps', 'logical', '-', 'F', 'hypoplastic: T integrates a stress that would '// &
           'change by over cfl of itself in a step in RK2 substeps; F cuts the global dt to cfl |sigma|/|dsigma/dt|')
    call k('numerics', 'active_set', 'logical', '-', 'F', 'soil that no disturbance has reached (at rest, '// &
           'every neighbour at rest) is not computed: its rates stay 0 until a neighbour moves faster than '// &
           'wake_speed')
    call k('numerics', 'wake_speed', 'real', 'm/s', '1e-3', 'active_set: a particle moving faster than this '// &
           'wakes the soil within its support, which is computed from the next step on')
    call k('numerics', 'sort_every', 'integer', '-', '1', 'the particle arrays are reordered by cell every '// &
           'this many steps (cells are found every step; in between they list the particles where they are)')
    call k('numerics', 'interface_repel', 'logical', '-', 'F', 'momentum and energy of pairs of different '// &
           'materials take the kernel gradient held at its peak below q = 2/3 (Thomas-Couchman), so that they '// &
           'keep repelling at short range')
    call k('numerics', 'wall_contact', 'string', '-', "'friction'", "a real particle whose centre reaches a "// &
           "wall's first dummy layer is put back there and loses its velocity into the wall: 'friction' (and Coulomb "// &
           "friction tan phi on its sliding, soil at a no-slip wall), 'frictionless' or 'none' (the dummies alone)")
    call k('numerics', 'grain_separation', 'real', '-', '0 (off)', 'a soil particle whose real neighbours '// &
           'of its material, kernel-weighted by volume, add up to less than this times its own kernel weight '// &
           '(about this many neighbours at the lattice spacing) has lost contact with the continuum and carries '// &
           'no stress (a hypoplastic one its floor); 1 takes a lone grain or a pair; 0 keeps every stress')
    call k('numerics', 'wall_stress', 'string', '-', "'extrapolate'", "stress of a dummy: 'extrapolate' "// &
           "(Shepard average of the material beside it with its weight gradient) or 'mirror' (the paper's "// &
           "sigma_j = sigma_i per pair)")
    call k('numerics', 'momentum_form', 'string', '-', "'paper'", "pair stress term: 'paper' "// &
           "((sigma_i + sigma_j)/(rho_i rho_j), eq. 8b) or 'standard' (sigma_i/rho_i^2 + sigma_j/rho_j^2); "// &
           "both conserve momentum and energy")
    call k('numerics', 'energy_form', 'string', '-', "'paper'", "pair internal-energy term: 'paper' (half of "// &
           "(sigma_i + sigma_j)'s work, eq. 8c) or 'own_stress' (particle i's own stress's work, sigma_i : "// &
           "grad v_i / rho_i, and half the viscosity's); both conserve the total energy exactly")
    call k('numerics', 'initial_density', 'string', '-', "'deck'", &
           "'deck': rho as given; 'summation': rho = sum m W at t = 0 (smooths initial jumps; no free surfaces)")
    call k('material', 'name', 'string', '-', 'required', 'unique name that regions refer to')
    call k('material', 'model', 'string', '-', 'required', "'ideal_gas', 'jwl' (explosive products, eq. 9), "// &
           "'drucker_prager' or 'hypoplastic' (sand, Sec. 3)")
    call k('material', 'preset', 'string', '-', 'name', "built-in constants to start from: 'C4' (Table 1), "// &
           "'sand' (Table 2); keys override")
    call k('material', 'rho0', 'real', 'kg/m3', 'preset', 'reference density; the default density of its regions')
    call k('material', 'rho_min', 'real', 'kg/m3', '0 (none)', 'density floor: a density stops falling there '// &
           '(counted in density_floored); a guard for products vented alone into sand, 0 <= rho_min < rho0')
    call k('material', 'gamma', 'real', '-', 'required*', 'ratio of specific heats, > 1 (*ideal_gas)')
    call k('material', 'p_ambient', 'real', 'Pa', '0 (absolute)', 'ideal_gas: the pressure of the atmosphere at '// &
           'rest at rho0 (101325 for air, with rho0 = 1.225): p and e are then measured from it (gauge), so the '// &
           'gas at rest exerts nothing on the sand, carries no weight, and sleeps with the active set')
    call k('material', 'a', 'real', 'Pa', 'preset', 'JWL A')
    call k('material', 'b', 'real', 'Pa', 'preset', 'JWL B')
    call k('material', 'r1', 'real', '-', 'preset', 'JWL R1')
    call k('material', 'r2', 'real', '-', 'preset', 'JWL R2')
    call k('material', 'w', 'real', '-', 'preset', 'JWL omega')
    call k('material', 'e0', 'real', 'J/kg', 'preset', 'chemical energy added to e when a particle lights')
    call k('material', 'd', 'real', 'm/s', 'preset', 'detonation velocity of the programmed burn')
    call k('material', 'young', 'real', 'Pa', 'preset', "Young's modulus E (drucker_prager)")
    call k('material', 'poisson', 'real', '-', 'preset', "Poisson's ratio nu, 0 <= nu < 0.5 (drucker_prager)")
    call k('material', 'friction_angle', 'real', 'deg', 'preset', 'friction angle phi (drucker_prager; '// &
           'both soils: the default K0 = 1 - sin phi)')
    call k('material', 'dilatancy_angle', 'real', 'deg', 'preset', 'dilatancy angle psi (drucker_prager)')
    call k('material', 'cohesion', 'real', 'Pa', 'preset', 'cohesion c (drucker_prager)')
    call k('material', 'dilatancy', 'string', '-', "'paper'", "plastic potential: 'paper' (a_psi = 3 sin psi, "// &
           "eq. 27) or 'bui' (tan psi/sqrt(9 + 12 tan^2 psi))")
    call k('material', 'c1', 'real', '-', 'preset', 'hypoplastic c1 (eq. 36, tension-positive stress)')
    call k('material', 'c2', 'real', '-', 'preset', 'hypoplastic c2')
    call k('material', 'c3', 'real', '-', 'preset', 'hypoplastic c3')
    call k('material', 'c4', 'real', '-', 'preset', 'hypoplastic c4')
    call k('material', 'p_min', 'real', 'Pa', '1', 'hypoplastic floor: a stress with tr > -3 p_min becomes -p_min I')
    call k('material', 'p_max', 'real', 'Pa', '0 (none)', 'hypoplastic stiffness bound: above this mean pressure '// &
           'the law is scaled by p_max/p (same limit surface), so its stiffness and wave speed stop growing')
    call k('material', 'igs_r', 'real', '-', '0 (none)', 'hypoplastic intergranular strain (Niemunis and Herle '// &
           '1997), beyond the paper: its size R; 0 is the paper''s law, which ratchets under small strain cycles')
    call k('material', 'igs_m_r', 'real', '-', '5', 'intergranular strain: stiffness factor m_R just after a '// &
           'strain reversal (m_R >= m_T)')
    call k('material', 'igs_m_t', 'real', '-', '2', 'intergranular strain: stiffness factor m_T after a '// &
           'turn of 90 degrees (m_T >= 1)')
    call k('material', 'igs_beta_r', 'real', '-', '0.5', 'intergranular strain: exponent beta_r of its evolution (> 0)')
    call k('material', 'igs_chi', 'real', '-', '6', 'intergranular strain: exponent chi of its interpolation (> 0)')
    call k('material', 'k0', 'real', '-', '1 - sin phi', 'lateral stress ratio of the geostatic initial stress')
    call k('material', 'lockup_density', 'real', 'kg/m3', '0 (none)', 'soil: the density at which the grains '// &
           'lock up (about the solid density); above it p gains lockup_modulus (rho/lockup_density - 1)')
    call k('material', 'lockup_modulus', 'real', 'Pa', '0', 'soil: bulk modulus of the locked-up grains '// &
           '(> 0 with lockup_density)')
    call k('region', 'shape', 'string', '-', "'box'", "'box': the axis-aligned box lo..hi; 'cylinder' (3D): "// &
           "a vertical cylinder (or annulus) clipped by the box lo..hi, which also gives its z range")
    call k('region', 'lo', 'real(dim)', 'm', 'required', 'lower corner (x; x z; or x y z)')
    call k('region', 'hi', 'real(dim)', 'm', 'required', 'upper corner, hi > lo on every axis')
    call k('region', 'centre', 'real(2)', 'm', 'required*', 'x y of the cylinder''s vertical axis (*cylinder)')
    call k('region', 'radius', 'real', 'm', 'required*', 'radius of the cylinder, > 0 (*cylinder)')
    call k('region', 'inner_radius', 'real', 'm', '0', 'inner radius of an annular cylinder, '// &
           '0 <= inner_radius < radius (cylinder)')
    call k('region', 'cut', 'logical', '-', 'F', 'remove the particles of earlier regions inside this '// &
           'region''s shape (a charge cut out of the sand); their masses keep each its net volume')
    call k('region', 'material', 'string', '-', 'required', 'name of a &material')
    call k('region', 'spacing', 'real', 'm', 'required', 'lattice spacing dx; the box holds round((hi-lo)/dx) '// &
           'cells per axis, a particle at each centre inside the shape')
    call k('region', 'rho', 'real', 'kg/m3', 'rho0', 'initial density; particle masses make the region weigh '// &
           'rho * volume (its exact volume, less what later regions cut)')
    call k('region', 'p', 'real', 'Pa', 'unset', 'initial pressure (gas: give p or e)')
    call k('region', 'e', 'real', 'J/kg', 'unset*', 'initial specific internal energy (gas: p or e; *explosive: 0)')
    call k('region', 'v', 'real(dim)', 'm/s', '0', 'initial velocity')
    call k('region', 'h_factor', 'real', '-', '1.5', 'initial smoothing length h = h_factor * spacing')
    call k('region', 'jitter', 'real', '-', '0', 'random displacement of each particle, as a fraction of spacing, < 0.5')
    call k('region', 'wall', 'string', '-', "'none'", "'no_slip' or 'free_slip': dummy particles of a wall; "// &
           "'symmetry': a mirror-image plane at the box face wall_normal points to (the box: a pool); 'none': real")
    call k('region', 'wall_normal', 'real(dim)', '-', 'required*', 'normal of a plane wall into the material '// &
           '(*free_slip, symmetry: axis-aligned)')
    call k('region', 'wall_velocity', 'real(dim)', 'm/s', '0', 'velocity of a moving wall from t = 0 on')
    call k('region', 'wall_remove_time', 'real', 's', 'never', 'time at which the wall is taken away '// &
           '(0: at the end of the settle phase)')
    call k('region', 'stress', 'string', '-', "'none'", "initial soil stress: 'none' or 'geostatic' "// &
           "(sigma_zz = -rho g (surface - z), sigma_xx = sigma_yy = K0 sigma_zz)")
    call k('region', 'surface', 'real', 'm', 'region top', 'level of the free surface of the geostatic stress')
    call k('detonation', 'shape', 'string', '-', "'point'", "'point' (one or several points) or 'plane'")
    call k('detonation', 'points', 'real(dim,16)', 'm', 'required', &
           'initiation points, dim values each (plane: a point on the plane)')
    call k('detonation', 'normal', 'real(dim)', '-', 'required*', 'normal of the initiation plane (*plane)')
    call k('detonation', 'time', 'real', 's', '0', 'initiation time')
    call k('detonation', 'velocity', 'real', 'm/s', 'material d', 'detonation velocity of the burn')
    call k('detonation', 'ramp', 'real', 'h', '0 (off)', 'burn-fraction ramp: full pressure after ramp h of travel')
    call k('detonation', 'beta_burn', 'logical', '-', 'F', &
           'also burn by compression: F = max(F1, (1 - rho0/rho)/(1 - rho0/rho_CJ))')
  contains
    subroutine k(group, key, kind, unit, default, meaning)
      character(len=*), intent(in) :: group, key, kind, unit, default, meaning
      keys = [keys, key_doc(group, key, kind, unit, default, meaning)]
    end subroutine k
  end subroutine init_keys

  !> The documentation of every group and key, as printed by `sphf --help`.
  subroutine deck_help(text)
    character(len=:), allocatable, intent(out) :: text
    character(len=12) :: last
    character(len=400) :: line
    integer :: i
    call init_keys()
    text = ''
    last = ''
    do i = 1, size(keys)
      if (keys(i)%group /= last) then
        last = keys(i)%group
        text = text//new_line('a')//'&'//trim(last)//new_line('a')
      end if
      write (line, '(2x,a16,1x,a10,1x,a6,1x,a12,1x,a)') keys(i)%key, keys(i)%kind, keys(i)%unit, &
        keys(i)%default, trim(keys(i)%meaning)
      text = text//trim(line)//new_line('a')
    end do
  end subroutine deck_help

  logical function is_group(name)
    character(len=*), intent(in) :: name
    integer :: i
    call init_keys()
    is_group = .false.
    do i = 1, size(keys)
      if (keys(i)%group == name) is_group = .true.
    end do
  end function is_group

  logical function is_key(group, key)
    character(len=*), intent(in) :: group, key
    integer :: i
    is_key = .false.
    do i = 1, size(keys)
      if (keys(i)%group == group .and. keys(i)%key == key) is_key = .true.
    end do
  end function is_key

  function keys_of(group) result(list)
    character(len=*), intent(in) :: group
    character(len=:), allocatable :: list
    integer :: i
    list = ''
    do i = 1, size(keys)
      if (keys(i)%group == group) then
        if (len(list) > 0) list = list//', '
        list = list//trim(keys(i)%key)
      end if
    end do
  end function keys_of

  ! ------------------------------------------------------------------ reading

  !> Read and validate a deck. status = 0 on success, else message says why.
  !> text: the deck's text, read instead of the file (path then only names it
  !> in messages; a restart reads the deck stored in its run's output).
  subroutine read_deck(path, deck, status, message, text)
    character(len=*), intent(in) :: path
    type(deck_t), intent(out) :: deck
    integer, intent(out) :: status
    character(len=max_message), intent(out) :: message
    character(len=*), intent(in), optional :: text
    character(len=12) :: groups(max_groups)
    integer :: ngroups, ios
    logical :: exists
    ! where the pre-scan found each group occurrence g (its '&', the first and last
    ! character of its terminator, its line, its first key) and each key k
    integer :: gfirst(max_groups), gclose(max_groups), gstop(max_groups), gline(max_groups)
    integer :: gkey1(max_groups), gnkeys(max_groups)
    integer :: nkeys, kfirst(max_keys), kline(max_keys)
    character(len=16) :: kname(max_keys)
    logical :: kwhole(max_keys)
    character(len=32) :: ksub(max_keys)   !< a key's subscript as written, blanks removed
    ! the records of the group being read, and the search for the key a failed read stumbled on
    type(records_t) :: rec
    integer :: jkey, ios_key
    character(len=256) :: iom_key
    ! each group as the namelist writes it back, for deck%canonical
    character(len=canon_len), allocatable :: canon(:)

    call init_keys()
    status = 0
    message = ''
    deck%file = path
    deck%canonical = ''
    allocate (canon(canon_records))
    canon = ''
    if (present(text)) then
      deck%text = text
    else
      inquire (file=path, exist=exists)
      if (.not. exists) then
        call fail('the deck file does not exist; expected the path of a namelist deck')
        return
      end if
      call load_text(path, deck%text, ios)
      if (ios == -2) then
        call fail('the deck file is larger than 16 MiB; expected a namelist deck (a few kB)')
        return
      else if (ios /= 0) then
        call fail('cannot read the deck file; expected a readable text file')
        return
      end if
    end if
    call prescan(deck%text, groups, ngroups)
    if (status /= 0) return

    if (count(groups(1:ngroups) == 'run') /= 1) then
      call fail('&run: expected exactly one &run group, found '//itoa(count(groups(1:ngroups) == 'run')))
      return
    end if
    if (count(groups(1:ngroups) == 'output') > 1) then
      call fail('&output: expected at most one &output group')
      return
    end if
    if (count(groups(1:ngroups) == 'numerics') > 1) then
      call fail('&numerics: expected at most one &numerics group')
      return
    end if
    if (count(groups(1:ngroups) == 'detonation') > 1) then
      call fail('&detonation: expected at most one &detonation group')
      return
    end if
    deck%nmat = count(groups(1:ngroups) == 'material')
    deck%nregion = count(groups(1:ngroups) == 'region')
    if (deck%nmat < 1) then
      call fail('&material: expected at least one &material group')
      return
    end if

    ! each group is read from its own text as the pre-scan delimited it, so a
    ! group name inside a string or comment can never be taken for a group
    call read_run_group()
    if (status == 0) call read_output_group()
    if (status == 0) call read_numerics_group()
    if (status == 0) call read_material_groups()
    if (status == 0) call read_region_groups()
    if (status == 0) call read_detonation_group()
    if (status /= 0) return
    call check_consistency()

  contains

    !> Append the group just written into canon to deck%canonical, one key a
    !> line (group, key and value separated by tabs), and clear canon. The
    !> namelist write puts each key at the start of a record, ' KEY=value,';
    !> a long value may run on into the next records.
    subroutine add_canonical(group)
      character(len=*), intent(in) :: group
      integer :: r, j, used
      character(len=:), allocatable :: key, value
      key = ''
      value = ''
      used = size(canon)
      do r = 1, size(canon)
        if (len_trim(canon(r)) == 0) cycle
        if (adjustl(canon(r)) == '/') then
          used = r     ! the end of the group: the records after it are blank
          exit
        end if
        if (canon(r)(1:1) == '&') cycle
        j = index(canon(r), '=')
        if (j > 2 .and. canon(r)(1:1) == ' ' .and. is_name_start(canon(r)(2:2))) then
          if (verify(canon(r)(2:j - 1), 'ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_') == 0) then
            if (len(key) > 0) call canonical_put(group, key, value)
            key = lower(canon(r)(2:j - 1))
            value = trim(adjustl(canon(r)(j + 1:)))
            cycle
          end if
        end if
        if (len(key) > 0) value = value//' '//trim(adjustl(canon(r)))
      end do
      if (len(key) > 0) call canonical_put(group, key, value)
      canon(1:used) = ''
    end subroutine add_canonical

    !> One line of deck%canonical: group, key, value (its trailing comma dropped).
    subroutine canonical_put(group, key, value)
      character(len=*), intent(in) :: group, key, value
      integer :: last
      last = len_trim(value)
      if (last > 0) then
        if (value(last:last) == ',') last = last - 1
      end if
      deck%canonical = deck%canonical//group//achar(9)//key//achar(9)//trim(value(1:last))//new_line('a')
    end subroutine canonical_put

    subroutine fail(what)
      character(len=*), intent(in) :: what
      integer :: i
      status = 1
      message = trim(path)//': '//what
      ! a value quoted from the deck may hold control characters (a NUL ends a C string)
      do i = 1, len_trim(message)
        if (iachar(message(i:i)) < 32 .or. iachar(message(i:i)) == 127) message(i:i) = '?'
      end do
    end subroutine fail

    !> Lexical scan: every &group and every `key =` inside it, checked
    !> against the table. Comments (!) and quoted strings are skipped.
    subroutine prescan(text, groups, ngroups)
      character(len=*), intent(in) :: text
      character(len=12), intent(out) :: groups(max_groups)
      integer, intent(out) :: ngroups
      integer :: pos, n, start, line, j, k, cap, vlen, vline
      character(len=1) :: ch, quote
      character(len=64) :: word, group
      logical :: in_group, whole
      character(len=32) :: sub
      n = len(text)
      pos = 1
      line = 1
      ngroups = 0
      nkeys = 0
      in_group = .false.
      group = ''
      ! a UTF-8 byte-order mark some editors write
      if (n >= 3) then
        if (text(1:3) == achar(239)//achar(187)//achar(191)) pos = 4
      end if
      do while (pos <= n)
        ch = text(pos:pos)
        if (.not. in_group .and. index(' &$!'//achar(9)//achar(10)//achar(12)//achar(13), ch) == 0) then
          ! the namelist read skips text between groups: a key there would be lost silently
          start = pos
          do while (pos <= n)
            if (text(pos:pos) == new_line('a')) exit
            pos = pos + 1
          end do
          if (ngroups > 0) then
            call fail('&'//trim(groups(ngroups))//' (line '//itoa(line)//'): text after the end of the group: '''// &
                      printable(text(start:min(pos - 1, start + 39)))//'''; expected keys inside a group '// &
                      '(&name key = value ... /) and comments after !')
          else
            call fail('line '//itoa(line)//': text before the first group: '''// &
                      printable(text(start:min(pos - 1, start + 39)))//'''; expected &run, &material, ... groups '// &
                      '(&name key = value ... /) and comments after !')
          end if
          return
        end if
        if (ch == new_line('a')) then
          line = line + 1
          pos = pos + 1
        else if (ch == '!') then
          do while (pos <= n)
            if (text(pos:pos) == new_line('a')) exit
            pos = pos + 1
          end do
        else if (ch == '"' .or. ch == "'") then
          quote = ch
          start = line
          pos = pos + 1
          do while (pos <= n)
            if (text(pos:pos) == quote) then
              if (pos < n) then
                if (text(pos + 1:pos + 1) == quote) then
                  pos = pos + 2
                  cycle
                end if
              end if
              exit
            end if
            if (text(pos:pos) == new_line('a')) line = line + 1
            pos = pos + 1
          end do
          if (pos > n .and. in_group) then
            call fail('&'//trim(group)//' (line '//itoa(start)//'): a string is not closed; expected a closing '// &
                      quote//' on the same value')
            return
          end if
          pos = pos + 1
        else if (ch == '&' .or. ch == '$') then
          start = pos + 1
          pos = start
          do while (pos <= n)
            if (.not. is_name_char(text(pos:pos))) exit
            pos = pos + 1
          end do
          word = lower(text(start:pos - 1))
          if (in_group .and. word /= 'end') then
            call fail('&'//trim(group)//': the group is not closed by / before &'//trim(word)// &
                      ' (line '//itoa(line)//'); expected / at the end of every group')
            return
          end if
          if (word == 'end') then
            if (in_group) then
              gclose(ngroups) = start - 1
              gstop(ngroups) = pos - 1
            end if
            in_group = .false.
            cycle
          end if
          if (.not. is_group(trim(word))) then
            call fail('&'//trim(word)//' (line '//itoa(line)//'): unknown group; expected one of '// &
                      '&run, &output, &numerics, &material, &region, &detonation')
            return
          end if
          if (ngroups >= max_groups) then
            call fail('&'//trim(word)//' (line '//itoa(line)//'): too many groups; expected at most '// &
                      itoa(max_groups)//' groups in a deck')
            return
          end if
          ngroups = ngroups + 1
          groups(ngroups) = word
          gfirst(ngroups) = start - 1
          gline(ngroups) = line
          gkey1(ngroups) = nkeys + 1
          gnkeys(ngroups) = 0
          group = word
          in_group = .true.
        else if (ch == '/' .and. in_group) then
          gclose(ngroups) = pos
          gstop(ngroups) = pos
          in_group = .false.
          pos = pos + 1
        else if (in_group .and. is_name_start(ch)) then
          start = pos
          do while (pos <= n)
            if (.not. is_name_char(text(pos:pos))) exit
            pos = pos + 1
          end do
          word = lower(text(start:pos - 1))
          ! a key is a name followed by '=' (or by a subscript and then '=')
          j = pos
          do while (j <= n)
            if (text(j:j) /= ' ' .and. text(j:j) /= achar(9)) exit
            j = j + 1
          end do
          whole = .true.
          sub = ''
          if (j <= n) then
            if (text(j:j) == '(' .or. text(j:j) == '%') then
              whole = .false.
              do while (j <= n)
                if (text(j:j) == '=' .or. text(j:j) == new_line('a')) exit
                if (text(j:j) /= ' ' .and. len_trim(sub) < len(sub)) sub = trim(sub)//text(j:j)
                j = j + 1
              end do
            end if
          end if
          if (j <= n) then
            if (text(j:j) == '=') then
              if (.not. is_key(trim(group), trim(word))) then
                call fail('&'//trim(group)//' (line '//itoa(line)//'): unknown key '''//trim(word)// &
                          '''; expected one of: '//keys_of(trim(group)))
                return
              end if
              ! a key given twice in one group: the namelist read would keep the last silently
              do k = gkey1(ngroups), nkeys
                if (kname(k) == word .and. (kwhole(k) .or. whole .or. ksub(k) == sub)) then
                  call fail('&'//trim(group)//' (line '//itoa(line)//'): '//trim(word)//': the key is given '// &
                            'twice (also on line '//itoa(kline(k))//'); expected each key once per group')
                  return
                end if
              end do
              if (nkeys >= max_keys) then
                call fail('&'//trim(group)//' (line '//itoa(line)//'): '//trim(word)//': too many keys; '// &
                          'expected at most '//itoa(max_keys)//' in a deck')
                return
              end if
              nkeys = nkeys + 1
              kname(nkeys) = word(1:16)
              kfirst(nkeys) = start
              kline(nkeys) = line
              kwhole(nkeys) = whole
              ksub(nkeys) = sub
              gnkeys(ngroups) = gnkeys(ngroups) + 1
              ! a string longer than the reader's buffer would be cut silently
              cap = string_capacity(trim(group), trim(word))
              if (cap > 0) then
                call value_length(text, j + 1, vlen, vline)
                if (vlen > cap) then
                  call fail('&'//trim(group)//' (line '//itoa(line + vline)//'): '//trim(word)//': the string is '// &
                            itoa(vlen)//' characters long; expected at most '//itoa(cap))
                  return
                end if
              end if
            end if
          end if
        else
          pos = pos + 1
        end if
      end do
      if (in_group) then
        call fail('&'//trim(group)//': the last group is not closed; expected / at its end')
      end if
    end subroutine prescan

    !> The occurrence index (in file order) of the ordinal-th group `name`
    !> (ordinal 0: the first).
    integer function occurrence(name, ordinal) result(g)
      character(len=*), intent(in) :: name
      integer, intent(in) :: ordinal
      integer :: seen
      seen = 0
      do g = 1, ngroups
        if (groups(g) == name) then
          seen = seen + 1
          if (seen >= max(ordinal, 1)) return
        end if
      end do
      g = 0
    end function occurrence

    !> The records of group occurrence g, '&name' to its terminator, for an internal namelist read.
    subroutine group_records(g, rec)
      integer, intent(in) :: g
      type(records_t), intent(out) :: rec
      call split_records(deck%text(gfirst(g):gstop(g)), rec)
    end subroutine group_records

    !> The next assignment (key = values) of group occurrence g alone, as the
    !> records of a one-key group; .false. after the last one. Used to find which
    !> key a failed namelist read stumbled on.
    logical function next_probe(g, j, rec) result(more)
      integer, intent(in) :: g
      integer, intent(inout) :: j
      type(records_t), intent(inout) :: rec
      integer :: k, last
      ! the read before this one failed: clear what it left behind
      if (.not. reset_internal_reads()) then
        call fail('&'//trim(groups(g))//': the Fortran runtime''s read state could not be reset after a failed '// &
                  'read; expected a working runtime library')
        more = .false.
        return
      end if
      more = j < gnkeys(g)
      if (.not. more) return
      j = j + 1
      k = gkey1(g) + j - 1
      last = gclose(g) - 1
      if (j < gnkeys(g)) last = kfirst(k + 1) - 1
      call split_records('&'//trim(groups(g))//new_line('a')//deck%text(kfirst(k):last)//new_line('a')//'/', rec)
    end function next_probe

    !> The message of a failed namelist read of group occurrence g: the key of
    !> assignment j when reading it alone failed too (ios_key, iom_key), else the
    !> reader's own message iom.
    subroutine nml_fail(g, iom, j, ios_key, iom_key)
      integer, intent(in) :: g, j, ios_key
      character(len=*), intent(in) :: iom, iom_key
      character(len=64) :: which
      integer :: k, ordinal, i
      logical :: clean
      clean = reset_internal_reads()
      ordinal = 0
      do i = 1, g
        if (groups(i) == groups(g)) ordinal = ordinal + 1
      end do
      which = '&'//trim(groups(g))
      if (groups(g) == 'material' .or. groups(g) == 'region') which = trim(which)//' #'//itoa(ordinal)
      if (ios_key /= 0 .and. j >= 1) then
        k = gkey1(g) + j - 1
        call fail(trim(which)//' (line '//itoa(kline(k))//'): '//trim(kname(k))//': cannot read the value ('// &
                  trim(iom_key)//'); expected '//kind_of(trim(groups(g)), trim(kname(k))))
      else if (gnkeys(g) == 0) then
        call fail(trim(which)//' (line '//itoa(gline(g))//'): '//trim(iom)//'; expected key = value pairs')
      else if (.not. only_blanks(deck%text(gfirst(g) + len_trim(groups(g)) + 1:kfirst(gkey1(g)) - 1))) then
        call fail(trim(which)//' (line '//itoa(gline(g))//'): unexpected text before the first key ('// &
                  trim(iom)//'); expected key = value pairs')
      else
        call fail(trim(which)//' (line '//itoa(gline(g))//'): '//trim(iom)// &
                  '; expected values of the types listed by sphf --help')
      end if
      if (.not. clean) message = trim(message)//' (and the Fortran runtime''s read state could not be reset)'
    end subroutine nml_fail

    subroutine read_run_group()
      integer :: dim, threads, seed, max_steps, ios
      real(dp) :: t_end, dt, cfl, domain_lo(3), domain_hi(3), memory_limit
      logical :: periodic(3)
      character(len=128) :: title
      character(len=256) :: iom
      real(dp) :: gravity, settle_time, settle_damping, dt_min, rest_fraction, rest_time
      namelist /run/ dim, t_end, dt, cfl, threads, seed, max_steps, periodic, domain_lo, domain_hi, title, &
        memory_limit, gravity, settle_time, settle_damping, dt_min, rest_fraction, rest_time
      dt_min = 0.0_dp
      rest_fraction = 0.0_dp
      rest_time = 0.0_dp
      gravity = 0.0_dp
      settle_time = 0.0_dp
      settle_damping = 0.0_dp
      dim = unset_int
      t_end = unset_real
      dt = 0.0_dp
      cfl = 0.2_dp
      threads = 0
      seed = 1
      max_steps = 0
      periodic = .false.
      domain_lo = unset_real
      domain_hi = unset_real
      title = ''
      memory_limit = 0.0_dp
      call group_records(occurrence('run', 0), rec)
      read (rec%line, nml=run, iostat=ios, iomsg=iom)
      if (ios /= 0) then
        ! read each key alone to find the one the reader stumbled on
        jkey = 0
        ios_key = 0
        do while (next_probe(occurrence('run', 0), jkey, rec))
          read (rec%line, nml=run, iostat=ios_key, iomsg=iom_key)
          if (ios_key /= 0) exit
        end do
        call nml_fail(occurrence('run', 0), iom, jkey, ios_key, iom_key)
        return
      end if
      write (canon, nml=run, iostat=ios)
      call add_canonical('run')
      if (dim == unset_int) then
        call fail('&run: dim: missing required value; expected 1, 2 or 3')
      else if (dim < 1 .or. dim > 3) then
        call fail('&run: dim = '//itoa(dim)//' is out of range; expected 1, 2 or 3')
      else if (t_end == unset_real) then
        call fail('&run: t_end: missing required value; expected an end time > 0 in s')
      else if (.not. positive(t_end)) then
        call fail('&run: t_end = '//rtoa(t_end)//' is out of range; expected a finite time > 0 in s')
      else if (.not. (ieee_is_finite(dt) .and. dt >= 0.0_dp)) then
        call fail('&run: dt = '//rtoa(dt)//' is out of range; expected a time step >= 0 in s (0: CFL)')
      else if (.not. (ieee_is_finite(cfl) .and. cfl > 0.0_dp .and. cfl <= 1.0_dp)) then
        call fail('&run: cfl = '//rtoa(cfl)//' is out of range; expected 0 < cfl <= 1')
      else if (threads < 0 .or. threads > 1024) then
        call fail('&run: threads = '//itoa(threads)//' is out of range; expected 0 (all cores) to 1024')
      else if (max_steps < 0) then
        call fail('&run: max_steps = '//itoa(max_steps)//' is out of range; expected >= 0 (0: no limit)')
      else if (dim < 3 .and. any(periodic(dim + 1:3))) then
        call fail('&run: periodic: an axis beyond dim is periodic; expected '//itoa(dim)//' values')
      else if (.not. (ieee_is_finite(gravity) .and. abs(gravity) <= 1.0e4_dp)) then
        call fail('&run: gravity = '//rtoa(gravity)//' is out of range; expected |g| <= 1e4 in m/s2 (9.81)')
      else if (.not. (ieee_is_finite(settle_time) .and. settle_time >= 0.0_dp)) then
        call fail('&run: settle_time = '//rtoa(settle_time)//' is out of range; expected a time >= 0 in s')
      else if (.not. (ieee_is_finite(settle_damping) .and. settle_damping >= 0.0_dp)) then
        call fail('&run: settle_damping = '//rtoa(settle_damping)//' is out of range; expected a rate >= 0 in 1/s')
      else if (.not. (ieee_is_finite(memory_limit) .and. memory_limit >= 0.0_dp)) then
        call fail('&run: memory_limit = '//rtoa(memory_limit)//' is out of range; expected bytes >= 0 '// &
                  '(0: the machine''s available memory)')
      else if (.not. (ieee_is_finite(rest_fraction) .and. rest_fraction >= 0.0_dp .and. rest_fraction < 1.0_dp)) then
        call fail('&run: rest_fraction = '//rtoa(rest_fraction)//' is out of range; expected 0 <= rest_fraction'// &
                  ' < 1 (0: off; 1e-4 stops once the kinetic energy is below 1e-4 of its peak)')
      else if (.not. (ieee_is_finite(rest_time) .and. rest_time >= 0.0_dp)) then
        call fail('&run: rest_time = '//rtoa(rest_time)//' is out of range; expected a time >= 0 in s')
      else if (rest_fraction > 0.0_dp .and. rest_time <= 0.0_dp) then
        call fail('&run: rest_time: missing required value with rest_fraction = '//rtoa(rest_fraction)// &
                  '; expected how long (s, > 0) the kinetic energy must stay below it')
      end if
      call beyond_dim('&run', 'domain_lo', domain_lo, dim)
      call beyond_dim('&run', 'domain_hi', domain_hi, dim)
      if (status /= 0) return
      deck%memory_limit = memory_limit
      deck%dim = dim
      deck%t_end = t_end
      deck%dt = dt
      deck%cfl = cfl
      deck%threads = threads
      deck%seed = seed
      deck%max_steps = max_steps
      deck%rest_fraction = rest_fraction
      deck%rest_time = rest_time
      deck%dt_min = dt_min
      if (.not. (ieee_is_finite(dt_min) .and. dt_min >= 0.0_dp)) then
        call fail('&run: dt_min = '//rtoa(dt_min)//' is out of range; expected a time >= 0 in s (0: 1e-6 of the '// &
                  'first step)')
        return
      end if
      deck%gravity = gravity
      deck%settle_time = settle_time
      deck%settle_damping = settle_damping
      deck%periodic = periodic
      deck%title = title
      deck%has_domain = any(domain_lo(1:dim) /= unset_real) .or. any(domain_hi(1:dim) /= unset_real)
      if (deck%has_domain) then
        if (any(domain_lo(1:dim) == unset_real) .or. any(domain_hi(1:dim) == unset_real)) then
          call fail('&run: domain_lo/domain_hi: only part of the box is given; expected '//itoa(dim)// &
                    ' values in each')
        else if (.not. all(ieee_is_finite(domain_lo(1:dim)) .and. ieee_is_finite(domain_hi(1:dim)))) then
          call fail('&run: domain_lo/domain_hi: expected finite coordinates in m')
        else if (any(domain_hi(1:dim) <= domain_lo(1:dim))) then
          call fail('&run: domain_hi: expected domain_hi > domain_lo on every axis')
        end if
        deck%domain_lo = 0.0_dp
        deck%domain_hi = 0.0_dp
        deck%domain_lo(1:dim) = domain_lo(1:dim)
        deck%domain_hi(1:dim) = domain_hi(1:dim)
      else if (any(periodic)) then
        call fail('&run: domain_lo: missing; expected domain_lo and domain_hi on a periodic axis')
      end if
    end subroutine read_run_group

    subroutine read_output_group()
      character(len=512) :: path
      real(dp) :: interval, progress
      integer :: diag_every, ios, checkpoint_every
      logical :: xdmf
      real(dp) :: checkpoint_wall
      character(len=256) :: iom
      namelist /output/ path, interval, diag_every, progress, xdmf, checkpoint_every, checkpoint_wall
      path = 'run.h5'
      interval = 0.0_dp
      diag_every = 1
      progress = 2.0_dp
      xdmf = .true.
      checkpoint_every = 1
      checkpoint_wall = 0.0_dp
      if (count(groups(1:ngroups) == 'output') == 1) then
        call group_records(occurrence('output', 0), rec)
        read (rec%line, nml=output, iostat=ios, iomsg=iom)
        if (ios /= 0) then
          ! read each key alone to find the one the reader stumbled on
          jkey = 0
          ios_key = 0
          do while (next_probe(occurrence('output', 0), jkey, rec))
            read (rec%line, nml=output, iostat=ios_key, iomsg=iom_key)
            if (ios_key /= 0) exit
          end do
          call nml_fail(occurrence('output', 0), iom, jkey, ios_key, iom_key)
          return
        end if
      end if
      write (canon, nml=output, iostat=ios)
      call add_canonical('output')
      if (len_trim(path) == 0) then
        call fail('&output: path: is empty; expected a file name')
      else if (.not. (ieee_is_finite(interval) .and. interval >= 0.0_dp)) then
        call fail('&output: interval = '//rtoa(interval)//' is out of range; expected a time >= 0 in s')
      else if (diag_every < 1) then
        call fail('&output: diag_every = '//itoa(diag_every)//' is out of range; expected >= 1')
      else if (.not. (ieee_is_finite(progress) .and. progress >= 0.0_dp)) then
        call fail('&output: progress = '//rtoa(progress)//' is out of range; expected seconds >= 0')
      else if (checkpoint_every < 0) then
        call fail('&output: checkpoint_every = '//itoa(checkpoint_every)//' is out of range; expected >= 0 '// &
                  '(0: no checkpoint at frames)')
      else if (.not. (ieee_is_finite(checkpoint_wall) .and. checkpoint_wall >= 0.0_dp)) then
        call fail('&output: checkpoint_wall = '//rtoa(checkpoint_wall)//' is out of range; expected wall-clock '// &
                  'seconds >= 0 (0: off)')
      end if
      deck%checkpoint_every = checkpoint_every
      deck%checkpoint_wall = checkpoint_wall
      deck%output_path = path
      deck%output_interval = interval
      if (interval == 0.0_dp) deck%output_interval = deck%t_end / 10.0_dp
      deck%diag_every = diag_every
      deck%progress_seconds = progress
      deck%xdmf = xdmf
    end subroutine read_output_group

    subroutine read_numerics_group()
      real(dp) :: alpha, beta, eps_phi, h_max, h_limit
      integer :: max_neighbours, sort_every
      character(len=16) :: continuity, initial_density, wall_stress, momentum_form, wall_contact, energy_form
      real(dp) :: ratio_threshold, kgc_det_min
      logical :: kgc, stress_substeps, active_set, interface_repel
      real(dp) :: wake_speed, grain_separation
      integer :: ios
      character(len=256) :: iom
      character(len=80) :: modified_pairs(16)
      namelist /numerics/ alpha, beta, eps_phi, h_max, continuity, ratio_threshold, kgc, kgc_det_min, modified_pairs, &
        initial_density, wall_stress, h_limit, max_neighbours, stress_substeps, momentum_form, &
        energy_form, active_set, wake_speed, interface_repel, wall_contact, grain_separation, sort_every
      sort_every = 1
      h_limit = 0.0_dp
      grain_separation = 0.0_dp
      max_neighbours = 1000
      alpha = 1.0_dp
      beta = 2.0_dp
      eps_phi = 0.1_dp
      h_max = 0.0_dp
      continuity = 'auto'
      modified_pairs = ''
      ratio_threshold = 10.0_dp
      kgc = .false.
      kgc_det_min = 0.1_dp
      stress_substeps = .false.
      active_set = .false.
      interface_repel = .false.
      wake_speed = 1.0e-3_dp
      initial_density = 'deck'
      wall_stress = 'extrapolate'
      wall_contact = 'friction'
      momentum_form = 'paper'
      energy_form = 'paper'
      if (count(groups(1:ngroups) == 'numerics') == 1) then
        call group_records(occurrence('numerics', 0), rec)
        read (rec%line, nml=numerics, iostat=ios, iomsg=iom)
        if (ios /= 0) then
          ! read each key alone to find the one the reader stumbled on
          jkey = 0
          ios_key = 0
          do while (next_probe(occurrence('numerics', 0), jkey, rec))
            read (rec%line, nml=numerics, iostat=ios_key, iomsg=iom_key)
            if (ios_key /= 0) exit
          end do
          call nml_fail(occurrence('numerics', 0), iom, jkey, ios_key, iom_key)
          return
        end if
      end if
      write (canon, nml=numerics, iostat=ios)
      call add_canonical('numerics')
      if (.not. (ieee_is_finite(alpha) .and. alpha >= 0.0_dp .and. alpha <= 100.0_dp)) then
        call fail('&numerics: alpha = '//rtoa(alpha)//' is out of range; expected 0 <= alpha <= 100')
      else if (.not. (ieee_is_finite(beta) .and. beta >= 0.0_dp .and. beta <= 100.0_dp)) then
        call fail('&numerics: beta = '//rtoa(beta)//' is out of range; expected 0 <= beta <= 100')
      else if (.not. (ieee_is_finite(eps_phi) .and. eps_phi > 0.0_dp .and. eps_phi <= 1.0_dp)) then
        call fail('&numerics: eps_phi = '//rtoa(eps_phi)//' is out of range; expected 0 < eps_phi <= 1')
      else if (.not. (ieee_is_finite(h_max) .and. h_max >= 0.0_dp)) then
        call fail('&numerics: h_max = '//rtoa(h_max)//' is out of range; expected a length >= 0 in m (0: none)')
      else if (lower(continuity) /= 'standard' .and. lower(continuity) /= 'modified' .and. &
               lower(continuity) /= 'auto') then
        call fail("&numerics: continuity = '"//trim(continuity)//"' is not known; expected 'standard', "// &
                  "'modified' or 'auto'")
      else if (.not. (ieee_is_finite(ratio_threshold) .and. ratio_threshold >= 1.0_dp)) then
        call fail('&numerics: ratio_threshold = '//rtoa(ratio_threshold)//' is out of range; expected >= 1')
      else if (lower(initial_density) /= 'deck' .and. lower(initial_density) /= 'summation') then
        call fail("&numerics: initial_density = '"//trim(initial_density)//"' is not known; "// &
                  "expected 'deck' or 'summation'")
      end if
      deck%initial_density = lower(initial_density)
      deck%wall_stress = lower(wall_stress)
      if (deck%wall_stress /= 'extrapolate' .and. deck%wall_stress /= 'mirror') then
        call fail("&numerics: wall_stress = '"//trim(wall_stress)//"' is not known; expected 'extrapolate' "// &
                  "or 'mirror'")
      end if
      deck%wall_contact = lower(wall_contact)
      if (deck%wall_contact /= 'friction' .and. deck%wall_contact /= 'frictionless' .and. &
          deck%wall_contact /= 'none') then
        call fail("&numerics: wall_contact = '"//trim(wall_contact)//"' is not known; expected 'friction', "// &
                  "'frictionless' or 'none'")
      end if
      if (.not. (ieee_is_finite(grain_separation) .and. grain_separation >= 0.0_dp .and. &
                 grain_separation <= 10.0_dp)) then
        call fail('&numerics: grain_separation = '//rtoa(grain_separation)//' is out of range; expected 0 <= '// &
                  'grain_separation <= 10 (0: off; 1: a lone grain or a pair carries no stress)')
      end if
      deck%grain_separation = grain_separation
      deck%momentum_form = lower(momentum_form)
      if (deck%momentum_form /= 'paper' .and. deck%momentum_form /= 'standard') then
        call fail("&numerics: momentum_form = '"//trim(momentum_form)//"' is not known; expected 'paper' "// &
                  "or 'standard'")
      end if
      deck%energy_form = lower(energy_form)
      if (deck%energy_form /= 'paper' .and. deck%energy_form /= 'own_stress') then
        call fail("&numerics: energy_form = '"//trim(energy_form)//"' is not known; expected 'paper' "// &
                  "or 'own_stress'")
      end if
      deck%alpha = alpha
      deck%beta = beta
      deck%eps_phi = eps_phi
      deck%h_max = h_max
      deck%h_limit = h_limit
      deck%max_neighbours = max_neighbours
      if (.not. (ieee_is_finite(h_limit) .and. h_limit >= 0.0_dp)) then
        call fail('&numerics: h_limit = '//rtoa(h_limit)//' is out of range; expected a length >= 0 in m (0: none)')
      else if (max_neighbours < 0) then
        call fail('&numerics: max_neighbours = '//itoa(max_neighbours)//' is out of range; expected >= 0 (0: none)')
      end if
      deck%continuity = lower(continuity)
      deck%ratio_threshold = ratio_threshold
      deck%modified_pairs = modified_pairs
      deck%kgc = kgc
      deck%kgc_det_min = kgc_det_min
      deck%stress_substeps = stress_substeps
      deck%active_set = active_set
      deck%interface_repel = interface_repel
      deck%wake_speed = wake_speed
      deck%sort_every = sort_every
      if (sort_every < 1) then
        call fail('&numerics: sort_every = '//itoa(sort_every)//' is out of range; expected a step count >= 1')
      end if
      if (.not. (ieee_is_finite(wake_speed) .and. wake_speed > 0.0_dp)) then
        call fail('&numerics: wake_speed = '//rtoa(wake_speed)//' is out of range; expected a speed > 0 in m/s')
      end if
      if (.not. (ieee_is_finite(kgc_det_min) .and. kgc_det_min > 0.0_dp .and. kgc_det_min < 1.0_dp)) then
        call fail('&numerics: kgc_det_min = '//rtoa(kgc_det_min)//' is out of range; expected 0 < kgc_det_min < 1')
      end if
    end subroutine read_numerics_group

    subroutine read_material_groups()
      character(len=32) :: name, model, preset
      real(dp) :: rho0, gamma, a, b, r1, r2, w, e0, d, rho_min
      real(dp) :: young, poisson, friction_angle, dilatancy_angle, cohesion, c1, c2, c3, c4, p_min, k0, p_max
      real(dp) :: lockup_density, lockup_modulus, igs_r, igs_m_r, igs_m_t, igs_beta_r, igs_chi, p_ambient
      character(len=16) :: dilatancy
      real(dp), parameter :: deg = acos(-1.0_dp) / 180.0_dp
      integer :: ios, m, j
      character(len=256) :: iom
      character(len=48) :: tag
      type(material_t) :: base
      logical :: known
      namelist /material/ name, model, preset, rho0, rho_min, gamma, a, b, r1, r2, w, e0, d, young, poisson, &
        friction_angle, dilatancy_angle, cohesion, dilatancy, c1, c2, c3, c4, p_min, k0, lockup_density, lockup_modulus, &
        p_max, igs_r, igs_m_r, igs_m_t, igs_beta_r, igs_chi, p_ambient
      allocate (deck%materials(deck%nmat))
      do m = 1, deck%nmat
        tag = ' #'//itoa(m)
        name = ''
        model = ''
        preset = ''
        rho0 = unset_real
        rho_min = unset_real
        gamma = unset_real
        p_ambient = unset_real
        a = unset_real
        b = unset_real
        r1 = unset_real
        r2 = unset_real
        w = unset_real
        e0 = unset_real
        d = unset_real
        young = unset_real
        poisson = unset_real
        friction_angle = unset_real
        dilatancy_angle = unset_real
        cohesion = unset_real
        dilatancy = ''
        c1 = unset_real
        c2 = unset_real
        c3 = unset_real
        c4 = unset_real
        p_min = unset_real
        p_max = unset_real
        igs_r = unset_real
        igs_m_r = unset_real
        igs_m_t = unset_real
        igs_beta_r = unset_real
        igs_chi = unset_real
        lockup_density = unset_real
        lockup_modulus = unset_real
        k0 = unset_real
        call group_records(occurrence('material', m), rec)
        read (rec%line, nml=material, iostat=ios, iomsg=iom)
        if (ios /= 0) then
          ! read each key alone to find the one the reader stumbled on
          jkey = 0
          ios_key = 0
          do while (next_probe(occurrence('material', m), jkey, rec))
            read (rec%line, nml=material, iostat=ios_key, iomsg=iom_key)
            if (ios_key /= 0) exit
          end do
          call nml_fail(occurrence('material', m), iom, jkey, ios_key, iom_key)
          return
        end if
        write (canon, nml=material, iostat=ios)
        call add_canonical('material #'//itoa(m))
        if (len_trim(name) == 0) then
          call fail('&material'//trim(tag)//': name: missing required value; expected a unique name')
          return
        end if
        tag = trim(tag)//' ('//trim(name)//')'
        ! every real given must be a number, whatever the model makes of it
        call finite_or_unset('material', '&material'//trim(tag), [character(len=9) :: 'rho0', 'rho_min', 'gamma', 'a', &
                             'b', 'r1', 'r2', 'w', 'e0', 'd', 'p_ambient'], &
                             [rho0, rho_min, gamma, a, b, r1, r2, w, e0, d, p_ambient])
        if (status /= 0) return
        if (model_id(lower(model)) /= model_ideal_gas) then
          call not_for_model('&material'//trim(tag), trim(lower(model)), [character(len=9) :: 'p_ambient'], [p_ambient])
          if (status /= 0) return
        end if
        call finite_or_unset('material', '&material'//trim(tag), [character(len=16) :: 'young', 'poisson', &
                             'friction_angle', 'dilatancy_angle', 'cohesion', 'c1', 'c2', 'c3', 'c4', 'p_min', 'k0', &
                             'lockup_density', 'lockup_modulus', 'p_max', 'igs_r', 'igs_m_r', 'igs_m_t', 'igs_beta_r', &
                             'igs_chi'], &
                             [young, poisson, friction_angle, dilatancy_angle, cohesion, c1, c2, c3, c4, p_min, k0, &
                              lockup_density, lockup_modulus, p_max, igs_r, igs_m_r, igs_m_t, igs_beta_r, igs_chi])
        if (status /= 0) return
        if (len_trim(dilatancy) > 0 .and. model_id(lower(model)) /= model_drucker_prager) then
          call fail('&material'//trim(tag)//': dilatancy: does not apply to model '''//trim(lower(model))// &
                    '''; expected it only with model = ''drucker_prager''')
          return
        end if
        if (model_id(lower(model)) /= model_drucker_prager .and. model_id(lower(model)) /= model_hypoplastic) then
          call not_for_model('&material'//trim(tag), trim(lower(model)), [character(len=16) :: 'young', 'poisson', &
                             'friction_angle', 'dilatancy_angle', 'cohesion', 'c1', 'c2', 'c3', 'c4', 'p_min', 'k0', &
                             'lockup_density', 'lockup_modulus', 'p_max', 'igs_r', 'igs_m_r', 'igs_m_t', 'igs_beta_r', &
                             'igs_chi'], &
                             [young, poisson, friction_angle, dilatancy_angle, cohesion, c1, c2, c3, c4, p_min, k0, &
                              lockup_density, lockup_modulus, p_max, igs_r, igs_m_r, igs_m_t, igs_beta_r, igs_chi])
          if (status /= 0) return
        else
          call not_for_model('&material'//trim(tag), trim(lower(model)), [character(len=8) :: 'gamma', 'a', 'b', &
                             'r1', 'r2', 'w', 'e0', 'd'], [gamma, a, b, r1, r2, w, e0, d])
          if (status /= 0) return
          if (model_id(lower(model)) == model_drucker_prager) then
            call not_for_model('&material'//trim(tag), 'drucker_prager', [character(len=16) :: 'c1', 'c2', 'c3', &
                               'c4', 'p_min', 'p_max', 'igs_r', 'igs_m_r', 'igs_m_t', 'igs_beta_r', 'igs_chi'], &
                               [c1, c2, c3, c4, p_min, p_max, igs_r, igs_m_r, igs_m_t, igs_beta_r, igs_chi])
          else
            call not_for_model('&material'//trim(tag), 'hypoplastic', [character(len=16) :: 'young', 'poisson', &
                               'dilatancy_angle', 'cohesion'], [young, poisson, dilatancy_angle, cohesion])
          end if
          if (status /= 0) return
          if (len_trim(preset) > 0 .and. lower(preset) /= 'sand') then
            call fail('&material'//trim(tag)//': preset = '''//trim(preset)//''' is an explosive; expected '// &
                      '''sand'' (or no preset) for a soil')
            return
          end if
        end if
        if (model_id(lower(model)) == model_jwl .and. len_trim(preset) > 0 .and. lower(preset) == 'sand') then
          call fail('&material'//trim(tag)//': preset = ''sand'' is a soil; expected ''C4'' (or no preset) for '// &
                    'an explosive')
          return
        end if
        do j = 1, m - 1
          if (lower(deck%materials(j)%name) == lower(name)) then
            call fail('&material'//trim(tag)//': name: '''//trim(name)//''' is used twice; expected unique names')
            return
          end if
        end do
        if (len_trim(model) == 0) then
          call fail('&material'//trim(tag)//': model: missing required value; expected '//models_known)
          return
        end if
        if (model_id(lower(model)) == 0) then
          call fail('&material'//trim(tag)//': model = '''//trim(model)// &
                    ''' is not known; expected '//models_known)
          return
        end if
        ! start from a preset: the one named, or the material's own name when it is one
        base = material_t()
        if (len_trim(preset) > 0) then
          if (.not. preset_constants(lower(preset), base)) then
            call fail('&material'//trim(tag)//': preset = '''//trim(preset)//''' is not known; '// &
                      'expected ''C4'' or ''sand''')
            return
          end if
        else if (lower(model) /= 'ideal_gas') then
          known = preset_constants(lower(name), base)
        end if
        base%name = name
        base%model = model_id(lower(model))
        call take(rho0, base%rho0)
        if (rho0 /= unset_real .and. .not. positive(rho0)) then
          call fail('&material'//trim(tag)//': rho0 = '//rtoa(rho0)//' is out of range; expected a density > 0 in kg/m3')
          return
        end if
        select case (lower(model))
        case ('ideal_gas')
          ! a key the model does not use would be ignored silently
          call not_for_model('&material'//trim(tag), 'ideal_gas', [character(len=8) :: 'a', 'b', 'r1', 'r2', 'w', &
                             'e0', 'd'], [a, b, r1, r2, w, e0, d])
          if (status /= 0) return
          if (len_trim(preset) > 0) then
            call fail('&material'//trim(tag)//': preset: does not apply to model ''ideal_gas'' (the presets are '// &
                      'explosives); expected no preset')
            return
          end if
          if (gamma == unset_real) then
            call fail('&material'//trim(tag)//': gamma: missing required value; expected a ratio of specific heats > 1')
            return
          end if
          if (.not. (ieee_is_finite(gamma) .and. gamma > 1.0_dp .and. gamma < 100.0_dp)) then
            call fail('&material'//trim(tag)//': gamma = '//rtoa(gamma)//' is out of range; expected 1 < gamma < 100')
            return
          end if
          base%gamma = gamma
          if (rho0 == unset_real) base%rho0 = unset_real
          if (p_ambient /= unset_real) then
            if (.not. (p_ambient >= 0.0_dp .and. p_ambient < 1.0e9_dp)) then
              call fail('&material'//trim(tag)//': p_ambient = '//rtoa(p_ambient)//' is out of range; expected '// &
                        'an ambient pressure >= 0 in Pa (101325 for air; 0: absolute pressure)')
              return
            end if
            if (p_ambient > 0.0_dp .and. rho0 == unset_real) then
              call fail('&material'//trim(tag)//': p_ambient = '//rtoa(p_ambient)//' needs the ambient density; '// &
                        'expected rho0 in kg/m3 (1.225 for air)')
              return
            end if
            base%p_ambient = p_ambient
          end if
        case ('jwl')
          call not_for_model('&material'//trim(tag), 'jwl', [character(len=8) :: 'gamma'], [gamma])
          if (status /= 0) return
          call take(a, base%a)
          call take(b, base%b)
          call take(r1, base%r1)
          call take(r2, base%r2)
          call take(w, base%w)
          call take(e0, base%e0)
          call take(d, base%d)
          if (.not. (base%rho0 > 0.0_dp .and. base%rho0 < huge(1.0_dp))) then
            call fail('&material'//trim(tag)//': rho0: missing; expected the explosive''s density > 0 in kg/m3 '// &
                      '(or a preset)')
          else if (.not. (ieee_is_finite(base%a) .and. base%a >= 0.0_dp)) then
            call fail('&material'//trim(tag)//': a = '//rtoa(base%a)//' is out of range; expected A >= 0 in Pa')
          else if (.not. (ieee_is_finite(base%b) .and. base%b >= 0.0_dp)) then
            call fail('&material'//trim(tag)//': b = '//rtoa(base%b)//' is out of range; expected B >= 0 in Pa')
          else if (.not. positive(base%r1)) then
            call fail('&material'//trim(tag)//': r1 = '//rtoa(base%r1)//' is out of range; expected R1 > 0')
          else if (.not. positive(base%r2)) then
            call fail('&material'//trim(tag)//': r2 = '//rtoa(base%r2)//' is out of range; expected R2 > 0')
          else if (.not. (positive(base%w) .and. base%w < 10.0_dp)) then
            call fail('&material'//trim(tag)//': w = '//rtoa(base%w)//' is out of range; expected 0 < omega < 10')
          else if (.not. (ieee_is_finite(base%e0) .and. base%e0 >= 0.0_dp)) then
            call fail('&material'//trim(tag)//': e0 = '//rtoa(base%e0)//' is out of range; expected E0 >= 0 in J/kg')
          else if (.not. positive(base%d)) then
            call fail('&material'//trim(tag)//': d = '//rtoa(base%d)//' is out of range; expected a detonation '// &
                      'velocity > 0 in m/s (or a preset)')
          end if
          if (status /= 0) return
          base%rho_cj = jwl_cj_density(base%rho0, base%a, base%b, base%r1, base%r2, base%w, base%e0)
        case ('drucker_prager', 'hypoplastic')
          call take(young, base%young)
          call take(poisson, base%poisson)
          if (friction_angle /= unset_real) base%phi = friction_angle * deg
          if (dilatancy_angle /= unset_real) base%psi = dilatancy_angle * deg
          call take(cohesion, base%cohesion)
          if (c1 /= unset_real) base%hypo(1) = c1
          if (c2 /= unset_real) base%hypo(2) = c2
          if (c3 /= unset_real) base%hypo(3) = c3
          if (c4 /= unset_real) base%hypo(4) = c4
          call take(p_min, base%p_min)
          call take(p_max, base%p_max)
          call take(igs_r, base%igs(1))
          call take(igs_m_r, base%igs(2))
          call take(igs_m_t, base%igs(3))
          call take(igs_beta_r, base%igs(4))
          call take(igs_chi, base%igs(5))
          call take(lockup_density, base%lockup_rho)
          call take(lockup_modulus, base%lockup_k)
          base%k0 = 1.0_dp - sin(base%phi)
          call take(k0, base%k0)
          select case (lower(dilatancy))
          case ('paper', '')
            base%dilatancy_form = 0
          case ('bui')
            base%dilatancy_form = 1
          case default
            call fail('&material'//trim(tag)//': dilatancy = '''//trim(dilatancy)//''' is not known; '// &
                      'expected ''paper'' or ''bui''')
            return
          end select
          if (.not. (base%rho0 > 0.0_dp .and. base%rho0 < huge(1.0_dp))) then
            call fail('&material'//trim(tag)//': rho0: missing; expected the soil''s density > 0 in kg/m3 (or a preset)')
          else if (.not. (ieee_is_finite(base%phi) .and. base%phi >= 0.0_dp .and. base%phi < 89.0_dp * deg)) then
            call fail('&material'//trim(tag)//': friction_angle = '//rtoa(base%phi / deg)//' is out of range; '// &
                      'expected 0 <= phi < 89 deg')
          else if (.not. (ieee_is_finite(base%k0) .and. base%k0 > 0.0_dp .and. base%k0 <= 5.0_dp)) then
            call fail('&material'//trim(tag)//': k0 = '//rtoa(base%k0)//' is out of range; expected 0 < K0 <= 5')
          end if
          if (status /= 0) return
          if (lower(model) == 'drucker_prager') then
            if (.not. positive(base%young)) then
              call fail('&material'//trim(tag)//': young = '//rtoa(base%young)//' is out of range; '// &
                        'expected E > 0 in Pa (or a preset)')
            else if (.not. (ieee_is_finite(base%poisson) .and. base%poisson >= 0.0_dp .and. &
                            base%poisson < 0.5_dp)) then
              call fail('&material'//trim(tag)//': poisson = '//rtoa(base%poisson)//' is out of range; '// &
                        'expected 0 <= nu < 0.5')
            else if (.not. (ieee_is_finite(base%psi) .and. base%psi >= 0.0_dp .and. base%psi <= base%phi)) then
              call fail('&material'//trim(tag)//': dilatancy_angle = '//rtoa(base%psi / deg)//' is out of range; '// &
                        'expected 0 <= psi <= phi')
            else if (.not. (ieee_is_finite(base%cohesion) .and. base%cohesion >= 0.0_dp)) then
              call fail('&material'//trim(tag)//': cohesion = '//rtoa(base%cohesion)//' is out of range; '// &
                        'expected c >= 0 in Pa')
            else if (base%phi <= 0.0_dp .and. base%cohesion <= 0.0_dp) then
              call fail('&material'//trim(tag)//': cohesion: with friction_angle = 0 the soil has no strength; '// &
                        'expected c > 0 or phi > 0')
            end if
            if (status /= 0) return
            call dp_parameters(base%young, base%poisson, base%phi, base%psi, base%cohesion, base%dilatancy_form, &
                               base%bulk, base%shear, base%alpha_phi, base%k_c, base%a_psi)
          else
            if (.not. all(ieee_is_finite(base%hypo) .and. base%hypo < 0.0_dp)) then
              call fail('&material'//trim(tag)//': c1..c4 = '//rtoa(base%hypo(1))//' '//rtoa(base%hypo(2))//' '// &
                        rtoa(base%hypo(3))//' '//rtoa(base%hypo(4))//' are out of range; expected four finite '// &
                        'constants < 0 (or a preset)')
            else if (.not. positive(base%p_min)) then
              call fail('&material'//trim(tag)//': p_min = '//rtoa(base%p_min)//' is out of range; '// &
                        'expected a floor pressure > 0 in Pa')
            else if (.not. (ieee_is_finite(base%p_max) .and. (base%p_max == 0.0_dp .or. base%p_max > base%p_min))) then
              call fail('&material'//trim(tag)//': p_max = '//rtoa(base%p_max)//' is out of range; '// &
                        'expected 0 (no bound) or a pressure above p_min = '//rtoa(base%p_min)//' in Pa')
            else if (.not. (base%igs(1) >= 0.0_dp .and. base%igs(1) < 0.1_dp)) then
              call fail('&material'//trim(tag)//': igs_r = '//rtoa(base%igs(1))//' is out of range; '// &
                        'expected 0 (no intergranular strain) or a strain 0 < R < 0.1 (about 1e-4 for sand)')
            else if (.not. (base%igs(3) >= 1.0_dp .and. base%igs(3) < 100.0_dp)) then
              call fail('&material'//trim(tag)//': igs_m_t = '//rtoa(base%igs(3))//' is out of range; '// &
                        'expected 1 <= m_T < 100')
            else if (.not. (base%igs(2) >= base%igs(3) .and. base%igs(2) < 100.0_dp)) then
              call fail('&material'//trim(tag)//': igs_m_r = '//rtoa(base%igs(2))//' is out of range; '// &
                        'expected m_T = '//rtoa(base%igs(3))//' <= m_R < 100')
            else if (.not. (positive(base%igs(4)) .and. base%igs(4) < 100.0_dp)) then
              call fail('&material'//trim(tag)//': igs_beta_r = '//rtoa(base%igs(4))//' is out of range; '// &
                        'expected 0 < beta_r < 100')
            else if (.not. (positive(base%igs(5)) .and. base%igs(5) < 100.0_dp)) then
              call fail('&material'//trim(tag)//': igs_chi = '//rtoa(base%igs(5))//' is out of range; '// &
                        'expected 0 < chi < 100')
            else if (base%igs(1) == 0.0_dp .and. any([igs_m_r, igs_m_t, igs_beta_r, igs_chi] /= unset_real)) then
              call fail('&material'//trim(tag)//': igs_m_r, igs_m_t, igs_beta_r and igs_chi have no effect '// &
                        'without igs_r; expected igs_r > 0 with them')
            end if
            if (status /= 0) return
          end if
          if (.not. (ieee_is_finite(base%lockup_rho) .and. (base%lockup_rho == 0.0_dp .or. &
                     base%lockup_rho > base%rho0))) then
            call fail('&material'//trim(tag)//': lockup_density = '//rtoa(base%lockup_rho)//' is out of range; '// &
                      'expected 0 (none) or a density above rho0 = '//rtoa(base%rho0)//' in kg/m3')
          else if (base%lockup_rho > 0.0_dp .and. .not. positive(base%lockup_k)) then
            call fail('&material'//trim(tag)//': lockup_modulus = '//rtoa(base%lockup_k)//' is out of range; '// &
                      'expected a bulk modulus > 0 in Pa with lockup_density')
          else if (base%lockup_rho == 0.0_dp .and. base%lockup_k /= 0.0_dp) then
            call fail('&material'//trim(tag)//': lockup_modulus: has no effect without lockup_density; '// &
                      'expected lockup_density > rho0 with it')
          end if
          if (status /= 0) return
          deck%has_soil = .true.
        end select
        if (rho_min /= unset_real) then
          if (.not. (rho_min >= 0.0_dp .and. (rho_min < base%rho0 .or. base%rho0 == unset_real))) then
            call fail('&material'//trim(tag)//': rho_min = '//rtoa(rho_min)//' is out of range; expected a '// &
                      'density floor 0 <= rho_min < rho0 in kg/m3 (0: none)')
            return
          end if
          base%rho_min = rho_min
        end if
        deck%materials(m) = base
      end do
    end subroutine read_material_groups

    !> A value the deck set replaces the preset's.
    subroutine take(value, field)
      real(dp), intent(in) :: value
      real(dp), intent(inout) :: field
      if (value /= unset_real) field = value
    end subroutine take

    !> A vector key (one value per axis) given more values than dim has axes.
    subroutine beyond_dim(where, key, x, dim)
      character(len=*), intent(in) :: where, key
      real(dp), intent(in) :: x(3)
      integer, intent(in) :: dim
      integer :: a, given
      if (status /= 0 .or. dim < 1 .or. dim >= 3) return
      given = 0
      do a = 1, 3
        if (x(a) /= unset_real) given = a
      end do
      if (given > dim) call fail(where//': '//key//': '//itoa(given)//' values given; expected '//itoa(dim)// &
                                 ' (one per axis, dim = '//itoa(dim)//')')
    end subroutine beyond_dim

    !> Every real a deck gives must be a finite number.
    subroutine finite_or_unset(group, where, names, values)
      character(len=*), intent(in) :: group, where
      character(len=*), intent(in) :: names(:)
      real(dp), intent(in) :: values(:)
      integer :: i
      do i = 1, size(values)
        if (values(i) /= unset_real .and. .not. ieee_is_finite(values(i))) then
          call fail(where//': '//trim(names(i))//' = '//rtoa(values(i))//' is not a finite number; expected '// &
                    kind_of(group, trim(names(i))))
          return
        end if
      end do
    end subroutine finite_or_unset

    !> Keys a model does not use would be ignored silently: refuse them.
    subroutine not_for_model(where, model, names, values)
      character(len=*), intent(in) :: where, model
      character(len=*), intent(in) :: names(:)
      real(dp), intent(in) :: values(:)
      integer :: i
      do i = 1, size(values)
        if (values(i) /= unset_real) then
          call fail(where//': '//trim(names(i))//': does not apply to model '''//model//'''; expected only '// &
                    'the keys of that model (see sphf --help)')
          return
        end if
      end do
    end subroutine not_for_model

    !> Keys of a cylinder on a box would be ignored silently: refuse them.
    subroutine not_for_shape(where, names, values)
      character(len=*), intent(in) :: where
      character(len=*), intent(in) :: names(:)
      real(dp), intent(in) :: values(:)
      integer :: i
      do i = 1, size(values)
        if (values(i) /= unset_real) then
          call fail(where//': '//trim(names(i))//': does not apply to shape = ''box''; expected centre, radius '// &
                    'and inner_radius only with shape = ''cylinder''')
          return
        end if
      end do
    end subroutine not_for_shape

    subroutine read_detonation_group()
      character(len=16) :: shape
      real(dp) :: points(3, 16), normal(3), time, velocity, ramp
      integer :: ios, k, dim, r, nexpl
      logical :: inside, beta_burn
      character(len=256) :: iom
      namelist /detonation/ shape, points, normal, time, velocity, ramp, beta_burn
      dim = deck%dim
      nexpl = 0
      do r = 1, deck%nregion
        if (deck%materials(deck%regions(r)%material)%model == model_jwl) nexpl = nexpl + 1
      end do
      if (count(groups(1:ngroups) == 'detonation') == 0) then
        if (nexpl > 0) call fail('&detonation: missing; expected a &detonation group to initiate the explosive regions')
        return
      end if
      if (nexpl == 0) then
        call fail('&detonation: there is no explosive region; expected a &region of a model = ''jwl'' material')
        return
      end if
      shape = 'point'
      points = unset_real
      normal = unset_real
      time = 0.0_dp
      velocity = 0.0_dp
      ramp = 0.0_dp
      beta_burn = .false.
      call group_records(occurrence('detonation', 0), rec)
      read (rec%line, nml=detonation, iostat=ios, iomsg=iom)
      if (ios /= 0) then
        ! read each key alone to find the one the reader stumbled on
        jkey = 0
        ios_key = 0
        do while (next_probe(occurrence('detonation', 0), jkey, rec))
          read (rec%line, nml=detonation, iostat=ios_key, iomsg=iom_key)
          if (ios_key /= 0) exit
        end do
        call nml_fail(occurrence('detonation', 0), iom, jkey, ios_key, iom_key)
        return
      end if
      write (canon, nml=detonation, iostat=ios)
      call add_canonical('detonation')
      deck%has_detonation = .true.
      if (lower(shape) /= 'point' .and. lower(shape) /= 'plane') then
        call fail('&detonation: shape = '''//trim(shape)//''' is not known; expected ''point'' or ''plane''')
        return
      end if
      deck%det_plane = lower(shape) == 'plane'
      call beyond_dim('&detonation', 'normal', normal, dim)
      if (status /= 0) return
      if (.not. deck%det_plane .and. any(normal /= unset_real)) then
        call fail('&detonation: normal: does not apply to shape = ''point''; expected it only with shape = ''plane''')
        return
      end if
      deck%det_npoints = 0
      call unpack_points(points, dim)
      if (status /= 0) return
      if (deck%det_npoints == 0) then
        call fail('&detonation: points: missing required value; expected an initiation point ('//itoa(dim)// &
                  ' coordinates in m)')
        return
      end if
      if (deck%det_plane) then
        if (any(normal(1:dim) == unset_real) .or. .not. all(ieee_is_finite(normal(1:dim)))) then
          call fail('&detonation: normal: missing or not finite; expected the plane''s normal ('//itoa(dim)// &
                    ' finite values)')
          return
        end if
        if (sum(normal(1:dim)**2) <= 0.0_dp) then
          call fail('&detonation: normal: is zero; expected a non-zero normal')
          return
        end if
        deck%det_normal = 0.0_dp
        deck%det_normal(1:dim) = normal(1:dim)
      else
        ! every initiation point must lie in (or on) an explosive region
        do k = 1, deck%det_npoints
          inside = .false.
          do r = 1, deck%nregion
            if (deck%materials(deck%regions(r)%material)%model /= model_jwl) cycle
            if (on_shape(dim, deck%regions(r), deck%det_points(1:dim, k))) inside = .true.
          end do
          if (.not. inside) then
            call fail('&detonation: points: point '//itoa(k)//' lies outside every explosive region; '// &
                      'expected it inside a &region of a jwl material')
            return
          end if
        end do
      end if
      if (.not. (ieee_is_finite(time) .and. time >= 0.0_dp)) then
        call fail('&detonation: time = '//rtoa(time)//' is out of range; expected a time >= 0 in s')
      else if (.not. (ieee_is_finite(velocity) .and. velocity >= 0.0_dp)) then
        call fail('&detonation: velocity = '//rtoa(velocity)//' is out of range; expected >= 0 in m/s (0: the '// &
                  'material''s d)')
      else if (.not. (ieee_is_finite(ramp) .and. ramp >= 0.0_dp .and. ramp <= 20.0_dp)) then
        call fail('&detonation: ramp = '//rtoa(ramp)//' is out of range; expected 0 (off) to 20 smoothing lengths')
      end if
      deck%det_time = time
      deck%det_velocity = velocity
      deck%det_ramp = ramp
      deck%det_beta_burn = beta_burn
    end subroutine read_detonation_group

    !> points as read holds dim values per point in storage order (a deck writes
    !> points = x1, x2 in 1D; x1 z1, x2 z2 in 2D); regroup them by point.
    subroutine unpack_points(points, dim)
      real(dp), intent(in) :: points(3, 16)
      integer, intent(in) :: dim
      real(dp) :: flat(48)
      integer :: k
      flat = reshape(points, [48])
      do k = 1, 16
        if (all(flat((k - 1) * dim + 1:k * dim) == unset_real)) exit
        if (any(flat((k - 1) * dim + 1:k * dim) == unset_real) .or. &
            .not. all(ieee_is_finite(flat((k - 1) * dim + 1:k * dim)))) then
          call fail('&detonation: points: point '//itoa(k)//' is incomplete or not finite; expected '// &
                    itoa(dim)//' coordinates in m per point')
          return
        end if
        deck%det_npoints = k
        deck%det_points(:, k) = 0.0_dp
        deck%det_points(1:dim, k) = flat((k - 1) * dim + 1:k * dim)
      end do
      ! values after the last point read (a gap, or more than 16 points) would be ignored
      if (any(flat(deck%det_npoints * dim + 1:) /= unset_real)) then
        k = findloc(flat(deck%det_npoints * dim + 1:) /= unset_real, .true., dim=1) + deck%det_npoints * dim
        call fail('&detonation: points: value '//itoa(k)//' lies beyond the '//itoa(deck%det_npoints)// &
                  ' complete points before it; expected at most 16 points of '//itoa(dim)// &
                  ' coordinates each, given one after another')
      end if
    end subroutine unpack_points

    subroutine read_region_groups()
      character(len=16) :: shape
      character(len=32) :: material
      real(dp) :: lo(3), hi(3), spacing, rho, p, e, v(3), h_factor, jitter, nper
      character(len=16) :: wall, stress
      real(dp) :: wall_normal(3), wall_velocity(3), wall_remove_time, surface, norm
      real(dp) :: centre(2), radius, inner_radius
      logical :: cut
      integer :: ios, r, m, a, dim, kind
      character(len=256) :: iom
      character(len=8) :: tag
      namelist /region/ shape, lo, hi, material, spacing, rho, p, e, v, h_factor, jitter, wall, wall_normal, &
        wall_velocity, wall_remove_time, stress, surface, centre, radius, inner_radius, cut
      dim = deck%dim
      if (deck%nregion < 1) then
        call fail('&region: expected at least one &region group')
        return
      end if
      allocate (deck%regions(deck%nregion))
      do r = 1, deck%nregion
        tag = ' #'//itoa(r)
        shape = 'box'
        material = ''
        lo = unset_real
        hi = unset_real
        spacing = unset_real
        rho = unset_real
        p = unset_real
        e = unset_real
        v = unset_real
        h_factor = 1.5_dp
        jitter = 0.0_dp
        wall = 'none'
        wall_normal = 0.0_dp
        wall_velocity = 0.0_dp
        wall_remove_time = huge(1.0_dp)
        stress = 'none'
        surface = unset_real
        centre = unset_real
        radius = unset_real
        inner_radius = unset_real
        cut = .false.
        call group_records(occurrence('region', r), rec)
        read (rec%line, nml=region, iostat=ios, iomsg=iom)
        if (ios /= 0) then
          ! read each key alone to find the one the reader stumbled on
          jkey = 0
          ios_key = 0
          do while (next_probe(occurrence('region', r), jkey, rec))
            read (rec%line, nml=region, iostat=ios_key, iomsg=iom_key)
            if (ios_key /= 0) exit
          end do
          call nml_fail(occurrence('region', r), iom, jkey, ios_key, iom_key)
          return
        end if
        write (canon, nml=region, iostat=ios)
        call add_canonical('region #'//itoa(r))
        ! every real given must be a number, whatever the shape makes of it
        call finite_or_unset('region', '&region'//trim(tag), [character(len=12) :: 'centre', 'centre', 'radius', &
                             'inner_radius'], [centre(1), centre(2), radius, inner_radius])
        if (status /= 0) return
        select case (lower(shape))
        case ('box')
          kind = shape_box
          call not_for_shape('&region'//trim(tag), [character(len=12) :: 'centre', 'centre', 'radius', &
                             'inner_radius'], [centre(1), centre(2), radius, inner_radius])
          if (status /= 0) return
        case ('cylinder')
          kind = shape_cylinder
          if (dim /= 3) then
            call fail('&region'//trim(tag)//': shape = ''cylinder'': a vertical cylinder needs dim = 3 (x y z); '// &
                      'expected shape = ''box'' in '//itoa(dim)//'D')
            return
          end if
          if (any(centre == unset_real)) then
            call fail('&region'//trim(tag)//': centre: missing required value; expected the x y of the '// &
                      'cylinder''s axis in m (2 values)')
            return
          end if
          if (radius == unset_real) then
            call fail('&region'//trim(tag)//': radius: missing required value; expected the cylinder''s '// &
                      'radius > 0 in m')
            return
          end if
          if (.not. positive(radius)) then
            call fail('&region'//trim(tag)//': radius = '//rtoa(radius)//' is out of range; expected a '// &
                      'radius > 0 in m')
            return
          end if
          if (inner_radius == unset_real) inner_radius = 0.0_dp
          if (.not. (inner_radius >= 0.0_dp .and. inner_radius < radius)) then
            call fail('&region'//trim(tag)//': inner_radius = '//rtoa(inner_radius)//' is out of range; '// &
                      'expected 0 <= inner_radius < radius = '//rtoa(radius)//' m')
            return
          end if
        case default
          call fail('&region'//trim(tag)//': shape = '''//trim(shape)//''' is not known; expected ''box'' '// &
                    'or ''cylinder''')
          return
        end select
        call beyond_dim('&region'//trim(tag), 'lo', lo, dim)
        call beyond_dim('&region'//trim(tag), 'hi', hi, dim)
        call beyond_dim('&region'//trim(tag), 'v', v, dim)
        if (status /= 0) return
        where (v == unset_real) v = 0.0_dp
        if (any(lo(1:dim) == unset_real)) then
          call fail('&region'//trim(tag)//': lo: missing required value; expected '//itoa(dim)//' coordinates in m')
          return
        end if
        if (any(hi(1:dim) == unset_real)) then
          call fail('&region'//trim(tag)//': hi: missing required value; expected '//itoa(dim)//' coordinates in m')
          return
        end if
        if (.not. all(ieee_is_finite(lo(1:dim)) .and. ieee_is_finite(hi(1:dim)))) then
          call fail('&region'//trim(tag)//': lo/hi: expected finite coordinates in m')
          return
        end if
        if (any(hi(1:dim) <= lo(1:dim))) then
          call fail('&region'//trim(tag)//': hi: the box is empty; expected hi > lo on every axis')
          return
        end if
        if (len_trim(material) == 0) then
          call fail('&region'//trim(tag)//': material: missing required value; expected the name of a &material')
          return
        end if
        m = 0
        do a = 1, deck%nmat
          if (lower(deck%materials(a)%name) == lower(material)) m = a
        end do
        if (m == 0) then
          call fail('&region'//trim(tag)//': material = '''//trim(material)// &
                    ''' is not defined; expected the name of a &material')
          return
        end if
        if (spacing == unset_real) then
          call fail('&region'//trim(tag)//': spacing: missing required value; expected a length > 0 in m')
          return
        end if
        if (.not. positive(spacing)) then
          call fail('&region'//trim(tag)//': spacing = '//rtoa(spacing)//' is out of range; expected a length > 0 in m')
          return
        end if
        nper = 1.0_dp
        do a = 1, dim
          nper = nper * max(1.0_dp, anint((hi(a) - lo(a)) / spacing))
        end do
        if (nper > 2.0e9_dp) then
          call fail('&region'//trim(tag)//': spacing = '//rtoa(spacing)//' gives '//count_text(nper)// &
                    ' particles; expected at most 2e9 per region')
          return
        end if
        if (rho == unset_real) rho = deck%materials(m)%rho0
        if (rho == unset_real) then
          call fail('&region'//trim(tag)//': rho: missing; expected a density > 0 in kg/m3 here or rho0 in &material')
          return
        end if
        if (.not. positive(rho)) then
          call fail('&region'//trim(tag)//': rho = '//rtoa(rho)//' is out of range; expected a density > 0 in kg/m3')
          return
        end if
        if (rho <= deck%materials(m)%rho_min) then
          call fail('&region'//trim(tag)//': rho = '//rtoa(rho)//' is at or below the density floor rho_min = '// &
                    rtoa(deck%materials(m)%rho_min)//' of &material '''//trim(deck%materials(m)%name)// &
                    '''; expected a density above it')
          return
        end if
        ! the wall word first: what p and e may be depends on it
        select case (lower(wall))
        case ('none')
          deck%regions(r)%wall = 0
        case ('no_slip')
          deck%regions(r)%wall = wall_no_slip
        case ('free_slip')
          deck%regions(r)%wall = wall_free_slip
        case ('symmetry')
          deck%regions(r)%wall = wall_symmetry
        case default
          call fail('&region'//trim(tag)//': wall = '''//trim(wall)//''' is not known; expected ''none'', '// &
                    '''no_slip'', ''free_slip'' or ''symmetry''')
          return
        end select
        if (p /= unset_real .and. e /= unset_real) then
          call fail('&region'//trim(tag)//': p, e: both are given; expected one of them')
          return
        end if
        if (is_soil(deck%materials(m)) .or. lower(wall) /= 'none') then
          ! soil and walls carry stress, not a gas state; e is the mechanical work stored
          if (p /= unset_real) then
            call fail('&region'//trim(tag)//': p: a soil or wall region has no gas pressure; expected '// &
                      'stress = ''geostatic'' or none')
            return
          end if
          if (e == unset_real) e = 0.0_dp
        end if
        if (deck%materials(m)%model == model_jwl) then
          if (p /= unset_real) then
            call fail('&region'//trim(tag)//': p: an explosive region starts unreacted; expected e (default 0) '// &
                      'instead of p')
            return
          end if
          if (e == unset_real) e = 0.0_dp
        end if
        if (p == unset_real .and. e == unset_real) then
          call fail('&region'//trim(tag)//': p: missing; expected an initial pressure p in Pa or energy e in J/kg')
          return
        end if
        if (p /= unset_real) then
          if (.not. (ieee_is_finite(p) .and. p >= 0.0_dp)) then
            call fail('&region'//trim(tag)//': p = '//rtoa(p)//' is out of range; expected a pressure >= 0 in Pa')
            return
          end if
          associate (gas => deck%materials(m))
            if (gas%p_ambient > 0.0_dp) then
              ! the gauge energy of sph_eos's ambient_gas_pressure (p the gauge pressure): 0 at rest at rho0
              e = (p - gas%gamma * gas%p_ambient * (rho / gas%rho0 - 1.0_dp)) / ((gas%gamma - 1.0_dp) * rho)
            else
              e = p / ((gas%gamma - 1.0_dp) * rho)
            end if
          end associate
          if (.not. ieee_is_finite(e)) then
            call fail('&region'//trim(tag)//': p = '//rtoa(p)//' gives the energy e = p/((gamma - 1) rho) = '// &
                      rtoa(e)//'; expected a pressure and density whose energy is a finite number')
            return
          end if
        else if (.not. (ieee_is_finite(e) .and. e >= 0.0_dp)) then
          call fail('&region'//trim(tag)//': e = '//rtoa(e)//' is out of range; expected an energy >= 0 in J/kg')
          return
        end if
        if (.not. all(ieee_is_finite(v(1:dim)))) then
          call fail('&region'//trim(tag)//': v: expected finite velocities in m/s')
          return
        end if
        if (.not. (ieee_is_finite(h_factor) .and. h_factor >= 0.5_dp .and. h_factor <= 4.0_dp)) then
          call fail('&region'//trim(tag)//': h_factor = '//rtoa(h_factor)//' is out of range; expected 0.5 to 4')
          return
        end if
        if (.not. (ieee_is_finite(jitter) .and. jitter >= 0.0_dp .and. jitter < 0.5_dp)) then
          call fail('&region'//trim(tag)//': jitter = '//rtoa(jitter)//' is out of range; expected 0 <= jitter < 0.5')
          return
        end if
        if (.not. all(ieee_is_finite(wall_normal(1:dim)))) then
          call fail('&region'//trim(tag)//': wall_normal: expected finite components')
          return
        end if
        norm = sqrt(sum(wall_normal(1:dim)**2))
        if ((deck%regions(r)%wall == wall_free_slip .or. deck%regions(r)%wall == wall_symmetry) .and. &
            .not. (norm > 0.0_dp)) then
          call fail('&region'//trim(tag)//': wall_normal: missing; a free-slip or symmetry wall needs its normal '// &
                    '(into the material, '//itoa(dim)//' components)')
          return
        end if
        if (deck%regions(r)%wall == wall_symmetry .and. .not. (count(wall_normal(1:dim) /= 0.0_dp) == 1 .and. &
            lower(shape) == 'box')) then
          call fail('&region'//trim(tag)//': wall = ''symmetry'': expected a box with an axis-aligned wall_normal '// &
                    '(one non-zero component)')
          return
        end if
        if (.not. all(ieee_is_finite(wall_velocity(1:dim)))) then
          call fail('&region'//trim(tag)//': wall_velocity: expected finite velocities in m/s')
          return
        end if
        if (.not. (ieee_is_finite(wall_remove_time) .and. wall_remove_time >= 0.0_dp)) then
          call fail('&region'//trim(tag)//': wall_remove_time = '//rtoa(wall_remove_time)//' is out of range; '// &
                    'expected a time >= 0 in s')
          return
        end if
        if (deck%regions(r)%wall == 0 .and. (any(wall_velocity /= 0.0_dp) .or. wall_remove_time < huge(1.0_dp))) then
          call fail('&region'//trim(tag)//': wall_velocity/wall_remove_time: only for a wall; expected '// &
                    'wall = ''no_slip'' or ''free_slip''')
          return
        end if
        deck%regions(r)%wall_normal = 0.0_dp
        if (norm > 0.0_dp) deck%regions(r)%wall_normal(1:dim) = wall_normal(1:dim) / norm
        deck%regions(r)%wall_velocity = 0.0_dp
        deck%regions(r)%wall_velocity(1:dim) = wall_velocity(1:dim)
        deck%regions(r)%wall_remove_time = wall_remove_time
        if (deck%regions(r)%wall /= 0) deck%has_walls = .true.
        select case (lower(stress))
        case ('none')
          deck%regions(r)%geostatic = .false.
        case ('geostatic')
          if (.not. is_soil(deck%materials(m)) .or. deck%regions(r)%wall /= 0) then
            call fail('&region'//trim(tag)//': stress = ''geostatic'': only for a soil region; expected '// &
                      'a drucker_prager or hypoplastic material')
            return
          end if
          deck%regions(r)%geostatic = .true.
        case default
          call fail('&region'//trim(tag)//': stress = '''//trim(stress)//''' is not known; expected '// &
                    '''none'' or ''geostatic''')
          return
        end select
        if (surface == unset_real) surface = hi(dim)
        if (.not. ieee_is_finite(surface)) then
          call fail('&region'//trim(tag)//': surface: expected a finite level in m')
          return
        end if
        deck%regions(r)%surface = surface
        deck%regions(r)%shape = kind
        if (kind == shape_cylinder) then
          deck%regions(r)%centre = centre
          deck%regions(r)%radius = radius
          deck%regions(r)%inner_radius = inner_radius
        end if
        deck%regions(r)%cut = cut
        deck%regions(r)%lo = 0.0_dp
        deck%regions(r)%hi = 0.0_dp
        deck%regions(r)%lo(1:dim) = lo(1:dim)
        deck%regions(r)%hi(1:dim) = hi(1:dim)
        deck%regions(r)%material = m
        deck%regions(r)%spacing = spacing
        deck%regions(r)%rho = rho
        deck%regions(r)%e = e
        deck%regions(r)%v = 0.0_dp
        deck%regions(r)%v(1:dim) = v(1:dim)
        deck%regions(r)%h_factor = h_factor
        deck%regions(r)%jitter = jitter
      end do
    end subroutine read_region_groups

    !> Checks that need more than one group.
    subroutine check_consistency()
      integer :: r, s, a, dim, m1, m2, q, cut, terms
      real(dp) :: volume
      logical :: cuts_some
      character(len=8) :: tag
      character(len=80) :: pair
      dim = deck%dim
      ! the substeps integrate the stress alone, not the intergranular strain beside it
      if (deck%stress_substeps .and. any(deck%materials%model == model_hypoplastic .and. &
                                         deck%materials%igs(1) > 0.0_dp)) then
        call fail('&numerics: stress_substeps = T does not integrate the intergranular strain of a '// &
                  '&material with igs_r > 0; expected stress_substeps = F with it, or igs_r = 0')
        return
      end if
      ! the material pairs of the modified continuity equation
      allocate (deck%modified_pair(deck%nmat, deck%nmat))
      deck%modified_pair = .not. any(len_trim(deck%modified_pairs) > 0)
      do q = 1, size(deck%modified_pairs)
        pair = lower(adjustl(deck%modified_pairs(q)))
        if (len_trim(pair) == 0) cycle
        do a = 1, len_trim(pair)
          if (pair(a:a) == ':' .or. pair(a:a) == ',') pair(a:a) = ' '
        end do
        cut = index(trim(pair), ' ')
        m1 = 0
        m2 = 0
        if (cut > 0) then
          do a = 1, deck%nmat
            if (lower(deck%materials(a)%name) == pair(1:cut - 1)) m1 = a
            if (lower(deck%materials(a)%name) == trim(adjustl(pair(cut + 1:)))) m2 = a
          end do
        end if
        if (m1 == 0 .or. m2 == 0 .or. m1 == m2) then
          call fail('&numerics: modified_pairs('//itoa(q)//') = '''//trim(deck%modified_pairs(q))// &
                    ''' is not a pair of materials; expected two different &material names, e.g. ''sand c4''')
          return
        end if
        deck%modified_pair(m1, m2) = .true.
        deck%modified_pair(m2, m1) = .true.
      end do
      do r = 1, deck%nregion
        tag = ' #'//itoa(r)
        ! regions may not overlap, unless the later one is cut out of the earlier
        cuts_some = .false.
        do s = 1, r - 1
          if (.not. shapes_meet(dim, deck%regions(r), deck%regions(s))) cycle
          cuts_some = .true.
          if (deck%regions(r)%cut) cycle
          if (deck%regions(r)%shape == shape_box .and. deck%regions(s)%shape == shape_box) then
            call fail('&region'//trim(tag)//': lo/hi: the box overlaps &region #'//itoa(s)// &
                      '; expected disjoint regions (or cut = T on this region to cut it out of the earlier one)')
          else
            call fail('&region'//trim(tag)//': lo/hi/radius: the '//shape_name(deck%regions(r))//' overlaps the '// &
                      shape_name(deck%regions(s))//' of &region #'//itoa(s)//'; expected disjoint regions (or '// &
                      'cut = T on this region to cut it out of the earlier one)')
          end if
          return
        end do
        if (deck%regions(r)%cut .and. .not. cuts_some) then
          if (r == 1) then
            call fail('&region'//trim(tag)//': cut: there is no earlier region to cut; expected cut = T only on '// &
                      'a region after the ones it is cut out of')
          else
            call fail('&region'//trim(tag)//': cut: the '//shape_name(deck%regions(r))//' meets no earlier '// &
                      'region, so it cuts nothing; expected it to overlap the region it is cut out of')
          end if
          return
        end if
        if (deck%has_domain) then
          do a = 1, dim
            if (deck%regions(r)%lo(a) < deck%domain_lo(a) - 1.0e-12_dp * abs(deck%domain_lo(a)) .or. &
                deck%regions(r)%hi(a) > deck%domain_hi(a) + 1.0e-12_dp * abs(deck%domain_hi(a))) then
              call fail('&region'//trim(tag)//': lo/hi: the box leaves the domain of &run; expected it inside '// &
                        'domain_lo..domain_hi')
              return
            end if
          end do
        end if
      end do
      ! the exact volume left to each region once cut: inclusion-exclusion over its cutters
      do r = 1, deck%nregion
        call net_volume(dim, deck%nregion, deck%regions, r, volume, terms)
        if (terms > max_cut_terms) then
          call fail('&region #'//itoa(r)//': cut: the region is cut by so many mutually overlapping regions that '// &
                    'its volume takes more than '//itoa(max_cut_terms)//' terms; expected fewer overlapping '// &
                    'cut = T regions over it')
          return
        end if
      end do
      do r = 1, deck%nregion
        if (deck%regions(r)%geostatic .and. .not. (deck%gravity > 0.0_dp)) then
          call fail('&region #'//itoa(r)//': stress = ''geostatic'': needs gravity; expected &run gravity > 0 '// &
                    '(9.81)')
          return
        end if
      end do
      if (deck%dt > 0.0_dp .and. deck%dt > deck%t_end) then
        call fail('&run: dt = '//rtoa(deck%dt)//' is out of range; expected dt <= t_end = '//rtoa(deck%t_end))
        return
      end if
      call check_smoothing_cap()
      if (status == 0) call check_periodic_support()
      if (status == 0) call check_size()
      if (status == 0) call check_time_step()
      if (status /= 0) return
      if (deck%t_end / deck%output_interval > max_frames) then
        call fail('&output: interval = '//rtoa(deck%output_interval)//' gives '// &
                  count_text(deck%t_end / deck%output_interval)//' frames to t_end = '//rtoa(deck%t_end)// &
                  '; expected at most '//count_text(max_frames)//' frames')
      end if
    end subroutine check_consistency

    !> A cap below the initial smoothing length would cut h at the first step.
    subroutine check_smoothing_cap()
      integer :: r
      real(dp) :: h
      if (deck%h_max <= 0.0_dp) return
      do r = 1, deck%nregion
        h = deck%regions(r)%h_factor * deck%regions(r)%spacing
        if (h > deck%h_max) then
          call fail('&numerics: h_max = '//rtoa(deck%h_max)//' is below the initial smoothing length h = '// &
                    rtoa(h)//' m of &region #'//itoa(r)//'; expected h_max >= every initial h, or 0 (no cap)')
          return
        end if
      end do
    end subroutine check_smoothing_cap

    !> The minimum-image search needs the support 2h shorter than half of a
    !> periodic box (the run would stop at step 0 otherwise).
    subroutine check_periodic_support()
      integer :: a, r
      real(dp) :: hmax, span
      character(len=1), parameter :: axis(3) = ['x', 'y', 'z']
      hmax = 0.0_dp
      do r = 1, deck%nregion
        hmax = max(hmax, deck%regions(r)%h_factor * deck%regions(r)%spacing)
      end do
      do a = 1, deck%dim
        if (.not. deck%periodic(a)) cycle
        span = deck%domain_hi(a) - deck%domain_lo(a)
        if (2.0_dp * hmax >= 0.5_dp * span) then
          call fail('&run: domain_hi: the periodic box is '//rtoa(span)//' m long along '//axis(a)// &
                    ', too short for the kernel support 2h = '//rtoa(2.0_dp * hmax)//' m; expected a box longer '// &
                    'than 4 h = '//rtoa(4.0_dp * hmax)//' m on every periodic axis')
          return
        end if
      end do
    end subroutine check_periodic_support

    !> The stability limit of the step at t = 0 (CFL number 1 with the deck's own
    !> sound speeds, velocities and burn front): a fixed dt far above it would blow
    !> up at once, and a run of more than max_run_steps steps to t_end (at that
    !> step or the fixed one; a run only ever takes more) would never end.
    subroutine check_time_step()
      integer :: r, worst
      real(dp) :: h, speed, c, limit, lowest, gamma, steps, step
      lowest = huge(1.0_dp)
      worst = 0
      do r = 1, deck%nregion
        associate (reg => deck%regions(r), mat => deck%materials(deck%regions(r)%material))
          h = reg%h_factor * reg%spacing
          speed = sqrt(sum(reg%v**2))
          if (mat%model == model_jwl) then
            ! unlit explosive carries no sound; the programmed front is the signal
            c = mat%d
            if (deck%det_velocity > 0.0_dp) c = deck%det_velocity
            speed = max(speed, c)
          else
            gamma = mat%gamma
            c = sqrt(max(gamma * (gamma - 1.0_dp) * reg%e, 0.0_dp))
            speed = speed + c * (1.0_dp + 1.2_dp * deck%alpha)
          end if
          if (speed > 0.0_dp) then
            limit = h / speed
            if (limit < lowest) then
              lowest = limit
              worst = r
            end if
          end if
        end associate
      end do
      if (deck%dt > 0.0_dp .and. worst > 0 .and. deck%dt > lowest) then
        call fail('&run: dt = '//rtoa(deck%dt)//' is far above the stability limit '//rtoa(lowest)// &
                  ' s of &region #'//itoa(worst)//' at t = 0 (CFL number 1); expected dt <= '// &
                  rtoa(deck%cfl * lowest)//' (cfl times the limit) or dt = 0 for the CFL step')
        return
      end if
      if (deck%max_steps > 0) return
      if (deck%dt > 0.0_dp) then
        step = deck%dt
      else if (worst > 0) then
        step = deck%cfl * lowest
      else
        return
      end if
      steps = deck%t_end / step
      if (steps > max_run_steps) then
        if (deck%dt > 0.0_dp) then
          call fail('&run: dt = '//rtoa(deck%dt)//' takes '//count_text(steps)//' steps to t_end = '// &
                    rtoa(deck%t_end)//'; expected at most '//count_text(max_run_steps)//' steps (a larger dt, '// &
                    'a shorter t_end, or max_steps)')
        else
          call fail('&run: t_end = '//rtoa(deck%t_end)//' takes at least '//count_text(steps)//' steps of '// &
                    rtoa(step)//' s (the CFL step of &region #'//itoa(worst)//' at t = 0); expected at most '// &
                    count_text(max_run_steps)//' steps (a shorter t_end, or max_steps)')
        end if
      end if
    end subroutine check_time_step

    !> The particle count and the estimated peak memory, against the memory the
    !> run may take (&run memory_limit, else what the machine has available).
    subroutine check_size()
      integer :: r, a, worst, terms, ncut, pass
      integer, allocatable :: cutters(:)
      real(dp) :: count_r, most, volume, cell
      logical :: estimated
      character(len=:), allocatable :: source, what
      real(dp), parameter :: max_particles = real(huge(1), dp)
      !> lattice points of a clipped or cut region counted one by one at once; a larger one is first
      !> estimated by its volume, so that an absurd deck is refused without the wait (the exact count
      !> follows in a second pass if the estimate passes)
      real(dp), parameter :: max_tested = 2.0e8_dp
      allocate (cutters(deck%nregion))
      estimated = .false.
      do pass = 1, 2
        if (pass == 2 .and. .not. estimated) exit
        deck%nparticles = 0.0_dp
        deck%memory_bytes = 0.0_dp
        most = 0.0_dp
        worst = 1
        do r = 1, deck%nregion
          associate (reg => deck%regions(r))
            call region_cutters(deck%dim, deck%nregion, deck%regions, r, ncut, cutters)
            call net_volume(deck%dim, deck%nregion, deck%regions, r, volume, terms)
            if (.not. (shape_volume(deck%dim, reg) > 0.0_dp)) then
              call fail('&region #'//itoa(r)//': centre/radius: the cylinder lies outside its box lo..hi; '// &
                        'expected a box that clips the cylinder (its x y range around the axis)')
              return
            end if
            if (.not. (volume > 1.0e-12_dp * shape_volume(deck%dim, reg))) then
              call fail('&region #'//itoa(r)//': cut: the later regions with cut = T take all of its '// &
                        shape_name(reg)//'; expected a region with some volume left')
              return
            end if
            if (pass == 1 .and. (reg%shape /= shape_box .or. ncut > 0) .and. &
                lattice_size(deck%dim, reg) > max_tested) then
              cell = 1.0_dp
              do a = 1, deck%dim
                cell = cell * (reg%hi(a) - reg%lo(a)) / max(1.0_dp, anint((reg%hi(a) - reg%lo(a)) / reg%spacing))
              end do
              count_r = max(1.0_dp, anint(volume / cell))
              estimated = .true.
            else
              count_r = real(kept_count(deck%dim, deck%nregion, deck%regions, r), dp)
            end if
            if (count_r < 1.0_dp) then
              what = 'its '//shape_name(reg)
              if (ncut > 0) what = what//' once cut'
              call fail('&region #'//itoa(r)//': spacing = '//rtoa(reg%spacing)//': no lattice point lies '// &
                        'inside '//what//'; expected a smaller spacing (the lattice is the box lo..hi''s, a '// &
                        'point at each cell centre)')
              return
            end if
            deck%nparticles = deck%nparticles + count_r
            deck%memory_bytes = deck%memory_bytes + count_r * bytes_per_particle(deck%dim, reg%h_factor)
            if (count_r > most) then
              most = count_r
              worst = r
            end if
          end associate
        end do
        what = ''
        if (pass == 1 .and. estimated) what = 'about '
        if (deck%nparticles > max_particles) then
          call fail('&region #'//itoa(worst)//': spacing: the regions hold '//what//count_text(deck%nparticles)// &
                    ' particles in all; expected at most '//itoa(huge(1)))
          return
        end if
        if (deck%memory_limit > 0.0_dp) then
          deck%memory_available = deck%memory_limit
        else
          deck%memory_available = available_memory()
        end if
        if (deck%memory_available > 0.0_dp .and. deck%memory_bytes > deck%memory_available) then
          source = 'the machine''s MemAvailable'
          if (deck%memory_limit > 0.0_dp) source = '&run memory_limit'
          call fail('&region #'//itoa(worst)//': spacing: the '//what//count_text(deck%nparticles)// &
                    ' particles need an estimated '//bytes_text(deck%memory_bytes)//' of memory ('// &
                    itoa(nint(deck%memory_bytes / deck%nparticles))//' bytes per particle), more than the '// &
                    'limit of '//bytes_text(deck%memory_available)//' ('//source//'); expected a coarser '// &
                    'spacing, smaller regions or a larger &run memory_limit')
          return
        end if
      end do
    end subroutine check_size

  end subroutine read_deck

  !> The first difference that matters between the deck of a run (old, as
  !> stored in its output) and a deck given for its restart (new), as one
  !> message naming the group and key; '' when there is none. A restart
  !> continues the same run, so every key of every group must agree (defaults
  !> filled in, values compared as read) but those that cannot change the
  !> computed state: &run threads, title, memory_limit, and &output path,
  !> progress, xdmf, checkpoint_every, checkpoint_wall; the guards &numerics
  !> max_neighbours and h_limit, which can stop a run but never change it (a run
  !> stopped by one continues with it raised); and t_end, max_steps,
  !> rest_fraction and rest_time, which may extend or shorten the run (so long
  !> as the frame times stay).
  function deck_difference(old, new) result(what)
    type(deck_t), intent(in) :: old, new
    character(len=:), allocatable :: what
    character(len=*), parameter :: may = '(a restart continues the same run: only &run threads, title, t_end, '// &
      'max_steps, rest_fraction, rest_time, memory_limit, &numerics max_neighbours, h_limit and &output path, '// &
      'progress, xdmf, checkpoint_every, checkpoint_wall may change)'
    character(len=:), allocatable :: lo, ln, go, gn, ko, kn, vo, vn
    integer :: po, pn
    what = ''
    if (old%nmat /= new%nmat) then
      what = '&material: the run''s deck has '//itoa(old%nmat)//' &material groups, this one '//itoa(new%nmat)// &
             '; expected the same groups '//may
      return
    else if (old%nregion /= new%nregion) then
      what = '&region: the run''s deck has '//itoa(old%nregion)//' &region groups, this one '// &
             itoa(new%nregion)//'; expected the same groups '//may
      return
    else if (old%has_detonation .neqv. new%has_detonation) then
      what = '&detonation: the group is in one deck only; expected the run''s &detonation group '//may
      return
    end if
    po = 1
    pn = 1
    do
      call next_line(old%canonical, po, lo)
      call next_line(new%canonical, pn, ln)
      if (len(lo) == 0 .and. len(ln) == 0) exit
      call split_line(lo, go, ko, vo)
      call split_line(ln, gn, kn, vn)
      if (go /= gn .or. ko /= kn) then
        what = '&'//gn//': '//kn//': the deck''s groups do not line up with the run''s (&'//go//' '//ko// &
               ' there); expected the run''s deck '//may
        return
      end if
      if (vo == vn .or. free(go, ko)) cycle
      what = '&'//gn//': '//kn//' = '//shown(vn)//' differs from the run''s '//shown(vo)//'; expected the '// &
             'run''s value '//may
      return
    end do
    if (old%output_interval /= new%output_interval) then
      what = '&output: interval: the frames fall every '//rtoa(new%output_interval)//' s here, every '// &
             rtoa(old%output_interval)//' s in the run (interval = 0 takes t_end/10); expected the run''s '// &
             'frame times: give interval = '//rtoa(old%output_interval)
    end if
  contains
    subroutine next_line(text, pos, line)
      character(len=*), intent(in) :: text
      integer, intent(inout) :: pos
      character(len=:), allocatable, intent(out) :: line
      integer :: k
      line = ''
      if (pos > len(text)) return
      k = index(text(pos:), new_line('a'))
      if (k == 0) then
        line = text(pos:)
        pos = len(text) + 1
      else
        line = text(pos:pos + k - 2)
        pos = pos + k
      end if
    end subroutine next_line
    subroutine split_line(line, group, key, value)
      character(len=*), intent(in) :: line
      character(len=:), allocatable, intent(out) :: group, key, value
      integer :: a, b
      a = index(line, achar(9))
      b = index(line, achar(9), back=.true.)
      if (a == 0 .or. b <= a) then
        group = line
        key = ''
        value = ''
        return
      end if
      group = line(1:a - 1)
      key = line(a + 1:b - 1)
      value = line(b + 1:)
    end subroutine split_line
    logical function free(group, key)
      character(len=*), intent(in) :: group, key
      select case (group)
      case ('run')
        free = any(key == [character(len=16) :: 'threads', 'title', 't_end', 'max_steps', 'memory_limit', &
                                           'rest_fraction', 'rest_time'])
      case ('numerics')
        free = any(key == [character(len=16) :: 'max_neighbours', 'h_limit'])
      case ('output')
        free = any(key == [character(len=16) :: 'path', 'progress', 'xdmf', 'checkpoint_every', 'checkpoint_wall'])
      case default
        free = .false.
      end select
    end function free
    !> A value as the namelist wrote it, blanks padding strings squeezed out, at most 80 characters.
    function shown(value) result(text)
      character(len=*), intent(in) :: value
      character(len=:), allocatable :: text
      integer :: i
      text = ''
      do i = 1, len(value)
        if (value(i:i) == ' ' .and. i < len(value)) then
          if (value(i + 1:i + 1) == ' ' .or. value(i + 1:i + 1) == '"' .or. value(i + 1:i + 1) == '''') cycle
        end if
        text = text//value(i:i)
      end do
      text = trim(adjustl(text))
      if (len(text) > 80) text = text(1:77)//'...'
    end function shown
  end function deck_difference

  ! ------------------------------------------------------------------ helpers

  !> Built-in material constants. C4: Chen, Peng & Lien (2019), Table 1.
  logical function preset_constants(name, mat)
    character(len=*), intent(in) :: name
    type(material_t), intent(inout) :: mat
    preset_constants = .true.
    select case (trim(name))
    case ('c4')
      mat%rho0 = 1601.0_dp
      mat%a = 6.098e11_dp
      mat%b = 1.3e10_dp
      mat%r1 = 4.5_dp
      mat%r2 = 1.4_dp
      mat%w = 0.25_dp
      mat%e0 = 5.621e6_dp
      mat%d = 8193.0_dp
    case ('sand')
      ! Chen, Peng & Lien (2019), Table 2 (psi as printed)
      mat%rho0 = 2100.0_dp
      mat%young = 20.0e6_dp
      mat%poisson = 0.25_dp
      mat%phi = 30.0_dp * acos(-1.0_dp) / 180.0_dp
      mat%psi = 1.0_dp * acos(-1.0_dp) / 180.0_dp
      mat%cohesion = 0.0_dp
      mat%hypo = [-55.6_dp, -171.2_dp, -540.9_dp, -170.9_dp]
    case default
      preset_constants = .false.
    end select
  end function preset_constants

  logical function positive(x)
    real(dp), intent(in) :: x
    positive = ieee_is_finite(x) .and. x > 0.0_dp
  end function positive

  subroutine load_text(path, text, ios)
    character(len=*), intent(in) :: path
    character(len=:), allocatable, intent(out) :: text
    integer, intent(out) :: ios
    integer :: u, nbytes
    open (newunit=u, file=path, access='stream', form='unformatted', status='old', action='read', iostat=ios)
    if (ios /= 0) return
    inquire (unit=u, size=nbytes)
    if (nbytes < 0 .or. nbytes > 16 * 1024 * 1024) then
      ios = 1
      if (nbytes > 0) ios = -2
      close (u)
      return
    end if
    allocate (character(len=nbytes) :: text)
    if (nbytes > 0) read (u, iostat=ios) text
    close (u)
  end subroutine load_text

  pure logical function is_name_start(ch)
    character(len=1), intent(in) :: ch
    is_name_start = (ch >= 'a' .and. ch <= 'z') .or. (ch >= 'A' .and. ch <= 'Z')
  end function is_name_start

  pure logical function is_name_char(ch)
    character(len=1), intent(in) :: ch
    is_name_char = is_name_start(ch) .or. (ch >= '0' .and. ch <= '9') .or. ch == '_'
  end function is_name_char

  pure function lower(s) result(t)
    character(len=*), intent(in) :: s
    character(len=len(s)) :: t
    integer :: i
    t = s
    do i = 1, len(s)
      if (s(i:i) >= 'A' .and. s(i:i) <= 'Z') t(i:i) = achar(iachar(s(i:i)) + 32)
    end do
  end function lower

  !> gfortran (12 at least) can leave the list-read state of a failed namelist
  !> read of an internal file behind, and the next internal read of any variable
  !> anywhere then assigns nothing and reports success (found by the deck
  !> fuzzer: 'kgc = 2 /'). Every failed read of the reader is followed by this:
  !> a read that drains the state, then a canary read that must assign its value.
  logical function reset_internal_reads() result(clean)
    character(len=1) :: drain
    character(len=16) :: probe(3)
    integer :: canary, ios, attempt, idummy
    namelist /deck_canary/ canary
    clean = .false.
    do attempt = 1, 4
      drain = ' '
      idummy = 0
      read (drain, *, iostat=ios) idummy
      canary = 0
      probe = [character(len=16) :: '&deck_canary', ' canary = 1', '/']
      read (probe, nml=deck_canary, iostat=ios)
      clean = ios == 0 .and. canary == 1
      if (clean) return
    end do
  end function reset_internal_reads

  !> A count as text: whole digits while it fits in 64 bits.
  function count_text(x) result(text)
    real(dp), intent(in) :: x
    character(len=:), allocatable :: text
    character(len=32) :: buf
    if (ieee_is_finite(x) .and. abs(x) < 9.0e18_dp) then
      write (buf, '(i0)') nint(x, i8)
      text = trim(buf)
    else
      text = rtoa(x)
    end if
  end function count_text

  !> A byte count as text: '123456789 bytes (117.7 MiB)'.
  function bytes_text(bytes) result(text)
    real(dp), intent(in) :: bytes
    character(len=:), allocatable :: text
    character(len=32) :: buf
    character(len=3), parameter :: units(5) = ['KiB', 'MiB', 'GiB', 'TiB', 'PiB']
    integer :: k
    k = 1
    do while (k < size(units) .and. bytes >= 1024.0_dp**(k + 1))
      k = k + 1
    end do
    write (buf, '(f0.1)') bytes / 1024.0_dp**k
    if (buf(1:1) == '.') buf = '0'//buf(1:len(buf) - 1)
    text = count_text(bytes)//' bytes ('//trim(buf)//' '//units(k)//')'
  end function bytes_text

  !> The type and unit of a key as the table documents them, for messages.
  function kind_of(group, key) result(what)
    character(len=*), intent(in) :: group, key
    character(len=:), allocatable :: what
    integer :: i
    what = 'a value of the type listed by sphf --help'
    do i = 1, size(keys)
      if (keys(i)%group == group .and. keys(i)%key == key) then
        what = 'a value of type '//trim(keys(i)%kind)
        if (trim(keys(i)%unit) /= '-') what = what//' in '//trim(keys(i)%unit)
      end if
    end do
  end function kind_of

  !> The length of the character buffer the reader reads a string key into
  !> (0: not a string key). A longer value would be cut silently, so the
  !> pre-scan refuses it.
  pure integer function string_capacity(group, key) result(cap)
    character(len=*), intent(in) :: group, key
    select case (group//'%'//key)
    case ('run%title')
      cap = 128
    case ('output%path')
      cap = 512
    case ('numerics%continuity', 'numerics%initial_density', 'region%shape', 'detonation%shape', &
          'numerics%wall_stress', 'numerics%momentum_form', 'numerics%energy_form', 'numerics%wall_contact', &
          'material%dilatancy', &
          'region%wall', 'region%stress')
      cap = 16
    case ('numerics%modified_pairs')
      cap = 80
    case ('material%name', 'material%model', 'material%preset', 'region%material')
      cap = 32
    case default
      cap = 0
    end select
  end function string_capacity

  !> Length of the value that starts after position from - 1 (a quoted string,
  !> doubled quotes counting once, or an undelimited word) and the lines skipped
  !> before it.
  pure subroutine value_length(text, from, vlen, vline)
    character(len=*), intent(in) :: text
    integer, intent(in) :: from
    integer, intent(out) :: vlen, vline
    integer :: pos, n
    character(len=1) :: quote
    n = len(text)
    pos = from
    vlen = 0
    vline = 0
    do while (pos <= n)
      if (index(' '//achar(9)//achar(13), text(pos:pos)) == 0 .and. text(pos:pos) /= new_line('a')) exit
      if (text(pos:pos) == new_line('a')) vline = vline + 1
      pos = pos + 1
    end do
    if (pos > n) return
    if (text(pos:pos) == '"' .or. text(pos:pos) == "'") then
      quote = text(pos:pos)
      pos = pos + 1
      do while (pos <= n)
        if (text(pos:pos) == quote) then
          if (pos == n) exit
          if (text(pos + 1:pos + 1) /= quote) exit
          pos = pos + 1
        end if
        vlen = vlen + 1
        pos = pos + 1
      end do
    else
      do while (pos <= n)
        if (index(' ,/!'//achar(9)//achar(13), text(pos:pos)) > 0 .or. text(pos:pos) == new_line('a')) exit
        vlen = vlen + 1
        pos = pos + 1
      end do
    end if
  end subroutine value_length

  !> s with every byte outside printable ASCII shown as '?', for messages.
  pure function printable(s) result(t)
    character(len=*), intent(in) :: s
    character(len=len(s)) :: t
    integer :: i
    t = s
    do i = 1, len(s)
      if (iachar(s(i:i)) < 32 .or. iachar(s(i:i)) > 126) t(i:i) = '?'
    end do
  end function printable

  !> True when s holds only blanks, line ends, commas and comments.
  pure logical function only_blanks(s)
    character(len=*), intent(in) :: s
    integer :: pos
    only_blanks = .false.
    pos = 1
    do while (pos <= len(s))
      if (s(pos:pos) == '!') then
        do while (pos <= len(s))
          if (s(pos:pos) == new_line('a')) exit
          pos = pos + 1
        end do
      else if (index(' ,'//achar(9)//achar(13), s(pos:pos)) == 0 .and. s(pos:pos) /= new_line('a')) then
        return
      end if
      pos = pos + 1
    end do
    only_blanks = .true.
  end function only_blanks

  !> Split text at line ends (dropping a carriage return before each) into the
  !> records of an internal file, as wide as the longest line.
  pure subroutine split_records(text, rec)
    character(len=*), intent(in) :: text
    type(records_t), intent(out) :: rec
    integer :: nrec, width, i, start, k, last
    nrec = 1
    width = 1
    start = 1
    do i = 1, len(text) + 1
      if (i > len(text)) then
        width = max(width, i - start)
      else if (text(i:i) == new_line('a')) then
        width = max(width, i - start)
        nrec = nrec + 1
        start = i + 1
      end if
    end do
    allocate (character(len=width) :: rec%line(nrec))
    k = 0
    start = 1
    do i = 1, len(text) + 1
      if (i <= len(text)) then
        if (text(i:i) /= new_line('a')) cycle
      end if
      k = k + 1
      last = i - 1
      if (last >= start) then
        if (text(last:last) == achar(13)) last = last - 1
      end if
      rec%line(k) = text(start:last)
      start = i + 1
    end do
  end subroutine split_records

end module sph_deck
