!> HDF5 output (one file per run) and its XDMF sidecar for ParaView.
!>
!> Layout: /frames/NNNNNN/{x, v, rho, p, e, h, m, mat, id} with attributes t and
!> step, written in input (id) order; /diagnostics/<column> time series; the deck
!> text and run metadata as root attributes. Every frame is flushed as it is
!> written, and the sidecar rewritten, so a killed run leaves every finished frame
!> readable.
module sph_io
  use hdf5
  use sph_kinds, only: dp, ip
  use sph_particles, only: particle_set
  use sph_strings, only: itoa
  implicit none
  private
  public :: io_file, io_create, io_write_frame, io_add_diagnostics, io_flush_diagnostics, io_close
  public :: io_set_attribute, io_set_real, diag_columns, ndiag, io_write_fault, io_bytes
  public :: io_write_checkpoint, io_read_run, io_open_restart, io_resume

  integer, parameter :: ndiag = 32
  character(len=16), parameter :: diag_columns(ndiag) = [character(len=16) :: &
    'step', 't', 'dt', 'kinetic', 'internal', 'potential', 'chemical', 'wall_work', 'total', &
    'energy_error', 'max_pressure', 'momentum_x', 'momentum_y', 'momentum_z', 'pressure_floor', &
    'sound_floor', 'lit', 'kgc_fallback', 'wall_time', 'damping_work', 'wall_crossed', 'wall_depth', &
    'return_mapped', 'stress_floored', 'density_floored', 'substepped', 'max_substeps', 'dt_by', 'asleep', &
    'wall_contacts', 'contact_work', 'separated']
  integer, parameter :: diag_chunk = 512
  integer, parameter :: block_ids = 32768   !< particles a frame writes at a time

  type :: io_file
    integer(hid_t) :: fid = -1
    integer(hid_t) :: frames = -1, diag = -1
    character(len=512) :: path = '', xdmf_path = ''
    logical :: xdmf = .true.
    logical :: has_stress = .false.
    integer :: dim = 0, n = 0
    integer :: nframes = 0
    real(dp), allocatable :: frame_t(:)
    integer, allocatable :: at_id(:)          !< a frame's particle index of each id (input order)
    real(dp), allocatable :: rblock(:)        !< one block of a frame's dataset, in input order
    integer, allocatable :: iblock(:)
    real(dp) :: diag_buf(ndiag, diag_chunk) = 0.0_dp
    integer :: nbuf = 0
    integer(hsize_t) :: nrows = 0
  end type io_file

