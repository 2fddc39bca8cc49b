"""Stability of the tether's transverse oscillations during the libration (docs/model.md §10, Eq. 9).

Between the cuts the transverse deviations separate into eigenfunctions of the tether (Φ = Ψ, with
eigenvalues λ_i, see :mod:`tether_num.modes`) times time factors obeying, in true anomaly ν,

    θ''  = (2e sin ν/κ)(θ' + 1) − (3/κ) sin θ cos θ
    E_i'' = (2e sin ν/κ) E_i' − [λ_i G + 1/κ] E_i          (out of plane)
    Z_i'' = (2e sin ν/κ) Z_i' − [λ_i G − H] Z_i            (in plane)

with G = (1 + θ')² − (1 − 3 cos²θ)/κ and H = (3 sin²θ + e cos ν)/κ + 2θ' + θ'². For each mode and
direction the two fundamental solutions "initial deviation" (X, X') = (1, 0) and "initial speed"
(0, 1) are integrated together with the libration, over K orbits of G. The record is the largest
|X| in each orbit (the envelope); a log-linear fit gives a growth rate per orbit, and the envelope's
shape a verdict: bounded, secular (linear drift, as the libration's own mode 1) or unbounded.

Two integrators give the same envelopes: a compiled DOP853 (numba, the ``fast`` extra) and scipy's
``solve_ivp(DOP853)`` with a numpy right-hand side. Both use scipy's DOP853 tableau and error norm.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from concurrent.futures import Executor
from dataclasses import dataclass, field
from functools import lru_cache, partial

import numpy as np
from scipy.integrate import solve_ivp
from scipy.integrate._ivp import dop853_coefficients as dop853

from .errors import IntegrationError, ParameterError, ValidityWarning
from .injection import FirstCut, first_cut
from .sweep import parallel_map
from .system import TetherSystem
from .tension import tension_factor
from .validation import check_integer

DIRECTIONS = ("out_of_plane", "in_plane")
"""Directions of the transverse deviation: η (out of plane, E) and ζ (in plane, Z)."""

SOLUTIONS = ("initial_deviation", "initial_speed")
"""Fundamental solutions: (X, X') = (1, 0) and (0, 1) at the first cut."""

DEFAULT_RTOL = 1e-10
DEFAULT_ATOL = 1e-12

BOUNDED_GROWTH = 10.0
"""An envelope is *bounded* if its largest value stays below this multiple of its largest value
over the first orbit (the initial transient) and it shows no sustained exponential trend."""

UNBOUNDED_EFOLDS = 1.0
"""Minimum e-folds gained by the log-linear fit over the second half of the run for *unbounded*."""

MIN_VALID_ORBITS = 4
"""Fewer valid (taut) orbits than this leave the verdicts undetermined ("invalid")."""

MAX_STEPS_PER_ORBIT = 2_000_000


# --- the equations -------------------------------------------------------------------------------


def coefficients(nu, theta, dtheta, e):
    """Coefficients of Eq. 9 at (ν, θ, θ'), for scalars or arrays.

    Returns
    -------
    tuple
        (κ, damping 2e sin ν/κ, libration acceleration θ'', G, H).
    """
    cos_nu = np.cos(nu)
    kappa = 1.0 + e * cos_nu
    damping = 2.0 * e * np.sin(nu) / kappa
    s, c = np.sin(theta), np.cos(theta)
    accel = damping * (dtheta + 1.0) - 3.0 * s * c / kappa
    g = tension_factor(theta, dtheta, e, nu)
    h = (3.0 * s * s + e * cos_nu) / kappa + 2.0 * dtheta + dtheta * dtheta
    return kappa, damping, accel, g, h


def _layout(lambdas: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per-column eigenvalue and out-of-plane flag of the 4N amplitude columns.

    Column ``(d * 2 + s) * N + i`` holds direction d, solution s, mode i.
    """
    n = len(lambdas)
    lam = np.tile(lambdas, 4)
    out_of_plane = np.repeat([1.0, 1.0, 0.0, 0.0], n)
    return lam, out_of_plane


def initial_state(theta0: float, dtheta0: float, n_modes: int) -> np.ndarray:
    """y = [θ, θ', X (4N), X' (4N)] with the two fundamental solutions per mode and direction."""
    x = np.zeros(4 * n_modes)
    v = np.zeros(4 * n_modes)
    for d in range(2):
        x[(2 * d) * n_modes : (2 * d + 1) * n_modes] = 1.0  # initial deviation
        v[(2 * d + 1) * n_modes : (2 * d + 2) * n_modes] = 1.0  # initial speed
    return np.concatenate(([theta0, dtheta0], x, v))


def time_equations_rhs(
    nu: float, y: np.ndarray, e: float, lam: np.ndarray, out_of_plane: np.ndarray
) -> np.ndarray:
    """Right-hand side of Eq. 9 for the state layout of :func:`initial_state` (numpy)."""
    m = lam.size
    kappa, damping, accel, g, h = coefficients(nu, y[0], y[1], e)
    x, v = y[2 : 2 + m], y[2 + m :]
    stiffness = lam * g + np.where(out_of_plane > 0, 1.0 / kappa, -h)
    return np.concatenate(([y[1], accel], v, damping * v - stiffness * x))


def orbit_peaks(nu: np.ndarray, x: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Largest |X| over an orbit from the step points, each step's cubic Hermite interpolant.

    Parameters
    ----------
    nu : ndarray, shape (k,)
        Step points of the integration (true anomaly).
    x, v : ndarray, shape (k, m)
        Amplitudes X and rates X' at the step points.

    Returns
    -------
    ndarray, shape (m,)
        max |X| over the span, exact for a cubic within each step.
    """
    h = (nu[1:] - nu[:-1]).reshape(-1, 1)
    x0, x1, v0, v1 = x[:-1], x[1:], v[:-1] * h, v[1:] * h
    # p(s) = x0 + v0 s + b s² + c s³ on s in [0, 1]
    b = 3.0 * (x1 - x0) - 2.0 * v0 - v1
    c = 2.0 * (x0 - x1) + v0 + v1
    peak = np.maximum(np.abs(x0), np.abs(x1))
    # p'(s) = v0 + 2b s + 3c s² = 0
    qa, qb = 3.0 * c, 2.0 * b
    disc = qb * qb - 4.0 * qa * v0
    root = np.sqrt(np.maximum(disc, 0.0))
    sgn = np.where(qb >= 0.0, 1.0, -1.0)
    q = -0.5 * (qb + sgn * root)
    safe_q = np.where(q != 0.0, q, 1.0)
    safe_a = np.where(qa != 0.0, qa, 1.0)
    linear = np.where(qb != 0.0, -v0 / np.where(qb != 0.0, qb, 1.0), -1.0)
    s1 = np.where(qa != 0.0, q / safe_a, linear)
    s2 = np.where(q != 0.0, v0 / safe_q, -1.0)
    for s in (s1, s2):
        inside = (disc >= 0.0) & (s > 0.0) & (s < 1.0)
        value = np.abs(x0 + s * (v0 + s * (b + s * c)))
        peak = np.maximum(peak, np.where(inside, value, 0.0))
    largest = peak[0].copy()
    for row in range(1, peak.shape[0]):  # (a loop: numba has no axis argument for max)
        largest = np.maximum(largest, peak[row])
    return largest


# --- compiled integrator (numba) ------------------------------------------------------------------


@lru_cache(maxsize=1)
def _compiled():
    """The numba kernels, compiled on first use (None when numba is not installed)."""
    try:
        import numba
    except ImportError:
        return None
    from ._core import register_compilable

    register_compilable()
    jit = numba.njit(cache=True)
    factor = jit(tension_factor)
    globals_ = {"tension_factor": factor, "np": np}
    coeffs = jit(_rebind(coefficients, globals_))
    peaks = jit(orbit_peaks)
    march = jit(
        _rebind(
            _march_orbits,
            {
                "np": np,
                "math": math,
                "coefficients": coeffs,
                "orbit_peaks": peaks,
                "tension_factor": factor,
            },
        )
    )
    return march


def _rebind(func, namespace):
    """A copy of ``func`` whose globals are ``namespace`` (so numba sees compiled callees)."""
    import types

    return types.FunctionType(func.__code__, {**func.__globals__, **namespace}, func.__name__)


def _march_orbits(nu0, y0, e, lam, out_of_plane, orbits, rtol, atol, a, b, c, e3, e5, max_steps):
    """DOP853 over ``orbits`` orbits from ν_0, with scipy's tableau, error norm and step control.

    Returns (peaks (K, m), end states (K, n), min G per orbit (K,), steps taken); a negative step
    count signals a failure (step size underflow or too many steps).
    """
    n = y0.size
    m = lam.size
    stages = b.size
    k = np.zeros((stages + 1, n))
    peaks = np.zeros((orbits, m))
    ends = np.zeros((orbits, n))
    tension_factor_min = np.zeros(orbits)
    cap = 4096
    nus = np.zeros(cap)
    ys = np.zeros((cap, n))
    y = y0.copy()
    f = np.zeros(n)
    ynew = np.zeros(n)
    ytmp = np.zeros(n)

    def rhs(nu, state, out):
        kappa, damping, accel, g, h = coefficients(nu, state[0], state[1], e)
        out[0] = state[1]
        out[1] = accel
        for j in range(m):
            stiff = lam[j] * g + (1.0 / kappa if out_of_plane[j] > 0.0 else -h)
            out[2 + j] = state[2 + m + j]
            out[2 + m + j] = damping * state[2 + m + j] - stiff * state[2 + j]

    rhs(nu0, y, f)
    h_abs = 1e-3
    total = 0
    nu = nu0
    for orbit in range(orbits):
        nu_end = nu0 + 2.0 * math.pi * (orbit + 1)
        count = 0
        nus[0] = nu
        ys[0] = y
        while nu < nu_end:
            min_step = 10.0 * abs(np.nextafter(nu, np.inf) - nu)
            rejected = False
            while True:
                if h_abs < min_step or total > max_steps:
                    return peaks, ends, tension_factor_min, -1
                step = min(h_abs, nu_end - nu)
                k[0] = f
                for s in range(1, stages):
                    for i in range(n):
                        acc = 0.0
                        for r in range(s):
                            acc += a[s, r] * k[r, i]
                        ytmp[i] = y[i] + step * acc
                    rhs(nu + c[s] * step, ytmp, k[s])
                for i in range(n):
                    acc = 0.0
                    for r in range(stages):
                        acc += b[r] * k[r, i]
                    ynew[i] = y[i] + step * acc
                rhs(nu + step, ynew, k[stages])
                err5 = 0.0
                err3 = 0.0
                for i in range(n):
                    scale = atol + max(abs(y[i]), abs(ynew[i])) * rtol
                    s5 = 0.0
                    s3 = 0.0
                    for r in range(stages + 1):
                        s5 += e5[r] * k[r, i]
                        s3 += e3[r] * k[r, i]
                    err5 += (s5 / scale) ** 2
                    err3 += (s3 / scale) ** 2
                if err5 == 0.0 and err3 == 0.0:
                    error = 0.0
                else:
                    error = step * err5 / math.sqrt((err5 + 0.01 * err3) * n)
                total += 1
                if error < 1.0:
                    grow = 10.0 if error == 0.0 else min(10.0, 0.9 * error ** (-1.0 / 8.0))
                    if rejected:
                        grow = min(1.0, grow)
                    h_abs = step * grow
                    break
                h_abs = step * max(0.2, 0.9 * error ** (-1.0 / 8.0))
                rejected = True
            nu = nu + step if nu + step < nu_end else nu_end
            y[:] = ynew
            f[:] = k[stages]
            count += 1
            if count >= cap:
                cap *= 2
                grown_nus = np.zeros(cap)
                grown_ys = np.zeros((cap, n))
                grown_nus[:count] = nus[:count]
                grown_ys[:count] = ys[:count]
                nus = grown_nus
                ys = grown_ys
            nus[count] = nu
            ys[count] = y
        seg_nu = nus[: count + 1]
        seg = ys[: count + 1]
        peaks[orbit] = orbit_peaks(seg_nu, seg[:, 2 : 2 + m], seg[:, 2 + m :])
        tension_factor_min[orbit] = np.min(tension_factor(seg[:, 0], seg[:, 1], e, seg_nu))
        ends[orbit] = y
    return peaks, ends, tension_factor_min, total


def _march_numpy(nu0, y0, e, lam, out_of_plane, orbits, rtol, atol):
    """The same record with scipy's solve_ivp(DOP853) and the numpy right-hand side, per orbit."""
    m = lam.size
    peaks = np.zeros((orbits, m))
    ends = np.zeros((orbits, y0.size))
    tension_factor_min = np.zeros(orbits)
    y, total = y0.copy(), 0
    for orbit in range(orbits):
        span = (nu0 + 2.0 * math.pi * orbit, nu0 + 2.0 * math.pi * (orbit + 1))
        sol = solve_ivp(
            time_equations_rhs,
            span,
            y,
            method="DOP853",
            rtol=rtol,
            atol=atol,
            args=(e, lam, out_of_plane),
        )
        if not sol.success:
            raise IntegrationError(
                f"time equations: integration failed in orbit {orbit + 1}: {sol.message}"
            )
        peaks[orbit] = orbit_peaks(sol.t, sol.y[2 : 2 + m].T, sol.y[2 + m :].T)
        tension_factor_min[orbit] = np.min(tension_factor(sol.y[0], sol.y[1], e, sol.t))
        y = sol.y[:, -1]
        ends[orbit] = y
        total += sol.nfev // 12
    return peaks, ends, tension_factor_min, total


def numba_available() -> bool:
    """Whether the compiled integrator (the ``fast`` extra, numba) can be used."""
    return _compiled() is not None


# --- results and verdicts -------------------------------------------------------------------------


def growth_rate(envelope: np.ndarray) -> float:
    """Least-squares slope of ln(envelope) against orbit number: e-folds per orbit."""
    k = np.arange(1, envelope.size + 1)
    return float(np.polyfit(k, np.log(envelope), 1)[0]) if envelope.size > 1 else 0.0


def verdict(envelope: np.ndarray) -> str:
    """Classify a per-orbit envelope: "bounded", "secular" or "unbounded".

    - bounded: the envelope never exceeds ``BOUNDED_GROWTH`` times its first-orbit value;
    - otherwise unbounded if ln(envelope) over the second half of the run is better fitted by a
      straight line in the orbit number k (exponential growth) than in ln k (power-law growth)
      and gains at least ``UNBOUNDED_EFOLDS`` e-folds there; secular (power-law drift) otherwise.
    """
    if envelope.max() <= BOUNDED_GROWTH * envelope[0]:
        return "bounded"
    half = envelope.size // 2
    k = np.arange(half + 1, envelope.size + 1, dtype=float)
    log_env = np.log(envelope[half:])
    exp_fit = np.polyfit(k, log_env, 1)
    pow_fit = np.polyfit(np.log(k), log_env, 1)
    exp_residual = np.sum((np.polyval(exp_fit, k) - log_env) ** 2)
    pow_residual = np.sum((np.polyval(pow_fit, np.log(k)) - log_env) ** 2)
    if exp_residual < pow_residual and exp_fit[0] * (k[-1] - k[0]) >= UNBOUNDED_EFOLDS:
        return "unbounded"
    return "secular"


@dataclass(frozen=True)
class Stability:
    """Envelopes and verdicts of the transverse modes over K orbits after the first cut.

    Attributes
    ----------
    first : the first cut (δ = 0 in the paper's procedure).
    lambdas : eigenvalues λ_1..λ_N used.
    orbits : number of orbits K integrated.
    envelope : max |X| per orbit, shape (2 directions, 2 solutions, N, K) in the order of
        :data:`DIRECTIONS` and :data:`SOLUTIONS`.
    end_states : the state y at the end of each orbit, shape (K, 2 + 8N) (layout of
        :func:`initial_state`).
    tension_factor_min : min of G(ν) over each orbit, shape (K,).
    integrator : "numba" or "numpy".
    rtol, atol : integration tolerances.
    steps : accepted plus rejected DOP853 steps.
    """

    first: FirstCut
    lambdas: np.ndarray
    orbits: int
    envelope: np.ndarray = field(repr=False)
    end_states: np.ndarray = field(repr=False)
    tension_factor_min: np.ndarray = field(repr=False)
    integrator: str
    rtol: float
    atol: float
    steps: int

    @property
    def slack(self) -> bool:
        """True if G(ν) ≤ 0 somewhere: the tether went slack and the model lost validity."""
        return bool(np.any(self.tension_factor_min <= 0.0))

    @property
    def valid_orbits(self) -> int:
        """Orbits completed before the tether first went slack (K if it never did)."""
        slack = np.flatnonzero(self.tension_factor_min <= 0.0)
        return int(slack[0]) if slack.size else self.orbits

    @property
    def growth_per_orbit(self) -> np.ndarray:
        """Growth rate (e-folds per orbit) of every envelope over the valid orbits, (2, 2, N)."""
        return self._per_envelope(growth_rate)

    @property
    def verdicts(self) -> np.ndarray:
        """Verdict of every envelope over the valid orbits, shape (2, 2, N); "invalid" if the
        tether went slack before ``MIN_VALID_ORBITS`` orbits."""
        if self.valid_orbits < MIN_VALID_ORBITS:
            return np.full(self.envelope.shape[:-1], "invalid", dtype=object)
        return self._per_envelope(verdict)

    def _per_envelope(self, judge) -> np.ndarray:
        """``judge`` applied to every envelope over the valid orbits, shape (2, 2, N)."""
        valid = self.valid_orbits
        out = np.empty(self.envelope.shape[:-1], dtype=object)
        for index in np.ndindex(out.shape):
            out[index] = judge(self.envelope[index][:valid])
        return out

    def to_dict(self) -> dict:
        """JSON-ready {lambda, orbits, envelope, growth_per_orbit, verdict, slack, ...}."""
        growth, words = self.growth_per_orbit, self.verdicts

        def nested(values, leaf):
            return {
                d: {s: leaf(values[i, j]) for j, s in enumerate(SOLUTIONS)}
                for i, d in enumerate(DIRECTIONS)
            }

        return {
            "m_kg": self.first.system.end_mass_kg,
            "theta_m_deg": self.first.theta_m_deg,
            "delta_deg": self.first.delta_deg,
            "e": self.first.e,
            "lambda": self.lambdas.tolist(),
            "orbits": self.orbits,
            "envelope": nested(self.envelope, lambda a: a.tolist()),
            "growth_per_orbit": nested(growth, lambda a: a.tolist()),
            "verdict": nested(words, lambda a: list(a)),
            "slack": self.slack,
            "valid_orbits": self.valid_orbits,
            "integrator": self.integrator,
            "rtol": self.rtol,
        }


def integrate_time_equations(
    e: float,
    nu0_rad: float,
    theta0_rad: float,
    dtheta0: float,
    lambdas: Sequence[float],
    orbits: int = 100,
    rtol: float = DEFAULT_RTOL,
    atol: float = DEFAULT_ATOL,
    integrator: str = "auto",
) -> tuple:
    """Integrate Eq. 9 for given orbit, libration start and eigenvalues.

    Parameters
    ----------
    e : float
        Eccentricity of G's orbit, in [0, 1) (e = 0: the circular-orbit limit).
    nu0_rad, theta0_rad, dtheta0 : float
        True anomaly (rad), libration angle (rad) and rate dθ/dν at the start.
    lambdas : sequence of float
        Eigenvalues λ_1..λ_N (> 0).
    orbits : int
        Number of orbits K (≥ 1); an orbit is 2π of true anomaly.
    rtol, atol : float
        DOP853 tolerances.
    integrator : {"auto", "numba", "numpy"}
        "auto" uses numba when installed.

    Returns
    -------
    tuple
        (envelope (2, 2, N, K), end states (K, 2 + 8N), min G per orbit (K,), integrator used,
        steps).
    """
    lam = np.asarray(lambdas, dtype=float)
    if lam.ndim != 1 or lam.size < 1 or not np.all(np.isfinite(lam)) or np.any(lam <= 0):
        raise ParameterError(
            f"lambdas must be one or more finite positive eigenvalues, got {lambdas!r}"
        )
    check_integer("orbits", orbits, 1)
    if not 0.0 <= e < 1.0:
        raise ParameterError(f"eccentricity e = {e!r} is out of range: allowed [0, 1)")
    if not (0 < rtol < 1 and 0 < atol < 1):
        raise ParameterError(f"tolerances rtol = {rtol!r}, atol = {atol!r} must lie in (0, 1)")
    if integrator not in ("auto", "numba", "numpy"):
        raise ParameterError(f"integrator = {integrator!r}: allowed 'auto', 'numba', 'numpy'")
    march = _compiled() if integrator != "numpy" else None
    if integrator == "numba" and march is None:
        raise ParameterError("integrator 'numba' needs numba: pip install 'tether-injection[fast]'")
    n = lam.size
    cols, out_of_plane = _layout(lam)
    y0 = initial_state(theta0_rad, dtheta0, n)
    with np.errstate(all="ignore"):
        if march is not None:
            peaks, ends, tension_factor_min, steps = march(
                float(nu0_rad),
                y0,
                float(e),
                cols,
                out_of_plane,
                int(orbits),
                float(rtol),
                float(atol),
                dop853.A[: dop853.N_STAGES, : dop853.N_STAGES],
                dop853.B,
                dop853.C[: dop853.N_STAGES],
                dop853.E3,
                dop853.E5,
                int(orbits) * MAX_STEPS_PER_ORBIT,
            )
            if steps < 0:
                raise IntegrationError(
                    "time equations: the step size collapsed or the step "
                    "budget ran out (is the tether slack or the solution "
                    "overflowing?)"
                )
            used = "numba"
        else:
            peaks, ends, tension_factor_min, steps = _march_numpy(
                nu0_rad, y0, e, cols, out_of_plane, int(orbits), rtol, atol
            )
            used = "numpy"
    if not (np.all(np.isfinite(peaks)) and np.all(np.isfinite(ends))):
        raise IntegrationError("time equations: the solution overflowed (non-finite amplitudes)")
    envelope = peaks.T.reshape(2, 2, n, int(orbits))
    return envelope, ends, tension_factor_min, used, int(steps)


def stability(
    system: TetherSystem,
    theta_m_deg: float,
    orbits: int = 100,
    n_modes: int = 6,
    delta_deg: float = 0.0,
    rtol: float = DEFAULT_RTOL,
    atol: float = DEFAULT_ATOL,
    integrator: str = "auto",
    eigen_method: str = "spectral",
) -> Stability:
    """Envelopes and verdicts of the first ``n_modes`` transverse modes after the first cut.

    Parameters
    ----------
    system : TetherSystem
        The tethered system (ρL > 0).
    theta_m_deg : float
        Libration amplitude before the first cut, degrees, in [0, 90).
    orbits : int
        Number of orbits of G to follow (≥ 1).
    n_modes : int
        Number of transverse modes N (≥ 1).
    delta_deg : float
        Libration angle at the first cut, degrees (the paper's procedure: 0).
    rtol, atol : float
        Integration tolerances.
    integrator : {"auto", "numba", "numpy"}
        Compiled DOP853 (numba) or scipy's solve_ivp with a numpy right-hand side.
    eigen_method : str
        Method of :func:`tether_num.modes.eigenvalues` for λ_1..λ_N.

    Returns
    -------
    Stability
        Flagged (``slack``) with a ValidityWarning if the tether goes slack during the run.
    """
    from .modes import eigenvalues

    first = first_cut(system, theta_m_deg, delta_deg)
    lambdas = np.asarray(eigenvalues(system, n_modes, method=eigen_method).lambdas, dtype=float)
    envelope, ends, tension_factor_min, used, steps = integrate_time_equations(
        first.e,
        first.nu_i_rad,
        first.theta0_rad,
        first.dtheta0,
        lambdas,
        orbits,
        rtol,
        atol,
        integrator,
    )
    result = Stability(
        first, lambdas, int(orbits), envelope, ends, tension_factor_min, used, rtol, atol, steps
    )
    if result.slack:
        warnings.warn(
            f"the tether goes slack (G <= 0) in orbit {result.valid_orbits + 1} at "
            f"theta_M = {theta_m_deg:g} deg, m = {system.end_mass_kg:g} kg: verdicts "
            f"use the {result.valid_orbits} taut orbits only",
            ValidityWarning,
            stacklevel=2,
        )
    return result


def _stability_case(system: TetherSystem, options: dict, case: tuple[float, float]) -> Stability:
    end_mass_kg, theta_m_deg = case
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ValidityWarning)  # the result carries the slack flag
        return stability(system.replace(end_mass_kg=end_mass_kg), theta_m_deg, **options)


def stability_sweep(
    system: TetherSystem,
    end_masses_kg: Sequence[float],
    theta_m_deg: Sequence[float],
    executor: Executor | None = None,
    progress: bool = True,
    **options,
) -> list[Stability]:
    """:func:`stability` over the grid of end masses × amplitudes (masses vary slowest).

    Parameters
    ----------
    system : TetherSystem
        The system whose end mass is replaced by each value of ``end_masses_kg``.
    end_masses_kg, theta_m_deg : sequence of float
        The grid, kg and degrees.
    executor : concurrent.futures.Executor, optional
        Runs the cases (e.g. a ProcessPoolExecutor); serial if None.
    progress : bool
        Show a progress bar.
    **options
        Passed to :func:`stability` (orbits, n_modes, rtol, integrator, …).

    Returns
    -------
    list of Stability
        In grid order; cases where the tether went slack are flagged, and one ValidityWarning
        lists them.
    """

    cases = [(float(m), float(t)) for m in end_masses_kg for t in theta_m_deg]
    results = parallel_map(
        partial(_stability_case, system, options),
        cases,
        executor=executor,
        progress=progress,
        desc="stability",
    )
    slack = [f"(m = {m:g} kg, theta_M = {t:g} deg)" for (m, t), r in zip(cases, results) if r.slack]
    if slack:
        warnings.warn(
            f"the tether goes slack (G <= 0) in {len(slack)} of {len(cases)} cases: "
            f"{', '.join(slack)}; their verdicts use the taut orbits only",
            ValidityWarning,
            stacklevel=2,
        )
    return results


VERDICT_CODES = {"bounded": "b", "secular": "s", "unbounded": "U", "invalid": "x"}
"""One-letter codes of the verdicts in tables."""


def stability_table(results: Sequence[Stability]) -> tuple[list[str], list[list]]:
    """A verdict table of several runs: one row per case.

    Columns: m_kg, theta_m_deg, e, slack, valid_orbits, then for each direction and solution the
    verdicts of modes 1..N as one-letter codes (:data:`VERDICT_CODES`, mode 1 first) and the
    largest growth rate among the modes (e-folds per orbit).
    """
    header = ["m_kg", "theta_m_deg", "e", "slack", "valid_orbits"]
    for d in DIRECTIONS:
        for s in SOLUTIONS:
            header += [f"{d}_{s}", f"{d}_{s}_max_growth"]
    rows = []
    for r in results:
        words, growth = r.verdicts, r.growth_per_orbit
        row = [
            r.first.system.end_mass_kg,
            r.first.theta_m_deg,
            round(r.first.e, 8),
            r.slack,
            r.valid_orbits,
        ]
        for i in range(2):
            for j in range(2):
                row += [
                    "".join(VERDICT_CODES[w] for w in words[i, j]),
                    round(float(np.max(growth[i, j].astype(float))), 5),
                ]
        rows.append(row)
    return header, rows
