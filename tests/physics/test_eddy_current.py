"""Eddy-current torques, seed 000 Eqs. (2)-(5)."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.integrate import solve_ivp
from scipy.special import zeta

from spacecraft_sim import quaternion as quat
from spacecraft_sim.constants import FT_LBF, GAUSS, RPM
from spacecraft_sim.torques.eddy_current import (
    DYN_CM_S_PER_G2,
    SIGMA_ALUMINIUM_20C,
    arrs_eddy_coefficients,
    arrs_eddy_tensor,
    eddy_induced_moment_torque,
    eddy_sphere_torque,
    eddy_three_coefficient_torque,
    rectangle_series,
    solid_sphere_k,
    thin_rectangular_plate_k,
    thin_spherical_shell_k,
)

EDDY_UNIT = FT_LBF / GAUSS**2  # 1 ft lb s / G^2 in N m s / T^2
PAPER_P = np.array([2.075e-6, 7.20e-6, 6.226e-6]) * EDDY_UNIT  # seed 000, after Eq. (5)
B_LEO = 3.0e-5  # T
SPIN = 3.0 * RPM  # ARRS, Table 1

# Components below 1e-30 of the scale are flushed to zero: products of such numbers underflow,
# which tells nothing about the physics.
rates = arrays(np.float64, 3, elements=st.floats(-1.0, 1.0).map(lambda x: x if abs(x) > 1e-30 else 0.0))
fields = arrays(np.float64, 3, elements=st.floats(-6e-5, 6e-5).map(lambda x: x if abs(x) > 1e-35 else 0.0))
coefficient = st.floats(1.0, 1e4)


def _tol(k, w, b):
    """Absolute tolerance for a torque-like quantity of size k |w| |b|^2."""
    return 1e-12 * k * (np.linalg.norm(w) * np.linalg.norm(b) ** 2 + 1e-300)


# --- Units ------------------------------------------------------------------------------------


def test_unit_factors():
    assert EDDY_UNIT == pytest.approx(1.3558e8, rel=1e-4)
    # 1 dyn cm s / G^2 = 1e-7 N m s / 1e-8 T^2.
    assert DYN_CM_S_PER_G2 == pytest.approx(1e-7 / GAUSS**2, rel=1e-15)


# --- Sphere, Eq. (2) --------------------------------------------------------------------------


@given(coefficient, rates, fields)
def test_sphere_expanded_form(k, w, b):
    expected = k * (b * (w @ b) - w * (b @ b))
    np.testing.assert_allclose(eddy_sphere_torque(k, w, b), expected, rtol=0, atol=_tol(k, w, b))


@given(coefficient, rates, fields)
def test_sphere_is_dissipative(k, w, b):
    torque = eddy_sphere_torque(k, w, b)
    power = w @ torque
    u = np.cross(w, b)
    assert power <= _tol(k, w, b) * np.linalg.norm(w)
    assert power == pytest.approx(-k * (u @ u), rel=1e-9, abs=_tol(k, w, b) * np.linalg.norm(w))


@given(coefficient, fields, st.floats(-1e5, 1e5))
def test_sphere_vanishes_for_rate_parallel_to_field(k, b, lam):
    w = lam * b  # rad/s, parallel to B
    assert np.linalg.norm(eddy_sphere_torque(k, w, b)) <= _tol(k, w, b)


@pytest.mark.parametrize("w_parallel", [0.0, 0.05])
def test_sphere_spin_decay_is_exponential(w_parallel):
    # Spherical inertia I (no gyroscopic term), constant B along z, spin along x (plus an optional
    # component along B): the perpendicular rate decays as exp(-K B^2 t / I), the parallel one stays.
    k = thin_spherical_shell_k(0.6, 1.5e-3, SIGMA_ALUMINIUM_20C)
    inertia = 88.0  # kg m^2, the ARRS I_y
    b = np.array([0.0, 0.0, 5e-5])
    w0 = np.array([SPIN, 0.0, w_parallel])
    tau = inertia / (k * (b @ b))  # decay time, s
    t_end = 2.0 * tau
    sol = solve_ivp(
        lambda t, w: eddy_sphere_torque(k, w, b) / inertia,
        (0.0, t_end),
        w0,
        rtol=1e-13,
        atol=1e-20,
        dense_output=True,
    )
    assert sol.success
    t = np.linspace(0.0, t_end, 9)
    w = sol.sol(t)
    np.testing.assert_allclose(w[0], SPIN * np.exp(-t / tau), rtol=1e-12, atol=0)  # measured: 7.2e-14
    np.testing.assert_allclose(w[1], 0.0, rtol=0, atol=1e-15 * SPIN)  # measured: 0
    np.testing.assert_allclose(w[2], w_parallel, rtol=0, atol=1e-15 * SPIN)  # measured: 0


def test_thin_shell_solves_the_boundary_value_problem():
    # The shell's current is J = sigma/2 (u x r), u = w x B.  Check that (i) it is Ohm's law with
    # the motional EMF (w x r) x B and a single-valued potential phi = r^2 (w.B)/2 - (w.r)(B.r)/2,
    # (ii) it is tangential to the shell (no current leaves it), and (iii) integrating
    # r x (J x B) over the shell gives K (w x B) x B with K = thin_spherical_shell_k.
    rng = np.random.default_rng(4)
    sigma, a, d = SIGMA_ALUMINIUM_20C, 0.7, 1e-3
    w, b = rng.normal(size=3), rng.normal(size=3) * B_LEO
    u = np.cross(w, b)

    def current(r):
        return 0.5 * sigma * np.cross(u, r)

    def phi(r):
        return 0.5 * (r @ r) * (w @ b) - 0.5 * (w @ r) * (b @ r)

    def grad_phi(r):
        return r * (w @ b) - 0.5 * (w * (b @ r) + b * (w @ r))

    for r in rng.normal(size=(10, 3)):
        emf = np.cross(np.cross(w, r), b)
        np.testing.assert_allclose(
            current(r), sigma * (emf - grad_phi(r)), rtol=1e-12, atol=1e-12 * sigma * B_LEO
        )
        # grad_phi is the gradient of phi (central differences, exact for a quadratic).
        fd = np.array([(phi(r + 1e-3 * e) - phi(r - 1e-3 * e)) / 2e-3 for e in np.eye(3)])
        np.testing.assert_allclose(fd, grad_phi(r), rtol=1e-9, atol=1e-12 * B_LEO)
        assert abs(current(r) @ r) <= 1e-12 * sigma * B_LEO * (r @ r) * np.linalg.norm(w)

    # Gauss-Legendre in cos(theta) x uniform in phi: exact for these low-degree polynomials.
    x, wx = np.polynomial.legendre.leggauss(8)
    ph = np.linspace(0.0, 2.0 * np.pi, 16, endpoint=False)
    torque = np.zeros(3)
    for ct, wt in zip(x, wx, strict=True):
        st_ = math.sqrt(1.0 - ct * ct)
        for p in ph:
            r = a * np.array([st_ * math.cos(p), st_ * math.sin(p), ct])
            torque += np.cross(r, np.cross(current(r), b)) * wt * (2.0 * np.pi / 16) * a * a * d
    k = thin_spherical_shell_k(a, d, sigma)
    assert k == pytest.approx(2.0 * np.pi / 3.0 * sigma * a**4 * d, rel=1e-15)
    np.testing.assert_allclose(torque, eddy_sphere_torque(k, w, b), rtol=1e-12)


def test_thin_shell_is_the_difference_of_solid_spheres():
    sigma, a, d = SIGMA_ALUMINIUM_20C, 0.5, 1e-4
    nested = solid_sphere_k(a + d / 2, sigma) - solid_sphere_k(a - d / 2, sigma)
    assert thin_spherical_shell_k(a, d, sigma) == pytest.approx(nested, rel=1e-7)


# --- General induced-moment law ---------------------------------------------------------------


def _psd(rng: np.random.Generator, scale: float = 1e3) -> np.ndarray:
    a = rng.normal(size=(3, 3))
    return scale * a @ a.T


@settings(max_examples=200)
@given(rates, fields, st.integers(0, 2**32 - 1))
def test_induced_moment_law_is_dissipative_and_covariant(w, b, seed):
    rng = np.random.default_rng(seed)
    m = _psd(rng)
    torque = eddy_induced_moment_torque(m, w, b)
    u = np.cross(w, b)
    scale = np.linalg.norm(m) * (np.linalg.norm(w) * np.linalg.norm(b) ** 2 + 1e-300)
    assert w @ torque == pytest.approx(-u @ m @ u, rel=1e-9, abs=1e-12 * scale * np.linalg.norm(w))
    assert w @ torque <= 1e-12 * scale * np.linalg.norm(w)
    c = quat.dcm(quat.normalize(rng.normal(size=4)))
    rotated = eddy_induced_moment_torque(c @ m @ c.T, c @ w, c @ b)
    np.testing.assert_allclose(rotated, c @ torque, rtol=0, atol=1e-12 * scale)


@given(coefficient, rates, fields)
def test_induced_moment_law_reduces_to_the_sphere(k, w, b):
    np.testing.assert_allclose(
        eddy_induced_moment_torque([k, k, k], w, b), eddy_sphere_torque(k, w, b), rtol=0, atol=_tol(k, w, b)
    )
    np.testing.assert_allclose(
        eddy_induced_moment_torque(k * np.eye(3), w, b),
        eddy_sphere_torque(k, w, b),
        rtol=0,
        atol=_tol(k, w, b),
    )


def test_induced_moment_law_rejects_bad_shapes():
    with pytest.raises(ValueError):
        eddy_induced_moment_torque(np.ones(4), np.ones(3), np.ones(3))


# --- Three-coefficient model, Eq. (4) ---------------------------------------------------------


@given(coefficient, rates, fields)
def test_three_coefficient_reduces_to_sphere(k, w, b):
    np.testing.assert_allclose(
        eddy_three_coefficient_torque([k, k, k], w, b),
        eddy_sphere_torque(k, w, b),
        rtol=0,
        atol=_tol(k, w, b),
    )


def test_three_coefficient_spin_axis_sign():
    # The printed "T_y = +p3 [...]" would spin the ARRS up; the implemented form decays it.
    w = np.array([0.0, SPIN, 0.0])
    b = np.array([B_LEO, 0.0, 0.0])
    torque = eddy_three_coefficient_torque(PAPER_P, w, b)
    np.testing.assert_allclose(torque, [0.0, -PAPER_P[2] * SPIN * B_LEO**2, 0.0], rtol=1e-15)
    assert w @ torque < 0.0


@given(coefficient, coefficient, rates, fields)
def test_three_coefficient_with_p3_equal_p1_is_the_exact_law(p1, p2, w, b):
    exact = eddy_induced_moment_torque([p1, p2, p1], w, b)
    model = eddy_three_coefficient_torque([p1, p2, p1], w, b)
    tol = _tol(max(p1, p2), w, b)
    np.testing.assert_allclose(model, exact, rtol=0, atol=tol)
    assert w @ model <= tol * np.linalg.norm(w)


@given(coefficient, coefficient, coefficient, rates, fields)
def test_three_coefficient_power_identity(p1, p2, p3, w, b):
    # -w.T = p2 (w x B)_y^2 + (p1 + p3)/2 |X - Y|^2 + (p1 - p3)/2 (|X|^2 - |Y|^2),
    # X = B_y (w_x, w_z), Y = w_y (B_x, B_z).
    x = b[1] * w[[0, 2]]
    y = w[1] * b[[0, 2]]
    u_y = np.cross(w, b)[1]
    expected = p2 * u_y**2 + 0.5 * (p1 + p3) * (x - y) @ (x - y) + 0.5 * (p1 - p3) * (x @ x - y @ y)
    power = -w @ eddy_three_coefficient_torque([p1, p2, p3], w, b)
    assert power == pytest.approx(expected, rel=1e-9, abs=_tol(max(p1, p2, p3), w, b) * np.linalg.norm(w))


@given(st.floats(1.0, 1e4), st.floats(1.0, 4.0), coefficient, rates, fields)
def test_three_coefficient_dissipative_in_the_spinner_regime(p1, ratio, p2, w, b):
    # For p3 >= p1 (the paper's p3 = 3 p1) the model is dissipative whenever
    # |B_y| |w_perp| <= |w_y| |B_perp|: every spinner attitude except B inside the nutation cone.
    assume(abs(b[1]) * np.linalg.norm(w[[0, 2]]) <= abs(w[1]) * np.linalg.norm(b[[0, 2]]))
    p = [p1, p2, ratio * p1]
    assert w @ eddy_three_coefficient_torque(p, w, b) <= _tol(max(p), w, b) * np.linalg.norm(w)


def test_three_coefficient_with_p3_not_p1_can_inject_energy():
    # Why Eq. (4) with independent p3 is not physical: with w nearly parallel to B (X slightly
    # longer than Y) the paper's p3 = 3 p1 gives w.T > 0.
    b = np.array([B_LEO, B_LEO, 0.0])
    w = np.array([1.05, 1.0, 0.0]) * SPIN
    assert w @ eddy_three_coefficient_torque(PAPER_P, w, b) > 0.0
    assert w @ eddy_three_coefficient_torque([PAPER_P[0], PAPER_P[1], PAPER_P[0]], w, b) < 0.0


def test_vectorized_over_leading_axis():
    rng = np.random.default_rng(5)
    w, b = rng.normal(size=(30, 3)), rng.normal(size=(30, 3)) * B_LEO
    m = _psd(rng)
    for fn, arg in [
        (eddy_sphere_torque, 100.0),
        (eddy_three_coefficient_torque, PAPER_P),
        (eddy_induced_moment_torque, m),
        (eddy_induced_moment_torque, PAPER_P),
    ]:
        batch = fn(arg, w, b)
        assert batch.shape == (30, 3)
        for i in range(30):
            np.testing.assert_allclose(batch[i], fn(arg, w[i], b[i]), rtol=1e-14, atol=1e-30)


# --- The series of Eq. (5) and the thin-plate coefficient -------------------------------------


@pytest.mark.parametrize("k", [3, 5])
@pytest.mark.parametrize("length, width", [(1.0, 1.0), (0.77, 0.385), (0.385, 0.77), (3.0, 0.2)])
def test_series_converges_to_the_accelerated_sum(k, length, width):
    full = rectangle_series(k, length, width)
    bound = (1.0 + (length / width) ** 4) / (2.0 * (k - 1) * np.pi**k)
    previous = np.inf
    for n in (10, 100, 1000, 10000):
        err = abs(rectangle_series(k, length, width, n) - full)
        # The tail of the plain partial sum is (1 + (L/W)^4) sum_{m > 2N} m^-k / pi^k.
        # (plus the rounding of the plain float sum, ~1e-16 per term of size (1 + (L/W)^4) / pi^k)
        assert err <= 1.01 * bound / (2.0 * n) ** (k - 1) + 1e-15 * np.sqrt(n) * (1.0 + (length / width) ** 4)
        assert err <= previous
        previous = err
    # Each of the two terms of A_m is below its limit, so the sum is below the closed form.
    closed = (1.0 + (length / width) ** 4) * (1.0 - 2.0**-k) * zeta(k) / np.pi**k
    assert 0.0 < full < closed


def test_plate_coefficient_is_the_torsion_constant():
    # c = sigma t J_t / 4 with J_t the Saint-Venant torsion constant of the rectangle:
    # square 0.1406 a^4; L/W = 2: 0.229 L W^3; L/W = 10: 0.312 L W^3 (Timoshenko & Goodier);
    # thin strip: J_t = L W^3 / 3 (1 - 0.6302 W / L) up to exponentially small terms.
    assert 4.0 * thin_rectangular_plate_k(1.0, 1.0, 1.0, 1.0) == pytest.approx(0.140577, rel=1e-5)
    assert 4.0 * thin_rectangular_plate_k(2.0, 1.0, 1.0, 1.0) / 2.0 == pytest.approx(0.2287, rel=1e-3)
    assert 4.0 * thin_rectangular_plate_k(10.0, 1.0, 1.0, 1.0) / 10.0 == pytest.approx(0.3123, rel=1e-3)
    lam5 = (1.0 - 2.0**-5) * 1.0369277551433699
    strip = 50.0 / 3.0 * (1.0 - 192.0 / np.pi**5 * lam5 / 50.0)
    assert 4.0 * thin_rectangular_plate_k(50.0, 1.0, 1.0, 1.0) == pytest.approx(strip, rel=1e-12)
    assert thin_rectangular_plate_k(0.3, 0.8, 2e-3, 3e7) == pytest.approx(
        thin_rectangular_plate_k(0.8, 0.3, 2e-3, 3e7), rel=1e-14
    )


@pytest.mark.parametrize("length, width", [(1.0, 1.0), (0.77, 0.385), (0.3, 0.8), (5.0, 0.7)])
def test_plate_coefficient_equals_the_symmetrised_eq5_series(length, width):
    # The form of Eq. (5): c = sigma t [(L W^3 + W L^3)/24 - 8 W^4 S_5(L, W)].
    symmetrised = (length * width**3 + width * length**3) / 24.0 - 8.0 * width**4 * rectangle_series(
        5, length, width
    )
    assert thin_rectangular_plate_k(length, width, 1.0, 1.0) == pytest.approx(symmetrised, rel=1e-13)


def _plate_torque_fv(center, e1, e2, length, width, thickness, sigma, w, b, n1=120, n2=90):
    """Eddy torque on a thin isolated plate from Ohm's law and charge conservation alone.

    Finite volumes on an n1 x n2 cell grid: the current across each interior cell face is
    sigma (E_t - dphi/ds) with the full motional EMF E = (w x r) x B at the face (r from the centre
    of mass, including the plate's offset), no current crosses the edges, and each cell conserves
    charge; the torque sums r x (J x B) over the faces (staggered midpoint rule).  No stream
    function and no decomposition of the EMF are used.
    """
    h1, h2 = length / n1, width / n2
    idx = np.arange(n1 * n2).reshape(n1, n2)
    s1 = -length / 2 + (np.arange(n1) + 0.5) * h1
    s2 = -width / 2 + (np.arange(n2) + 0.5) * h2

    def emf(p1, p2):
        r = center + p1[..., None] * e1 + p2[..., None] * e2
        return np.cross(np.cross(w, r), b), r

    # Faces normal to e1 between cells (i, j) and (i+1, j); faces normal to e2 likewise.
    f1_s1, f1_s2 = np.meshgrid(-length / 2 + h1 * np.arange(1, n1), s2, indexing="ij")
    f2_s1, f2_s2 = np.meshgrid(s1, -width / 2 + h2 * np.arange(1, n2), indexing="ij")
    emf1, r1 = emf(f1_s1, f1_s2)
    emf2, r2 = emf(f2_s1, f2_s2)
    e1_face = emf1 @ e1
    e2_face = emf2 @ e2
    rows, cols, vals = [], [], []
    rhs = np.zeros(n1 * n2)
    # Flux out of cell a into cell b across a face of length ell: sigma ell (E - (phi_b - phi_a)/h).
    for a_idx, b_idx, e_face, ell, h in (
        (idx[:-1, :], idx[1:, :], e1_face, h2, h1),
        (idx[:, :-1], idx[:, 1:], e2_face, h1, h2),
    ):
        g = sigma * ell / h
        a_f, b_f, e_f = a_idx.ravel(), b_idx.ravel(), e_face.ravel()
        # Conservation in a: sum of outward fluxes = 0 -> g (phi_b - phi_a) terms move to A.
        rows += [a_f, a_f, b_f, b_f]
        cols += [a_f, b_f, b_f, a_f]
        vals += [np.full_like(e_f, g), np.full_like(e_f, -g), np.full_like(e_f, g), np.full_like(e_f, -g)]
        np.add.at(rhs, a_f, -sigma * ell * e_f)
        np.add.at(rhs, b_f, sigma * ell * e_f)
    a_mat = sp.csr_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n1 * n2,) * 2
    )
    # The Neumann problem fixes phi up to a constant: pin cell 0.
    a_mat = a_mat.tolil()
    a_mat[0, :] = 0.0
    a_mat[0, 0] = 1.0
    rhs[0] = 0.0
    phi = spla.spsolve(a_mat.tocsc(), rhs).reshape(n1, n2)
    j1 = sigma * (e1_face - np.diff(phi, axis=0) / h1)
    j2 = sigma * (e2_face - np.diff(phi, axis=1) / h2)
    da = thickness * h1 * h2
    torque = np.sum(np.cross(r1, np.cross(j1[..., None] * e1, b)), axis=(0, 1)) * da
    torque += np.sum(np.cross(r2, np.cross(j2[..., None] * e2, b)), axis=(0, 1)) * da
    return torque


@pytest.mark.parametrize(
    "center",
    [np.zeros(3), np.array([0.333, 0.4, 0.0]), np.array([1.5, -2.0, 0.7])],
    ids=["at-cm", "arrs-side-panel-offset", "far-offset"],
)
def test_plate_coefficient_against_finite_volumes(center):
    # One ARRS-like cylinder panel (0.77 m x 0.385 m x 1 mm aluminium), tilted, at several
    # offsets from the centre of mass, in a generic field and rate.  The series coefficient
    # predicts T = c (n.(w x B)) n x B whatever the offset; the finite-volume solution must agree
    # within 1 % (the grid's error is about 1e-4).
    rng = np.random.default_rng(6)
    c_rot = quat.dcm(quat.normalize(rng.normal(size=4)))
    e1, e2 = c_rot[:, 0], c_rot[:, 1]
    n = np.cross(e1, e2)
    length, width, thickness, sigma = 0.77, 0.385, 1e-3, SIGMA_ALUMINIUM_20C
    w = np.array([0.01, SPIN, -0.02])
    b = np.array([2.0e-5, -1.0e-5, 2.5e-5])
    c = thin_rectangular_plate_k(length, width, thickness, sigma)
    expected = np.cross(c * (n @ np.cross(w, b)) * n, b)
    coarse = _plate_torque_fv(center, e1, e2, length, width, thickness, sigma, w, b, 60, 45)
    torque = _plate_torque_fv(center, e1, e2, length, width, thickness, sigma, w, b, 120, 90)
    np.testing.assert_allclose(torque, expected, rtol=0, atol=1e-2 * np.linalg.norm(expected))
    np.testing.assert_allclose(torque, expected, rtol=0, atol=1e-3 * np.linalg.norm(expected))
    # Second-order convergence: Richardson's extrapolation of the two grids lands on the series.
    richardson = (4.0 * torque - coarse) / 3.0
    np.testing.assert_allclose(richardson, expected, rtol=0, atol=2e-5 * np.linalg.norm(expected))


# --- Eq. (5) ----------------------------------------------------------------------------------


@settings(max_examples=50)
@given(
    st.floats(0.2, 2.0), st.floats(0.2, 1.5), st.floats(0.0, 1.0), st.floats(0.1, 1.5), st.floats(0.1, 1.5)
)
def test_printed_p3_is_three_times_p1(length, width, l1_fraction, h, d):
    # The printed bracket of p3 is -3 x the printed p1 for every dimension; the paper's quoted
    # values show it: 6.226 / 2.075 = 3.0005.
    p1, _, p3 = arrs_eddy_coefficients(
        SIGMA_ALUMINIUM_20C, 1e-3, length, width, l1_fraction * length, 1e-3, h, d
    )
    scale = SIGMA_ALUMINIUM_20C * 1e-3 * max(length, width) ** 5
    assert p3 == pytest.approx(3.0 * p1, rel=1e-12, abs=1e-15 * scale)  # measured: ~1e-16
    assert PAPER_P[2] / PAPER_P[0] == pytest.approx(3.0, abs=1e-3)


def test_printed_p1_is_exact_only_with_the_cm_at_mid_cylinder():
    sigma, tau, length, width = SIGMA_ALUMINIUM_20C, 1e-3, 0.77, 0.385
    exact = arrs_eddy_tensor(sigma, tau, length, width, 1e-3, 0.6, 0.6)
    p_mid = arrs_eddy_coefficients(sigma, tau, length, width, length / 2, 1e-3, 0.6, 0.6)
    assert p_mid[0] == pytest.approx(exact[0], rel=1e-12)
    assert exact[0] == pytest.approx(exact[2], rel=1e-15)
    # Moving the cm changes the printed p1 (a spurious dependence; see the FV test above).
    p_off = arrs_eddy_coefficients(sigma, tau, length, width, 0.4 * length, 1e-3, 0.6, 0.6)
    assert abs(p_off[0] / p_mid[0] - 1.0) > 1.0


def test_eq5_series_truncation_converges():
    args = (SIGMA_ALUMINIUM_20C, 1e-3, 0.77, 0.385, 0.35, 1e-3, 0.5, 0.3)
    full = np.array(arrs_eddy_coefficients(*args))
    errors = [
        np.max(np.abs(np.array(arrs_eddy_coefficients(*args, n_terms=n)) - full) / np.abs(full))
        for n in (10, 100, 1000, 10000)
    ]
    assert all(e2 < e1 / 50.0 for e1, e2 in itertools.pairwise(errors))  # ~N^-2: a factor 100 a decade
    assert errors[-1] < 1e-8


def test_eq5_gaussian_to_si():
    # Evaluating the same formula the paper's way -- sigma c^-2 with sigma in 1/s, lengths in cm --
    # gives dyn cm s / G^2, which is 10 N m s / T^2.
    eps0 = 8.8541878128e-12
    c_cgs = 2.99792458e10
    sigma = SIGMA_ALUMINIUM_20C
    dims_m = (1e-3, 0.77, 0.385, 0.35, 1e-3, 0.5, 0.3)
    si = np.array(arrs_eddy_coefficients(sigma, *dims_m))
    sigma_gaussian = sigma / (4.0 * np.pi * eps0)  # 1/s
    gaussian = np.array(arrs_eddy_coefficients(sigma_gaussian / c_cgs**2, *(100.0 * x for x in dims_m)))
    np.testing.assert_allclose(gaussian * DYN_CM_S_PER_G2, si, rtol=1e-9)


def test_arrs_tensor_is_the_sum_over_panels():
    # Side-panel normals of seed 000 (aerodynamic section): cos(60 deg (i-1)) x - sin(60 deg (i-1)) z;
    # solar-panel normals -y.  M = sum c n n^T.
    sigma, tau, length, width, eps, h, d = SIGMA_ALUMINIUM_20C, 1e-3, 0.77, 0.385, 1e-3, 0.59, 0.59
    c_side = thin_rectangular_plate_k(length, width, tau, sigma)
    c_solar = thin_rectangular_plate_k(h, d, eps, sigma)
    m = np.zeros((3, 3))
    for i in range(6):
        ang = np.pi / 3.0 * i
        n = np.array([np.cos(ang), 0.0, -np.sin(ang)])
        m += c_side * np.outer(n, n) + c_solar * np.outer([0.0, -1.0, 0.0], [0.0, -1.0, 0.0])
    np.testing.assert_allclose(
        np.diag(arrs_eddy_tensor(sigma, tau, length, width, eps, h, d)), m, rtol=1e-12, atol=1e-9 * c_side
    )
    # These dimensions give the paper's p1 (and p3 = p1) and p2 to a few per cent.
    np.testing.assert_allclose(
        arrs_eddy_tensor(sigma, tau, length, width, eps, h, d) / EDDY_UNIT,
        [2.075e-6, 7.20e-6, 2.075e-6],
        rtol=0.03,
    )
