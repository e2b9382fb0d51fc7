!> The memory a run will need, estimated before it starts, and the memory the
!> machine has available.
!>
!> The estimate adds, per particle, the arrays of the particle set, the peak of
!> the neighbour search (its list for the neighbours a lattice of the region's
!> h/dx holds, with its slack) and the output buffers (a frame's index map), each counted
!> by a function next to the code that allocates them. The program itself (code,
!> libraries, HDF5) comes on top, some 15 MB for sphf.
module sph_memory
  use sph_kinds, only: dp
  use sph_particles, only: particles_bytes
  use sph_neighbours, only: neighbours_bytes, expected_neighbours
  use sph_io, only: io_bytes
  implicit none
  private
  public :: bytes_per_particle, available_memory

contains

  !> Peak bytes per particle of a run in dim dimensions whose particles have
  !> h = h_over_dx times their spacing.
  pure real(dp) function bytes_per_particle(dim, h_over_dx) result(bytes)
    integer, intent(in) :: dim
    real(dp), intent(in) :: h_over_dx
    real(dp) :: per_cell
    per_cell = (2.0_dp * h_over_dx)**dim     ! cells of 2 h
    bytes = particles_bytes(dim) + neighbours_bytes(expected_neighbours(dim, h_over_dx), per_cell) + io_bytes()
  end function bytes_per_particle

  !> The memory available for a new run in bytes: MemAvailable of
  !> /proc/meminfo (Linux); -1 where it cannot be read.
  function available_memory() result(bytes)
    real(dp) :: bytes
    integer :: u, ios, i
    character(len=256) :: line
    real(dp) :: kib
    bytes = -1.0_dp
    open (newunit=u, file='/proc/meminfo', status='old', action='read', iostat=ios)
    if (ios /= 0) return
    do
      read (u, '(a)', iostat=ios) line
      if (ios /= 0) exit
      if (line(1:13) == 'MemAvailable:') then
        ! the digits by hand: no internal read that could fail and leave its state behind
        kib = 0.0_dp
        do i = 14, len_trim(line)
          if (line(i:i) >= '0' .and. line(i:i) <= '9') then
            kib = 10.0_dp * kib + real(iachar(line(i:i)) - iachar('0'), dp)
          else if (kib > 0.0_dp) then
            exit
          end if
        end do
        if (kib > 0.0_dp) bytes = 1024.0_dp * kib
        exit
      end if
    end do
    close (u)
  end function available_memory

end module sph_memory
