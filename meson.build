project('pysph_f', ['c', 'fortran'],
  version: '0.1.0',
  license: 'MIT',
  meson_version: '>=1.1.0',
  default_options: ['buildtype=release', 'optimization=3', 'b_ndebug=if-release', 'warning_level=1', 'b_lto=true'],
)

fc = meson.get_compiler('fortran')
omp = dependency('openmp', language: 'fortran')
hdf5 = dependency('hdf5', language: 'fortran')

# Release flags are -O3 and portable; -Dnative=true adds -march=native for this CPU only.
# -fno-trapping-math: no program here traps on floating-point exceptions, and without it
# GCC will not turn the selects of the pair passes' kernel loops into vector blends
# (it changes no computed value: nothing is reassociated)
core_args = ['-fimplicit-none', '-std=f2008', '-fall-intrinsics', '-fno-trapping-math']
if get_option('native')
  core_args += ['-march=native']
endif
if get_option('vectorisation_report')
  core_args += ['-fopt-info-vec-optimized']
endif

core_sources = files(
  'fortran/sph_kinds.f90',
  'fortran/sph_tensor.f90',
  'fortran/sph_drucker_prager.f90',
  'fortran/sph_hypoplastic.f90',
  'fortran/sph_stress_point.f90',
  'fortran/sph_strings.f90',
  'fortran/sph_kernel.f90',
  'fortran/sph_neighbours.f90',
  'fortran/sph_eos.f90',
  'fortran/sph_materials.f90',
  'fortran/sph_particles.f90',
  'fortran/sph_rates.f90',
  'fortran/sph_soil.f90',
  'fortran/sph_region.f90',
  'fortran/sph_walls.f90',
  'fortran/sph_symmetry.f90',
  'fortran/sph_guards.f90',
  'fortran/sph_integrate.f90',
  'fortran/sph_deck.f90',
  'fortran/sph_scene.f90',
  'fortran/sph_burn.f90',
  'fortran/sph_diagnostics.f90',
  'fortran/sph_io.f90',
  'fortran/sph_signals.f90',
  'fortran/sph_memory.f90',
  'fortran/sph_simulation.f90',
  'fortran/sph_session.f90',
)

# One core library; both the executable and the Python extension link it.
core = static_library('sphcore', core_sources,
  dependencies: [omp, hdf5],
  fortran_args: core_args,
  pic: true,
)

# the program uses Fortran 2018's quiet stop for clean exit statuses
executable('sphf', 'fortran/sphf.f90',
  link_with: core,
  dependencies: [omp, hdf5],
  fortran_args: [core_args, '-std=f2018'],
  install: true,
)

# The f2py extension pysph_f._core.
py = import('python').find_installation(pure: false)
incdir_numpy = run_command(py, ['-c', 'import numpy; print(numpy.get_include())'], check: true).stdout().strip()
incdir_f2py = run_command(py, ['-c', 'import numpy.f2py; print(numpy.f2py.get_include())'], check: true).stdout().strip()

core_wrap = custom_target('_core_wrappers',
  input: ['fortran/wrap/core_api.f90', 'fortran/wrap/soil_api.f90'],
  output: ['_coremodule.c', '_core-f2pywrappers2.f90'],
  command: [py, '-m', 'numpy.f2py', '@INPUT@', '-m', '_core', '--lower', '--build-dir', '@OUTDIR@'],
)

py.extension_module('_core',
  ['fortran/wrap/core_api.f90', 'fortran/wrap/soil_api.f90', core_wrap, incdir_f2py / 'fortranobject.c'],
  include_directories: include_directories(incdir_numpy, incdir_f2py),
  link_with: core,
  dependencies: [py.dependency(), omp, hdf5],
  install: true,
  subdir: 'pysph_f',
)

py.install_sources(
  'pysph_f/__init__.py',
  'pysph_f/deck.py',
  'pysph_f/run.py',
  'pysph_f/results.py',
  'pysph_f/riemann.py',
  'pysph_f/plot.py',
  'pysph_f/cli.py',
  'pysph_f/cases.py',
  'pysph_f/jwl.py',
  'pysph_f/soil.py',
  'pysph_f/sand.py',
  'pysph_f/kernel.py',
  'pysph_f/landmine.py',
  subdir: 'pysph_f',
)
