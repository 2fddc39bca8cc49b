"""The coupled planar rigid-body model between the cuts (``model = "rigid"``, docs/model.md §11).

After the first cut the tethered system is a rigid body: the satellite S (mass M), the end mass m
at B and a uniform straight tether between them. Every mass element feels the exact inverse-square
gravity (no expansion in L/r), and G's translation and the attitude α are integrated together, so
the orbit and the attitude are coupled. The tether's mass sits on the nodes of an n-point
Gauss–Legendre rule on [−OG, GS]: its gravity is then accurate to rounding from n = 4 on (the
integrand is analytic with a radius of convergence ~ R/L) and its moment of inertia exact from
n = 2 on.

The model is planar: the state is (r_G, v_G, α, α̇) in the inertial frame of O's orbit plane at the
first cut (x along O's radius, y along-track). The 3-D extension (an out-of-plane component of the
initial state) and the lumped-mass (beads) tether are not implemented yet.

The equations are integrated in units of R_O and 1/ω_O (so μ = 1) with DOP853. The second cut
comes either at the elapsed time t_c at which the reduced model's G reaches ν_c on its first-cut
ellipse (``cut="time"``, the default: Kepler's equation from ν_i, revolutions unwrapped) or when
G's osculating true anomaly reaches ν_c (``cut="anomaly"``, an event).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cache

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from ..constants import MU_KM3_S2
from ..errors import IntegrationError, ParameterError
from ..injection import (
    LIBRATION_ATOL,
    LIBRATION_RTOL,
    MAX_LIBRATION_ORBITS,
    RTOL_RANGE,
    FirstCut,
    Orbit,
    SecondCut,
)
from ..kepler import check_above_surface, elements
from ..system import TetherSystem
from ..validation import check_choice, check_eccentricity, check_instance, check_number

DEFAULT_NODES = 8
"""Gauss–Legendre nodes on the tether: the gravity agrees with 16 and 32 nodes to < 1e-15
relative (tests/test_rigid.py), so the rule is exact to rounding."""

MAX_NODES = 256
"""Most Gauss–Legendre nodes accepted."""

ENGINES = ("numba", "numpy")
"""Right-hand sides: compiled with numba (cached on disk; the default) or the numpy reference."""

CUTS = ("time", "anomaly")
"""Second-cut rules: at the reduced model's elapsed time, or at G's osculating true anomaly."""

EVENT_WINDOW = 0.02
"""Half-width of the search window of the ``"anomaly"`` cut around t_c, in orbits of G."""


def time_of_flight(
    a_km: float, e: float, nu_from_rad: float | np.ndarray, nu_to_rad: float | np.ndarray
) -> float | np.ndarray:
    """Time to go from true anomaly ν_from to ν_to on a Keplerian ellipse, whole turns included.

    The eccentric anomaly E = 2 atan2(sqrt(1 − e) sin(ν/2), sqrt(1 + e) cos(ν/2)) is unwrapped so
    that E − ν stays in (−π, π] (E advances 2π with each turn of ν); then the mean anomaly
    M = E − e sin E gives t = (M_to − M_from)/n with n = sqrt(μ/a³).

    Parameters
    ----------
    a_km : float
        Semimajor axis, km.
    e : float
        Eccentricity, in [0, 1).
    nu_from_rad, nu_to_rad : float or ndarray
        True anomalies, rad, not wrapped (ν_to − ν_from = 2π is one orbit).

    Returns
    -------
    float or ndarray
        Elapsed time, s (negative if ν_to < ν_from).
    """
    a_km = check_number("a_km", a_km, 0.0, closed=False)
    e = check_eccentricity(e)
    n = math.sqrt(MU_KM3_S2 / a_km) / a_km

    def mean_anomaly(nu: np.ndarray) -> np.ndarray:
        turns = np.round(nu / (2.0 * math.pi))
        wrapped = nu - 2.0 * math.pi * turns
        ecc = 2.0 * np.arctan2(
            math.sqrt(1.0 - e) * np.sin(wrapped / 2), math.sqrt(1.0 + e) * np.cos(wrapped / 2)
        )
        ecc = ecc + 2.0 * math.pi * turns
        return ecc - e * np.sin(ecc)

    t = mean_anomaly(np.asarray(nu_to_rad, float)) - mean_anomaly(np.asarray(nu_from_rad, float))
    t = t / n
    return float(t) if np.ndim(t) == 0 else t


@dataclass(frozen=True)
class RigidModel:
    """The rigid tethered system as point masses on a line through G (nondimensional).

    Lengths are in units of R_O, times of 1/ω_O (so μ = 1), masses of m_T.

    Attributes
    ----------
    system : TetherSystem
        The tethered system.
    n_nodes : int
        Gauss–Legendre nodes on the tether.
    ell : ndarray, shape (K,)
        Signed distances ℓ_k from G along e_α = (cos α, sin α), units of R_O: B (−OG), S (+GS),
        then the tether's nodes.
    mass : ndarray, shape (K,)
        Mass fractions m_k/m_T (sum 1; Σ m_k ℓ_k = 0).
    inertia : float
        I_G/(m_T R_O²) = Σ m_k ℓ_k².
    """

    system: TetherSystem
    n_nodes: int
    ell: np.ndarray = field(repr=False)
    mass: np.ndarray = field(repr=False)
    inertia: float

    def rhs(self, t: float, y: np.ndarray) -> np.ndarray:
        """d/dτ of y = (x_G, y_G, ẋ_G, ẏ_G, α, α̇): m_T r̈_G = Σ F_k, I_G α̈ = Σ ℓ_k (e_α × F_k)·ẑ."""
        c, s = math.cos(y[4]), math.sin(y[4])
        rx = y[0] + self.ell * c
        ry = y[1] + self.ell * s
        w = self.mass / (rx * rx + ry * ry) ** 1.5
        fx, fy = -w * rx, -w * ry
        torque = self.ell @ (c * fy - s * fx)
        return np.array([y[2], y[3], fx.sum(), fy.sum(), y[5], torque / self.inertia])

    def energy(self, y: np.ndarray) -> float:
        """Total energy per unit mass, ½|v_G|² + ½ I α̇² − Σ m_k/|r_k| (units ω_O² R_O²)."""
        rx = y[0] + self.ell * math.cos(y[4])
        ry = y[1] + self.ell * math.sin(y[4])
        potential = -float(self.mass @ (1.0 / np.hypot(rx, ry)))
        return 0.5 * (y[2] ** 2 + y[3] ** 2) + 0.5 * self.inertia * y[5] ** 2 + potential

    def angular_momentum(self, y: np.ndarray) -> float:
        """Total angular momentum about the Earth per unit mass, r_G × v_G + I α̇ (ω_O R_O²)."""
        return float(y[0] * y[3] - y[1] * y[2] + self.inertia * y[5])


def rigid_model(system: TetherSystem, n_nodes: int = DEFAULT_NODES) -> RigidModel:
    """The mass distribution of ``system``: B, S and an n-point Gauss–Legendre tether.

    Parameters
    ----------
    system : TetherSystem
    n_nodes : int
        Gauss–Legendre nodes on the tether, in [2, :data:`MAX_NODES`] (exact inertia from 2).

    Returns
    -------
    RigidModel
    """
    check_instance("system", system, TetherSystem)
    if isinstance(n_nodes, bool) or not isinstance(n_nodes, (int, np.integer)):
        raise ParameterError(f"n_nodes must be an integer, got {n_nodes!r}")
    if not 2 <= n_nodes <= MAX_NODES:
        raise ParameterError(f"n_nodes = {n_nodes!r} is out of range: allowed [2, {MAX_NODES}]")
    scale = system.orbit_radius_km
    og, gs = system.og_km / scale, system.gs_km / scale
    x, w = np.polynomial.legendre.leggauss(int(n_nodes))
    total = system.total_mass_kg
    ell = np.concatenate([[-og, gs], 0.5 * (gs - og) + 0.5 * (gs + og) * x])
    mass = np.concatenate(
        [
            [system.end_mass_kg / total, system.sat_mass_kg / total],
            system.tether_mass_kg / total * w / 2,
        ]
    )
    return RigidModel(system, int(n_nodes), ell, mass, float(mass @ ell**2))


def initial_state(first: FirstCut) -> np.ndarray:
    """The rigid state at the first cut, nondimensional: G from ``first``, α = δ, α̇ = ω_O (1 + u).

    O's orbital frame at the cut (x along O's radius, y along-track) is the inertial frame, so
    G's state is ``first.r_km``, ``first.v_km_s`` scaled by R_O and ω_O R_O.
    """
    check_instance("first", first, FirstCut)
    scale = first.system.orbit_radius_km
    speed = first.system.omega_o_rad_s * scale
    return np.array(
        [
            first.r_km[0] / scale,
            first.r_km[1] / scale,
            first.v_km_s[0] / speed,
            first.v_km_s[1] / speed,
            math.radians(first.delta_deg),
            1.0 + first.u,
        ]
    )


@dataclass(frozen=True)
class RigidCut(SecondCut):
    """The satellite's final orbit after a second cut of the rigid model (one ν_c).

    The :class:`~tether_num.injection.SecondCut` fields keep their meaning: ``nu_c_rad`` is the
    requested ν_c; ``theta_c_rad`` is α − (polar angle of G) and ``dtheta_c`` = α̇/φ̇_G − 1 with
    φ̇_G = |r_G × v_G|/r_G² (the reduced model's θ, θ' for a Keplerian G); ``r_s_km``, ``v_s_km_s``
    are S's state in G's radial/along-track frame. ``tension`` is left None by
    :func:`rigid_second_cut` (the rigid model assumes a taut tether).

    Attributes
    ----------
    model : str
        ``"rigid"``.
    cut : str
        ``"time"`` or ``"anomaly"`` (see :func:`rigid_second_cut`).
    t_c_s : float
        Time from the first cut to the second, s.
    n_nodes : int
        Gauss–Legendre nodes on the tether.
    state : ndarray, shape (6,)
        Nondimensional rigid state at the cut (units R_O, 1/ω_O; O's inertial frame).
    """

    model: str = "rigid"
    cut: str = "time"
    t_c_s: float = 0.0
    n_nodes: int = DEFAULT_NODES
    state: np.ndarray = field(default_factory=lambda: np.zeros(6), repr=False)

    def to_dict(self) -> dict:
        """:meth:`SecondCut.to_dict` plus ``"model"``."""
        return {**super().to_dict(), "model": self.model}


def _rhs_loop(
    t: float, y: np.ndarray, ell: np.ndarray, mass: np.ndarray, inertia: float
) -> np.ndarray:
    """:meth:`RigidModel.rhs` as a scalar loop, for numba (same arithmetic, summed in order)."""
    c, s = math.cos(y[4]), math.sin(y[4])
    ax = ay = torque = 0.0
    for k in range(ell.size):
        rx, ry = y[0] + ell[k] * c, y[1] + ell[k] * s
        r2 = rx * rx + ry * ry
        w = mass[k] / (r2 * math.sqrt(r2))
        ax -= w * rx
        ay -= w * ry
        torque += ell[k] * w * (s * rx - c * ry)
    out = np.empty(6)
    out[0], out[1], out[2], out[3], out[4], out[5] = y[2], y[3], ax, ay, y[5], torque / inertia
    return out


@cache
def _compiled_rhs() -> Callable:
    """:func:`_rhs_loop` compiled by numba (imported here only; cached on disk)."""
    import numba

    return numba.njit(cache=True)(_rhs_loop)


def _integrate(
    model: RigidModel, y0: np.ndarray, tau_end: float, rtol: float, dense: bool, engine: str
):
    if engine == "numba":
        kernel = _compiled_rhs()
        args: tuple = (model.ell, model.mass, model.inertia)
    else:
        kernel, args = model.rhs, ()
    sol = solve_ivp(
        kernel,
        (0.0, tau_end),
        y0,
        method="DOP853",
        rtol=rtol,
        atol=rtol * LIBRATION_ATOL / LIBRATION_RTOL,
        dense_output=dense,
        args=args or None,
    )
    if not sol.success:
        raise IntegrationError(f"rigid-body integration failed: {sol.message}")
    return sol


def rigid_second_cut(
    first: FirstCut,
    nu_c_deg: float,
    *,
    cut: str = "time",
    n_nodes: int = DEFAULT_NODES,
    rtol: float = LIBRATION_RTOL,
    engine: str = "numba",
) -> RigidCut:
    """Integrate the rigid body from the first cut and release S at the second cut.

    Parameters
    ----------
    first : FirstCut
        The first cut (its exact state of every point starts the rigid body).
    nu_c_deg : float
        True anomaly of the second cut, degrees (> ν_i, at most
        :data:`~tether_num.injection.MAX_LIBRATION_ORBITS` orbits after it).
    cut : {"time", "anomaly"}
        ``"time"``: at the elapsed time t_c at which the reduced model's G reaches ν_c on the
        first-cut ellipse (:func:`time_of_flight`). ``"anomaly"``: when G's osculating true
        anomaly (from its state r_G, v_G) reaches ν_c, searched within ±0.02 orbits of t_c.
    n_nodes : int
        Gauss–Legendre nodes on the tether.
    rtol : float
        Relative tolerance of DOP853 (nondimensional state; atol = rtol).
    engine : {"numba", "numpy"}
        The compiled right-hand side (about 3x faster) or the numpy reference.

    Returns
    -------
    RigidCut
        S is released with r_S = r_G + GS e_α, v_S = v_G + α̇ GS e_⊥, e_⊥ = (−sin α, cos α).
    """
    check_instance("first", first, FirstCut)
    cut = check_choice("cut", cut, CUTS)
    rtol = check_number("rtol", rtol, *RTOL_RANGE)
    engine = check_choice("engine", engine, ENGINES)
    nu_c = math.radians(check_number("nu_c_deg", nu_c_deg))
    if not nu_c > first.nu_i_rad:
        raise ParameterError(
            f"nu_c = {nu_c_deg!r} deg is out of range: the second cut must come after the "
            f"first, nu_c > nu_i = {math.degrees(first.nu_i_rad):.6g} deg"
        )
    if nu_c - first.nu_i_rad > 2.0 * math.pi * MAX_LIBRATION_ORBITS:
        raise ParameterError(
            f"nu_c = {nu_c_deg!r} deg is too far: allowed at most {MAX_LIBRATION_ORBITS} orbits "
            "of G after the first cut"
        )
    model = rigid_model(first.system, n_nodes)
    system = first.system
    w, scale = system.omega_o_rad_s, system.orbit_radius_km
    t_c = float(time_of_flight(first.a_km, first.e, first.nu_i_rad, nu_c))
    y0 = initial_state(first)
    if cut == "time":
        y = _integrate(model, y0, t_c * w, rtol, False, engine).y[:, -1]
    else:
        window = EVENT_WINDOW * 2.0 * math.pi * w / float(first.orbit.mean_motion_rad_s)
        window = min(window, 0.5 * t_c * w)
        sol = _integrate(model, y0, t_c * w + window, rtol, True, engine).sol

        def miss(tau: float) -> float:
            s = sol(tau)
            nu = float(elements(s[:2], s[2:4], mu=1.0).nu)
            return math.remainder(nu - nu_c, 2.0 * math.pi)

        low, high = t_c * w - window, t_c * w + window
        if not miss(low) < 0.0 < miss(high):
            raise IntegrationError(
                f"G's osculating true anomaly does not reach nu_c = {nu_c_deg!r} deg within "
                f"{EVENT_WINDOW} orbits of the reduced model's cut time"
            )
        tau = brentq(miss, low, high, xtol=1e-14, rtol=4 * np.finfo(float).eps)
        y = sol(tau)
        t_c = tau / w
    r_g, v_g, alpha, rate = y[:2] * scale, y[2:4] * scale * w, y[4], y[5] * w
    e_a = np.array([math.cos(alpha), math.sin(alpha)])
    e_p = np.array([-e_a[1], e_a[0]])
    r_s = r_g + system.gs_km * e_a
    v_s = v_g + rate * system.gs_km * e_p
    el = elements(r_s, v_s)
    check_above_surface(el, "the satellite after the second cut")
    e_r = r_g / np.hypot(*r_g)
    e_t = np.array([-e_r[1], e_r[0]])
    basis = np.stack([e_r, e_t])
    polar_rate = float(r_g[0] * v_g[1] - r_g[1] * v_g[0]) / float(r_g @ r_g)
    return RigidCut(
        first,
        nu_c,
        math.remainder(alpha - math.atan2(r_g[1], r_g[0]), 2.0 * math.pi),
        rate / polar_rate - 1.0,
        Orbit(a_km=float(el.a), e=float(el.e)),
        basis @ r_s,
        basis @ v_s,
        cut=cut,
        t_c_s=float(t_c),
        n_nodes=model.n_nodes,
        state=y,
    )
