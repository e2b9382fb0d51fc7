!> The material table and the per-particle equation-of-state dispatch.
module sph_materials
  use sph_kinds, only: dp, ip
  use sph_eos, only: ideal_gas_pressure, ideal_gas_sound_speed, ambient_gas_pressure, jwl_pressure, &
                     jwl_sound_speed_squared
  use sph_hypoplastic, only: hypo_wave_speed, hypo_igs_wave_factor
  implicit none
  private
  public :: material_t, model_ideal_gas, model_jwl, model_drucker_prager, model_hypoplastic
  public :: model_name, model_id, materials_eos, is_explosive, is_soil, soil_sound_speed, lockup_pressure, &
            has_intergranular_strain, is_ambient_gas, pair_phase

  integer, parameter :: model_ideal_gas = 1, model_jwl = 2, model_drucker_prager = 3, model_hypoplastic = 4

  type :: material_t
    character(len=32) :: name = ''
    integer :: model = model_ideal_gas
    real(dp) :: rho0 = 1.0_dp        !< reference density, kg/m3
    real(dp) :: rho_min = 0.0_dp     !< density floor of its particles, kg/m3 (0: none)
    real(dp) :: gamma = 1.4_dp       !< ideal-gas ratio of specific heats
    !> ideal gas: the ambient pressure at rho0 its pressure is measured from (gauge; 0: absolute)
    real(dp) :: p_ambient = 0.0_dp   !< Pa
    ! JWL products (eq. 9) and programmed burn
    real(dp) :: a = 0.0_dp, b = 0.0_dp   !< Pa
    real(dp) :: r1 = 1.0_dp, r2 = 1.0_dp, w = 0.0_dp
    real(dp) :: e0 = 0.0_dp              !< chemical energy released on lighting, J/kg
    real(dp) :: d = 0.0_dp               !< detonation velocity, m/s
    real(dp) :: rho_cj = 0.0_dp          !< Chapman-Jouguet density of the JWL set (computed)
    ! soil (Sec. 3, Table 2): Drucker-Prager constants, hypoplastic c1..c4
    real(dp) :: young = 0.0_dp, poisson = 0.0_dp     !< Pa, -
    real(dp) :: phi = 0.0_dp, psi = 0.0_dp           !< friction and dilatancy angles, rad
    real(dp) :: cohesion = 0.0_dp                    !< Pa
    integer :: dilatancy_form = 0                    !< 0 the paper's a_psi = 3 sin psi, 1 Bui et al.'s
    real(dp) :: hypo(4) = 0.0_dp                     !< c1..c4 (tension-positive stress)
    real(dp) :: p_min = 1.0_dp                       !< hypoplastic isotropic floor, Pa
    real(dp) :: p_max = 0.0_dp                       !< hypoplastic: stiffness bounded above this pressure, Pa (0: none)
    !> hypoplastic: intergranular strain constants R, m_R, m_T, beta_r, chi (sph_hypoplastic);
    !> R = 0: none, the paper's law. The others are Niemunis and Herle's (1997) for a sand.
    real(dp) :: igs(5) = [0.0_dp, 5.0_dp, 2.0_dp, 0.5_dp, 6.0_dp]
    real(dp) :: k0 = 0.0_dp                          !< lateral earth pressure at rest of geostatic stress
    real(dp) :: lockup_rho = 0.0_dp                  !< soil: density at which the grains lock up (0: never)
    real(dp) :: lockup_k = 0.0_dp                    !< soil: bulk modulus of the locked-up grains, Pa
    real(dp) :: bulk = 0.0_dp, shear = 0.0_dp        !< derived: K, G
    real(dp) :: alpha_phi = 0.0_dp, k_c = 0.0_dp, a_psi = 0.0_dp   !< derived Drucker-Prager fit
  end type material_t

