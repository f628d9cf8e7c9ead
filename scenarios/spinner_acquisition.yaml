# Acquisition from the worst attitude (issue 18): scenarios/spinner_magnetic_control.yaml with the spin axis
# exactly anti-parallel to the orbit normal (180 deg off).  The controller's large-angle mode
# (docs/magnetic_controller.md, section 12) precesses it back and hands over to the paper's filter
# and minimum-energy law.  The robustness table's other cases are changes of the shipped file in
# spacecraft_sim/control/robustness.py (python -m spacecraft_sim.control.robustness).
name: spinner_acquisition
description: the spinner magnetic controller acquiring the orbit normal from 180 deg

epoch: "2026-06-21T00:00:00Z"
duration: 186126 s       # 26 orbits of 7159 s
step: 0.5 s              # control / exchange interval (the dipole is held over one step)
integration_step: 0.25 s # plant RK4 step
seed: 5

orbit:
  # "a highly eccentric orbit" (paper); ASSUMED 300 x 3000 km: e = 0.168159, period 7159 s
  perigee_altitude: 300 km
  apogee_altitude: 3000 km
  inclination: 80 deg          # ASSUMED: near-polar
  raan: 17.19 deg
  argument_of_perigee: 28.65 deg
  true_anomaly: 0 deg          # start at perigee

environment:
  magnetic_field: dipole       # tilted IGRF dipole; igrf works too (slower)

spacecraft:
  # ASSUMED small axisymmetric spinner, spin about the maximum axis (body +y); I_a / I_t = 1.25
  inertia: {value: [[6.4, 0, 0], [0, 8.0, 0], [0, 0, 6.4]], unit: kg*m^2}
  initial:
    spin_rate: 9 rpm                 # 10 % low (nominal 10 rpm, controller.nominal_spin_rate)
    tilt_from_orbit_normal: 180 deg  # anti-parallel to the orbit normal
    tilt_azimuth: 30 deg             # from the radial direction toward along-track (yaw and roll)
    cone_angle: 0 deg
    spin_phase: 0 deg

torques:
  gravity_gradient: {}               # the only environmental disturbance in the loop
  magnetic_actuator:
    max_dipole: 10 A*m^2             # per axis
    latency_steps: 0                 # a command from measurements at t_k acts over [t_k+1, t_k+2)

sensors:
  spinner_horizon: {rate: 1/6 Hz, noise_std: 0.1 deg}   # one roll reading per spin
  magnetometer: {rate: 2 Hz, noise_std: 100 nT}
  gyro: {rate: 2 Hz, noise_std: 1.0e-5 rad/s}

controller:
  type: kalman                 # kalman (the paper's), simple (no filter), external (your node)
  nominal_spin_rate: 10 rpm
  reference_field: dipole      # the on-board field model
  spin_error_high: 0.03        # SPIN mode above 3 % spin error
  spin_error_low: 0.005        # POINT mode below 0.5 %
  hysteresis: 0.0025
  spin_time_constant: 1500 s
  pointing_gain: 6.0
  pointing_horizon: 7159 s     # one orbit
  simple_time_constant: 1500 s
  nutation_time_constant: 300 s
  q_angle: 1.0e-10 rad^2/s
  q_drift: 1.0e-16 rad^2/s^3
