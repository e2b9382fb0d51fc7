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
  implicit none
  private
  public :: io_file, io_create, io_write_frame, io_add_diagnostics, io_flush_diagnostics, io_close
  public :: io_set_attribute, io_set_real, diag_columns, ndiag, io_write_fault, io_bytes

  integer, parameter :: ndiag = 27
  character(len=16), parameter :: diag_columns(ndiag) = [character(len=16) :: &
    'step', 't', 'dt', 'kinetic', 'internal', 'potential', 'chemical', 'wall_work', 'total', &
    'energy_error', 'max_pressure', 'momentum_x', 'momentum_y', 'momentum_z', 'pressure_floor', &
    'sound_floor', 'lit', 'kgc_fallback', 'wall_time', 'damping_work', 'wall_crossed', 'wall_depth', &
    'return_mapped', 'stress_floored', 'density_floored', 'substepped', 'max_substeps']
  integer, parameter :: diag_chunk = 512

  type :: io_file
    integer(hid_t) :: fid = -1
    integer(hid_t) :: frames = -1, diag = -1
    character(len=512) :: path = '', xdmf_path = ''
    logical :: xdmf = .true.
    logical :: has_stress = .false.
    integer :: dim = 0, n = 0
    integer :: nframes = 0
    real(dp), allocatable :: frame_t(:)
    real(dp), allocatable :: rbuf(:), rbuf3(:, :)
    integer, allocatable :: ibuf(:)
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
    integer :: err, c, k
    integer(hid_t) :: space, dset, plist
    integer(hsize_t) :: dims(1), maxdims(1), chunk(1)
    integer, allocatable :: conn(:)

    status = 0
    message = ''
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
    if (allocated(io%rbuf)) deallocate (io%rbuf, io%ibuf, io%rbuf3)
    allocate (io%rbuf(n), io%ibuf(n), io%rbuf3(3, n))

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

  !> Bytes per particle of the output buffers (keep in step with io_create and
  !> io_write_frame): rbuf, ibuf, rbuf3, and write_vector's dim-vector buffer.
  pure real(dp) function io_bytes(dim) result(bytes)
    integer, intent(in) :: dim
    integer, parameter :: rb = storage_size(1.0_dp) / 8, ib = storage_size(1) / 8
    bytes = real(rb * (1 + 3 + dim) + ib, dp)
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

    call write_vector('x', ps%x)
    call write_vector('v', ps%v)
    if (io%dim < 3) then
      ! padded 3-vectors for viewers; in 2D the plane is (x, z)
      call write_padded('xyz', ps%x)
      call write_padded('v3', ps%v)
    end if
    call write_scalar('rho', ps%rho)
    call write_scalar('p', ps%p)
    call write_scalar('e', ps%e)
    call write_scalar('h', ps%h)
    call write_scalar('m', ps%mass)
    do i = 1, ps%n
      io%ibuf(ps%id(i)) = ps%mat(i)
    end do
    call write_int_1d(g, 'mat', io%ibuf)
    do i = 1, ps%n
      io%ibuf(ps%id(i)) = ps%lit(i)
    end do
    call write_int_1d(g, 'lit', io%ibuf)
    io%has_stress = ps%has_stress
    if (ps%has_stress) then
      call write_stress()
    end if
    if (any(ps%wall /= 0)) then
      do i = 1, ps%n
        io%ibuf(ps%id(i)) = ps%wall(i)
      end do
      call write_int_1d(g, 'wall', io%ibuf)
    end if
    io%ibuf = [(i, i = 1, ps%n)]
    call write_int_1d(g, 'id', io%ibuf)
    call h5gclose_f(g, err)

    io%nframes = io%nframes + 1
    io%frame_t = [io%frame_t, t]
    call io_flush_diagnostics(io)
    if (io%xdmf) call write_xdmf(io)

  contains

    subroutine write_scalar(dname, q)
      character(len=*), intent(in) :: dname
      real(dp), intent(in) :: q(:)
      integer :: j
      do j = 1, ps%n
        io%rbuf(ps%id(j)) = q(j)
      end do
      call write_real_1d(g, dname, io%rbuf)
    end subroutine write_scalar

    subroutine write_vector(dname, q)
      character(len=*), intent(in) :: dname
      real(dp), intent(in) :: q(:, :)
      real(dp), allocatable :: buf(:, :)
      integer :: j
      allocate (buf(size(q, 1), ps%n))
      do j = 1, ps%n
        buf(:, ps%id(j)) = q(:, j)
      end do
      call write_real_2d(g, dname, buf)
    end subroutine write_vector

    !> sigma in DESIGN.md's output order xx yy zz xy yz zx (held as xx yy zz xy xz yz).
    subroutine write_stress()
      real(dp), allocatable :: buf(:, :)
      integer :: j
      allocate (buf(6, ps%n))
      do j = 1, ps%n
        buf(:, ps%id(j)) = ps%sigma([1, 2, 3, 4, 6, 5], j)
      end do
      call write_real_2d(g, 'sigma', buf)
    end subroutine write_stress

    subroutine write_padded(dname, q)
      character(len=*), intent(in) :: dname
      real(dp), intent(in) :: q(:, :)
      integer :: j
      io%rbuf3 = 0.0_dp
      do j = 1, ps%n
        if (io%dim == 1) then
          io%rbuf3(1, ps%id(j)) = q(1, j)
        else
          io%rbuf3(1, ps%id(j)) = q(1, j)
          io%rbuf3(3, ps%id(j)) = q(2, j)
        end if
      end do
      call write_real_2d(g, dname, io%rbuf3)
    end subroutine write_padded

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

  ! ------------------------------------------------------------- low level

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