contains

  pure function model_name(model) result(name)
    integer, intent(in) :: model
    character(len=16) :: name
    select case (model)
    case (model_ideal_gas)
      name = 'ideal_gas'
    case (model_jwl)
      name = 'jwl'
    case (model_drucker_prager)
      name = 'drucker_prager'
    case (model_hypoplastic)
      name = 'hypoplastic'
    case default
      name = 'unknown'
    end select
  end function model_name

  !> Model id of a deck name, 0 if unknown.
  pure function model_id(name) result(model)
    character(len=*), intent(in) :: name
    integer :: model
    select case (trim(adjustl(name)))
    case ('ideal_gas')
      model = model_ideal_gas
    case ('jwl')
      model = model_jwl
    case ('drucker_prager')
      model = model_drucker_prager
    case ('hypoplastic')
      model = model_hypoplastic
    case default
      model = 0
    end select
  end function model_id

  elemental logical function is_explosive(mat)
    type(material_t), intent(in) :: mat
    is_explosive = mat%model == model_jwl
  end function is_explosive

  elemental logical function is_soil(mat)
    type(material_t), intent(in) :: mat
    is_soil = mat%model == model_drucker_prager .or. mat%model == model_hypoplastic
  end function is_soil

  !> An ideal gas in gauge form (p_ambient > 0): at rest at rho0 and e = 0 it exerts no pressure,
  !> and it carries no weight (the ambient's pressure gradient carries it), so it can sleep.
  elemental logical function is_ambient_gas(mat)
    type(material_t), intent(in) :: mat
    is_ambient_gas = mat%model == model_ideal_gas .and. mat%p_ambient > 0.0_dp
  end function is_ambient_gas

  !> The phase of a material for the soil-gas pair rules of both pair passes (sph_rates's
  !> kinematic_rates and momentum_energy_rate): 1 a soil, 2 a gas in gauge form, 0 any other.
  elemental integer function pair_phase(mat) result(phase)
    type(material_t), intent(in) :: mat
    phase = 0
    if (is_soil(mat)) phase = 1
    if (is_ambient_gas(mat)) phase = 2
  end function pair_phase

  !> A hypoplastic material with the intergranular strain (igs R > 0).
  elemental logical function has_intergranular_strain(mat)
    type(material_t), intent(in) :: mat
    has_intergranular_strain = mat%model == model_hypoplastic .and. mat%igs(1) > 0.0_dp
  end function has_intergranular_strain

  !> Longitudinal wave speed of soil for the time step and the viscosity:
  !> elastoplastic, the P-wave modulus K + 4G/3 (sqrt(E/rho), the paper's, is
  !> 9% slower at nu = 0.25 and would not bound the fastest wave); hypoplastic,
  !> the current tangent stiffness, which follows the stress.
  pure function soil_sound_speed(mat, rho, sigma) result(c)
    type(material_t), intent(in) :: mat
    real(dp), intent(in) :: rho, sigma(6)
    real(dp) :: c
    if (mat%model == model_drucker_prager) then
      c = sqrt((mat%bulk + 4.0_dp * mat%shear / 3.0_dp) / rho)
    else if (has_intergranular_strain(mat)) then
      ! stiffer by up to m_R just after a strain reversal
      c = hypo_wave_speed(sigma, rho, mat%hypo(1), mat%hypo(2), mat%hypo(3), mat%hypo(4), mat%p_max, &
                          hypo_igs_wave_factor(mat%igs))
    else
      c = hypo_wave_speed(sigma, rho, mat%hypo(1), mat%hypo(2), mat%hypo(3), mat%hypo(4), mat%p_max)
    end if
  end function soil_sound_speed

  !> The lock-up pressure of compacted soil, K_l (rho/rho_l - 1) above rho_l, else 0.
  !> Neither soil model has a volumetric limit: under the products' gigapascals
  !> the Table 2 sand (K = 13 MPa) compacts to 2.5 times its density, which dry
  !> sand cannot (grains 2650 kg/m3, quartz K = 37 GPa), and the thinned layer lets
  !> the products through it (a particle pair closer than 2h/3 repels less the
  !> closer it gets). Locked-up grains resist like the solid they are.
  elemental real(dp) function lockup_pressure(rho_l, k_l, rho) result(p)
    real(dp), intent(in) :: rho_l, k_l, rho
    p = 0.0_dp
    if (rho_l > 0.0_dp .and. rho > rho_l) p = k_l * (rho / rho_l - 1.0_dp)
  end function lockup_pressure

  !> Pressure and sound speed of every particle from its material's EOS.
  !> burn(i) scales the pressure of explosive products (0 unlit, 1 fully burnt).
  !> n_floor counts the particles whose pressure is not positive where it should
  !> be (gas, burnt products; floored to 0 for products, which carry no tension),
  !> n_c_floor those whose c^2 came out negative (floored to 0).
  !> Soil: p = -tr(sigma)/3 (plus the lock-up pressure) and its wave speed.
  subroutine materials_eos(nmat, mats, n, mat, rho, e, burn, sigma, p, c, n_floor, n_c_floor, nthreads, skip)
    integer, intent(in) :: nmat, n, nthreads
    type(material_t), intent(in) :: mats(nmat)
    integer(ip), intent(in) :: mat(n)
    real(dp), intent(in) :: rho(n), e(n), burn(n), sigma(6, n)
    real(dp), intent(inout) :: p(n), c(n)      !< out, except where skip keeps them
    integer, intent(out) :: n_floor, n_c_floor
    !> particles whose state has not changed since p and c were last computed (left as they are)
    logical, intent(in), optional :: skip(n)
    integer :: i, k
    real(dp) :: c2
    n_floor = 0
    n_c_floor = 0
    !$omp parallel do num_threads(nthreads) schedule(static) private(k, c2) reduction(+:n_floor, n_c_floor)
    do i = 1, n
      if (present(skip)) then
        if (skip(i)) cycle
      end if
      k = mat(i)
      select case (mats(k)%model)
      case (model_ideal_gas)
        if (mats(k)%p_ambient > 0.0_dp) then
          ! gauge: p may be negative (a rarefaction below the ambient); the absolute p + p_amb may not
          p(i) = ambient_gas_pressure(mats(k)%gamma, mats(k)%p_ambient, mats(k)%rho0, rho(i), e(i))
          c(i) = ideal_gas_sound_speed(mats(k)%gamma, rho(i), p(i) + mats(k)%p_ambient)
          if (.not. (p(i) + mats(k)%p_ambient > 0.0_dp)) n_floor = n_floor + 1
        else
          p(i) = ideal_gas_pressure(mats(k)%gamma, rho(i), e(i))
          c(i) = ideal_gas_sound_speed(mats(k)%gamma, rho(i), p(i))
          if (.not. (p(i) > 0.0_dp)) n_floor = n_floor + 1
        end if
      case (model_jwl)
        if (burn(i) > 0.0_dp) then
          associate (m => mats(k))
            p(i) = jwl_pressure(m%rho0, m%a, m%b, m%r1, m%r2, m%w, rho(i), e(i))
            c2 = jwl_sound_speed_squared(m%rho0, m%a, m%b, m%r1, m%r2, m%w, rho(i), e(i), p(i))
          end associate
          if (.not. (p(i) > 0.0_dp)) then
            n_floor = n_floor + 1
            p(i) = 0.0_dp
          end if
          if (c2 > 0.0_dp) then
            c(i) = sqrt(c2)
          else
            n_c_floor = n_c_floor + 1
            c(i) = 0.0_dp
          end if
          p(i) = burn(i) * p(i)
        else
          p(i) = 0.0_dp          ! unreacted explosive carries no JWL pressure
          c(i) = 0.0_dp
        end if
      case (model_drucker_prager, model_hypoplastic)
        p(i) = -(sigma(1, i) + sigma(2, i) + sigma(3, i)) / 3.0_dp
        c(i) = soil_sound_speed(mats(k), rho(i), sigma(:, i))
        if (mats(k)%lockup_rho > 0.0_dp .and. rho(i) > mats(k)%lockup_rho) then
          ! the locked-up grains add their pressure and their stiffness dp/drho
          p(i) = p(i) + lockup_pressure(mats(k)%lockup_rho, mats(k)%lockup_k, rho(i))
          c(i) = sqrt(c(i)**2 + mats(k)%lockup_k / mats(k)%lockup_rho)
        end if
      case default
        p(i) = 0.0_dp
        c(i) = 0.0_dp
      end select
    end do
    !$omp end parallel do
  end subroutine materials_eos

end module sph_materials
