# The typical gravity-gradient satellite of seed 002's first paper ("Magnetic Compensation of a
# Gravity-Gradient Stabilized Satellite"), Table 2, at 300 nmi: a roll-skewed vee pair of CMGs
# damps the librations; one orbit of horizon-sensor and gimbal data identifies the residual magnetic
# and area moments (Eqs. 14-22) and the controller commands compensating moments (Eqs. 23-24).
# Numbers in the paper's units, converted once at load.  The baseline ("before"): --controller none.
# Report: spacecraft-sim agena-report BAG [BAG_BEFORE]  (docs/agena_equations.md, msgs_doc/topics/agena.md)
kind: agena
name: agena_typical_300nmi
description: seed 002 Table 2 at 300 nmi, magnetic compensation after one orbit of data

epoch: "2026-03-20T00:00:00Z"   # ASSUMED (the paper's runs give no date; March: sun near the equator)
# With RAAN 0 the sun is 1 deg from this polar orbit's plane (noon-midnight) and the drag bulge apex
# 29 deg from it: one of the harder sun geometries at 300 nmi (a large aerodynamic pitch torque to
# cancel).  Kept on purpose, not tuned: the cut against the sun geometry, bulge exponent, field model
# and measuring window is tabulated in docs/agena_compensation.md (python -m spacecraft_sim.agena.sweep).
orbits: 38              # 8 orbits for the start-up librations to decay, the data orbit, 29 more (30 in all)
step: 5 s               # exchange step (torques held linearly over it; halving it moves 30 orbits < 1e-4 deg)
seed: 0                 # sensor noise

craft:
  inertia: {value: [7300, 8300, 1400], unit: slug*ft**2}          # ft-lb-sec^2 = slug ft^2
  magnetic_moment: {value: [0.0004, 0.0004, 0.0004], unit: ft*lbf/oersted}   # residual, per axis
  area_moment: {value: [1000, 60, 600], unit: ft**3}
  drag_coefficient: 2.0   # ASSUMED (the paper gives area moments, not the drag law)

cmgs:                   # a roll-skewed vee pair (Fig. 1); tau: Eq. (13) -omega_0 h sin(beta)
  - {h: 3.32 ft*lbf*s, beta: 30 deg, damping: 1.8 ft*lbf*s, side: CMG1}
  - {h: 3.32 ft*lbf*s, beta: 30 deg, damping: 1.8 ft*lbf*s, side: CMG2}

orbit:
  altitude: 300 nmi     # mean altitude: a = R_E + 300 nmi
  eccentricity: 0.005
  inclination: 90 deg
  # raan, argument_of_perigee, true_anomaly: 0 (start at the ascending node, at perigee)

solar_series:           # Table 2, x 1e-5 ft-lb, t from the ascending node
  x: {constant: 1.2e-5 ft*lbf, cos: {value: [-15, -3, -0.5], unit: 1e-5 ft*lbf}, sin: {value: [-5, 1, 0], unit: 1e-5 ft*lbf}}
  # pitch: the table prints "-2 sin 2w0t - 6 s 2w0t": both at 2 w0 t, summed (-8)
  y: {constant: -2.0e-5 ft*lbf, cos: {value: [-1.5, -10, 0.8], unit: 1e-5 ft*lbf}, sin: {value: [12, -8, 0], unit: 1e-5 ft*lbf}}
  z: {constant: 0.8e-5 ft*lbf, cos: {value: [3, 0, -0.2], unit: 1e-5 ft*lbf}, sin: {value: [-3, 0.5, 0], unit: 1e-5 ft*lbf}}

environment:
  magnetic_field: igrf  # IGRF-14 (the paper: a twelve-offset-dipole fit of the 1960s field)
  bulge_exponent: 6     # Harris-Priester, polar orbit

torques: {aerodynamic: true, solar_series: true, residual_magnetic: true}

sensors:
  horizon: {noise_std: 0.05 deg, interval: 30 s}   # roll and pitch
  gimbals: {noise_std: 0.05 deg, interval: 30 s}   # pick-offs (one telemetry frame with the horizon)
  # sun_yaw: {noise_std: 0.05 deg, interval: 300 s}   # optional, not used by the identification

controller:
  type: compensation    # none: zero dipole (the baseline); external: your node (msgs_doc/topics/agena.md)
  data_start: 8         # orbits: the data orbit starts here
  horizon_orbits: 28    # the prediction the compensating moments minimise (Eqs. 23-24): the rest of the run
  model_step: 10 s      # the identification model's RK4 step
  # The measured design (docs/agena_compensation.md): the moment chosen by the constrained criterion
  # (predicted pitch half p-p minimised, roll within +10 %, yaw not growing; the paper's Eqs. 23-24:
  # least_squares), switched on at once with 4 shaping pulses per axis (<= 5 A m^2) over
  # the next orbit, so that the switch-on does not excite the 1.37 w0 mode.
  criterion: constrained
  ramp: 0               # orbits, raised cosine (0: a step, whose transient the pulses cancel)
  shaping: 4            # pulses per axis over the orbit after the command
  shaping_limit: 5 A*m**2

plant:
  torque_hold: linear   # the torques extrapolated from the last two steps (zoh: held)
  input_timeout: 300 s  # covers the identification (~20-60 s with the 28-orbit prediction)
