# ARRS: a 3 rpm spin-stabilized craft in a 500 km sun-synchronous orbit under environmental torques.
# Source: seed 000 ("Modeling of Environmental Torques of a Spin-Stabilized Spacecraft in a
# Near-Earth Orbit"), Table 1 and the text.  Quantities are written in the paper's own units and
# converted to SI once, on load.  Every assumption the paper leaves open is marked ASSUMED and
# listed in README.md ("What the ARRS scenario assumes").
name: arrs
description: ARRS spinner, seed 000 Table 1, the five environmental torques

# ASSUMED: the paper gives the phasing ("3:00 a.m. or 3:00 p.m." nodes for RAAN 45 deg) but no date
# or time of day.  Its solar torque acts from the start, so the run starts on the sunlit side: the
# descending node (where the run starts, heading south) at 3 p.m., the ascending node at 3 a.m.,
# which puts the sun at right ascension ~180 deg (a September equinox).  The year is the paper's era
# (IGRF at 1975).  The time of day (the ground track's longitude) is the one whose eddy-current spin
# decay best matches the paper's own Table 2 column (least squares over 5..45 min; README).
epoch: "1975-09-23T00:20:00Z"
duration: 45 min        # the paper's Tables 2-3 run to 45 min
step: 60 s              # exchange window of the node graph: 600 RK4 steps a message (plant.exchange: stages)
integration_step: 0.1 s # the plant's RK4 step (a whole fraction of step); every torque at every stage
seed: 0

orbit:
  altitude: 500 km
  eccentricity: 0
  inclination: 97.38 deg        # Table 1 (the text's 97.83 deg is a typo: 97.4 deg is sun-synchronous at 500 km)
  raan: 45 deg                  # Table 1 / text
  argument_of_perigee: 0 deg
  argument_of_latitude: 187 deg # "local anomaly at the equator and a south heading ... 187 deg"
  gravitational_parameter: 1.4082e16 ft^3/s^2   # the paper's mu

environment:
  magnetic_field: igrf          # IGRF-14 at the epoch (ppigrf); dipole / centred_dipole are the cheap options
  # ASSUMED: no Earth shadow.  The paper's solar model takes the exposed area as constant and its
  # solar torque "essentially constant over the simulation period" (Fig. 4, Table 2 growing
  # linearly to 45 min), i.e. no eclipse in its runs; cylindrical / conical model the shadow.
  shadow: none
  atmosphere: exponential
  corotating_atmosphere: true
  solar_constant: 1396 W/m^2    # the paper's E0
  solar_pressure: 1e-7 lb/ft^2  # the paper's constant P_e (E0/c would be 4.66e-6 Pa); 0 in shadow

spacecraft:
  inertia: {value: [[54.2, 0, 0], [0, 65, 0], [0, 0, 54.2]], unit: slug*ft^2}   # Table 1
  initial:
    spin_rate: 3 rpm                  # Table 1
    tilt_from_orbit_normal: 7.5 deg   # "principal y axis misaligned to the orbit normal by ~7.5 deg"
    tilt_azimuth: 270 deg             # ASSUMED: tilted toward -along-track at the epoch (see README)
    cone_angle: 0.61 deg              # "a cone angle of 0.61 deg was obtained"
    spin_phase: 0 deg                 # ASSUMED
  # Fig. 1's craft (hexagonal cylinder, six solar panels at the +y end): the built-in model, whose
  # dimensions are ASSUMED (docs/pressure_torques.md) to give the paper's torque magnitudes.
  surfaces: arrs

torques:
  residual_magnetic:
    # "M_x = M_y = M_z = 5.170856e-6 ft-lb/gauss" (the 1-orbit simulation, early Tiros value)
    moment: {value: [5.170856e-6, 5.170856e-6, 5.170856e-6], unit: ft-lb/gauss}
    # Table 1: Delta M_x between sunlight and dark = 5% of M_x
    dark_change: {value: [2.585428e-7, 0, 0], unit: ft-lb/gauss}
  eddy_current:
    model: sphere                 # "the spherical model is adequate" (p3 = K)
    k: 6.226e-6 ft-lb-s/G^2       # K = p3
    p: {value: [2.075e-6, 7.20e-6, 6.226e-6], unit: ft-lb-s/G^2}   # Eq. (5) values, for model: three_coefficient
  gravity_gradient: {}
  solar_pressure:
    fast_mode: false              # true: the paper's "modified program" (one spin cycle tabulated)
    magnitude: 2.75e-6 ft-lb      # the paper's constant solar torque magnitude (direction from the geometry)
  aerodynamic:
    dissipative: false            # the paper drops Eq. (11)'s dissipative term (1e-4 of the pressure term)

plant:
  exchange: stages      # windowed: torques at every RK4 stage, corrected to tolerance (held: one per step)
  tolerance: 1e-12 rad  # the corrector's bound on the stage states (rad; rates times the window)
  torque_hold: linear   # plant.exchange: held only -- torques extrapolated linearly across a step
  input_timeout: 20 s   # wall-clock wait for a step's inputs before the run stops naming the silent node
