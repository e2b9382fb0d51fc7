!> The particle state as a structure of arrays.
!>
!> Between steps v, rho, e, h hold the leapfrog half-step values (n+1/2) and x
!> the integer-step position (n+1); inside a step they are predicted to time n.
module sph_particles
  use sph_kinds, only: dp, ip
  implicit none
  private
  public :: particle_set, particles_allocate, particles_allocate_igs, particles_permute, particles_bytes

  type :: particle_set
    integer :: dim = 0
    integer :: n = 0
    !> changes whenever the particles change places (particles_permute, a restart's read):
    !> what maps ids to indices is made again only then
    integer :: order_stamp = 0
    logical :: has_stress = .false.                  !< any soil: sigma is carried (else it stays 0)
    logical :: active_set = .false.                  !< the active set: a sleeping particle keeps its KGC matrix,
                                                     !< so lmat moves with the particles (and wake and lmat are
                                                     !< part of a checkpoint)
    real(dp), allocatable :: x(:, :), v(:, :)
    real(dp), allocatable :: rho(:), e(:), h(:), mass(:)
    real(dp), allocatable :: p(:), c(:)              !< from the EOS at time n
    integer(ip), allocatable :: mat(:), id(:)        !< material index; input order
    real(dp), allocatable :: dv(:, :), drho(:), de(:), dh(:)   !< rates at time n
    real(dp), allocatable :: v_half(:, :), rho_half(:), e_half(:), h_half(:)
    real(dp), allocatable :: phimax(:)               !< max |phi_ij| of the viscosity, for the CFL
    real(dp), allocatable :: log_k(:)                !< ln of the density ratio over the support
    real(dp), allocatable :: lmat(:, :, :)           !< kernel gradient correction L_i (dim, dim, n)
    real(dp), allocatable :: t_light(:)              !< programmed-burn lighting time (huge: never)
    real(dp), allocatable :: burn(:)                 !< burn fraction scaling the products' pressure
    integer(ip), allocatable :: lit(:)               !< 1 once the explosive particle has lit
    real(dp), allocatable :: sigma(:, :)             !< soil stress, Voigt (xx yy zz xy xz yz) on 3D axes; 0 else
    real(dp), allocatable :: dsigma(:, :), sigma_half(:, :)
    !> hypoplastic intergranular strain delta (Voigt, tensor components) at time n and its rate;
    !> allocated (6, n) only with has_igs
    logical :: has_igs = .false.
    real(dp), allocatable :: igs(:, :), digs(:, :)
    integer(ip), allocatable :: wall(:)              !< region index of a dummy (wall) particle, 0 for a real one,
                                                     !< negative once its wall is removed
    integer(ip), allocatable :: crossed(:)           !< 1 once a real particle has been found inside a wall
    integer(ip), allocatable :: image_src(:)         !< an image (sph_symmetry): the id of its source, else 0
    integer(ip), allocatable :: image_flip(:)        !< an image: bit a-1 set when axis a is mirrored
    integer(ip), allocatable :: wake(:)              !< the active set: 0 asleep (not computed), 1 awake,
                                                     !< 2 awake and waking the soil within its support
    !> the active set: asleep since before the previous step, so that its state, p and c are
    !> those of the step before and the per-particle updates leave it as it is (set each step, not moved)
    logical, allocatable :: frozen(:)
    real(dp), allocatable :: wall_power(:)           !< power of the wall forces on each particle (scratch)
    real(dp), allocatable :: work(:)                 !< scratch for permutations
    integer(ip), allocatable :: iwork(:)
  end type particle_set

contains

  subroutine particles_allocate(ps, dim, n)
    type(particle_set), intent(inout) :: ps
    integer, intent(in) :: dim, n
    ps%dim = dim
    ps%n = n
    allocate (ps%x(dim, n), ps%v(dim, n), source=0.0_dp)
    allocate (ps%rho(n), ps%e(n), ps%h(n), ps%mass(n), ps%p(n), ps%c(n), source=0.0_dp)
    allocate (ps%mat(n), ps%id(n), source=0_ip)
    allocate (ps%dv(dim, n), ps%drho(n), ps%de(n), ps%dh(n), source=0.0_dp)
    allocate (ps%v_half(dim, n), ps%rho_half(n), ps%e_half(n), ps%h_half(n), source=0.0_dp)
    allocate (ps%phimax(n), ps%work(n), source=0.0_dp)
    allocate (ps%t_light(n), source=huge(1.0_dp))
    allocate (ps%log_k(n), source=0.0_dp)
    allocate (ps%lmat(dim, dim, n), source=0.0_dp)
    allocate (ps%burn(n), source=1.0_dp)
    allocate (ps%lit(n), source=0_ip)
    allocate (ps%sigma(6, n), ps%dsigma(6, n), ps%sigma_half(6, n), source=0.0_dp)
    allocate (ps%wall(n), ps%crossed(n), ps%image_src(n), ps%image_flip(n), source=0_ip)
    allocate (ps%wake(n), source=1_ip)
    allocate (ps%frozen(n), source=.false.)
    allocate (ps%wall_power(n), source=0.0_dp)
    allocate (ps%iwork(n), source=0_ip)
  end subroutine particles_allocate

  !> The intergranular strain and its rate, zero, for a deck with a hypoplastic
  !> material that uses it.
  subroutine particles_allocate_igs(ps)
    type(particle_set), intent(inout) :: ps
    ps%has_igs = .true.
    allocate (ps%igs(6, ps%n), ps%digs(6, ps%n), source=0.0_dp)
  end subroutine particles_allocate_igs

  !> Bytes per particle of the arrays particles_allocate allocates (keep the two
  !> in step): 4 dim-vectors, 17 scalars and the dim x dim KGC matrix of reals,
  !> and 10 integer-sized arrays (9 integers and the logical frozen).
  pure real(dp) function particles_bytes(dim) result(bytes)
    integer, intent(in) :: dim
    integer, parameter :: real_bytes = storage_size(1.0_dp) / 8, int_bytes = storage_size(1_ip) / 8
    bytes = real(real_bytes * (4 * dim + 17 + dim * dim) + int_bytes * 10, dp)
  end function particles_bytes

  !> Reorder the persistent state by perm (new index -> old index).
  !> phimax and the half-step scratch are recomputed each step and not moved; so are p and c,
  !> except with the active set, whose frozen sleepers keep theirs (as they keep lmat).
  !> Only the range where perm is not the identity is touched: where most of the
  !> particles keep their cells (the active set's sleeping soil) that is a part.
  subroutine particles_permute(ps, perm, nthreads)
    type(particle_set), intent(inout) :: ps
    integer(ip), intent(in) :: perm(:)
    integer, intent(in), optional :: nthreads   !< threads for the copies (default 1)
    integer :: a, b, i, lo, hi, nt
    nt = 1
    if (present(nthreads)) nt = max(nthreads, 1)
    lo = 1
    do while (lo <= ps%n)
      if (perm(lo) /= lo) exit
      lo = lo + 1
    end do
    if (lo > ps%n) return
    ps%order_stamp = ps%order_stamp + 1
    hi = ps%n
    do while (perm(hi) == hi)
      hi = hi - 1
    end do
    call permute_rows(ps%x)
    call permute_rows(ps%v)
    call permute_rows(ps%dv)
    if (ps%has_stress) then
      call permute_rows(ps%sigma)
      call permute_rows(ps%dsigma)
    end if
    if (ps%has_igs) then
      call permute_rows(ps%igs)
      call permute_rows(ps%digs)
    end if
    call permute_real(ps%rho)
    call permute_real(ps%e)
    call permute_real(ps%h)
    call permute_real(ps%mass)
    call permute_real(ps%drho)
    call permute_real(ps%de)
    call permute_real(ps%dh)
    call permute_real(ps%t_light)
    if (ps%active_set) then
      call permute_real(ps%p)
      call permute_real(ps%c)
      do a = 1, ps%dim
        do b = 1, ps%dim
          !$omp parallel do num_threads(nt) schedule(static)
          do i = lo, hi
            ps%work(i) = ps%lmat(b, a, perm(i))
          end do
          !$omp end parallel do
          !$omp parallel do num_threads(nt) schedule(static)
          do i = lo, hi
            ps%lmat(b, a, i) = ps%work(i)
          end do
          !$omp end parallel do
        end do
      end do
    end if
    call permute_int(ps%mat)
    call permute_int(ps%id)
    call permute_int(ps%lit)
    call permute_int(ps%wall)
    call permute_int(ps%crossed)
    call permute_int(ps%image_src)
    call permute_int(ps%image_flip)
    call permute_int(ps%wake)
  contains
    subroutine permute_real(arr)
      real(dp), intent(inout) :: arr(:)
      integer :: i
      !$omp parallel do num_threads(nt) schedule(static)
      do i = lo, hi
        ps%work(i) = arr(perm(i))
      end do
      !$omp end parallel do
      !$omp parallel do num_threads(nt) schedule(static)
      do i = lo, hi
        arr(i) = ps%work(i)
      end do
      !$omp end parallel do
    end subroutine permute_real
    !> each row of a (m, n) array, without the copy a strided section would make
    subroutine permute_rows(arr)
      real(dp), intent(inout) :: arr(:, :)
      integer :: i, r
      do r = 1, size(arr, 1)
        !$omp parallel do num_threads(nt) schedule(static)
        do i = lo, hi
          ps%work(i) = arr(r, perm(i))
        end do
        !$omp end parallel do
        !$omp parallel do num_threads(nt) schedule(static)
        do i = lo, hi
          arr(r, i) = ps%work(i)
        end do
        !$omp end parallel do
      end do
    end subroutine permute_rows
    subroutine permute_int(arr)
      integer(ip), intent(inout) :: arr(:)
      integer :: i
      !$omp parallel do num_threads(nt) schedule(static)
      do i = lo, hi
        ps%iwork(i) = arr(perm(i))
      end do
      !$omp end parallel do
      !$omp parallel do num_threads(nt) schedule(static)
      do i = lo, hi
        arr(i) = ps%iwork(i)
      end do
      !$omp end parallel do
    end subroutine permute_int
  end subroutine particles_permute

end module sph_particles
