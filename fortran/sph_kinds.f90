!> Central precision and integer kinds for the whole solver.
!> The C-interoperable kinds double as the kinds of the f2py wrapper layer.
module sph_kinds
  use, intrinsic :: iso_c_binding, only: c_double, c_int, c_int64_t
  implicit none
  private
  public :: dp, ip, i8, pi, tiny_dp, huge_dp

  integer, parameter :: dp = c_double      !< working real kind
  integer, parameter :: ip = c_int         !< particle and neighbour indices
  integer, parameter :: i8 = c_int64_t     !< counters that may pass 2**31
  real(dp), parameter :: pi = 3.14159265358979323846264338327950288_dp
  real(dp), parameter :: tiny_dp = tiny(1.0_dp)
  real(dp), parameter :: huge_dp = huge(1.0_dp)
end module sph_kinds
