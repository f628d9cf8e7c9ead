# The spinner magnetic controller (seed 002; scenarios/spinner_magnetic_control.yaml) over its
# initial errors, spin deficits, sensor-noise seeds and residual dipoles: settling time (spin axis
# within 1 deg of the orbit normal and spin within 1 %, and staying so), dipole energy, final errors,
# and the fraction that settles within 12 orbits.  Each run is 13 orbits (a settled run is seen
# staying settled for at least one orbit); a plain-loop run takes ~5 min on this machine.
#   spacecraft-sim campaign campaigns/spinner.yaml --plain --engine dask --scheduler tcp://HOST:8786
name: spinner-control
description: seed 002 magnetic controller over initial errors, spin deficit, noise and residual dipole
base: ../scenarios/spinner_magnetic_control.yaml
samples: 100
seed: 20261217
keep_bags: false

overrides:
  duration: 93100 s          # 13 orbits of 7159 s
  torques:
    residual_magnetic:       # a residual dipole beside the coils (the parameters below set it)
      moment: {value: [0.0, 0.0, 0.0], unit: A*m^2}

parameters:
  tilt: {path: spacecraft.initial.tilt_from_orbit_normal, uniform: [5 deg, 30 deg]}
  tilt_azimuth: {path: spacecraft.initial.tilt_azimuth, uniform: [0 deg, 360 deg]}
  nutation: {path: spacecraft.initial.cone_angle, uniform: [0 deg, 2 deg]}
  spin_rate: {path: spacecraft.initial.spin_rate, uniform: [8.0 rpm, 9.8 rpm]}   # nominal 10 rpm
  noise_seed: {path: seed, integers: [0, 1000000]}
  residual_x: {path: "torques.residual_magnetic.moment[0]", normal: [0 A*m^2, 0.1 A*m^2]}
  residual_y: {path: "torques.residual_magnetic.moment[1]", normal: [0 A*m^2, 0.1 A*m^2]}
  residual_z: {path: "torques.residual_magnetic.moment[2]", normal: [0 A*m^2, 0.1 A*m^2]}

quantities:
  control: {angle_tolerance: 1 deg, spin_tolerance: 0.01}

criteria:
  settles_within_12_orbits: {quantity: settling_orbits, max: 12}
