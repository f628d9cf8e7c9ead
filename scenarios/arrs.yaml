# ARRS: a 3 rpm spin-stabilized craft in a 500 km sun-synchronous orbit under environmental torques.
# Source: seed 000 ("Modeling of Environmental Torques of a Spin-Stabilized Spacecraft in a
# Near-Earth Orbit"), Table 1 and the text.  Quantities are written in the paper's own units and
# converted to SI once, on load.  Every assumption the paper leaves open is marked ASSUMED and
# listed in README.md ("What the ARRS scenario assumes").
name: arrs
description: ARRS spinner, seed 000 Table 1, the five environmental torques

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
  # panel_cant -- FITTED: the windmill twist of the six panels about their centre lines, to the
  #   paper's solar spin-up at 45 min (delta-theta +122.6 arcsec; Fig. 1's mirror-symmetric panels
  #   give none);
  # drag_coefficient -- FITTED: C of Eq. (12) (the torque goes with C rho), so that the aerodynamic
  #   peak over one orbit is the paper's 3.0e-6 ft-lb (Fig. 8); at C = 2 that is the density
  #   0.69 x CIRA-72's 6.967e-13 kg/m^3.
  surfaces: {builtin: arrs, panel_cant: 0.19405 deg, drag_coefficient: 1.385}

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
