r"""Torques of the eddy currents induced in a spinning conductor by the geomagnetic field (seed 000,
Eqs. (2)-(5)).

Body-frame, SI: rates in rad/s, field in T, torque in N m, eddy coefficients (``K`` in
``T = K (w x B) x B``, the ``p``'s of Eq. (4)) in N m s / T^2 (= S m^4).

Units of the papers.  Seed 000 quotes coefficients in ft lb s / G^2 and writes Eqs. (3)-(5) in
gaussian units (``sigma`` in 1/s, ``c`` in cm/s, lengths in cm, ``H = B`` in gauss, coefficient in
dyn cm s / G^2 = erg s / G^2).  The factors are::

    1 ft lbf s / G^2  = 1.3558 N m s / (1e-4 T)^2 = 1.3558e8 N m s / T^2   (FT_LBF / GAUSS**2)
    1 dyn cm s / G^2  = 1e-7 N m s / (1e-4 T)^2   = 10 N m s / T^2          (DYN_CM_S_PER_G2)

and a gaussian formula ``K = sigma_g c^-2 X`` (``X`` a length^5 in cm^5) becomes the SI formula
``K = sigma X`` (``sigma`` in S/m, ``X`` in m^5): since ``sigma_g = sigma / (4 pi eps0)`` and
``1 / (4 pi eps0 c^2) = mu0 / 4 pi = 1e-7``, ``10 * sigma_g / c_cgs^2 * X_cm = sigma * X_m``.  So
every ``sigma c^-2`` of Eq. (5) reads ``sigma`` in SI, with lengths in metres.

Physics common to all the models (quasi-static limit, no self-inductance).  A conductor spinning
at ``w`` in a uniform field ``B`` has the motional EMF field ``(w x r) x B`` in it.  That field is
``1/2 u x r`` (curl ``u = w x B``, uniform) plus the gradient of
``r^2 (w.B)/2 - (w.r)(B.r)/2``, which the charges on the conductor cancel exactly, so the current
``J`` depends only on ``u`` (seed 000's ``J = 1/2 sigma (w x H) x r + grad phi``, in gaussian
``sigma / 2c``).  For currents closed in the
conductor, ``integral r x (J x B) dV = m x B`` with the induced moment ``m = 1/2 integral r x J dV``
(independent of the origin), and ``m = M u`` with ``M`` a symmetric positive semidefinite 3x3
matrix (``u.M.u`` is the Joule power).  Hence the general law, :func:`eddy_induced_moment_torque`::

    T = (M (w x B)) x B,         w . T = -(w x B) . M (w x B) <= 0

which is the sphere's Eq. (2) for ``M = K 1``, and for a body with 3- or 6-fold symmetry about
body y (the ARRS hexagonal cylinder) ``M = diag(M_xx, M_yy, M_xx)``.  Its quasi-static validity
needs the magnetic Reynolds number ``mu0 sigma w a d`` (shell radius ``a``, thickness ``d``) to be
small: about 7e-3 for a 0.5 m, 1 mm aluminium shell at 3 rpm.

Functions broadcast over leading axes of the vectors (``(3,)`` or ``(N, 3)``).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.special import expit, zeta

Array = NDArray[np.float64]

DYN_CM_S_PER_G2 = 10.0
"""One gaussian eddy coefficient unit, dyn cm s / G^2, in N m s / T^2."""

SIGMA_ALUMINIUM_20C = 3.77e7
"""Static conductivity of pure aluminium at 20 C, S/m (resistivity 2.65e-8 ohm m).  Structural
alloys are lower (6061-T6: 2.5e7 S/m)."""

SERIES_RTOL = 1e-15
"""Relative size of the last term kept in the series of Eq. (5)."""


# --- Sphere: seed 000, Eq. (2) ----------------------------------------------------------------


def eddy_sphere_torque(k: float, omega_body: ArrayLike, b_body: ArrayLike) -> Array:
    """``T = K (w x B) x B = K [B (w.B) - w |B|^2]`` (seed 000, Eq. (2); Vinti 1957).

    ``w . T = -K |w x B|^2 <= 0`` for ``K >= 0``: the torque only removes energy.  It vanishes for
    ``w`` parallel to ``B``, and a spin perpendicular to a constant ``B`` decays as
    ``exp(-K B^2 t / I)``.

    Args:
        k: eddy coefficient ``K``, N m s / T^2 (see :func:`thin_spherical_shell_k`).
        omega_body: body rate, rad/s, shape ``(..., 3)``.
        b_body: field, T, body axes, shape ``(..., 3)``.
    """
    w = np.asarray(omega_body, dtype=float)
    b = np.asarray(b_body, dtype=float)
    return k * np.cross(np.cross(w, b), b)


def thin_spherical_shell_k(radius: float, thickness: float, conductivity: float) -> float:
    """``K = (2 pi / 3) sigma a^4 d`` of a thin conducting spherical shell, N m s / T^2.

    Derivation (SI form of Eq. (3) and of the current quoted after it): the EMF field
    ``(w x r) x B`` equals ``1/2 (u x r) + grad[...]`` with ``u = w x B``; the solenoidal part
    ``J = sigma/2 (u x r)`` is tangential to every sphere about the centre, so it satisfies the
    boundary conditions and ``grad phi`` cancels the rest.  Then::

        T = integral r x (J x B) dV = -sigma/2 integral (r.B) r dV x u
          = -sigma/6 (integral r^2 dV) B x u = sigma/6 (integral r^2 dV) (w x B) x B

    and ``integral r^2 dV = 4 pi a^4 d`` for the shell (``4 pi a^5 / 5`` for the solid sphere,
    giving Hertz's ``2 pi sigma a^5 / 15``, :func:`solid_sphere_k`).  This is the low-frequency
    result of Vinti (1957, BRL Report 1020, cited by seed 000) and of Smythe, *Static and Dynamic
    Electricity* (rotating conducting sphere / shell in a uniform field), valid while the
    shell's magnetic Reynolds number ``mu0 sigma w a d`` is small (self-shielding neglected).

    Args:
        radius: mean radius ``a``, m.
        thickness: wall thickness ``d``, m (``d << a``).
        conductivity: ``sigma``, S/m.
    """
    return 2.0 * math.pi / 3.0 * conductivity * radius**4 * thickness


def solid_sphere_k(radius: float, conductivity: float) -> float:
    """``K = (2 pi / 15) sigma a^5`` of a solid conducting sphere (Hertz), N m s / T^2."""
    return 2.0 * math.pi / 15.0 * conductivity * radius**5


# --- General induced-moment law ---------------------------------------------------------------


def eddy_induced_moment_torque(m_tensor: ArrayLike, omega_body: ArrayLike, b_body: ArrayLike) -> Array:
    """``T = (M (w x B)) x B``: exact quasi-static eddy torque of any thin-walled conductor.

    ``M`` (N m s / T^2) maps ``u = w x B`` to the induced magnetic moment ``m = M u`` (A m^2); it
    is symmetric positive semidefinite, so ``w . T = -u.M.u <= 0`` (see the module docstring).
    ``M = K 1`` is the sphere, Eq. (2).  For the ARRS hexagon ``M = diag(p1, p2, p1)`` in the
    notation of Eq. (4) (:func:`arrs_eddy_tensor`).

    Args:
        m_tensor: the diagonal ``(M_xx, M_yy, M_zz)``, shape ``(3,)``, or the full ``(3, 3)``.
        omega_body: body rate, rad/s, shape ``(..., 3)``.
        b_body: field, T, body axes, shape ``(..., 3)``.
    """
    m = np.asarray(m_tensor, dtype=float)
    w = np.asarray(omega_body, dtype=float)
    b = np.asarray(b_body, dtype=float)
    u = np.cross(w, b)
    if m.shape == (3,):
        moment = m * u
    elif m.shape == (3, 3):
        moment = np.einsum("ij,...j->...i", m, u)
    else:
        raise ValueError(f"m_tensor must have shape (3,) or (3, 3), got {m.shape}")
    return np.cross(moment, b)


# --- ARRS three-coefficient model: seed 000, Eq. (4) ------------------------------------------


def eddy_three_coefficient_torque(p: ArrayLike, omega_body: ArrayLike, b_body: ArrayLike) -> Array:
    """Seed 000's three-coefficient eddy torque of the ARRS configuration, Eq. (4), in SI.

    Eq. (4) is written with ``H = B / mu0`` in gaussian units (``mu0 = 1``, so ``H`` = ``B`` in
    gauss); here ``B`` is in tesla and ``p`` in N m s / T^2, so that the paper's values in
    ft lb s / G^2 convert by ``FT_LBF / GAUSS**2`` (1.3558e8).  With ``p = (p1, p2, p3) >= 0``
    and the spin axis body y::

        T_x = -p1 (w_x B_y^2 - w_y B_x B_y) - p2 (w_x B_z^2 - w_z B_x B_z)
        T_y = -p3 [w_y (B_x^2 + B_z^2) - w_x B_x B_y - w_z B_y B_z]
        T_z = -p1 (w_z B_y^2 - w_y B_y B_z) - p2 (w_z B_x^2 - w_x B_x B_z)

    **Changed from the print: the sign of T_y.**  Eq. (4) prints ``T_y = +p3 [...]``; with the
    positive ``p3 = 6.226e-6`` the paper quotes, that torque *spins the body up* (``w.T > 0`` for
    ``w = w_y y``, ``B`` in the x-z plane) and does not reduce to the sphere.  With ``-p3``,
    ``p1 = p2 = p3 = K`` gives exactly ``K (w x B) x B`` component by component
    (``T_x`` and ``T_z`` are printed correctly).  The printed Eq. (5) itself evaluates to
    ``p3 = -3 p1`` (negative), so printed (4) and (5) together decay the spin; the quoted values
    are magnitudes.

    **Not changed, but physically inconsistent unless p3 = p1.**  Exactly, the eddy torque is
    ``(M (w x B)) x B`` with ``M = diag(p1, p2, p1)`` for the 6-fold-symmetric ARRS
    (:func:`eddy_induced_moment_torque`): ``T_x`` and ``T_z`` above identify ``M_xx = M_zz = p1``
    (cylinder panels) and ``M_yy = p2`` (solar panels), and the same ``M_xx, M_zz`` multiply
    ``T_y``, so the T_y coefficient must be ``p1``.  The printed Eq. (5) gives
    ``|p3| = 3 p1`` identically for every dimension (the quoted 6.226 / 2.075 = 3.0005), a
    factor-3 slip in the paper.  For ``p3 != p1`` this model is *not* dissipative for every
    ``(w, B)``: with ``X = B_y (w_x, w_z)`` and ``Y = w_y (B_x, B_z)``::

        -w.T = p2 (w x B)_y^2 + (p1 + p3)/2 |X - Y|^2 + (p1 - p3)/2 (|X|^2 - |Y|^2)

    which is >= 0 whenever ``(p1 - p3)(|X|^2 - |Y|^2) >= 0`` -- for the paper's ``p3 > p1`` that
    is ``|B_y| |w_perp| <= |w_y| |B_perp|``, i.e. always for a spinner unless ``B`` is within the
    spin-axis cone of the nutation angle -- and negative for ``X`` slightly longer than ``Y``.
    This function keeps the paper's model (it is what the paper's runs used, with ``p3 = K``
    and ``p1, p2`` scaled); pass ``p3 = p1`` or use :func:`eddy_induced_moment_torque` for the
    physically consistent torque.

    Args:
        p: ``(p1, p2, p3)``, N m s / T^2.
        omega_body: body rate, rad/s, shape ``(..., 3)``.
        b_body: field ``B`` (the paper's ``H``, in SI), T, body axes, shape ``(..., 3)``.
    """
    p1, p2, p3 = np.asarray(p, dtype=float)
    w = np.asarray(omega_body, dtype=float)
    b = np.asarray(b_body, dtype=float)
    wx, wy, wz = w[..., 0], w[..., 1], w[..., 2]
    bx, by, bz = b[..., 0], b[..., 1], b[..., 2]
    tx = -p1 * (wx * by**2 - wy * bx * by) - p2 * (wx * bz**2 - wz * bx * bz)
    ty = -p3 * (wy * (bx**2 + bz**2) - wx * bx * by - wz * by * bz)
    tz = -p1 * (wz * by**2 - wy * by * bz) - p2 * (wz * bx**2 - wx * bx * bz)
    return np.stack(np.broadcast_arrays(tx, ty, tz), axis=-1)


# --- The series of Eq. (5) --------------------------------------------------------------------


def _odd_lambda(k: int) -> float:
    """``sum over odd m of m^-k = (1 - 2^-k) zeta(k)``."""
    return (1.0 - 2.0**-k) * float(zeta(k))


def _tanh_series(k: int, ratio: float) -> float:
    """``sum over odd m of tanh(m pi ratio / 2) / (m pi)^k`` to full precision.

    Split as ``lambda(k) - sum e_m / m^k`` with ``e_m = 1 - tanh(m pi ratio / 2) = 2 expit(-m pi
    ratio)`` (no cancellation in ``e_m``); the closed part is ``(1 - 2^-k) zeta(k)``.  The terms
    ``e_m / m^k`` are positive and decrease at least geometrically, by ``q = exp(-2 pi ratio)`` per
    term asymptotically, so the sum stops at the first term below
    ``SERIES_RTOL * (1 - q) * |result|``: the neglected tail is below ``SERIES_RTOL`` relative.
    """
    closed = _odd_lambda(k)
    q = math.exp(-2.0 * math.pi * ratio)
    # e_m < 1e-40 once m pi ratio > 93: no term beyond that can matter.
    n_cap = math.ceil(93.0 / (math.pi * ratio) / 2.0) + 2
    m = 2.0 * np.arange(1, n_cap + 1) - 1.0
    terms = 2.0 * expit(-m * math.pi * ratio) / m**k
    running = closed - np.cumsum(terms)
    small = terms < SERIES_RTOL * (1.0 - q) * np.abs(running)
    n_keep = int(np.argmax(small)) + 1 if np.any(small) else n_cap
    return float(running[n_keep - 1] / math.pi**k)


def rectangle_series(k: int, length: float, width: float, n_terms: int | None = None) -> float:
    """``S_k = sum_{n>=1} A_m / (m pi)^k``, ``m = 2n - 1``, ``A_m = tanh(m pi L / 2W) +
    (L/W)^4 tanh(m pi W / 2L)``: the series of seed 000, Eq. (5) (``B`` is the same with
    ``L, W -> h, d``).

    With ``n_terms=None`` the sum is evaluated to full precision: each of the two tanh series is
    split into a closed form (``(1 - 2^-k) zeta(k)`` for the odd ``m^-k``) minus an exponentially
    decaying remainder, truncated when its terms fall below ``SERIES_RTOL`` (1e-15) relative
    (:func:`_tanh_series`).  With an integer ``n_terms`` the plain partial sum of the first
    ``n_terms`` terms is returned, as the paper would have summed it (for convergence checks; its
    error is about ``(1 + (L/W)^4) / (2 (k - 1) pi^k (2N)^(k-1))``).
    """
    ratio4 = (length / width) ** 4
    if n_terms is not None:
        m = 2.0 * np.arange(1, n_terms + 1) - 1.0
        a = np.tanh(m * np.pi * length / (2 * width)) + ratio4 * np.tanh(m * np.pi * width / (2 * length))
        return float(np.sum(a / (m * np.pi) ** k))
    return _tanh_series(k, length / width) + ratio4 * _tanh_series(k, width / length)


def thin_rectangular_plate_k(length: float, width: float, thickness: float, conductivity: float) -> float:
    """Induced-moment coefficient ``c`` of one thin conducting rectangular plate, N m s / T^2.

    A plate of sides ``L x W``, thickness ``t`` and unit normal ``n``, electrically isolated,
    acquires the moment ``m = c (n . (w x B)) n``, so its torque is ``c (n.(w x B)) n x B``, for any
    position of the plate relative to the centre of mass.  In the plate the current is
    ``J = grad(psi) x n`` with the stream function solving the Dirichlet problem
    ``lap psi = -sigma n.(w x B)``, ``psi = 0`` on the edges (no current across them); then
    ``m = t integral psi dA n``.  With ``psi = sigma (n.u) Phi``, ``lap Phi = -1``: Prandtl's torsion
    problem, ``integral Phi dA = J_t / 4`` (``J_t`` the Saint-Venant torsion constant of the
    rectangle).  Its series, symmetrised in ``L`` and ``W``, is the ``(1/m pi)^5`` series of
    seed 000 Eq. (5)::

        c = sigma t [ (L W^3 + W L^3) / 24 - 8 W^4 S_5(L, W) ]
          = sigma t [ L W^3 / 12 - 16 W^4 sum_m tanh(m pi L / 2W) / (m pi)^5 ]   (either side as L)

    and is evaluated by the second form with ``L >= W`` (no cancellation; the symmetrised form
    loses about ``log10((L/W)^2 / 2)`` digits).  Limits: ``L >> W``: ``c -> sigma t L W^3 / 12``;
    square of side ``a``: ``c = 0.0351443 sigma t a^4``.
    """
    long_side, short_side = max(length, width), min(length, width)
    s = _tanh_series(5, long_side / short_side)
    return conductivity * thickness * (long_side * short_side**3 / 12.0 - 16.0 * short_side**4 * s)


def arrs_eddy_coefficients(
    sigma: float,
    tau: float,
    L: float,
    W: float,
    L1: float,
    eps: float,
    h: float,
    d: float,
    n_terms: int | None = None,
) -> tuple[float, float, float]:
    """``(p1, p2, p3)`` of seed 000, Eq. (5), as printed, in SI (N m s / T^2).

    Inputs: ``sigma`` in S/m; cylinder panels of thickness ``tau``, length ``L`` (along the spin
    axis y) and width ``W`` (side of the hexagon, apothem ``a = sqrt(3) W / 2``); ``L1`` the
    distance from the centre of mass to the cylinder end opposite the solar panels; six solar
    panels of thickness ``eps``, length ``h`` (radial) and width ``d``.  All lengths in m.  The
    paper's gaussian form (``sigma c^-2`` with ``sigma`` in 1/s, lengths in cm, ``p`` in
    dyn cm s / G^2) becomes this SI form by reading ``sigma c^-2`` as ``sigma`` in S/m (module
    docstring).  With ``D = L1 L - L^2/2``, ``S_k = rectangle_series(k, L, W)`` and
    ``S'_k = rectangle_series(k, h, d)``::

        p1 = sigma tau [W L^3/2 + L W^3/8 - 3/4 L1 L^2 W + 3/2 L W D - 12 W^2 D S_3 - 24 W^4 S_5]
        p2 = sigma eps [-3 a d h^2 - 9/8 d h^3 - 1/8 d^3 h + 24 d^2 (a h + h^2/2) S'_3 - 48 d^4 S'_5]
        p3 = -sigma tau [-3/8 W^3 L - 3/8 W L^3 - 9/4 W L D + 36 W^2 D S_3 + 72 W^4 S_5]

    Reading of the print: the OCR of ``p2`` lost the operator before ``24 d^2 (a h + h^2/2) S'_3``
    (it shows a line-end ``x``, which would multiply two terms of different dimensions); it is
    taken as ``+``, the sign that the pattern of ``p1`` predicts for a radial offset.  ``p3`` is
    returned with the sign of the printed bracket reversed: the bracket equals ``-3 p1``
    identically (expand it), the paper quotes ``p3 = +6.226e-6`` (= 3.0005 x its ``p1``), and
    :func:`eddy_three_coefficient_torque` takes positive ``p3``.

    What the series are: each panel is a thin isolated plate whose eddy current follows a stream
    function solving ``lap psi = -sigma n.(w x B)`` with ``psi = 0`` on its edges (the Neumann
    problem for the potential turned into a Dirichlet problem by the Cauchy-Riemann relations,
    as the paper says).  The ``S_5`` terms with the ``L W^3/8`` term are the exact torsion-series
    result, ``3 c_side`` and ``6 c_solar`` (:func:`thin_rectangular_plate_k`); the ``D``,
    ``a``-dependent and ``S_3`` terms depend on where each plate sits relative to the centre of
    mass, which the exact result does not (a closed current loop's moment has no origin), so
    they are an error of the paper's torque integration.  For ``L1 = L/2`` the printed ``p1``
    equals the exact ``3 c_side``; ``p2`` is not the exact ``6 c_solar`` for any ``a > 0``.  Use
    :func:`arrs_eddy_tensor` for the exact coefficients.

    Returns:
        ``(p1, p2, p3)``, N m s / T^2 (divide by ``FT_LBF / GAUSS**2`` for ft lb s / G^2).
    """
    a = math.sqrt(3.0) * W / 2.0
    dd = L1 * L - L**2 / 2.0
    s3 = rectangle_series(3, L, W, n_terms)
    s5 = rectangle_series(5, L, W, n_terms)
    s3p = rectangle_series(3, h, d, n_terms)
    s5p = rectangle_series(5, h, d, n_terms)
    p1 = (
        W * L**3 / 2.0
        + L * W**3 / 8.0
        - 0.75 * L1 * L**2 * W
        + 1.5 * L * W * dd
        - 12.0 * W**2 * dd * s3
        - 24.0 * W**4 * s5
    )
    p2 = (
        -3.0 * a * d * h**2
        - 9.0 / 8.0 * d * h**3
        - d**3 * h / 8.0
        + 24.0 * d**2 * (a * h + h**2 / 2.0) * s3p
        - 48.0 * d**4 * s5p
    )
    p3_printed = (
        -3.0 / 8.0 * W**3 * L
        - 3.0 / 8.0 * W * L**3
        - 9.0 / 4.0 * W * L * dd
        + 36.0 * W**2 * dd * s3
        + 72.0 * W**4 * s5
    )
    return sigma * tau * p1, sigma * eps * p2, -sigma * tau * p3_printed


def arrs_eddy_tensor(sigma: float, tau: float, L: float, W: float, eps: float, h: float, d: float) -> Array:
    """Exact ``diag(M)`` of the ARRS skin for :func:`eddy_induced_moment_torque`, N m s / T^2.

    Six isolated cylinder panels ``L x W x tau`` with normals in the x-z plane, 60 deg apart
    (``sum n n^T = 3 (xx + zz)``), and six isolated solar panels ``h x d x eps`` with normal y
    (``sum n n^T = 6 yy``)::

        M = diag(3 c(L, W, tau), 6 c(h, d, eps), 3 c(L, W, tau)),  c = thin_rectangular_plate_k

    This is Eq. (4) with ``p1 = 3 c_side``, ``p2 = 6 c_solar`` and ``p3 = p1``, independent of the
    centre-of-mass position ``L1`` and of the apothem ``a``.
    """
    c_side = thin_rectangular_plate_k(L, W, tau, sigma)
    c_solar = thin_rectangular_plate_k(h, d, eps, sigma)
    return np.array([3.0 * c_side, 6.0 * c_solar, 3.0 * c_side])
