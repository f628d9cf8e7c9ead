"""Physical constants and unit factors, SI throughout.

Every model in :mod:`spacecraft_sim` takes and returns SI values (m, s, kg, N, T, A m^2, rad).
Conversions from the papers' units happen once, when a scenario is loaded
(:mod:`spacecraft_sim.units`); the factors below exist for tests and reports.
"""

from __future__ import annotations

import math

# --- Earth -------------------------------------------------------------------------------------
MU_EARTH = 3.986004418e14
"""Earth's gravitational parameter, m^3/s^2 (WGS-84/EGM-96).  Seed 000 uses 1.4082e16 ft^3/s^2
(= 3.9876e14 m^3/s^2); a scenario may override it."""
R_EARTH = 6378137.0
"""Earth's equatorial radius, m (WGS-84)."""
OMEGA_EARTH = 7.292115e-5
"""Earth's rotation rate, rad/s (IERS)."""

# --- Sun and light -----------------------------------------------------------------------------
AU = 1.495978707e11
"""Astronomical unit, m (IAU 2012)."""
SPEED_OF_LIGHT = 299792458.0
"""m/s."""
SOLAR_CONSTANT = 1396.0
"""Solar power density at 1 AU, W/m^2, as seed 000 states (1396 +- 14)."""
R_SUN = 6.957e8
"""Nominal solar radius, m (IAU 2015)."""

# --- Angles and time ---------------------------------------------------------------------------
DEG = math.pi / 180.0
ARCSEC = DEG / 3600.0
RPM = 2.0 * math.pi / 60.0
MINUTE = 60.0
HOUR = 3600.0

# --- The papers' units, for tests and reports (the scenario loader uses pint) -----------------
FT = 0.3048
LBF = 4.4482216152605
SLUG = LBF / FT  # kg
GAUSS = 1.0e-4  # T
SLUG_FT2 = SLUG * FT**2  # kg m^2
FT_LBF = FT * LBF  # N m
