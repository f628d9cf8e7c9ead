# Magnetic attitude control of an axisymmetric spinner (seed 002, second paper: "A Magnetic
# Attitude Control System for an Axisymmetric Spinning Spacecraft", J. Spacecraft 8(5), 1971).
# DRAFT data for project issue #5: the sections controller/sensors/actuator are not yet known to
# spacecraft_sim.scenario (the lead adapts them to the loader); until then
# spacecraft_sim.control.closed_loop.load_config reads this file.
# The paper's text after its introduction is not available; every number below is ASSUMED unless
# marked otherwise (see docs/magnetic_controller.md, "Scenario").
name: spinner_magnetic_control
description: spin axis to the normal of an eccentric orbit and spin speed held by magnetic torquing

epoch: "2026-06-21T00:00:00Z"
duration: 36000 s        # 5 orbits of 2 h: the paper's controller settles in ~3
step: 0.5 s              # control / exchange interval (the dipole is held over one step)
integration_step: 0.25 s # plant RK4 step
seed: 5

orbit:
  # "a highly eccentric orbit" (paper); ASSUMED 300 x 3000 km: a = 8028.137 km,
  # e = (r_a - r_p) / (r_a + r_p) = 0.168159 (follows from the two altitudes), period 7159 s
  perigee_altitude: 300 km
  apogee_altitude: 3000 km
  inclination: 80 deg          # ASSUMED: near-polar (drag-free geodesy satellites fly polar orbits)
  raan: 17.19 deg
  argument_of_perigee: 28.65 deg
  true_anomaly: 0 deg          # start at perigee

environment:
  magnetic_field: dipole       # tilted IGRF dipole; igrf works too (slower)
  gravity_gradient: true       # the only environmental disturbance in the loop

spacecraft:
  # ASSUMED small axisymmetric spinner, spin about the maximum axis (body +y); I_a / I_t = 1.25
  inertia: {value: [[6.4, 0, 0], [0, 8.0, 0], [0, 0, 6.4]], unit: kg*m^2}
  nominal_spin_rate: 10 rpm
  initial:
    tilt_from_orbit_normal: 20 deg   # brief: 20 deg off the orbit normal
    tilt_azimuth: 30 deg             # from the radial direction toward along-track (yaw and roll)
    spin_rate_error: -0.10           # 10 % low (fraction of nominal_spin_rate)
    cone_angle: 0 deg
    spin_phase: 0 deg

sensors:
  horizon:                     # SpinnerHorizonSensor (roll error of the spin axis, one reading per spin)
    period: 6 s
    noise: 0.1 deg
    bias: 0 deg
  magnetometer:               # sampled every control step (period = step)
    period: 0.5 s
    noise: 1.0e-7 T            # 100 nT per axis
  gyro:                        # body rates (spin speed, nutation damping); every control step
    period: 0.5 s
    noise: 1.0e-5 rad/s

actuator:
  max_dipole: 10 A*m^2         # per axis, direction-preserving scaling
  latency_steps: 0             # a command from measurements at t_k acts over [t_{k+1}, t_{k+2})

controller:
  reference_field: dipole      # the on-board field model (orbit-frame field direction)
  spin_error_high: 0.03        # SPIN mode above 3 % spin error
  spin_error_low: 0.005        # POINT mode below 0.5 %
  hysteresis: 0.0025           # leave SPIN below 2.75 %, leave POINT above 0.75 %
  spin_time_constant: 1500 s
  pointing_gain: 6.0           # kappa: the error is removed kappa times per horizon
  pointing_horizon: 7159 s     # one orbit
  simple_time_constant: 1500 s # roll loop of the simple controller (comparison)
  nutation_time_constant: 300 s
  q_angle: 1.0e-10 rad^2/s
  q_drift: 1.0e-16 rad^2/s^3
