# ARRS with its attitude-determination sensors (seed 000; issue 12): scenarios/arrs.yaml (the five
# environmental torques, Table 1) plus the star mapper and the sun mapper, and the estimator node
# reducing their transits (spacecraft_sim/determination, docs/attitude_determination.md).  The
# mappers' settings are not in the paper: every one is ASSUMED, the values of the determination
# library's MapperConfig (spacecraft_sim/determination/transits.py), chosen so that one star
# transit is a few arcsec of spin phase at 3 rpm and the paper's 14 arcsec is met with margin.
# Everything above "sensors:" is a copy of scenarios/arrs.yaml (keep the two in step).
name: arrs_mappers
description: ARRS spinner, seed 000 Table 1, the five environmental torques, star and sun mappers, the attitude estimator

# ASSUMED: the paper gives the phasing ("3:00 a.m. or 3:00 p.m." nodes for RAAN 45 deg) but no date
# or time of day.  The ascending node at 3 p.m. (the descending node, where the run starts heading
# south, at 3 a.m.) puts the sun at right ascension ~0 deg, a March equinox: the sun on the +y (panel)
# side of the orbit plane, as the paper's solar model assumes ("the sun never shines on the end
# opposite the solar panels").  Of the two phasings it is the one that gives the paper's delta-phi
# signs of every column together (with the spin axis along +orbit normal and phi, psi read in the
# paper's inertial frame, the report's --convention paper; docs/table2.md has the runs).
# ASSUMED, with it: the paper reads phi and psi in an inertial frame turned 180 deg about X (its
# Y, Z = our -Y, -Z): that flips delta-phi and delta-psi of every column, never delta-theta.  The
# year is the paper's era (IGRF at 1975).  FITTED: the time of day (the ground track's longitude) is
# the one whose eddy-current spin decay best matches the paper's own Table 2 column (least squares
# over 5..45 min; README); 12:31 UTC on 21 March turns the Earth as 00:20 UTC on 23 September did.
epoch: "1975-03-21T12:31:00Z"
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
  # ASSUMED (the paper's own model): "the direction of the stream is in the orbit plane" -- no
  # co-rotation of the atmosphere (true raises the aerodynamic peak by 1.54 here).
  corotating_atmosphere: false
  solar_constant: 1396 W/m^2    # the paper's E0
  solar_pressure: 1e-7 lb/ft^2  # the paper's constant P_e (E0/c would be 4.66e-6 Pa); 0 in shadow

spacecraft:
  inertia: {value: [[54.2, 0, 0], [0, 65, 0], [0, 0, 54.2]], unit: slug*ft^2}   # Table 1
  initial:
    spin_rate: 3 rpm                  # Table 1
    tilt_from_orbit_normal: 7.5 deg   # "principal y axis misaligned to the orbit normal by ~7.5 deg"
    tilt_azimuth: 225 deg             # FITTED: of 8 azimuths 45 deg apart, the best least-squares fit to the paper's gravity-gradient columns (docs/table2.md)
    cone_angle: 0.61 deg              # "a cone angle of 0.61 deg was obtained"
    spin_phase: 0 deg                 # ASSUMED
  # Fig. 1's craft (hexagonal cylinder, six solar panels at the +y end): the built-in model, whose
  # dimensions are ASSUMED (docs/pressure_torques.md) to give the paper's torque magnitudes.
  # The paper's two magnitudes that its geometry cannot give are FITTED, each once (docs/table2.md):
  surfaces:
    builtin: arrs
    # FITTED: the windmill twist of the six panels about their centre lines, to the paper's solar
    # spin-up at 45 min (delta-theta +122.6 arcsec; Fig. 1's mirror-symmetric panels give none).
    panel_cant: 0.19405 deg
    # FITTED: C of Eq. (12) -- the torque goes with C rho -- so that the aerodynamic peak over one orbit
    # is the paper's 3.0e-6 ft-lb (Fig. 8); at C = 2 it is the density 0.69 x CIRA-72's 6.967e-13 kg/m^3.
    drag_coefficient: 1.385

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
    # ASSUMED (the paper's own model): Eq. (12) takes the panels as a solid disk, so the fitted panel
    # twist acts on the solar torque only.  With the twist here too (true) the flow, within 7.5 deg
    # of the panels' plane, windmills the craft: aerodynamic delta-theta -54 arcsec at 45 min
    # against the paper's +0.5 (docs/table2.md) -- the paper's spin-up is not a twist both see.
    windmill: false

plant:
  exchange: stages      # windowed: torques at every RK4 stage, corrected to tolerance (held: one per step)
  tolerance: 1e-12 rad  # the corrector's bound on the stage states (rad; rates times the window)
  torque_hold: linear   # plant.exchange: held only -- torques extrapolated linearly across a step
  input_timeout: 20 s   # wall-clock wait for a step's inputs before the run stops naming the silent node

# The mappers (ASSUMED, MapperConfig's values).  With plant.exchange: stages each mapper searches
# every integration step of the converged window (/plant/trajectory) and publishes each transit as
# an event (msgs_doc/topics/transits.md); `rate` is then the exchange rate (once a window).
sensors:
  star_mapper:
    rate: 1 /min                    # = the exchange rate (step 60 s); transits at every 0.1 s step
    slit_tilts: {value: [0, 30], unit: deg}   # V pair about the boresight (body +x), spin axis +y
    half_length: 5 deg              # along-slit half field of view
    limiting_magnitude: 3.5         # 96 of the catalogue's 108 stars
    timing_noise_std: 1.0e-4 s      # 1 sigma: 6.5 arcsec of spin phase at 3 rpm
    magnitude_noise_std: 0.1        # mag, 1 sigma
    earth_margin: 1 deg             # stars within 1 deg of the Earth's limb are occulted
  sun_mapper:
    rate: 1 /min
    tilt: 35 deg                    # slit 1 from slit 0 about the boresight
    half_length: 60 deg
    timing_noise_std: 1.0e-3 s      # 1 sigma: 65 arcsec (the Sun's 32 arcmin disk, centroided)

# The estimator node (nodes/estimator.py): a multiplicative EKF on the transits, identifying each
# star against the catalogue, propagating with this torque subset of seed 000's five.
estimator:
  torques: all five
  initial_attitude_sigma: 0.1 deg   # ASSUMED prior (no lost-in-space start): 1 sigma per axis
  initial_rate_sigma: 1.0e-4 rad/s
  # White angular acceleration.  The model is the truth's own physics (all five torques): what it
  # omits is numerics (1e-7 arcsec over 20 min), so the process noise is next to nothing.  The
  # library's default 1e-18 rad^2/s^3 made the rate covariance too large (Monte Carlo NEES over 24
  # runs of 20 min, mean after 300 s: 4.8 against 6; 1e-24: 5.6 +- 0.4, inside its 95 % bounds at
  # every checkpoint; tests/physics/test_determination_consistency.py).  A model with fewer
  # torques needs process noise for the omitted ones (not tuned here).
  process_noise: 1.0e-24 rad^2/s^3
