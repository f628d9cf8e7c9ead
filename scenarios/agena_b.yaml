# Agena flight vehicle B (seed 002, first paper, Table 3): two vee pairs with unequal vee angles
# (four CMGs), products of inertia, its residual magnetic and area moments and the roll solar
# series.  tau ("torque generator and drift") read as an offset on the Eq. (13) command
# (spacecraft_sim/agena/parameters.py: the craft then settles to a steady state, gimbals 10-18 deg).
kind: agena
name: agena_b
description: seed 002 Table 3 (Agena B, four CMGs), magnetic compensation after one orbit of data

orbits: 38
step: 5 s

craft:
  inertia: {value: [7900, 8200, 1000], unit: slug*ft**2}
  products_of_inertia: {value: [100, 200, 260], unit: slug*ft**2}   # I_xy, I_xz, I_yz
  magnetic_moment: {value: [5.1e-4, 0.9e-4, 5.2e-4], unit: ft*lbf/oersted}
  area_moment: {value: [950, -500, 0], unit: ft**3}

cmgs:
  - {h: 3.32 ft*lbf*s, beta: 22 deg, damping: 1.3 ft*lbf*s, side: CMG1, tau_offset: 4.0e-4 ft*lbf}
  - {h: 3.32 ft*lbf*s, beta: 22 deg, damping: 2.0 ft*lbf*s, side: CMG2, tau_offset: -3.9e-4 ft*lbf}
  - {h: 3.32 ft*lbf*s, beta: 38 deg, damping: 1.7 ft*lbf*s, side: CMG1, tau_offset: -6.8e-4 ft*lbf}
  - {h: 3.32 ft*lbf*s, beta: 38 deg, damping: 1.9 ft*lbf*s, side: CMG2, tau_offset: -6.6e-4 ft*lbf}

orbit:
  orbit_rate: 0.0011 rad/s
  inclination: 75 deg

solar_series:        # M_sx of Table 3, x 1e-5 ft-lb; M_sy = M_sz = 0
  x: {constant: 6.8e-5 ft*lbf, cos: {value: [-27, -1.3, 0], unit: 1e-5 ft*lbf}, sin: {value: [-16.1, -0.3, 0], unit: 1e-5 ft*lbf}}

controller:
  type: compensation
  data_start: 8
  horizon_orbits: 28

plant:
  input_timeout: 300 s   # covers the identification with the 28-orbit prediction
