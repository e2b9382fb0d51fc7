!> The one simulation that the Python extension drives (pysph_f._core holds no
!> derived types; its routines forward to this instance).
module sph_session
  use sph_simulation, only: simulation
  implicit none
  private
  public :: active, active_open

  type(simulation), allocatable, save :: active
  logical, save :: active_open = .false.
end module sph_session
