# Agena flight test vehicle A (seed 002, first paper, Table 1): the gravity-gradient Agena with a
# vee pair of CMGs.  The table gives no residual moments, area moments or solar torque: none here;
# started 2 deg off in roll and pitch, it shows the CMG damping of the librations.
kind: agena
name: agena_a
description: seed 002 Table 1 (Agena A), free librations damped by a vee pair of CMGs

orbits: 10
step: 5 s

craft:
  inertia: {value: [6000, 6000, 600], unit: slug*ft**2}

cmgs:
  - {h: 3.32 ft*lbf*s, beta: 20 deg, damping: 2.21 ft*lbf*s, side: CMG1}
  - {h: 3.32 ft*lbf*s, beta: 20 deg, damping: 2.21 ft*lbf*s, side: CMG2}

orbit:
  orbit_rate: 0.0011 rad/s   # a = (mu / omega_0^2)^(1/3); e = 0 (not stated)
  inclination: 75 deg

torques: {aerodynamic: false, solar_series: false, residual_magnetic: false}

initial: {roll: 2 deg, pitch: 2 deg}

controller:
  type: none                 # nothing to compensate; the gimbal torque commands of Eq. (13)
