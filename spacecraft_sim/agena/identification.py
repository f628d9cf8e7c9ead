"""On-orbit identification and magnetic compensation (seed 002, first paper, Eqs. 14-24).

* :func:`gyro_parameters` -- CMG damping and torque-generator bias, Eqs. (14)-(16) **corrected**:
  eliminating ``omega_z`` from Eq. (12) gives, for a vee pair with ``K = 0``,
  ``h2 c(phi2) D1 s1' + h1 c(phi1) D2 s2' - h2 c(phi2) tau1 - h1 c(phi1) tau2 = -omega_y h1 h2 sin(phi1 + phi2)``;
  the paper prints the right side as ``omega_y h s(sigma1 - sigma2)``.
* :func:`fourier_fit` -- the modified Fourier series of Eqs. (17)-(19) (5 harmonics, a constant and
  a ramp **with its own coefficient**; the paper prints the ramp coefficient as ``a0``).
* :func:`identify` -- the perturbation estimate of Eqs. (20)-(22), iterated: the regressors are the
  **increments** ``x_j - x0`` of the perturbed runs over the nominal one, and each iteration adds
  ``alpha_j dP_j`` to the current value (Eq. 22 is the first iteration from zero).  Parameters whose
  predicted standard error exceeds a bound are reported unobservable (value None) and held.
* :func:`compensating_moments` -- Eqs. (23)-(24) with the sign of the solution made explicit:
  ``alpha = -(X^T X)^-1 X^T x_n`` (``criterion="least_squares"``, the paper's); or, on the same
  predicted responses, pitch's half peak-to-peak minimised with roll's kept within :data:`ROLL_GROWTH`
  and yaw's within :data:`YAW_GROWTH` of their values without compensation (``criterion="constrained"``:
  a linear programme, :func:`constrained_moment`).
All derivations and checks: ``docs/agena_equations.md``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .environment import EnvironmentTorque, OrbitEnvironment, SwitchOn
from .parameters import Craft
from .plant import AgenaPlant
from .sensors import horizon_roll_pitch

Array = NDArray[np.float64]

N_HARMONICS = 5
PARAMETER_NAMES = ("m_x", "m_y", "m_z", "a_x", "a_y", "a_z")
"""The identified vector P: residual magnetic moment (A m^2) and area moment (m^3), body axes."""
INITIAL_NAMES = ("roll0", "pitch0", "yaw0", "wx0", "wy0", "wz0")
"""Optional initial-state parameters of :class:`ModelRunner` (offsets on the filtered telemetry)."""


# --- Eqs. 14-16: gyro parameters ---------------------------------------------------------------------


def gyro_parameters(sigma: ArrayLike, sigma_dot: ArrayLike, omega_y: ArrayLike, h: ArrayLike, beta: ArrayLike,
                    pairs: Sequence[tuple[int, int]] = ((0, 1),)) -> tuple[Array, Array]:
    """``(D, tau)`` per CMG from gimbal angles, rates and the pitch rate (Eqs. 14-16, corrected).

    ``sigma``, ``sigma_dot``: (N, n) rad, rad/s; ``omega_y``: (N,) rad/s (body pitch rate, inertial);
    ``h``, ``beta``: (n,).  Each pair ``(i, j)`` is a CMG_1-type ``i`` and a CMG_2-type ``j``; for
    each pair the least-squares problem ``F p = y`` (Eq. 16) is solved with its columns scaled to
    unit norm (the unscaled normal equations of Eq. 16 mix rad/s and dimensionless columns)."""
    s = np.asarray(sigma, dtype=float)
    sd = np.asarray(sigma_dot, dtype=float)
    wy = np.asarray(omega_y, dtype=float)
    h = np.asarray(h, dtype=float)
    beta = np.asarray(beta, dtype=float)
    d_out = np.full(s.shape[1], np.nan)
    tau_out = np.full(s.shape[1], np.nan)
    for i, j in pairs:
        ci, cj = np.cos(beta[i] - s[:, i]), np.cos(beta[j] - s[:, j])
        f = np.column_stack([h[j] * cj * sd[:, i], h[i] * ci * sd[:, j], -h[j] * cj, -h[i] * ci])
        y = -wy * h[i] * h[j] * np.sin((beta[i] - s[:, i]) + (beta[j] - s[:, j]))
        norms = np.linalg.norm(f, axis=0)
        p, *_ = np.linalg.lstsq(f / norms, y, rcond=None)
        p = p / norms
        d_out[[i, j]] = p[0:2]
        tau_out[[i, j]] = p[2:4]
    return d_out, tau_out


def gyro_parameters_from_telemetry(plant: AgenaPlant, t: ArrayLike, pitch: ArrayLike, sigma: ArrayLike,
                                   window: int = 21, polyorder: int = 3) -> tuple[Array, Array]:
    """Eqs. (14)-(16) from sampled telemetry: the data filter (Savitzky-Golay, ``scipy.signal``) gives
    the gimbal angles, their rates and the pitch rate; the body pitch rate is ``theta' - nu'`` (first
    order in the angles, ``nu'`` from the ephemeris, Eq. 8).  Uniform sampling is assumed.  A local
    filter, not the Fourier series of Eq. (17): the one-orbit series has no term at the free
    libration frequencies (1.37 w0 in pitch for Table 2) and its derivative is biased."""
    from scipy.signal import savgol_filter

    t = np.asarray(t, dtype=float)
    dt = float(t[1] - t[0])
    s_f = savgol_filter(np.asarray(sigma, dtype=float), window, polyorder, axis=0)
    sd_f = savgol_filter(np.asarray(sigma, dtype=float), window, polyorder, deriv=1, delta=dt, axis=0)
    theta_dot = savgol_filter(np.asarray(pitch, dtype=float), window, polyorder, deriv=1, delta=dt)
    _, nu_dot, _ = plant.orbit_states(t)
    pairs = [(i, i + 1) for i in range(0, plant.n_cmg, 2)]
    return gyro_parameters(s_f, sd_f, theta_dot - nu_dot, plant.h, plant.beta, pairs)


def initial_state_from_telemetry(plant: AgenaPlant, t: ArrayLike, roll: ArrayLike, pitch: ArrayLike, sigma: ArrayLike,
                                 damping: ArrayLike, tau: ArrayLike, yaw0: float = 0.0, window: int = 21,
                                 polyorder: int = 3) -> Array:
    """The state at ``t[0]`` from telemetry, as the paper's processing gives it: roll, pitch, gimbal
    angles and their rates from the data filter (Savitzky-Golay), ``w_x = roll' - nu' yaw``,
    ``w_y = pitch' - nu'`` (first order), ``w_z`` from Eq. (12) with the identified gyro parameters
    (averaged over the CMGs), and the yaw ``yaw0`` (a sun sensor's, or to be estimated: the horizon
    sensor and the gimbals do not observe it)."""
    from scipy.signal import savgol_filter

    t = np.asarray(t, dtype=float)
    dt = float(t[1] - t[0])

    def filt(y: ArrayLike, deriv: int) -> Array:
        return savgol_filter(np.asarray(y, dtype=float), window, polyorder, deriv=deriv, delta=dt, axis=0)[0]

    phi, theta, sig = filt(roll, 0), filt(pitch, 0), filt(sigma, 0)
    phi_d, theta_d, sig_d = filt(roll, 1), filt(pitch, 1), filt(sigma, 1)
    _, nu_dot, _ = plant.orbit_state(float(t[0]))
    wy = theta_d - nu_dot
    ang = plant.beta - sig
    d, tq = np.asarray(damping, dtype=float), np.asarray(tau, dtype=float)
    # Eq. (12): D s' + K s = tau - w_y h sin(phi) + side w_z h cos(phi)
    wz = np.mean(plant.side * (d * sig_d + plant.spring * sig - tq + wy * plant.h * np.sin(ang))
                 / (plant.h * np.cos(ang)))
    x = plant.state_from_angles(float(t[0]), float(phi), float(theta), yaw0, sigma=sig)
    x[4:7] = [phi_d - nu_dot * yaw0, wy, wz]
    return x


# --- Eqs. 17-19: the modified Fourier series -----------------------------------------------------------


def fourier_design(t: ArrayLike, omega0: float, n_harmonics: int = N_HARMONICS, t0: float = 0.0) -> Array:
    """``Q`` of Eq. (18): columns 1, cos(n w0 t), sin(n w0 t) (n = 1..N), ramp w0 t / 2 pi; ``t`` from ``t0``."""
    tt = np.asarray(t, dtype=float) - t0
    n = np.arange(1, n_harmonics + 1)
    arg = omega0 * tt[:, None] * n
    return np.column_stack([np.ones_like(tt), np.cos(arg), np.sin(arg), omega0 * tt / (2.0 * np.pi)])


def fourier_fit(t: ArrayLike, y: ArrayLike, omega0: float, n_harmonics: int = N_HARMONICS, t0: float = 0.0) -> Array:
    """Coefficients ``x = (Q^T Q)^-1 Q^T y`` (Eq. 19), computed by least squares: ``(2N + 2, channels)``,
    rows ``[a0, a_1..a_N, b_1..b_N, c]``."""
    q = fourier_design(t, omega0, n_harmonics, t0)
    coeffs, *_ = np.linalg.lstsq(q, np.asarray(y, dtype=float), rcond=None)
    return coeffs


def fourier_eval(coeffs: ArrayLike, t: ArrayLike, omega0: float, t0: float = 0.0, derivative: bool = False) -> Array:
    """The series (or its time derivative) of :func:`fourier_fit` coefficients at ``t``."""
    c = np.asarray(coeffs, dtype=float)
    n_h = (c.shape[0] - 2) // 2
    tt = np.asarray(t, dtype=float) - t0
    if not derivative:
        return fourier_design(t, omega0, n_h, t0) @ c
    n = np.arange(1, n_h + 1)
    arg = omega0 * tt[:, None] * n
    dq = np.column_stack([np.zeros_like(tt), -omega0 * n * np.sin(arg), omega0 * n * np.cos(arg),
                          np.full_like(tt, omega0 / (2.0 * np.pi))])
    return dq @ c


def fourier_covariance(t: ArrayLike, omega0: float, noise_std: float, n_harmonics: int = N_HARMONICS) -> Array:
    """Covariance of one channel's coefficients under white sample noise: ``s^2 (Q^T Q)^-1``."""
    q = fourier_design(t, omega0, n_harmonics)
    return noise_std**2 * np.linalg.inv(q.T @ q)


# --- the model runs ----------------------------------------------------------------------------------------


@dataclass
class ModelRunner:
    """The simulation used by the estimator: the craft with parameters P (magnetic and area moments),
    started from ``x_start`` at ``t_start``, sampled at ``t_samples``, in batches.

    ``channels(P)`` returns ``(B, N, 2 + n)`` roll, pitch, gimbal angles for a batch ``P`` (B, 6)."""

    craft: Craft
    env: OrbitEnvironment
    x_start: Array
    t_samples: Array
    step: float = 10.0
    t_start: float = 0.0
    compensating_moment: Array = field(default_factory=lambda: np.zeros(3))
    switch_on: SwitchOn | None = None
    """How the compensating moment comes on, as the controller applies it (a raised-cosine ramp and
    shaping pulses, :class:`~.environment.SwitchOn`; the compensating moments are then its parameters
    ``theta``); None: the moment, full from ``t_start`` (a step)."""
    yaw_parameter: bool = False
    """Shorthand for ``initial=("yaw0",)``."""
    initial: tuple[str, ...] = ()
    """Initial-state offsets estimated after the six moments, from :data:`INITIAL_NAMES`: angles
    (rad) added to ``x_start``'s 3-2-1 angles, body rates (rad/s) added to its rates."""

    def __post_init__(self) -> None:
        self.plant = AgenaPlant(self.craft)
        if self.yaw_parameter and "yaw0" not in self.initial:
            self.initial = ("yaw0",) + tuple(self.initial)
        unknown = set(self.initial) - set(INITIAL_NAMES)
        if unknown:
            raise ValueError(f"unknown initial-state parameters {sorted(unknown)}; use {INITIAL_NAMES}")

    @property
    def names(self) -> tuple[str, ...]:
        return PARAMETER_NAMES + tuple(self.initial)

    def start_states(self, params: Array) -> Array:
        """``x_start`` for each row of ``params`` (with the initial-state offsets when estimated)."""
        b = params.shape[0]
        x0 = np.broadcast_to(self.x_start, (b, self.plant.size)).copy()
        if not self.initial:
            return x0
        angles = AgenaPlant.angles(self.x_start)
        nu_dot = self.plant.orbit_state(self.t_start)[1]
        for k in range(b):
            off = dict(zip(self.initial, params[k, 6:], strict=True))
            d_ang = np.array([off.get("roll0", 0.0), off.get("pitch0", 0.0), off.get("yaw0", 0.0)])
            x0[k, 0:4] = self.plant.state_from_angles(self.t_start, *(angles + d_ang))[0:4]
            x0[k, 4] += off.get("wx0", 0.0) - nu_dot * d_ang[2]  # w_x = roll' - nu' yaw
            x0[k, 5] += off.get("wy0", 0.0)
            x0[k, 6] += off.get("wz0", 0.0)
        return x0

    def run(self, params: Array, compensating: Array | None = None) -> tuple[Array, Array]:
        """States ``(B, N, n)`` at the sample times, and the final states, for a batch of P."""
        params = np.atleast_2d(np.asarray(params, dtype=float))
        comp = self.compensating_moment if compensating is None else np.asarray(compensating, dtype=float)
        torque = EnvironmentTorque(self.craft, self.env, magnetic_moment=params[:, 0:3], area_moment=params[:, 3:6],
                                   compensating_moment=comp, switch_on=self.switch_on)
        n_steps = round((self.t_samples[-1] - self.t_start) / self.step)
        every = round((self.t_samples[1] - self.t_samples[0]) / self.step)
        x0 = self.start_states(params)
        ts, xs = self.plant.propagate(self.t_start, x0, self.step, n_steps, torque, every=1)
        idx = np.searchsorted(ts, self.t_samples - 1e-6)
        if not np.allclose(ts[idx], self.t_samples, atol=1e-6) or every < 1:
            raise ValueError("sample times must lie on the integration grid")
        return np.swapaxes(xs[idx], 0, 1), xs[-1]

    def channels(self, params: Array, compensating: Array | None = None) -> Array:
        states, _ = self.run(params, compensating)
        rp = horizon_roll_pitch(states)
        return np.concatenate([rp, states[..., 7:]], axis=-1)


# --- Eqs. 20-22: perturbation estimate ---------------------------------------------------------------------


@dataclass(frozen=True)
class Estimate:
    """Result of :func:`identify`: the values (None where unobservable), their predicted standard
    errors from the sensor noise, the reasons, and the fit history (rms data - model, rad).
    With a batch of data sets, ``p_full`` is ``(S, 6)`` and ``values`` holds the first set."""

    names: tuple[str, ...]
    values: tuple[float | None, ...]
    std: tuple[float, ...]
    reasons: dict[str, str]
    rms_history: tuple[float, ...]
    p_full: Array
    observable: tuple[bool, ...]

    def value(self, name: str) -> float | None:
        return self.values[self.names.index(name)]


def _coefficients(runner: ModelRunner, ch: Array) -> Array:
    """Stacked Eq. (19) coefficients of channels ``(..., N, c)`` -> ``(..., (2N+2) c)``."""
    q = fourier_design(runner.t_samples, runner.craft.orbit.mean_motion)
    coeffs = np.einsum("kn,...nc->...kc", np.linalg.pinv(q), ch)
    return coeffs.reshape(coeffs.shape[:-2] + (-1,))


def _increments(runner: ModelRunner, p: Array, dp: Array, idx: Array) -> tuple[Array, Array]:
    """Nominal coefficients ``x0`` (S, K) and increments ``X`` (S, K, M) of the runs at ``p`` (S, 6)
    and ``p + dP_j e_j`` (all sets and perturbations in one batch)."""
    s, m = p.shape[0], len(idx)
    batch = np.repeat(p[:, None, :], 1 + m, axis=1)
    for k, j in enumerate(idx):
        batch[:, 1 + k, j] += dp[j]
    coeffs = _coefficients(runner, runner.channels(batch.reshape(-1, p.shape[1]))).reshape(s, 1 + m, -1)
    x0 = coeffs[:, 0]
    return x0, np.swapaxes(coeffs[:, 1:] - x0[:, None, :], 1, 2)


def identify(runner: ModelRunner, data: Array, p0: ArrayLike, dp: ArrayLike, *, noise_std: float = np.deg2rad(0.05),
             iterations: int = 3, max_relative_std: float = 0.2) -> Estimate:
    """Estimate P from data channels ``(N, 2 + n)`` or a batch ``(S, N, 2 + n)`` (roll, pitch,
    gimbals at ``runner.t_samples``), iterating Eqs. (20)-(22).

    ``p0``: starting values (and the values held for unobservable parameters); ``dp``: the nominal
    perturbations ``dP_j``, which also set the scale of each parameter.  Observability (decided at
    ``p0``, before any data are used): with white sensor noise ``noise_std`` per sample the
    coefficients of one channel have covariance ``s^2 (Q^T Q)^-1``, so the estimate has covariance
    ``X^+ C X^+T``; a parameter whose predicted standard error exceeds ``max_relative_std * |dP_j|``
    is held at ``p0`` and reported as None, with the reason (largest offender first, then the
    test is repeated on the rest)."""
    data = np.asarray(data, dtype=float)
    single = data.ndim == 2
    data = data[None] if single else data
    p = np.repeat(np.array(p0, dtype=float)[None, :], data.shape[0], axis=0)
    dp = np.array(dp, dtype=float)
    x_data = _coefficients(runner, data)
    cov_one = fourier_covariance(runner.t_samples, runner.craft.orbit.mean_motion, noise_std)
    cov = np.kron(cov_one, np.eye(data.shape[2]))  # coefficient-major order of _coefficients
    use = np.ones(p.shape[1], bool)
    reasons: dict[str, str] = {}
    std = np.zeros(p.shape[1])
    rms: list[float] = []
    _, big_x = _increments(runner, p[:1], dp, np.arange(p.shape[1]))
    while True:  # observability at p0
        idx = np.flatnonzero(use)
        pinv = np.linalg.pinv(big_x[0][:, idx])
        rel = np.sqrt(np.diag(pinv @ cov @ pinv.T))  # in units of dP
        std[idx] = rel * np.abs(dp[idx])
        worst = int(np.argmax(rel))
        if rel[worst] <= max_relative_std or len(idx) == 1:
            break
        j = idx[worst]
        use[j] = False
        reasons[runner.names[j]] = (
            f"not observable from this data: predicted standard error {std[j]:.3g} exceeds "
            f"{max_relative_std:g} x its scale {abs(dp[j]):.3g} (the effect on the data is below the sensor noise)")
    idx = np.flatnonzero(use)
    for _ in range(iterations):
        x0, big_x = _increments(runner, p, dp, idx)
        rms.append(float(np.sqrt(np.mean((x_data - x0) ** 2))))
        for s in range(p.shape[0]):
            alpha, *_ = np.linalg.lstsq(big_x[s], x_data[s] - x0[s], rcond=None)
            p[s, idx] += alpha * dp[idx]  # Eq. (22), iterated
        dp = dp.copy()
        dp[idx] *= 0.5  # smaller perturbations near the solution (linear range)
    coeffs = _coefficients(runner, runner.channels(p))
    rms.append(float(np.sqrt(np.mean((x_data - coeffs) ** 2))))
    values = tuple(float(p[0, j]) if use[j] else None for j in range(p.shape[1]))
    return Estimate(runner.names, values, tuple(float(v) for v in std), reasons, tuple(rms),
                    p[0] if single else p, tuple(bool(u) for u in use))


# --- Eqs. 23-24: compensating moments --------------------------------------------------------------------


def libration_coefficients(runner: ModelRunner, states: Array, per_orbit: int, include_bias: bool = False,
                           weights: ArrayLike = (1.0, 1.0, 1.0)) -> Array:
    """Eq. (19) coefficients of roll, pitch and yaw of ``states`` (..., N, n), fitted orbit by orbit
    (``per_orbit`` samples each), the constant term dropped unless ``include_bias``; each axis
    multiplied by its weight (roll, pitch, yaw)."""
    ang = AgenaPlant.angles(states) * np.asarray(weights, dtype=float)
    w0 = runner.craft.orbit.mean_motion
    out = []
    n_orbits = ang.shape[-2] // per_orbit
    for k in range(n_orbits):
        sl = slice(k * per_orbit, (k + 1) * per_orbit + 1)
        t = runner.t_samples[sl]
        q = fourier_design(t, w0, t0=t[0])
        c = np.einsum("kn,...nc->...kc", np.linalg.pinv(q), ang[..., sl, :])
        if not include_bias:
            c = c[..., 1:, :]
        out.append(c.reshape(c.shape[:-2] + (-1,)))
    return np.concatenate(out, axis=-1)


def constrained_moment(base: Array, jac: Array, groups: Sequence[Array] | None = None, *,
                       roll_max: float | None = None, yaw_max: float | None = None,
                       bounds: Sequence[tuple[float | None, float | None]] | None = None) -> Array:
    """The moment change ``m`` (A m^2) minimising pitch's half peak-to-peak in the linearised
    response ``base + jac m`` -- ``base`` (N, 3) roll, pitch, yaw (rad), ``jac`` (N, 3 axes, M) per
    unit of each of the M inputs (the three moment axes, A m^2) -- summed over the sample ``groups``
    (boolean masks; None: one group, all samples), with
    roll's and yaw's summed peak-to-peak kept within ``roll_max`` and ``yaw_max`` (rad; None: free).
    The peak-to-peak of an affine function is convex in ``m``: a linear programme in ``m`` and an
    (upper, lower) bound per group and axis.  ``bounds``: (lo, hi) per input (None: free)."""
    from scipy.optimize import linprog

    groups = [np.ones(len(base), bool)] if groups is None else list(groups)
    g, n_m = len(groups), jac.shape[-1]
    n_var = n_m + 6 * g

    def ul(axis: int, i: int) -> tuple[int, int]:
        return n_m + 2 * (axis * g + i), n_m + 2 * (axis * g + i) + 1

    a_ub, b_ub = [], []
    for axis in range(3):
        for i, grp in enumerate(groups):
            u, lo = ul(axis, i)
            jg, bg = jac[grp, axis], base[grp, axis]
            rows_u = np.zeros((len(bg), n_var))
            rows_u[:, 0:n_m] = jg
            rows_u[:, u] = -1.0  # b + J m <= u
            rows_l = np.zeros((len(bg), n_var))
            rows_l[:, 0:n_m] = -jg
            rows_l[:, lo] = 1.0  # l <= b + J m
            a_ub += [rows_u, rows_l]
            b_ub += [-bg, bg]
    for axis, most in ((0, roll_max), (2, yaw_max)):
        if most is None:
            continue
        row = np.zeros(n_var)
        for i in range(g):
            u, lo = ul(axis, i)
            row[u], row[lo] = 1.0, -1.0
        a_ub.append(row[None, :])
        b_ub.append(np.array([most]))
    box: list[tuple[float | None, float | None]] = [(None, None)] * n_var
    if bounds is not None:
        box[:n_m] = list(bounds)
    c = np.zeros(n_var)
    for i in range(g):
        u, lo = ul(1, i)
        c[u], c[lo] = 1.0, -1.0
    res = linprog(c, A_ub=np.vstack(a_ub), b_ub=np.concatenate(b_ub), bounds=box, method="highs")
    if not res.success:
        raise RuntimeError(f"the linear programme failed: {res.message}")
    return res.x[0:n_m]


CRITERIA = ("least_squares", "constrained")
"""``controller.criterion``: Eq. (23)'s least squares of the librations, or the constrained pitch
half peak-to-peak (:func:`constrained_moment`; roll within :data:`ROLL_GROWTH`, yaw within
:data:`YAW_GROWTH` of their predicted values without compensation)."""
ROLL_GROWTH = 1.05
YAW_GROWTH = 0.95
"""The issue's limits (roll +10 %, yaw not growing) less a margin of 5 % for the model's error: the
constraints bind, and yaw is not observed by the identification (horizon sensor and gimbals); with
the limits themselves the flown roll and yaw came out 0.3 % inside (300 nmi) and 3 % outside (yaw,
the 8-orbit prediction at 500 nmi) -- docs/agena_compensation.md."""


def compensating_moments(runner: ModelRunner, p: ArrayLike, *, dm: float = 1.0, iterations: int = 2,
                         per_orbit: int | None = None, weights: ArrayLike = (1.0, 1.0, 1.0),
                         criterion: str = "least_squares", skip_orbits: int = 1, thin: int = 3,
                         pulse_limit: float = 5.0) -> tuple[Array, Array]:
    """``Delta m`` (A m^2) minimising the predicted roll, pitch and yaw librations (Eqs. 23-24):
    ``alpha = -(X^T X)^-1 X^T x_n``, ``Delta m_j = alpha_j dm``, iterated.  ``runner`` predicts over the
    chosen horizon (its ``x_start``/``t_start`` are the state at the command time; its ``switch_on`` the
    way the moment is applied: then ``Delta m`` is the :class:`~.environment.SwitchOn` parameters, the
    moment and the pulses).  Returns ``(Delta m, history of the criterion)``.  ``weights`` (roll,
    pitch, yaw) weigh the axes in the quadratic criterion (the paper weighs them equally).

    ``criterion="constrained"``: on the same predicted responses (linearised about the current
    command, iterated), pitch's half peak-to-peak over the prediction -- from ``skip_orbits`` whole
    orbits after its start (1: the orbit of the switch-on is left out, as the report's orbits 3-30
    leave out orbit 2), every ``thin``-th sample -- minimised with roll's within :data:`ROLL_GROWTH`
    and yaw's within :data:`YAW_GROWTH` of the predicted values without compensation
    (:func:`constrained_moment`), the shaping pulses within ``+-pulse_limit`` A m^2; the history holds
    pitch's predicted half peak-to-peak."""
    if criterion not in CRITERIA:
        raise ValueError(f"unknown criterion {criterion!r}; use one of {CRITERIA}")
    p = np.asarray(p, dtype=float)
    if per_orbit is None:
        per_orbit = round(2 * np.pi / runner.craft.orbit.mean_motion / (runner.t_samples[1] - runner.t_samples[0]))
    n_m = 3 if runner.switch_on is None else runner.switch_on.size
    start = np.zeros(n_m)
    start[0:3] = runner.compensating_moment[0:3]
    m = start.copy()
    sel = slice(skip_orbits * per_orbit, None, thin)
    history = []
    limits: tuple[float, float] | None = None
    for _ in range(iterations):
        comps = np.repeat(m[None, :], 1 + n_m, axis=0)
        comps[1:] += dm * np.eye(n_m)
        states, _ = runner.run(np.repeat(p[None, :], 1 + n_m, axis=0), compensating=comps)
        if criterion == "least_squares":
            xs = libration_coefficients(runner, states, per_orbit, weights=weights)
            x_n = xs[0]
            big_x = (xs[1:] - x_n).T
            history.append(float(np.linalg.norm(x_n)))
            alpha, *_ = np.linalg.lstsq(big_x, -x_n, rcond=None)  # Eq. (23): 0 = x_n + X alpha
            m = m + alpha * dm  # Eq. (24)
            continue
        ang = AgenaPlant.angles(states)[:, sel, 0:3]  # (1 + M, N, 3)
        if limits is None:  # without compensation
            off, _ = runner.run(p[None, :], compensating=np.zeros((1, n_m)))
            a0 = AgenaPlant.angles(off[0])[sel, 0:3]
            limits = (ROLL_GROWTH * float(np.ptp(a0[:, 0])), YAW_GROWTH * float(np.ptp(a0[:, 2])))
        history.append(0.5 * float(np.ptp(ang[0, :, 1])))
        jac = np.moveaxis(ang[1:] - ang[0], 0, -1) / dm  # (N, 3 axes, M)
        box = [(None, None)] * 3 + [(-pulse_limit - v, pulse_limit - v) for v in m[3:]]
        m = m + constrained_moment(ang[0], jac, roll_max=limits[0], yaw_max=limits[1], bounds=box)
    states, _ = runner.run(p[None, :], compensating=m[None, :])
    if criterion == "least_squares":
        history.append(float(np.linalg.norm(libration_coefficients(runner, states, per_orbit, weights=weights)[0])))
    else:
        history.append(0.5 * float(np.ptp(AgenaPlant.angles(states[0])[sel, 1])))
    return m - start, np.array(history)
