"""Small-angle stability of the CMG-damped gravity-gradient craft (seed 002, first paper).

Two independent linearisations about the equilibrium of a circular orbit (body on the orbit axes,
``omega = (0, -omega_0, 0)``, gimbals at null, Eq. (13) commands):

* :func:`hand_matrix` -- the equations linearised by hand (``docs/agena_equations.md``, section
  "Linearised equations"), for principal axes and CMGs whose nominal momenta have no yaw part;
* :func:`numerical_jacobian` -- central differences of :meth:`AgenaPlant.derivative` in the error
  state ``z = [eps (3), d_omega (3), sigma (n)]``: the attitude is ``q = exp(eps / 2)`` (a rotation
  vector of the body from the orbit frame, ``A = exp(-eps x)``, so ``eps = (roll, pitch, yaw)`` to
  first order), ``omega = (0, -omega_0, 0) + d_omega``, and ``eps' = 2 vec(q')`` (exact at first
  order; the second-order error cancels in a central difference).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import linear_sum_assignment

from .plant import AgenaPlant

Array = NDArray[np.float64]


def hand_matrix(plant: AgenaPlant) -> Array:
    """``z' = F z`` of the hand linearisation (state ``[roll, pitch, yaw, dw_x, dw_y, dw_z, sigma_i]``).

    With ``w0`` the orbit rate, ``H0 = sum h_i cos beta_i``, ``g_i = h_i sin beta_i`` and
    ``c_i = s_i h_i cos beta_i``::

        roll'  = dw_x + w0 yaw,   pitch' = dw_y,   yaw' = dw_z - w0 roll
        D_i sigma_i' = -(K_i + w0 h_i cos beta_i) sigma_i - g_i dw_y + c_i dw_z
        I_x dw_x' = -((I_y - I_z) w0 + H0) dw_z + w0 sum c_i sigma_i - 3 w0^2 (I_y - I_z) roll
        I_y dw_y' = sum g_i sigma_i' - 3 w0^2 (I_x - I_z) pitch
        I_z dw_z' = -((I_x - I_y) w0 - H0) dw_x - sum c_i sigma_i'
    """
    inertia = plant.inertia
    if np.abs(inertia - np.diag(np.diag(inertia))).max() > 0.0:
        raise ValueError("the hand linearisation is written for principal axes (no products of inertia)")
    if abs(float(np.sum(plant.side * plant.h * np.sin(plant.beta)))) > 1e-12 * float(plant.h.sum()):
        raise ValueError("the hand linearisation needs CMG momenta without a nominal yaw component")
    if plant.craft.orbit.e != 0.0:
        raise ValueError("linearise about a circular orbit (e = 0)")
    ix, iy, iz = np.diag(inertia)
    w0 = plant.omega0
    n = plant.n_cmg
    cb, sb = np.cos(plant.beta), np.sin(plant.beta)
    h0 = float(np.sum(plant.h * cb))
    g = plant.h * sb
    c = plant.side * plant.h * cb
    f = np.zeros((6 + n, 6 + n))
    # kinematics
    f[0, 3], f[0, 2] = 1.0, w0
    f[1, 4] = 1.0
    f[2, 5], f[2, 0] = 1.0, -w0
    # gimbals: sigma_i' = a_i sigma_i + b_i dw_y + e_i dw_z
    a = -(plant.spring + w0 * plant.h * cb) / plant.damping
    b = -g / plant.damping
    e = c / plant.damping
    for i in range(n):
        f[6 + i, 6 + i] = a[i]
        f[6 + i, 4] = b[i]
        f[6 + i, 5] = e[i]
    # roll rate
    f[3, 5] = -((iy - iz) * w0 + h0) / ix
    f[3, 0] = -3.0 * w0**2 * (iy - iz) / ix
    f[3, 6:] = w0 * c / ix
    # pitch rate: sum g_i sigma_i' = sum g_i (a_i sigma_i + b_i dw_y + e_i dw_z)
    f[4, 1] = -3.0 * w0**2 * (ix - iz) / iy
    f[4, 6:] = g * a / iy
    f[4, 4] = float(np.sum(g * b)) / iy
    f[4, 5] = float(np.sum(g * e)) / iy
    # yaw rate: -sum c_i sigma_i'
    f[5, 3] = -((ix - iy) * w0 - h0) / iz
    f[5, 6:] = -c * a / iz
    f[5, 4] = -float(np.sum(c * b)) / iz
    f[5, 5] = -float(np.sum(c * e)) / iz
    return f


def _state_of(plant: AgenaPlant, z: Array) -> Array:
    eps = z[0:3]
    angle = float(np.linalg.norm(eps))
    if angle == 0.0:
        q = np.array([1.0, 0.0, 0.0, 0.0])
    else:
        q = np.concatenate([[math.cos(0.5 * angle)], math.sin(0.5 * angle) * eps / angle])
    omega = np.array([0.0, -plant.omega0, 0.0]) + z[3:6]
    return np.concatenate([q, omega, z[6:]])


def numerical_jacobian(plant: AgenaPlant, step: float = 1e-6, t: float = 0.0) -> Array:
    """Central-difference Jacobian of :meth:`AgenaPlant.derivative` in the error state (module doc).

    ``step`` is scaled per component: ``step`` rad for angles and gimbals, ``step * omega_0`` for
    rates."""
    n = 6 + plant.n_cmg
    scale = np.ones(n)
    scale[3:6] = plant.omega0

    def g(z: Array) -> Array:
        x = _state_of(plant, z)
        xd = plant.derivative(t, x)
        return np.concatenate([2.0 * xd[1:4], xd[4:7], xd[7:]])

    jac = np.zeros((n, n))
    for j in range(n):
        dz = np.zeros(n)
        dz[j] = step * scale[j]
        jac[:, j] = (g(dz) - g(-dz)) / (2.0 * dz[j])
    return jac


def matched_eigenvalues(plant: AgenaPlant) -> tuple[Array, Array]:
    """Eigenvalues (1/s) of :func:`hand_matrix` and :func:`numerical_jacobian`, paired one to one
    (minimum total distance), sorted by frequency."""
    a = np.linalg.eigvals(hand_matrix(plant))
    b = np.linalg.eigvals(numerical_jacobian(plant))
    rows, cols = linear_sum_assignment(np.abs(a[:, None] - b[None, :]))
    a, b = a[rows], b[cols]
    order = np.lexsort((a.real, a.imag))
    return a[order], b[order]


def modes(eigenvalues: Array, omega0: float) -> list[dict[str, float]]:
    """Each eigenvalue as frequency (in orbit rates) and damping ratio, for a report."""
    out = []
    for lam in eigenvalues:
        wn = abs(lam)
        out.append({"re": float(lam.real), "im": float(lam.imag), "omega_over_omega0": float(abs(lam.imag) / omega0),
                    "damping_ratio": float(-lam.real / wn) if wn > 0 else 0.0,
                    "time_constant_s": float(-1.0 / lam.real) if lam.real != 0 else math.inf})
    return out
