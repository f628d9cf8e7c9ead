"""Aerodynamic pressure torque (seed 000, "Aerodynamic Torque", Eqs. 11-12).

Free-molecular flow with full momentum accommodation (Newtonian): the air, moving at ``u`` relative to
the spacecraft, puts on a windward element (``n . u < 0``) the force ``dF = -1/2 C rho (n . u) u dA``.
With ``V = |u|`` and ``e_v = -u / V`` (the direction the spacecraft moves through the air; seed 000's
``e_v = V_o / |V_o|``), ``n . e_v > 0`` on windward elements and the torque ``r x dF`` is

    T_a = 1/2 C rho V^2 Int (n . e_v)(e_v x r) ds                                  (Eq. 12)
        + 1/2 C rho V Int [(n . (w x r))(e_v x r) + (n . e_v)(w x r) x r] ds         (Eq. 11, 2nd term)

the second term being the first order in ``|w x r| / V`` of the element's own velocity ``w x r``.
Expanding ``-(n . u_rel) u_rel`` with ``u_rel = u - w x r`` reproduces Eq. (11) term by term, so the
paper's signs are right once ``e_v`` is the spacecraft's velocity direction.  Sign check (tested): a
plate behind the centre of mass -- offset along +y while the craft flies towards -y -- gets a torque that
turns the -y axis back into the velocity (weathervane stability).

The integral runs over the windward surfaces not shadowed from the flow by other parts -- seed 000's
Fig. 7: flow from the panel side, the panels shield part of the cylinder; flow from the other side, the
body shields part of the panels -- in closed form, exactly as the solar torque with pressure
``1/2 C rho V^2`` and every surface absorbing (:mod:`spacecraft_sim.torques.pressure_integrals`).  The
paper's replacement of the six panels by a solid annulus (the ``v, v'`` of its summary) is not made.
The domain of the dissipative term is the windward lit region of the mean flow (its shift with
``w x r`` is of second order).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ..surfaces import SurfaceModel
from .pressure_integrals import dissipative_force_torque, lit_components, optical_force_torque
from .solar_pressure import SPHERE_STEP_DEG, SolarTorqueTable


def aerodynamic_force_torque(flow_velocity_body: ArrayLike, density: float, model: SurfaceModel,
                             omega_body: ArrayLike | None = None,
                             dissipative: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Force (N) and torque (N m), body frame; arguments as :func:`aerodynamic_torque`."""
    u = np.asarray(flow_velocity_body, dtype=float)
    V = float(np.linalg.norm(u))
    if V == 0.0 or density == 0.0:
        return np.zeros(3), np.zeros(3)
    if density < 0.0:
        raise ValueError(f"density: must be >= 0, got {density!r}")
    s = -u / V
    C = model.drag_coefficient
    if dissipative:
        if omega_body is None:
            raise ValueError("dissipative=True needs omega_body")
        om = np.asarray(omega_body, dtype=float)
        comps = lit_components(model, s, om)
        F, T = optical_force_torque(comps, s, 0.5 * C * density * V * V, absorbing=True)
        Fd, Td = dissipative_force_torque(comps, s, om, 0.5 * C * density * V)
        return F + Fd, T + Td
    comps = lit_components(model, s)
    return optical_force_torque(comps, s, 0.5 * C * density * V * V, absorbing=True)


def aerodynamic_torque(flow_velocity_body: ArrayLike, density: float, model: SurfaceModel,
                       omega_body: ArrayLike | None = None, dissipative: bool = False) -> np.ndarray:
    """Aerodynamic pressure torque, N m, body frame -- seed 000, Eq. (12) (and the dissipative second
    term of Eq. (11) with ``dissipative=True``).

    ``flow_velocity_body``: velocity of the air relative to the spacecraft, body frame, m/s (minus the
    spacecraft's velocity relative to the co-rotating atmosphere); ``density``: kg/m^3;
    ``omega_body``: body rate, rad/s (needed for the dissipative term)."""
    return aerodynamic_force_torque(flow_velocity_body, density, model, omega_body, dissipative)[1]


DEFAULT_ANGLES_OF_ATTACK = np.radians(np.arange(-10.0, 10.01, 0.25))
"""The table's default grid: +-10 degrees in steps of 0.25 (81 rows of 360 azimuths, ~10 s to build)."""


class AerodynamicTorqueTable:
    """Fast mode of Eq. (12): the torque per unit dynamic pressure tabulated over one spin cycle
    (``n_azimuth`` flow azimuths about the spin axis) at the angles of attack ``angles_of_attack``
    (rad, increasing; the angle of ``e_v`` above the spin plane, positive towards +axis) and
    interpolated (:class:`~spacecraft_sim.torques.solar_pressure.SolarTorqueTable` with the absorbing
    law).  Outside the grid the full model answers.  No dissipative term.  :meth:`sphere`: the table
    over every direction; :meth:`many`: many points at once."""

    def __init__(self, model: SurfaceModel, angles_of_attack: ArrayLike = DEFAULT_ANGLES_OF_ATTACK,
                 n_azimuth: int = 360, axis: ArrayLike = (0.0, 1.0, 0.0), reference: ArrayLike | None = None) -> None:
        self.model = model
        self.table = SolarTorqueTable(model, angles_of_attack, n_azimuth, axis, reference, absorbing=True)

    def __call__(self, flow_velocity_body: ArrayLike, density: float) -> np.ndarray:
        """Torque, N m, body frame -- the drop-in for :func:`aerodynamic_torque` (without dissipation)."""
        u = np.asarray(flow_velocity_body, dtype=float)
        V2 = float(u @ u)
        if V2 == 0.0 or density == 0.0:
            return np.zeros(3)
        return self.table(-u, 0.5 * self.model.drag_coefficient * density * V2)

    @classmethod
    def sphere(cls, model: SurfaceModel, step_deg: float = SPHERE_STEP_DEG, axis: ArrayLike = (0.0, 1.0, 0.0),
               reference: ArrayLike | None = None, cache: bool = True) -> AerodynamicTorqueTable:
        """The table over every flow direction (:meth:`SolarTorqueTable.sphere` with the absorbing law,
        built and cached with the solar one): the stand-in for Eq. (12) in the source's batch."""
        self = cls.__new__(cls)
        self.model = model
        self.table = SolarTorqueTable.sphere(model, True, step_deg, axis, reference, cache)
        return self

    def many(self, flow_velocity_body: ArrayLike, density: ArrayLike) -> np.ndarray:
        """:meth:`__call__` at ``N`` points: flow velocities ``(N, 3)`` (body, m/s), densities ``(N,)`` or
        one -> ``(N, 3)`` N m (zero where the flow or the density is 0); each row on its own."""
        u = np.asarray(flow_velocity_body, dtype=float).reshape(-1, 3)
        rho = np.broadcast_to(np.asarray(density, dtype=float), (len(u),))
        V2 = u[:, 0] * u[:, 0] + u[:, 1] * u[:, 1] + u[:, 2] * u[:, 2]
        out = np.zeros((len(u), 3))
        on = np.nonzero((V2 != 0.0) & (rho != 0.0))[0]
        if len(on):
            out[on] = self.table.many(-u[on], 0.5 * self.model.drag_coefficient * rho[on] * V2[on])
        return out


__all__ = ["DEFAULT_ANGLES_OF_ATTACK", "AerodynamicTorqueTable", "aerodynamic_force_torque", "aerodynamic_torque"]
