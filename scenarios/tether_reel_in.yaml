# The extensible tether of seed 001's second note (Eades, "Analytical Solution for Extensible
# Tethers"): a subsatellite m2 on an ideal massless tether from a station m1 in a circular orbit,
# in the orbit plane (Eqs. 1-3).  The tension controller applies Eq. (8)'s law, which holds the
# tether angle theta fixed; the length then follows Eq. (7) and the time Eq. (9).  This file: a
# reel-in in the first quadrant (theta = +45 deg), from l_max toward 1 % of it: unstable, it drifts;
# scenarios/tether.yaml: the reel-out at -45 deg.  Report: spacecraft-sim tether-report BAG.
# The note gives no numbers: masses, altitude and lengths are ASSUMED (lambda_max = l_max / r1
# below 1e-3, the issue's accuracy criterion).
kind: tether
name: tether_reel_in
description: seed 001 extensible tether, reel-in at theta = +45 deg under the law of Eq. (8) (it drifts off)

duration: 5500 s        # Eq. (9): 5503 s from full length to 1 %; the law is unstable on the way in
step: 0.5 s             # exchange step (the unstable drift amplifies the hold: halving it moves the report < 4e-4)
integration_step: 0.5 s # RK4 step of Eqs. (3)

station:                # m1 on a circular orbit
  mass: 100000 kg       # ASSUMED (the reduced mass m~ only scales the tension)
  altitude: 463 km      # ASSUMED (250 nmi, seed 001's first note)
subsatellite:
  mass: 500 kg          # ASSUMED
tether:
  max_length: 6.8 km    # l_max: lambda_max = 6.8 / 6841 = 9.9e-4
  initial_length: 6.8 km  # sigma0 = 1
  initial_angle: 45 deg           # theta from the local vertical (up) toward along-track
  # initial_length_rate: default on the law, Eq. (10): l_dot = K_sigma n l0 (-5.7 m/s here)
  initial_angle_rate: 0 deg/s

controller:
  type: angle_hold      # Eq. (8); external: your node on /control/tension (msgs_doc/topics/tether.md)
  angle: 45 deg         # theta held: first quadrant, reel-in (the Discussion's quadrant rule)

plant:
  tension_hold: linear  # extrapolated from the last two commands across a step (zoh: held)
  input_timeout: 20 s