contains

  !> Create the output file and its groups; store the deck text.
  subroutine io_create(io, path, xdmf, dim, n, deck_text, title, status, message)
    type(io_file), intent(inout) :: io
    character(len=*), intent(in) :: path, deck_text, title
    logical, intent(in) :: xdmf
    integer, intent(in) :: dim, n
    integer, intent(out) :: status
    character(len=*), intent(out) :: message
    integer :: err, c
    integer(hid_t) :: space, dset, plist
    integer(hsize_t) :: dims(1), maxdims(1), chunk(1)
    integer, allocatable :: conn(:)

    status = 0
    message = ''
    call io_init_file(io, path, xdmf, dim, n)

    call h5open_f(err)
    call h5eset_auto_f(0, err)
    call h5fcreate_f(trim(path), H5F_ACC_TRUNC_F, io%fid, err)
    if (err /= 0) then
      status = 1
      message = trim(path)//': cannot create the output file; expected a writable path (&output: path)'
      return
    end if
    call io_set_attribute(io, 'deck', deck_text)
    call io_set_attribute(io, 'title', title)
    call io_set_attribute(io, 'code', 'pysph_f')
    call set_int_attribute(io%fid, 'dim', dim)
    call set_int_attribute(io%fid, 'n', n)
    call h5gcreate_f(io%fid, 'frames', io%frames, err)
    call h5gcreate_f(io%fid, 'diagnostics', io%diag, err)

    ! point connectivity for the XDMF Polyvertex topology (n is fixed for a run)
    allocate (conn(n))
    conn = [(c - 1, c = 1, n)]
    call write_int_1d(io%fid, 'connectivity', conn)

    dims = 0
    maxdims = H5S_UNLIMITED_F
    chunk = diag_chunk
    do c = 1, ndiag
      call h5screate_simple_f(1, dims, space, err, maxdims)
      call h5pcreate_f(H5P_DATASET_CREATE_F, plist, err)
      call h5pset_chunk_f(plist, 1, chunk, err)
      call h5dcreate_f(io%diag, trim(diag_columns(c)), H5T_NATIVE_DOUBLE, space, dset, err, plist)
      call h5dclose_f(dset, err)
      call h5pclose_f(plist, err)
      call h5sclose_f(space, err)
    end do
    call h5fflush_f(io%fid, H5F_SCOPE_GLOBAL_F, err)
  end subroutine io_create

  !> Bytes per particle of the output buffers (keep in step with io_init_file and
  !> io_write_frame): at_id, the index of each id. A frame is written a block of
  !> particles at a time (block_ids of them), so its buffers do not grow with n.
  pure real(dp) function io_bytes() result(bytes)
    integer, parameter :: ib = storage_size(1) / 8
    bytes = real(ib, dp)
  end function io_bytes

  !> Write one frame, in input order (particle id), flush, and refresh the sidecar.
  subroutine io_write_frame(io, step, t, ps)
    type(io_file), intent(inout) :: io
    integer, intent(in) :: step
    real(dp), intent(in) :: t
    type(particle_set), intent(in) :: ps
    character(len=16) :: name
    integer(hid_t) :: g
    integer :: err, i, a

    write (name, '(i6.6)') io%nframes
    call h5gcreate_f(io%frames, trim(name), g, err)
    call set_real_attribute(g, 't', t)
    call set_int_attribute(g, 'step', step)

    ! the frame is written in input order: the particle of each id
    do i = 1, ps%n
      io%at_id(ps%id(i)) = i
    end do
    call write_by_id(io, g, 'x', ps%dim, ps%x, ps%dim, [1, 2, 3])
    call write_by_id(io, g, 'v', ps%dim, ps%v, ps%dim, [1, 2, 3])
    if (io%dim == 2) then
      ! padded 3-vectors for viewers; in 2D the plane is (x, z)
      call write_by_id(io, g, 'xyz', 2, ps%x, 3, [1, 0, 2])
      call write_by_id(io, g, 'v3', 2, ps%v, 3, [1, 0, 2])
    else if (io%dim == 1) then
      call write_by_id(io, g, 'xyz', 1, ps%x, 3, [1, 0, 0])
      call write_by_id(io, g, 'v3', 1, ps%v, 3, [1, 0, 0])
    end if
    call write_by_id(io, g, 'rho', 1, ps%rho, 0, [1])
    call write_by_id(io, g, 'p', 1, ps%p, 0, [1])
    call write_by_id(io, g, 'e', 1, ps%e, 0, [1])
    call write_by_id(io, g, 'h', 1, ps%h, 0, [1])
    call write_by_id(io, g, 'm', 1, ps%mass, 0, [1])
    call write_ints_by_id(io, g, 'mat', ps%mat)
    call write_ints_by_id(io, g, 'lit', ps%lit)
    io%has_stress = ps%has_stress
    ! sigma in DESIGN.md's output order xx yy zz xy yz zx (held as xx yy zz xy xz yz)
    if (ps%has_stress) call write_by_id(io, g, 'sigma', 6, ps%sigma, 6, [1, 2, 3, 4, 6, 5])
    if (any(ps%wall /= 0)) call write_ints_by_id(io, g, 'wall', ps%wall)
    ! the active set: 0 asleep (not computed), 1 awake, 2 awake and waking its neighbours
    if (ps%active_set) call write_ints_by_id(io, g, 'wake', ps%wake)
    call write_ints_by_id(io, g, 'id', ps%id)
    call h5gclose_f(g, err)

    io%nframes = io%nframes + 1
    io%frame_t = [io%frame_t, t]
    call io_flush_diagnostics(io)
    if (io%xdmf) call write_xdmf(io)

  end subroutine io_write_frame

  !> The /fault group of a run a guard stopped: which guard, when, and the
  !> offending particles (their ids in input order, positions, materials, and
  !> the offending value of the first).
  subroutine io_write_fault(io, code, guard, step, t, value, ids, xs, mats)
    type(io_file), intent(inout) :: io
    integer, intent(in) :: code, step
    character(len=*), intent(in) :: guard
    real(dp), intent(in) :: t, value, xs(:, :)
    integer(ip), intent(in) :: ids(:), mats(:)
    integer(hid_t) :: g
    integer :: err
    if (io%fid < 0) return
    call h5gcreate_f(io%fid, 'fault', g, err)
    call set_int_attribute(g, 'status', code)
    call set_int_attribute(g, 'step', step)
    call set_real_attribute(g, 't', t)
    call set_real_attribute(g, 'value', value)
    call write_int_1d(g, 'id', ids)
    call write_int_1d(g, 'mat', mats)
    call write_real_2d(g, 'x', xs)
    call h5gclose_f(g, err)
    call io_set_attribute(io, 'fault', guard)
    call io_flush_diagnostics(io)
  end subroutine io_write_fault

  !> Buffer one row of diagnostics (columns as diag_columns).
  subroutine io_add_diagnostics(io, row)
    type(io_file), intent(inout) :: io
    real(dp), intent(in) :: row(ndiag)
    io%nbuf = io%nbuf + 1
    io%diag_buf(:, io%nbuf) = row
    if (io%nbuf == diag_chunk) call io_flush_diagnostics(io)
  end subroutine io_add_diagnostics

  !> Append the buffered rows to /diagnostics and flush the file.
  subroutine io_flush_diagnostics(io)
    type(io_file), intent(inout) :: io
    integer(hid_t) :: dset, fspace, mspace
    integer(hsize_t) :: newsize(1), offset(1), cnt(1)
    integer :: err, c
    real(dp), allocatable :: column(:)
    if (io%fid < 0) return
    if (io%nbuf > 0) then
      allocate (column(io%nbuf))
      cnt = io%nbuf
      offset = io%nrows
      newsize = io%nrows + io%nbuf
      do c = 1, ndiag
        call h5dopen_f(io%diag, trim(diag_columns(c)), dset, err)
        call h5dset_extent_f(dset, newsize, err)
        call h5dget_space_f(dset, fspace, err)
        call h5sselect_hyperslab_f(fspace, H5S_SELECT_SET_F, offset, cnt, err)
        call h5screate_simple_f(1, cnt, mspace, err)
        column = io%diag_buf(c, 1:io%nbuf)
        call h5dwrite_f(dset, H5T_NATIVE_DOUBLE, column, cnt, err, mspace, fspace)
        call h5sclose_f(mspace, err)
        call h5sclose_f(fspace, err)
        call h5dclose_f(dset, err)
      end do
      io%nrows = newsize(1)
      io%nbuf = 0
    end if
    call h5fflush_f(io%fid, H5F_SCOPE_GLOBAL_F, err)
  end subroutine io_flush_diagnostics

  !> A string attribute on the file root.
  subroutine io_set_attribute(io, name, value)
    type(io_file), intent(inout) :: io
    character(len=*), intent(in) :: name, value
    integer(hid_t) :: atype, space, attr
    integer(hsize_t) :: dims(1)
    integer :: err
    logical :: exists_flag
    call h5tcopy_f(H5T_NATIVE_CHARACTER, atype, err)
    call h5tset_size_f(atype, int(max(len(value), 1), size_t), err)
    call h5screate_f(H5S_SCALAR_F, space, err)
    call h5aexists_f(io%fid, name, exists_flag, err)
    if (exists_flag) call h5adelete_f(io%fid, name, err)
    call h5acreate_f(io%fid, name, atype, space, attr, err)
    dims = 1
    if (len(value) > 0) then
      call h5awrite_f(attr, atype, value, dims, err)
    else
      call h5awrite_f(attr, atype, ' ', dims, err)
    end if
    call h5aclose_f(attr, err)
    call h5sclose_f(space, err)
    call h5tclose_f(atype, err)
  end subroutine io_set_attribute

  !> A real attribute on the file root.
  subroutine io_set_real(io, name, value)
    type(io_file), intent(inout) :: io
    character(len=*), intent(in) :: name
    real(dp), intent(in) :: value
    integer :: err
    logical :: exists_flag
    call h5aexists_f(io%fid, name, exists_flag, err)
    if (exists_flag) call h5adelete_f(io%fid, name, err)
    call set_real_attribute(io%fid, name, value)
  end subroutine io_set_real

  subroutine io_close(io)
    type(io_file), intent(inout) :: io
    integer :: err
    if (io%fid < 0) return
    call io_flush_diagnostics(io)
    call h5gclose_f(io%frames, err)
    call h5gclose_f(io%diag, err)
    call h5fclose_f(io%fid, err)
    io%fid = -1
  end subroutine io_close

  ! ------------------------------------------------------------- checkpoints

  !> Write a checkpoint: the whole state a step starts from, so that a restart
  !> continues bitwise as if never stopped. Two slots, /checkpoint/0 and
  !> /checkpoint/1, take turns: the one not holding the newest checkpoint is
  !> marked incomplete, overwritten in place (the file does not grow), then
  !> marked complete with the next sequence number and flushed, so a kill while
  !> writing leaves the previous checkpoint intact. The particle arrays are
  !> stored in the solver's current (cell-sorted) order, with the input id of
  !> each, because the next step's sort starts from that order; the run's
  !> scalars (names, values) become attributes, stored as doubles (counters are
  !> exact below 2**53). With them the slot records how many frames and
  !> diagnostics rows the run had written: a restart drops what came after.
  subroutine io_write_checkpoint(io, ps, names, values, status, message)
    type(io_file), intent(inout) :: io
    type(particle_set), intent(in) :: ps
    character(len=*), intent(in) :: names(:)
    real(dp), intent(in) :: values(:)
    integer, intent(out) :: status
    character(len=*), intent(out) :: message
    integer(hid_t) :: cg, g
    integer :: err, slot, newest, k
    real(dp) :: sequence
    logical :: exists
    status = 0
    message = ''
    if (io%fid < 0) return
    call io_flush_diagnostics(io)
    call h5lexists_f(io%fid, 'checkpoint', exists, err)
    if (exists) then
      call h5gopen_f(io%fid, 'checkpoint', cg, err)
    else
      call h5gcreate_f(io%fid, 'checkpoint', cg, err)
    end if
    if (err /= 0) then
      status = 4
      message = trim(io%path)//': /checkpoint: cannot write the checkpoint group; expected a writable file'
      return
    end if
    call newest_slot(cg, newest, sequence)
    slot = 0
    if (newest == 0) slot = 1
    call h5lexists_f(cg, achar(iachar('0') + slot), exists, err)
    if (exists) then
      call h5gopen_f(cg, achar(iachar('0') + slot), g, err)
    else
      call h5gcreate_f(cg, achar(iachar('0') + slot), g, err)
    end if
    call put_real_attribute(g, 'complete', 0.0_dp)
    call h5fflush_f(io%fid, H5F_SCOPE_GLOBAL_F, err)

    call put_reals(g, 'x', size(ps%x), ps%x)
    call put_reals(g, 'v', size(ps%v), ps%v)
    call put_reals(g, 'rho', ps%n, ps%rho)
    call put_reals(g, 'e', ps%n, ps%e)
    call put_reals(g, 'h', ps%n, ps%h)
    call put_reals(g, 'm', ps%n, ps%mass)
    call put_reals(g, 'dv', size(ps%dv), ps%dv)
    call put_reals(g, 'drho', ps%n, ps%drho)
    call put_reals(g, 'de', ps%n, ps%de)
    call put_reals(g, 'dh', ps%n, ps%dh)
    call put_reals(g, 't_light', ps%n, ps%t_light)
    if (ps%has_stress) then
      call put_reals(g, 'sigma', size(ps%sigma), ps%sigma)
      call put_reals(g, 'dsigma', size(ps%dsigma), ps%dsigma)
    end if
    if (ps%has_igs) then
      call put_reals(g, 'igs', size(ps%igs), ps%igs)
      call put_reals(g, 'digs', size(ps%digs), ps%digs)
    end if
    call put_ints(g, 'mat', ps%n, ps%mat)
    call put_ints(g, 'id', ps%n, ps%id)
    call put_ints(g, 'lit', ps%n, ps%lit)
    call put_ints(g, 'wall', ps%n, ps%wall)
    call put_ints(g, 'crossed', ps%n, ps%crossed)
    if (ps%active_set) then
      call put_ints(g, 'wake', ps%n, ps%wake)
      call put_reals(g, 'lmat', size(ps%lmat), ps%lmat)
      ! the frozen sleepers' p and c are the EOS's of an earlier step (a dummy's its extrapolated stress's)
      call put_reals(g, 'p', ps%n, ps%p)
      call put_reals(g, 'c', ps%n, ps%c)
    end if
    do k = 1, size(names)
      call put_real_attribute(g, trim(names(k)), values(k))
    end do
    call put_real_attribute(g, 'n', real(ps%n, dp))
    call put_real_attribute(g, 'dim', real(ps%dim, dp))
    call put_real_attribute(g, 'has_stress', merge(1.0_dp, 0.0_dp, ps%has_stress))
    call put_real_attribute(g, 'frames', real(io%nframes, dp))
    call put_real_attribute(g, 'diagnostics_rows', real(io%nrows, dp))
    call put_real_attribute(g, 'sequence', sequence + 1.0_dp)
    call h5fflush_f(io%fid, H5F_SCOPE_GLOBAL_F, err)
    call put_real_attribute(g, 'complete', 1.0_dp)
    call h5gclose_f(g, err)
    call h5gclose_f(cg, err)
    call h5fflush_f(io%fid, H5F_SCOPE_GLOBAL_F, err)
    if (err /= 0) then
      status = 4
      message = trim(io%path)//': /checkpoint: the checkpoint could not be flushed to disk; expected a writable file'
    end if
  end subroutine io_write_checkpoint

  !> The deck text stored in a run's output, and whether it holds a complete
  !> checkpoint (its step and time). status 5: not the output of a pysph_f run
  !> or no checkpoint, with the message saying which.
  subroutine io_read_run(path, deck_text, step, t, status, message)
    character(len=*), intent(in) :: path
    character(len=:), allocatable, intent(out) :: deck_text
    real(dp), intent(out) :: step, t
    integer, intent(out) :: status
    character(len=*), intent(out) :: message
    integer(hid_t) :: fid, cg, g
    integer :: err, slot
    real(dp) :: sequence
    logical :: exists, ok
    status = 0
    message = ''
    deck_text = ''
    step = 0.0_dp
    t = 0.0_dp
    inquire (file=path, exist=exists)
    if (.not. exists) then
      status = 5
      message = trim(path)//': no such file; expected the HDF5 output of a pysph_f run to restart'
      return
    end if
    call h5open_f(err)
    call h5eset_auto_f(0, err)
    call h5fopen_f(trim(path), H5F_ACC_RDONLY_F, fid, err)
    if (err /= 0) then
      status = 5
      message = trim(path)//': cannot open it as an HDF5 file; expected the output of a pysph_f run '// &
                '(not one still being written)'
      return
    end if
    call get_string_attribute(fid, 'deck', deck_text, ok)
    if (.not. ok) then
      status = 5
      message = trim(path)//': /: no deck attribute; expected the HDF5 output of a pysph_f run'
      call h5fclose_f(fid, err)
      return
    end if
    slot = -1
    call h5lexists_f(fid, 'checkpoint', exists, err)
    if (exists) then
      call h5gopen_f(fid, 'checkpoint', cg, err)
      call newest_slot(cg, slot, sequence)
      if (slot >= 0) then
        call h5gopen_f(cg, achar(iachar('0') + slot), g, err)
        call get_real_attribute(g, 'step', step, ok)
        call get_real_attribute(g, 't', t, ok)
        call h5gclose_f(g, err)
      end if
      call h5gclose_f(cg, err)
    end if
    call h5fclose_f(fid, err)
    if (slot < 0) then
      status = 5
      message = trim(path)//': /checkpoint: the file holds no complete checkpoint; expected the output of a '// &
                'run with &output checkpoint_every >= 1 (the default) or checkpoint_wall > 0 that passed a '// &
                'checkpoint, or of one stopped by SIGINT or SIGTERM'
    end if
  end subroutine io_read_run

  !> Open a run's output for its restart and read its newest checkpoint into
  !> ps (allocated by the scene fill of the same deck: dim, n, has_stress must
  !> match) and values (by names). Nothing in the file changes until io_resume.
  subroutine io_open_restart(io, path, xdmf, ps, names, values, status, message, optional_from, eos_read)
    type(io_file), intent(inout) :: io
    character(len=*), intent(in) :: path
    logical, intent(in) :: xdmf
    type(particle_set), intent(inout) :: ps
    character(len=*), intent(in) :: names(:)
    real(dp), intent(out) :: values(:)
    integer, intent(out) :: status
    character(len=*), intent(out) :: message
    !> names(optional_from:) may be missing (a checkpoint of an older version): 0 then
    integer, intent(in), optional :: optional_from
    !> the active set's p and c were in the checkpoint (false without the active set)
    logical, intent(out), optional :: eos_read
    logical :: have_eos
    integer(hid_t) :: cg, g
    integer :: err, slot, k
    real(dp) :: sequence, n_ck, dim_ck, stress_ck, frames, rows
    logical :: ok, exists
    status = 5
    values = 0.0_dp
    have_eos = .false.
    if (present(eos_read)) eos_read = .false.
    call io_init_file(io, path, xdmf, ps%dim, ps%n)
    call h5open_f(err)
    call h5eset_auto_f(0, err)
    call h5fopen_f(trim(path), H5F_ACC_RDWR_F, io%fid, err)
    if (err /= 0) then
      message = trim(path)//': cannot open it for writing; expected a writable HDF5 output of a pysph_f run '// &
                '(not one still being written)'
      io%fid = -1
      return
    end if
    call h5gopen_f(io%fid, 'frames', io%frames, err)
    if (err == 0) call h5gopen_f(io%fid, 'diagnostics', io%diag, err)
    slot = -1
    call h5lexists_f(io%fid, 'checkpoint', exists, err)
    if (exists) then
      call h5gopen_f(io%fid, 'checkpoint', cg, err)
      call newest_slot(cg, slot, sequence)
      if (slot < 0) call h5gclose_f(cg, err)
    end if
    if (slot < 0) then
      message = trim(path)//': /checkpoint: the file holds no complete checkpoint; expected the output of a '// &
                'run that passed a checkpoint'
      return
    end if
    call h5gopen_f(cg, achar(iachar('0') + slot), g, err)
    call get_real_attribute(g, 'n', n_ck, ok)
    call get_real_attribute(g, 'dim', dim_ck, ok)
    call get_real_attribute(g, 'has_stress', stress_ck, ok)
    if (nint(n_ck) /= ps%n .or. nint(dim_ck) /= ps%dim .or. (stress_ck /= 0.0_dp .neqv. ps%has_stress)) then
      message = trim(path)//': /checkpoint/'//achar(iachar('0') + slot)//': holds '//itoa(nint(n_ck))// &
                ' particles in '//itoa(nint(dim_ck))//'D, the deck makes '//itoa(ps%n)//' in '// &
                itoa(ps%dim)//'D; expected the deck of this run'
      call h5gclose_f(g, err)
      call h5gclose_f(cg, err)
      return
    end if
    ok = .true.
    call get_reals(g, 'x', size(ps%x), ps%x, ok)
    call get_reals(g, 'v', size(ps%v), ps%v, ok)
    call get_reals(g, 'rho', ps%n, ps%rho, ok)
    call get_reals(g, 'e', ps%n, ps%e, ok)
    call get_reals(g, 'h', ps%n, ps%h, ok)
    call get_reals(g, 'm', ps%n, ps%mass, ok)
    call get_reals(g, 'dv', size(ps%dv), ps%dv, ok)
    call get_reals(g, 'drho', ps%n, ps%drho, ok)
    call get_reals(g, 'de', ps%n, ps%de, ok)
    call get_reals(g, 'dh', ps%n, ps%dh, ok)
    call get_reals(g, 't_light', ps%n, ps%t_light, ok)
    if (ps%has_stress) then
      call get_reals(g, 'sigma', size(ps%sigma), ps%sigma, ok)
      call get_reals(g, 'dsigma', size(ps%dsigma), ps%dsigma, ok)
    end if
    if (ps%has_igs) then
      call get_reals(g, 'igs', size(ps%igs), ps%igs, ok)
      call get_reals(g, 'digs', size(ps%digs), ps%digs, ok)
    end if
    call get_ints(g, 'mat', ps%n, ps%mat, ok)
    call get_ints(g, 'id', ps%n, ps%id, ok)
    ps%order_stamp = ps%order_stamp + 1
    call get_ints(g, 'lit', ps%n, ps%lit, ok)
    call get_ints(g, 'wall', ps%n, ps%wall, ok)
    call get_ints(g, 'crossed', ps%n, ps%crossed, ok)
    if (ps%active_set) then
      call get_ints(g, 'wake', ps%n, ps%wake, ok)
      call get_reals(g, 'lmat', size(ps%lmat), ps%lmat, ok)
      ! p and c: a checkpoint written before they were kept has neither (eos_read false)
      have_eos = ok
      call get_reals(g, 'p', ps%n, ps%p, have_eos)
      call get_reals(g, 'c', ps%n, ps%c, have_eos)
    end if
    if (present(eos_read)) eos_read = have_eos
    do k = 1, size(names)
      if (.not. ok) exit
      call get_real_attribute(g, trim(names(k)), values(k), ok)
      if (.not. ok .and. present(optional_from)) then
        if (k >= optional_from) then
          values(k) = 0.0_dp
          ok = .true.
        end if
      end if
    end do
    if (ok) call get_real_attribute(g, 'frames', frames, ok)
    if (ok) call get_real_attribute(g, 'diagnostics_rows', rows, ok)
    call h5gclose_f(g, err)
    call h5gclose_f(cg, err)
    if (.not. ok) then
      message = trim(path)//': /checkpoint/'//achar(iachar('0') + slot)//': a dataset or attribute is missing '// &
                'or of the wrong size; expected a checkpoint written by this version of pysph_f'
      return
    end if
    io%nframes = nint(frames)
    io%nrows = int(rows, hsize_t)
    io%has_stress = ps%has_stress
    status = 0
    message = ''
  end subroutine io_open_restart

  !> Continue a reopened run's output from its checkpoint: the frames and
  !> diagnostics rows written after it (by the run that was stopped) are
  !> removed, so the restarted run writes them again; a /fault group goes too.
  subroutine io_resume(io)
    type(io_file), intent(inout) :: io
    character(len=16) :: name
    integer(hid_t) :: g, dset
    integer :: err, k, c
    integer(hsize_t) :: newsize(1)
    logical :: exists, ok
    real(dp) :: t
    k = io%nframes
    do
      write (name, '(i6.6)') k
      call h5lexists_f(io%frames, trim(name), exists, err)
      if (.not. exists) exit
      call h5ldelete_f(io%frames, trim(name), err)
      k = k + 1
    end do
    newsize = io%nrows
    do c = 1, ndiag
      call h5dopen_f(io%diag, trim(diag_columns(c)), dset, err)
      if (err /= 0) cycle
      call h5dset_extent_f(dset, newsize, err)
      call h5dclose_f(dset, err)
    end do
    call h5lexists_f(io%fid, 'fault', exists, err)
    if (exists) call h5ldelete_f(io%fid, 'fault', err)
    call h5aexists_f(io%fid, 'fault', exists, err)
    if (exists) call h5adelete_f(io%fid, 'fault', err)
    deallocate (io%frame_t)
    allocate (io%frame_t(io%nframes))
    io%frame_t = 0.0_dp
    do k = 1, io%nframes
      write (name, '(i6.6)') k - 1
      call h5gopen_f(io%frames, trim(name), g, err)
      if (err /= 0) cycle
      call get_real_attribute(g, 't', t, ok)
      if (ok) io%frame_t(k) = t
      call h5gclose_f(g, err)
    end do
    call h5fflush_f(io%fid, H5F_SCOPE_GLOBAL_F, err)
    if (io%xdmf) call write_xdmf(io)
  end subroutine io_resume

  !> The complete slot with the highest sequence number (-1: none) under /checkpoint.
  subroutine newest_slot(cg, slot, sequence)
    integer(hid_t), intent(in) :: cg
    integer, intent(out) :: slot
    real(dp), intent(out) :: sequence
    integer(hid_t) :: g
    integer :: s, err
    logical :: exists, ok
    real(dp) :: complete, seq
    slot = -1
    sequence = 0.0_dp
    do s = 0, 1
      call h5lexists_f(cg, achar(iachar('0') + s), exists, err)
      if (.not. exists) cycle
      call h5gopen_f(cg, achar(iachar('0') + s), g, err)
      if (err /= 0) cycle
      call get_real_attribute(g, 'complete', complete, ok)
      if (ok .and. complete == 1.0_dp) then
        call get_real_attribute(g, 'sequence', seq, ok)
        if (ok .and. seq > sequence) then
          slot = s
          sequence = seq
        end if
      end if
      call h5gclose_f(g, err)
    end do
  end subroutine newest_slot

  !> The buffers and names of an output file, as io_create sets them up.
  subroutine io_init_file(io, path, xdmf, dim, n)
    type(io_file), intent(inout) :: io
    character(len=*), intent(in) :: path
    logical, intent(in) :: xdmf
    integer, intent(in) :: dim, n
    integer :: k
    io%path = path
    io%dim = dim
    io%n = n
    io%xdmf = xdmf
    io%nframes = 0
    io%nbuf = 0
    io%nrows = 0
    k = index(path, '.', back=.true.)
    if (k > index(path, '/', back=.true.)) then
      io%xdmf_path = path(1:k - 1)//'.xmf'
    else
      io%xdmf_path = trim(path)//'.xmf'
    end if
    if (allocated(io%frame_t)) deallocate (io%frame_t)
    allocate (io%frame_t(0))
    if (allocated(io%at_id)) deallocate (io%at_id, io%rblock, io%iblock)
    allocate (io%at_id(n), io%rblock(6 * max(1, min(n, block_ids))), io%iblock(max(1, min(n, block_ids))))
  end subroutine io_init_file

  ! ------------------------------------------------------------- low level

  !> A real attribute, created or overwritten in place.
  subroutine put_real_attribute(loc, name, value)
    integer(hid_t), intent(in) :: loc
    character(len=*), intent(in) :: name
    real(dp), intent(in) :: value
    integer(hid_t) :: attr
    integer(hsize_t) :: dims(1)
    integer :: err
    logical :: exists
    call h5aexists_f(loc, name, exists, err)
    if (.not. exists) then
      call set_real_attribute(loc, name, value)
      return
    end if
    dims = 1
    call h5aopen_f(loc, name, attr, err)
    call h5awrite_f(attr, H5T_NATIVE_DOUBLE, value, dims, err)
    call h5aclose_f(attr, err)
  end subroutine put_real_attribute

  subroutine get_real_attribute(loc, name, value, ok)
    integer(hid_t), intent(in) :: loc
    character(len=*), intent(in) :: name
    real(dp), intent(out) :: value
    logical, intent(out) :: ok
    integer(hid_t) :: attr
    integer(hsize_t) :: dims(1)
    integer :: err
    value = 0.0_dp
    call h5aexists_f(loc, name, ok, err)
    if (.not. ok .or. err /= 0) then
      ok = .false.
      return
    end if
    dims = 1
    call h5aopen_f(loc, name, attr, err)
    call h5aread_f(attr, H5T_NATIVE_DOUBLE, value, dims, err)
    call h5aclose_f(attr, err)
    ok = err == 0
  end subroutine get_real_attribute

  !> A fixed-length string attribute (as io_set_attribute writes them), whatever its length.
  subroutine get_string_attribute(loc, name, value, ok)
    integer(hid_t), intent(in) :: loc
    character(len=*), intent(in) :: name
    character(len=:), allocatable, intent(out) :: value
    logical, intent(out) :: ok
    integer(hid_t) :: attr, atype
    integer(size_t) :: nchar
    integer(hsize_t) :: dims(1)
    integer :: err, tclass
    value = ''
    call h5aexists_f(loc, name, ok, err)
    if (.not. ok .or. err /= 0) then
      ok = .false.
      return
    end if
    call h5aopen_f(loc, name, attr, err)
    call h5aget_type_f(attr, atype, err)
    call h5tget_class_f(atype, tclass, err)
    ok = tclass == H5T_STRING_F
    if (ok) then
      call h5tget_size_f(atype, nchar, err)
      deallocate (value)
      allocate (character(len=nchar) :: value)
      dims = 1
      call h5aread_f(attr, atype, value, dims, err)
      ok = err == 0
    end if
    call h5tclose_f(atype, err)
    call h5aclose_f(attr, err)
  end subroutine get_string_attribute

  !> A 1D double dataset of m values, created or overwritten in place.
  subroutine put_reals(loc, name, m, q)
    integer(hid_t), intent(in) :: loc
    character(len=*), intent(in) :: name
    integer, intent(in) :: m
    real(dp), intent(in) :: q(m)
    integer(hid_t) :: dset
    integer(hsize_t) :: dims(1)
    integer :: err
    logical :: exists
    dims = m
    exists = reusable_dataset(loc, name, m)
    if (.not. exists) then
      call write_real_1d(loc, name, q)
      return
    end if
    call h5dopen_f(loc, name, dset, err)
    call h5dwrite_f(dset, H5T_NATIVE_DOUBLE, q, dims, err)
    call h5dclose_f(dset, err)
  end subroutine put_reals

  !> True when loc has a dataset name of m values to overwrite in place; one of
  !> another size is deleted (false).
  logical function reusable_dataset(loc, name, m) result(exists)
    integer(hid_t), intent(in) :: loc
    character(len=*), intent(in) :: name
    integer, intent(in) :: m
    integer :: err
    call h5lexists_f(loc, name, exists, err)
    if (exists) then
      if (dataset_size(loc, name) /= m) then
        call h5ldelete_f(loc, name, err)
        exists = .false.
      end if
    end if
  end function reusable_dataset

  subroutine put_ints(loc, name, m, q)
    integer(hid_t), intent(in) :: loc
    character(len=*), intent(in) :: name
    integer, intent(in) :: m
    integer(ip), intent(in) :: q(m)
    integer(hid_t) :: dset
    integer(hsize_t) :: dims(1)
    integer :: err
    logical :: exists
    dims = m
    exists = reusable_dataset(loc, name, m)
    if (.not. exists) then
      call write_int_1d(loc, name, q)
      return
    end if
    call h5dopen_f(loc, name, dset, err)
    call h5dwrite_f(dset, H5T_NATIVE_INTEGER, q, dims, err)
    call h5dclose_f(dset, err)
  end subroutine put_ints

  !> Read m doubles of a 1D dataset; ok stays false once anything is missing or of another size.
  subroutine get_reals(loc, name, m, q, ok)
    integer(hid_t), intent(in) :: loc
    character(len=*), intent(in) :: name
    integer, intent(in) :: m
    real(dp), intent(inout) :: q(m)
    logical, intent(inout) :: ok
    integer(hid_t) :: dset
    integer(hsize_t) :: dims(1)
    integer :: err
    if (.not. ok) return
    if (dataset_size(loc, name) /= m) then
      ok = .false.
      return
    end if
    dims = m
    call h5dopen_f(loc, name, dset, err)
    call h5dread_f(dset, H5T_NATIVE_DOUBLE, q, dims, err)
    call h5dclose_f(dset, err)
    ok = err == 0
  end subroutine get_reals

  subroutine get_ints(loc, name, m, q, ok)
    integer(hid_t), intent(in) :: loc
    character(len=*), intent(in) :: name
    integer, intent(in) :: m
    integer(ip), intent(inout) :: q(m)
    logical, intent(inout) :: ok
    integer(hid_t) :: dset
    integer(hsize_t) :: dims(1)
    integer :: err
    if (.not. ok) return
    if (dataset_size(loc, name) /= m) then
      ok = .false.
      return
    end if
    dims = m
    call h5dopen_f(loc, name, dset, err)
    call h5dread_f(dset, H5T_NATIVE_INTEGER, q, dims, err)
    call h5dclose_f(dset, err)
    ok = err == 0
  end subroutine get_ints

  !> Elements of a dataset (-1: none by that name).
  integer function dataset_size(loc, name) result(m)
    integer(hid_t), intent(in) :: loc
    character(len=*), intent(in) :: name
    integer(hid_t) :: dset, space
    integer(hssize_t) :: npoints
    integer :: err
    logical :: exists
    m = -1
    call h5lexists_f(loc, name, exists, err)
    if (.not. exists) return
    call h5dopen_f(loc, name, dset, err)
    if (err /= 0) return
    call h5dget_space_f(dset, space, err)
    call h5sget_simple_extent_npoints_f(space, npoints, err)
    m = int(npoints)
    call h5sclose_f(space, err)
    call h5dclose_f(dset, err)
  end function dataset_size

  subroutine set_real_attribute(loc, name, value)
    integer(hid_t), intent(in) :: loc
    character(len=*), intent(in) :: name
    real(dp), intent(in) :: value
    integer(hid_t) :: space, attr
    integer(hsize_t) :: dims(1)
    integer :: err
    dims = 1
    call h5screate_f(H5S_SCALAR_F, space, err)
    call h5acreate_f(loc, name, H5T_NATIVE_DOUBLE, space, attr, err)
    call h5awrite_f(attr, H5T_NATIVE_DOUBLE, value, dims, err)
    call h5aclose_f(attr, err)
    call h5sclose_f(space, err)
  end subroutine set_real_attribute

  subroutine set_int_attribute(loc, name, value)
    integer(hid_t), intent(in) :: loc
    character(len=*), intent(in) :: name
    integer, intent(in) :: value
    integer(hid_t) :: space, attr
    integer(hsize_t) :: dims(1)
    integer :: err
    dims = 1
    call h5screate_f(H5S_SCALAR_F, space, err)
    call h5acreate_f(loc, name, H5T_NATIVE_INTEGER, space, attr, err)
    call h5awrite_f(attr, H5T_NATIVE_INTEGER, value, dims, err)
    call h5aclose_f(attr, err)
    call h5sclose_f(space, err)
  end subroutine set_int_attribute

  !> A frame's dataset in input order, block_ids particles at a time: component c of
  !> the particle of id k is q(comps(c), at_id(k)), 0 where comps(c) is 0. nout = 0:
  !> a scalar (rank 1, n values); else nout components (rank 2, nout x n).
  subroutine write_by_id(io, loc, name, nsrc, q, nout, comps)
    type(io_file), intent(inout) :: io
    integer(hid_t), intent(in) :: loc
    character(len=*), intent(in) :: name
    integer, intent(in) :: nsrc, nout, comps(:)
    real(dp), intent(in) :: q(nsrc, *)
    integer(hid_t) :: fspace, mspace, dset
    integer(hsize_t) :: dims(2), offset(2), count(2)
    integer :: err, rank, nc, k0, nb, k, c, j
    rank = merge(1, 2, nout == 0)
    nc = max(nout, 1)
    if (rank == 1) then
      dims(1) = io%n
    else
      dims = [integer(hsize_t) :: nc, io%n]
    end if
    call h5screate_simple_f(rank, dims(1:rank), fspace, err)
    call h5dcreate_f(loc, name, H5T_NATIVE_DOUBLE, fspace, dset, err)
    do k0 = 1, io%n, block_ids
      nb = min(block_ids, io%n - k0 + 1)
      do k = 1, nb
        j = io%at_id(k0 + k - 1)
        do c = 1, nc
          io%rblock((k - 1) * nc + c) = 0.0_dp
          if (comps(c) > 0) io%rblock((k - 1) * nc + c) = q(comps(c), j)
        end do
      end do
      if (rank == 1) then
        offset(1) = k0 - 1
        count(1) = nb
      else
        offset = [integer(hsize_t) :: 0, k0 - 1]
        count = [integer(hsize_t) :: nc, nb]
      end if
      call h5sselect_hyperslab_f(fspace, H5S_SELECT_SET_F, offset(1:rank), count(1:rank), err)
      call h5screate_simple_f(rank, count(1:rank), mspace, err)
      call h5dwrite_f(dset, H5T_NATIVE_DOUBLE, io%rblock(1:nc * nb), count(1:rank), err, mspace, fspace)
      call h5sclose_f(mspace, err)
    end do
    call h5dclose_f(dset, err)
    call h5sclose_f(fspace, err)
  end subroutine write_by_id

  !> An integer dataset of a frame in input order (see write_by_id): q(at_id(k)).
  subroutine write_ints_by_id(io, loc, name, q)
    type(io_file), intent(inout) :: io
    integer(hid_t), intent(in) :: loc
    character(len=*), intent(in) :: name
    integer(ip), intent(in) :: q(*)
    integer(hid_t) :: fspace, mspace, dset
    integer(hsize_t) :: dims(1), offset(1), count(1)
    integer :: err, k0, nb, k
    dims(1) = io%n
    call h5screate_simple_f(1, dims, fspace, err)
    call h5dcreate_f(loc, name, H5T_NATIVE_INTEGER, fspace, dset, err)
    do k0 = 1, io%n, block_ids
      nb = min(block_ids, io%n - k0 + 1)
      do k = 1, nb
        io%iblock(k) = q(io%at_id(k0 + k - 1))
      end do
      offset(1) = k0 - 1
      count(1) = nb
      call h5sselect_hyperslab_f(fspace, H5S_SELECT_SET_F, offset, count, err)
      call h5screate_simple_f(1, count, mspace, err)
      call h5dwrite_f(dset, H5T_NATIVE_INTEGER, io%iblock(1:nb), count, err, mspace, fspace)
      call h5sclose_f(mspace, err)
    end do
    call h5dclose_f(dset, err)
    call h5sclose_f(fspace, err)
  end subroutine write_ints_by_id

  subroutine write_real_1d(loc, name, q)
    integer(hid_t), intent(in) :: loc
    character(len=*), intent(in) :: name
    real(dp), intent(in) :: q(:)
    integer(hid_t) :: space, dset
    integer(hsize_t) :: dims(1)
    integer :: err
    dims = size(q)
    call h5screate_simple_f(1, dims, space, err)
    call h5dcreate_f(loc, name, H5T_NATIVE_DOUBLE, space, dset, err)
    call h5dwrite_f(dset, H5T_NATIVE_DOUBLE, q, dims, err)
    call h5dclose_f(dset, err)
    call h5sclose_f(space, err)
  end subroutine write_real_1d

  subroutine write_real_2d(loc, name, q)
    integer(hid_t), intent(in) :: loc
    character(len=*), intent(in) :: name
    real(dp), intent(in) :: q(:, :)
    integer(hid_t) :: space, dset
    integer(hsize_t) :: dims(2)
    integer :: err
    dims = shape(q, kind=hsize_t)
    call h5screate_simple_f(2, dims, space, err)
    call h5dcreate_f(loc, name, H5T_NATIVE_DOUBLE, space, dset, err)
    call h5dwrite_f(dset, H5T_NATIVE_DOUBLE, q, dims, err)
    call h5dclose_f(dset, err)
    call h5sclose_f(space, err)
  end subroutine write_real_2d

  subroutine write_int_1d(loc, name, q)
    integer(hid_t), intent(in) :: loc
    character(len=*), intent(in) :: name
    integer, intent(in) :: q(:)
    integer(hid_t) :: space, dset
    integer(hsize_t) :: dims(1)
    integer :: err
    dims = size(q)
    call h5screate_simple_f(1, dims, space, err)
    call h5dcreate_f(loc, name, H5T_NATIVE_INTEGER, space, dset, err)
    call h5dwrite_f(dset, H5T_NATIVE_INTEGER, q, dims, err)
    call h5dclose_f(dset, err)
    call h5sclose_f(space, err)
  end subroutine write_int_1d

  !> The XDMF time series: one Polyvertex grid per frame, pointing into the HDF5 file.
  subroutine write_xdmf(io)
    type(io_file), intent(in) :: io
    integer :: u, f, ios, k
    character(len=16) :: name
    character(len=32) :: nstr
    character(len=512) :: h5name
    character(len=:), allocatable :: pos, vel

    k = index(io%path, '/', back=.true.)
    h5name = io%path(k + 1:)
    write (nstr, '(i0)') io%n
    if (io%dim == 3) then
      pos = 'x'
      vel = 'v'
    else
      pos = 'xyz'
      vel = 'v3'
    end if
    open (newunit=u, file=trim(io%xdmf_path), status='replace', action='write', iostat=ios)
    if (ios /= 0) return
    write (u, '(a)') '<?xml version="1.0" ?>'
    write (u, '(a)') '<Xdmf Version="3.0">'
    write (u, '(a)') '  <Domain>'
    write (u, '(a)') '    <Grid Name="particles" GridType="Collection" CollectionType="Temporal">'
    do f = 1, io%nframes
      write (name, '(i6.6)') f - 1
      write (u, '(a)') '      <Grid Name="frame'//trim(name)//'" GridType="Uniform">'
      write (u, '(a,es24.16,a)') '        <Time Value="', io%frame_t(f), '"/>'
      write (u, '(a)') '        <Topology TopologyType="Polyvertex" NumberOfElements="'//trim(nstr)// &
        '" NodesPerElement="1">'
      write (u, '(a)') '          <DataItem Dimensions="'//trim(nstr)//' 1" NumberType="Int" Format="HDF">'// &
        trim(h5name)//':/connectivity</DataItem>'
      write (u, '(a)') '        </Topology>'
      write (u, '(a)') '        <Geometry GeometryType="XYZ">'
      write (u, '(a)') '          <DataItem Dimensions="'//trim(nstr)//' 3" NumberType="Float" Precision="8" '// &
        'Format="HDF">'//trim(h5name)//':/frames/'//trim(name)//'/'//pos//'</DataItem>'
      write (u, '(a)') '        </Geometry>'
      call attribute('v', 'Vector', ' 3', vel)
      call attribute('rho', 'Scalar', '', 'rho')
      call attribute('p', 'Scalar', '', 'p')
      call attribute('e', 'Scalar', '', 'e')
      call attribute('h', 'Scalar', '', 'h')
      ! components in the output's Voigt order (xx yy zz xy yz zx), not XDMF's Tensor6 order
      if (io%has_stress) call attribute('sigma', 'Matrix', ' 6', 'sigma')
      write (u, '(a)') '        <Attribute Name="mat" AttributeType="Scalar" Center="Node">'
      write (u, '(a)') '          <DataItem Dimensions="'//trim(nstr)//'" NumberType="Int" Format="HDF">'// &
        trim(h5name)//':/frames/'//trim(name)//'/mat</DataItem>'
      write (u, '(a)') '        </Attribute>'
      write (u, '(a)') '      </Grid>'
    end do
    write (u, '(a)') '    </Grid>'
    write (u, '(a)') '  </Domain>'
    write (u, '(a)') '</Xdmf>'
    close (u)
  contains
    subroutine attribute(aname, atype, extra, dset)
      character(len=*), intent(in) :: aname, atype, extra, dset
      write (u, '(a)') '        <Attribute Name="'//aname//'" AttributeType="'//atype//'" Center="Node">'
      write (u, '(a)') '          <DataItem Dimensions="'//trim(nstr)//extra//'" NumberType="Float" '// &
        'Precision="8" Format="HDF">'//trim(h5name)//':/frames/'//trim(name)//'/'//dset//'</DataItem>'
      write (u, '(a)') '        </Attribute>'
    end subroutine attribute
  end subroutine write_xdmf

end module sph_io
