# The orbiting electromagnet of seed 001's first note (Cohen and Savet, "Attitude Dynamics of an
# Orbiting Electromagnet"): a 150,000 lb homogeneous cylinder carrying a 3.3e9 abamp cm^2 dipole
# along its axis, on a 250 nmi circular orbit at 25 deg, under T = M x H only.  Fig. 5's case:
# initial misalignment sin(psi0) = 0.00267 (scenarios/electromagnet.yaml: Fig. 4's 0.927).
# Quantities in the note's units, converted to SI on load.  Report: spacecraft-sim electromagnet-report BAG.
name: electromagnet_aligned
description: seed 001 orbiting electromagnet, Fig. 5 (sin psi0 = 0.00267), field of Eq. (1)

# The note gives no date (received Nov. 1972); the era's date keeps IGRF-14 valid for
# environment.magnetic_field: igrf.  With simplified_eq1 the date does not matter.
epoch: "1973-01-01T00:00:00Z"
duration: 16894 s       # three orbits of 5631.3 s (the note rounds the period to 5400 s)
step: 60 s              # exchange window (plant.exchange: stages)
integration_step: 2 s   # RK4 step: ~95 a swing of 190 s (halving it moves the report's figures < 1e-4)
seed: 0

orbit:
  altitude: 250 nmi             # "a 250 naut mile altitude"
  eccentricity: 0               # "zero eccentricity"
  inclination: 25 deg           # "25 deg orbital inclination"
  raan: 0 deg                   # "zero ascending node"
  argument_of_perigee: 0 deg    # "zero argument of perigee"
  # Eq. (1)'s orbit angle is measured from the point of maximum latitude: the run starts there.
  argument_of_latitude: 90 deg

environment:
  # simplified_eq1: the note's Eq. (1) in the orbit frame (x_o along-track, y_o up, z_o = -h);
  # igrf: the full field (the note's "digital subroutine of the Earth's field furnished by NASA").
  magnetic_field: simplified_eq1
  shadow: none                  # the magnet's moment does not change in shadow

spacecraft:
  # Eq. (2): I1 = I2 = 1.92e5 kg m^2 across the dipole (150,000 lb = 6.8e4 kg at a radius of
  # gyration of 1.7 m), I3 = 3.1e5 kg m^2 along it (7 ft).  The dipole is body eta = +y.
  inertia: {value: [[1.92e+5, 0, 0], [0, 3.1e+5, 0], [0, 0, 1.92e+5]], unit: kg*m^2}
  initial_misalignment:
    sine: 0.00267               # Fig. 5: psi0 = 0.153 deg
    # "All cases were run with zero initial angular momentum": relative to the orbit frame (the
    # body turns with it); zero_inertial is the other reading (a larger swing when aligned).
    angular_momentum: zero_relative_to_orbit

torques:
  residual_magnetic:
    moment: {value: [0, 3.3e+9, 0], unit: abA*cm^2}   # M = B V / 4 pi = 3.3e9 abamp cm^2 = 3.3e6 A m^2

plant:
  exchange: stages      # the torque at every RK4 stage (the swing is 190 s; held would lag it)
  tolerance: 1e-12 rad
  input_timeout: 20 s
