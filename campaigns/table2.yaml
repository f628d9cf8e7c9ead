# Seed 000's Table 2 under the paper's unknowns: how far the assumed epoch time of day, spin phase,
# tilt azimuth, spin sense and residual moment can move each entry, and whether the paper's printed
# value lies inside each entry's 95 % band.  Run:
#   spacecraft-sim campaign campaigns/table2.yaml --plain      # the plain loop (~3 s a sample here)
#   spacecraft-sim campaign campaigns/table2.yaml              # recorded graph runs (7 a sample)
# Every sample runs the untorqued twin, each torque alone and all five with the SAME unknowns.
name: arrs-table2
description: seed 000 Table 2 over the paper's unknowns
base: ../scenarios/arrs.yaml
samples: 200
seed: 20261216
keep_bags: false

parameters:
  # The paper gives the nodes' local times (3 a.m. / 3 p.m.), not the time of day of the run: the
  # ground track's longitude, i.e. where the polar passes meet the magnetic poles.  Any hour.
  time_of_day: {path: epoch, mode: add, uniform: [-12 h, 12 h]}
  # Not given: the initial spin phase about the spin axis.
  spin_phase: {path: spacecraft.initial.spin_phase, uniform: [0 deg, 360 deg]}
  # Not given: the direction of the 7.5 deg tilt from the orbit normal (0 radial, 90 along-track).
  tilt_azimuth: {path: spacecraft.initial.tilt_azimuth, uniform: [0 deg, 360 deg]}
  # Not given: the spin sense about the orbit normal.  172.5 deg puts the spin axis (body +y, the
  # positive spin) 7.5 deg from the anti-normal: the craft spins the other way about the orbit
  # normal, theta still counts the spin (a decay is still a negative d_theta).
  spin_sense: {path: spacecraft.initial.tilt_from_orbit_normal, choice: [7.5 deg, 172.5 deg]}
  # The residual moment: the paper's 1-orbit value on each axis, each known to ~5 % (Table 1's
  # sun/dark change of M_x, the one size of its variation the paper gives), and the sign of that
  # dark change (not given).
  moment_x: {path: "torques.residual_magnetic.moment[0]", mode: scale, normal: [1.0, 0.05]}
  moment_y: {path: "torques.residual_magnetic.moment[1]", mode: scale, normal: [1.0, 0.05]}
  moment_z: {path: "torques.residual_magnetic.moment[2]", mode: scale, normal: [1.0, 0.05]}
  dark_change_sign: {path: "torques.residual_magnetic.dark_change[0]", mode: scale, choice: [1.0, -1.0]}

quantities:
  table2: {}        # every column (each torque, total, sum_1_5), d_theta and d_phi, 5..45 min

plots: ["*.45min"]
