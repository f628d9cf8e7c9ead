# The extensible tether of seed 001's second note (Eades, "Analytical Solution for Extensible
# Tethers"): a subsatellite m2 on an ideal massless tether from a station m1 in a circular orbit,
# in the orbit plane (Eqs. 1-3).  The tension controller applies Eq. (8)'s law, which holds the
# tether angle theta fixed; the length then follows Eq. (7) and the time Eq. (9).  This file: a
# reel-out in the fourth quadrant (theta = -45 deg), from 1 % to ~100 % of l_max in one orbit;
# scenarios/tether_reel_in.yaml: the reel-in at +45 deg.  Report: spacecraft-sim tether-report BAG.
# The note gives no numbers: masses, altitude and lengths are ASSUMED (lambda_max = l_max / r1
# below 1e-3, the issue's accuracy criterion).
kind: tether
name: tether
description: seed 001 extensible tether, reel-out at theta = -45 deg under the law of Eq. (8)

duration: 5500 s        # Eq. (9): ln(1 / 0.01) / (0.75 phi1_dot) = 5503 s to full length
step: 1 s               # exchange step: one tension command per step (halving it moves the report < 2e-4)
integration_step: 1 s   # RK4 step of Eqs. (3)

station:                # m1 on a circular orbit
  mass: 100000 kg       # ASSUMED (the reduced mass m~ only scales the tension)
  altitude: 463 km      # ASSUMED (250 nmi, seed 001's first note)
subsatellite:
  mass: 500 kg          # ASSUMED
tether:
  max_length: 6.8 km    # l_max: lambda_max = 6.8 / 6841 = 9.9e-4
  initial_length: 68 m  # sigma0 = 0.01
  initial_angle: -45 deg          # theta from the local vertical (up) toward along-track
  # initial_length_rate: default on the law, Eq. (10): l_dot = K_sigma n l0 (0.057 m/s here)
  initial_angle_rate: 0 deg/s

controller:
  type: angle_hold      # Eq. (8); external: your node on /control/tension (msgs_doc/topics/tether.md)
  angle: -45 deg        # theta held: fourth quadrant, reel-out (the Discussion's quadrant rule)

plant:
  tension_hold: linear  # extrapolated from the last two commands across a step (zoh: held)
  input_timeout: 20 s
