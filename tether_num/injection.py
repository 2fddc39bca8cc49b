"""The two-cut slingshot injection, computed exactly (docs/model.md §2–§5).

The pipeline is ``first_cut → libration → second_cut``:

1. :func:`first_cut` — the TS swings about the deploying craft O (Eq. 1) and is cut free at O at
   libration angle δ; its centre of mass G enters an elliptic orbit (a, e, ν_i) and the TS starts to
   librate about G's local vertical with (θ_0, θ'_0).
2. :func:`libration` — the rigid-dumbbell libration Eq. 2 in G's elliptic orbit, integrated once in
   true anomaly with dense output.
3. :func:`second_cut` — the tether is cut at S at true anomaly ν_c (any number of values at once) and
   the satellite enters its final orbit (a_s, e_s).

:func:`one_cut` is the baseline in which the satellite is released from the tether tip at the first
cut, and :func:`ideal_cut` the limit of the "14L rule" (θ_M = 90°, δ = 0, second cut at apogee with
θ_c = 0, θ'_c = √3). Angles in the public API are in degrees where the paper uses degrees
(θ_M, δ, ν_c); results give both radians and derived quantities with unit-suffixed names.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

import numpy as np
from scipy.integrate import OdeSolution, solve_ivp

from ._results import jsonable, scalar_or_array
from .constants import MU_KM3_S2, R_E_KM
from .errors import IntegrationError, ParameterError, ValidityWarning
from .kepler import Elements, check_above_surface, elements
from .system import TetherSystem
from .validation import check_eccentricity, check_instance, check_number, check_vector

if TYPE_CHECKING:
    from .tension import SlackCheck

LIBRATION_RTOL = 1e-12
"""Default relative tolerance of the libration integration (DOP853)."""

LIBRATION_ATOL = 1e-12
"""Default absolute tolerance of the libration integration (rad, and rad per rad of ν)."""

DEFAULT_SPAN_DEG = 720.0
"""Default end of the libration integration: two orbits of G (ν = 4π)."""

MAX_LIBRATION_ORBITS = 100
"""Longest libration integrated, in orbits of G (ν_end − ν_0 ≤ 100 · 360° = 36000°). At the default
tolerances DOP853 takes about 72 steps per orbit, ≈ 7 ms and 70 kB of dense output per orbit on
one core: 100 orbits cost under a second, and a runaway span (ν_c = 1e7°) is refused up front
instead of running for minutes."""

RTOL_RANGE = (1e-13, 1e-2)
"""Allowed relative tolerance of the libration integration (scipy's floor is 100 ε ≈ 2.2e-14)."""

ATOL_RANGE = (1e-15, 1e-2)
"""Allowed absolute tolerance of the libration integration (> 0: θ passes through zero)."""

MAX_CUTS = 1_000_000
"""Most second cuts evaluated in one call (arrays of ν_c): at the limit a call takes about 2 s and
0.3 GB of temporaries (measured), instead of exhausting the memory."""


def pendulum_rate(theta_m_deg: float, delta_deg: float) -> float:
    """Nondimensional libration rate u = θ̇/ω_O at angle δ of a swing of amplitude θ_M (Eq. 1).

    Parameters
    ----------
    theta_m_deg : float
        Libration amplitude θ_M before the first cut, degrees, in [0, 90).
    delta_deg : float
        Libration angle δ at the first cut, degrees, |δ| ≤ θ_M (forward swing).

    Returns
    -------
    float
        u = √3 · sqrt(sin²θ_M − sin²δ) ≥ 0.
    """
    theta_m_deg = check_number("theta_m_deg", theta_m_deg, 0.0)
    if theta_m_deg >= 90.0:
        raise ParameterError(f"theta_m_deg = {theta_m_deg!r} is out of range: allowed [0, 90)")
    delta_deg = check_number("delta_deg", delta_deg)
    if abs(delta_deg) > theta_m_deg:
        raise ParameterError(
            f"delta_deg = {delta_deg!r} is out of range: allowed |delta| <= "
            f"theta_m = {theta_m_deg!r}"
        )
    sm, sd = math.sin(math.radians(theta_m_deg)), math.sin(math.radians(delta_deg))
    return math.sqrt(3.0) * math.sqrt(max(sm * sm - sd * sd, 0.0))


def _pendulum_release(system: TetherSystem, u: float, delta_rad: float, arm_km: float) -> tuple:
    """Inertial state of a point at distance ``arm_km`` from O along the swinging tether.

    O's orbital frame at the cut: x radial along EO, y along-track. The tether rotates about O with
    the inertial rate ω_O (1 + u).
    """
    R, w = system.orbit_radius_km, system.omega_o_rad_s
    c, s = math.cos(delta_rad), math.sin(delta_rad)
    r = np.array([R + arm_km * c, arm_km * s])
    v = np.array([-w * (1.0 + u) * arm_km * s, w * R + w * (1.0 + u) * arm_km * c])
    return r, v


@dataclass(frozen=True)
class Orbit:
    """A Keplerian orbit in the plane (km), with its apsidal heights above R_E.

    Attributes
    ----------
    a_km : float or ndarray
        Semimajor axis, km.
    e : float or ndarray
        Eccentricity.
    """

    a_km: float | np.ndarray
    e: float | np.ndarray

    @property
    def h_p_km(self) -> float | np.ndarray:
        """Perigee height a(1 − e) − R_E, km."""
        return self.a_km * (1.0 - self.e) - R_E_KM

    @property
    def h_a_km(self) -> float | np.ndarray:
        """Apogee height a(1 + e) − R_E, km."""
        return self.a_km * (1.0 + self.e) - R_E_KM

    @property
    def mean_motion_rad_s(self) -> float | np.ndarray:
        """Mean motion n = sqrt(μ/a³), rad/s."""
        return np.sqrt(MU_KM3_S2 / self.a_km) / self.a_km

    def radius_km(self, nu_rad: float | np.ndarray) -> float | np.ndarray:
        """Orbital radius R(ν) = a(1 − e²)/(1 + e cos ν), km."""
        return self.a_km * (1.0 - self.e**2) / (1.0 + self.e * np.cos(nu_rad))

    def nu_dot_rad_s(self, nu_rad: float | np.ndarray) -> float | np.ndarray:
        """True-anomaly rate ν̇ = n (1 + e cos ν)²/(1 − e²)^{3/2}, rad/s."""
        kappa = 1.0 + self.e * np.cos(nu_rad)
        return self.mean_motion_rad_s * kappa**2 / (1.0 - self.e**2) ** 1.5

    def to_dict(self) -> dict:
        """JSON-ready {a_km, e, h_p_km, h_a_km}."""
        return {
            "a_km": jsonable(self.a_km),
            "e": jsonable(self.e),
            "h_p_km": jsonable(self.h_p_km),
            "h_a_km": jsonable(self.h_a_km),
        }


def _orbit(el: Elements, what: str) -> Orbit:
    check_above_surface(el, what)
    return Orbit(a_km=scalar_or_array(el.a), e=scalar_or_array(el.e))


@dataclass(frozen=True)
class FirstCut:
    """State right after the first cut: G's elliptic orbit and the libration initial conditions.

    Attributes
    ----------
    system : TetherSystem
        The tethered system.
    theta_m_deg, delta_deg : float
        Cut parameters θ_M and δ, degrees.
    u : float
        Nondimensional libration rate θ̇/ω_O at the cut (about O's vertical).
    r_km, v_km_s : ndarray, shape (2,)
        G's inertial state in O's orbital frame at the cut (x radial, y along-track), km, km/s.
    orbit : Orbit
        G's orbit.
    nu_i_rad : float
        True anomaly of G at the cut, rad.
    phi_rad : float
        Angle φ between EO and EG, rad.
    theta0_rad : float
        Libration angle about G's local vertical, θ_0 = δ − φ, rad.
    dtheta0 : float
        Libration rate about G's vertical in true anomaly, θ'_0 = dθ/dν.
    """

    system: TetherSystem
    theta_m_deg: float
    delta_deg: float
    u: float
    r_km: np.ndarray = field(repr=False)
    v_km_s: np.ndarray = field(repr=False)
    orbit: Orbit
    nu_i_rad: float
    phi_rad: float
    theta0_rad: float
    dtheta0: float

    @property
    def a_km(self) -> float:
        """Semimajor axis of G's orbit, km."""
        return float(self.orbit.a_km)

    @property
    def e(self) -> float:
        """Eccentricity of G's orbit."""
        return float(self.orbit.e)

    @property
    def h_pg_km(self) -> float:
        """Perigee height of G's orbit above R_E, km."""
        return float(self.orbit.h_p_km)

    @property
    def h_ag_km(self) -> float:
        """Apogee height of G's orbit above R_E, km."""
        return float(self.orbit.h_a_km)

    def to_dict(self) -> dict:
        """JSON-ready summary (unit-suffixed keys; heights above R_E)."""
        return {
            "theta_m_deg": self.theta_m_deg,
            "delta_deg": self.delta_deg,
            "u": self.u,
            "a_km": self.a_km,
            "e": self.e,
            "nu_i_rad": self.nu_i_rad,
            "phi_rad": self.phi_rad,
            "theta0_rad": self.theta0_rad,
            "dtheta0": self.dtheta0,
            "h_pg_km": self.h_pg_km,
            "h_ag_km": self.h_ag_km,
        }


def _first_cut_from_rate(
    system: TetherSystem, theta_m_deg: float, delta_deg: float, u: float
) -> FirstCut:
    delta = math.radians(delta_deg)
    r, v = _pendulum_release(system, u, delta, system.og_km)
    el = elements(r, v)
    orbit = _orbit(el, "G's orbit after the first cut")
    phi = math.atan2(r[1], r[0])
    nu_i = float(el.nu)
    nu_dot = orbit.nu_dot_rad_s(nu_i)
    dtheta0 = (system.omega_o_rad_s * (1.0 + u) - nu_dot) / nu_dot
    return FirstCut(
        system, theta_m_deg, delta_deg, u, r, v, orbit, nu_i, phi, delta - phi, float(dtheta0)
    )


def first_cut(system: TetherSystem, theta_m_deg: float = 60.0, delta_deg: float = 2.0) -> FirstCut:
    """Cut the tether at O: the orbit of G and the initial conditions of its libration.

    Parameters
    ----------
    system : TetherSystem
        The tethered system (B at O before the cut).
    theta_m_deg : float
        Libration amplitude θ_M before the cut, degrees, in [0, 90).
    delta_deg : float
        Libration angle δ at the cut, degrees, |δ| ≤ θ_M, on the forward swing.

    Returns
    -------
    FirstCut

    Raises
    ------
    ParameterError
        For θ_M or δ out of range.
    OrbitError
        If G's orbit is not elliptic or its perigee is below the Earth's surface.
    """
    check_instance("system", system, TetherSystem)
    u = pendulum_rate(theta_m_deg, delta_deg)
    return _first_cut_from_rate(system, float(theta_m_deg), float(delta_deg), u)


def one_cut(system: TetherSystem, theta_m_deg: float = 60.0, delta_deg: float = 2.0) -> Orbit:
    """The one-cut baseline: the satellite alone is released from the tether tip at the first cut.

    Same as the first cut with OG replaced by L (the satellite at distance L from O).

    Parameters
    ----------
    system : TetherSystem
    theta_m_deg, delta_deg : float
        Cut parameters, degrees (as in :func:`first_cut`).

    Returns
    -------
    Orbit
        The satellite's orbit.
    """
    check_instance("system", system, TetherSystem)
    u = pendulum_rate(theta_m_deg, delta_deg)
    r, v = _pendulum_release(system, u, math.radians(delta_deg), system.length_km)
    return _orbit(elements(r, v), "the satellite after a single cut")


def libration_rhs(nu: float | np.ndarray, y: np.ndarray, e: float | np.ndarray) -> np.ndarray:
    """Right-hand side of Eq. 2 as a first-order system in true anomaly.

    (1 + e cos ν) θ'' − 2 e sin ν (1 + θ') + 3 sin θ cos θ = 0,  y = (θ, θ').
    """
    theta, dtheta = y
    kappa = 1.0 + e * np.cos(nu)
    return np.array(
        [
            dtheta,
            (2.0 * e * np.sin(nu) * (1.0 + dtheta) - 3.0 * np.sin(theta) * np.cos(theta)) / kappa,
        ]
    )


def integrate_libration(
    e: float,
    nu0_rad: float,
    theta0_rad: float,
    dtheta0: float,
    nu_end_rad: float,
    rtol: float = LIBRATION_RTOL,
    atol: float = LIBRATION_ATOL,
) -> OdeSolution:
    """Integrate Eq. 2 from ν_0 to ν_end with DOP853 and return the dense solution.

    Parameters
    ----------
    e : float
        Eccentricity of the orbit of G, in [0, 1).
    nu0_rad, nu_end_rad : float
        Initial and final true anomaly, rad (ν_end > ν_0).
    theta0_rad, dtheta0 : float
        Initial libration angle (rad) and rate dθ/dν.
    rtol, atol : float
        Integration tolerances, in [1e-13, 1e-2] and [1e-15, 1e-2].

    Returns
    -------
    scipy.integrate.OdeSolution
        Callable on any ν in [ν_0, ν_end]; returns (θ, θ').

    Raises
    ------
    ParameterError
        For a non-finite argument, tolerances out of range, or a span that does not run forward or
        exceeds :data:`MAX_LIBRATION_ORBITS` orbits.
    """
    e = check_eccentricity(e)
    nu0_rad, nu_end_rad = check_number("nu0_rad", nu0_rad), check_number("nu_end_rad", nu_end_rad)
    theta0_rad, dtheta0 = check_number("theta0_rad", theta0_rad), check_number("dtheta0", dtheta0)
    rtol, atol = check_number("rtol", rtol, *RTOL_RANGE), check_number("atol", atol, *ATOL_RANGE)
    if not nu_end_rad > nu0_rad:
        raise ParameterError(
            f"the libration must run forward: nu_end = {nu_end_rad!r} rad must "
            f"exceed nu_0 = {nu0_rad!r} rad"
        )
    if nu_end_rad - nu0_rad > 2.0 * math.pi * MAX_LIBRATION_ORBITS:
        raise ParameterError(
            f"the libration span nu_end - nu_0 = {math.degrees(nu_end_rad - nu0_rad):.6g} deg is "
            f"too long: allowed at most {MAX_LIBRATION_ORBITS} orbits of G "
            f"({360 * MAX_LIBRATION_ORBITS} deg) after the start"
        )
    sol = solve_ivp(
        libration_rhs,
        (nu0_rad, nu_end_rad),
        [theta0_rad, dtheta0],
        method="DOP853",
        rtol=rtol,
        atol=atol,
        dense_output=True,
        args=(e,),
    )
    if not sol.success:
        raise IntegrationError(f"libration integration failed: {sol.message}")
    return sol.sol


@dataclass(frozen=True)
class Libration:
    """The libration θ(ν) of the TS about G's local vertical between the cuts (Eq. 2).

    Attributes
    ----------
    first : FirstCut
        The first cut it starts from (ν_i, θ_0, θ'_0, e).
    nu_end_rad : float
        Last true anomaly covered by the dense solution, rad.
    """

    first: FirstCut
    nu_end_rad: float
    solution: OdeSolution = field(repr=False)

    def state(self, nu_rad: float | np.ndarray) -> tuple:
        """(θ, θ') at true anomaly ν (rad; scalar or array within [ν_i, ν_end])."""
        nu = np.asarray(nu_rad, dtype=float)
        if not np.all(np.isfinite(nu)):
            raise ParameterError("nu must be finite numbers (rad)")
        if np.any(nu < self.first.nu_i_rad) or np.any(nu > self.nu_end_rad):
            raise ParameterError(
                f"nu = {np.min(nu):.6g}..{np.max(nu):.6g} rad is outside the integrated span "
                f"[{self.first.nu_i_rad:.6g}, {self.nu_end_rad:.6g}] rad"
            )
        y = self.solution(nu)
        return scalar_or_array(y[0]), scalar_or_array(y[1])

    def to_dict(self, samples: int = 721) -> dict:
        """θ (rad) and θ' sampled uniformly in ν over the integrated span."""
        nu = np.linspace(self.first.nu_i_rad, self.nu_end_rad, samples)
        theta, dtheta = self.state(nu)
        return {"nu_rad": nu.tolist(), "theta_rad": theta.tolist(), "dtheta": dtheta.tolist()}


def libration(
    first: FirstCut,
    nu_end_deg: float = DEFAULT_SPAN_DEG,
    rtol: float = LIBRATION_RTOL,
    atol: float = LIBRATION_ATOL,
) -> Libration:
    """Integrate the libration after the first cut, from ν_i to ν_end.

    Parameters
    ----------
    first : FirstCut
    nu_end_deg : float
        End of the integration, true anomaly of G in degrees (> ν_i, at most
        :data:`MAX_LIBRATION_ORBITS` orbits after it); default two orbits (720°).
    rtol, atol : float
        Integration tolerances, in [1e-13, 1e-2] and [1e-15, 1e-2].

    Returns
    -------
    Libration
        Dense solution, evaluated at any number of ν by :meth:`Libration.state`.

    Raises
    ------
    ParameterError
        For ν_end not after ν_i or beyond the longest span, or tolerances out of range.
    """
    check_instance("first", first, FirstCut)
    nu_end = math.radians(check_number("nu_end_deg", nu_end_deg))
    if not nu_end > first.nu_i_rad:
        raise ParameterError(
            f"nu_end_deg = {nu_end_deg!r} must exceed the true anomaly at the first "
            f"cut, nu_i = {math.degrees(first.nu_i_rad):.6g} deg"
        )
    sol = integrate_libration(
        first.e, first.nu_i_rad, first.theta0_rad, first.dtheta0, nu_end, rtol, atol
    )
    return Libration(first, nu_end, sol)


@dataclass(frozen=True)
class SecondCut:
    """The satellite's final orbit after the cut at S (scalars, or arrays over ν_c).

    Attributes
    ----------
    first : FirstCut
        The first cut.
    nu_c_rad : float or ndarray
        True anomaly of G at the second cut, rad.
    theta_c_rad, dtheta_c : float or ndarray
        Libration angle (rad) and rate dθ/dν at the cut.
    orbit : Orbit
        The satellite's final orbit (a_s, e_s).
    r_s_km, v_s_km_s : ndarray, shape (..., 2)
        Satellite state at the cut in G's local frame (radial, along-track), km, km/s.
    tension : SlackCheck or None
        Min of the tension factor G between the cuts (:func:`second_cut` sets it; None where no
        libration was integrated, as for the ideal cut).
    """

    first: FirstCut
    nu_c_rad: float | np.ndarray
    theta_c_rad: float | np.ndarray
    dtheta_c: float | np.ndarray
    orbit: Orbit
    r_s_km: np.ndarray = field(repr=False)
    v_s_km_s: np.ndarray = field(repr=False)
    tension: SlackCheck | None = field(default=None, repr=False)

    @property
    def tension_factor_min(self) -> float | np.ndarray | None:
        """Min of G over [ν_i, ν_c] (> 0: the tether stays taut), or None if not checked."""
        return None if self.tension is None else self.tension.tension_factor_min

    @property
    def slack(self) -> bool | np.ndarray | None:
        """True where the tether goes slack between the cuts (min G ≤ 0), or None if not checked."""
        return None if self.tension is None else scalar_or_array(~np.asarray(self.tension.taut))

    @property
    def a_s_km(self) -> float | np.ndarray:
        """Semimajor axis of the satellite's final orbit, km."""
        return self.orbit.a_km

    @property
    def e_s(self) -> float | np.ndarray:
        """Eccentricity of the satellite's final orbit."""
        return self.orbit.e

    @property
    def h_ps_km(self) -> float | np.ndarray:
        """Perigee height of the final orbit above R_E, km."""
        return self.orbit.h_p_km

    @property
    def h_as_km(self) -> float | np.ndarray:
        """Apogee height of the final orbit above R_E, km."""
        return self.orbit.h_a_km

    def to_dict(self) -> dict:
        """JSON-ready {nu_c_rad, theta_c_rad, dtheta_c, a_s_km, e_s, h_ps_km, h_as_km}, and
        {tension_factor_min, slack} where the tension was checked."""
        keys = ("nu_c_rad", "theta_c_rad", "dtheta_c", "a_s_km", "e_s", "h_ps_km", "h_as_km")
        checked = ("tension_factor_min", "slack") if self.tension is not None else ()
        return {key: jsonable(getattr(self, key)) for key in keys + checked}


def release_satellite(
    first: FirstCut,
    nu_c_rad: float | np.ndarray,
    theta_c_rad: float | np.ndarray,
    dtheta_c: float | np.ndarray,
) -> SecondCut:
    """Cut the tether at S when G is at ν_c and the TS at libration state (θ_c, θ'_c).

    The satellite's state in G's local frame (radial, along-track) is
    r_S = (R(ν_c) + GS cos θ_c, GS sin θ_c) and
    v_S = ν̇(ν_c)(1 + θ'_c) GS (−sin θ_c, cos θ_c) + n a (e sin ν_c, 1 + e cos ν_c)/sqrt(1 − e²).
    Broadcasts over array arguments (numbers or 1-D arrays, finite).
    """
    check_instance("first", first, FirstCut)
    nu, th, dth = np.broadcast_arrays(
        *(
            check_vector(name, x, max_size=MAX_CUTS, scalar=True)
            for name, x in (
                ("nu_c_rad", nu_c_rad),
                ("theta_c_rad", theta_c_rad),
                ("dtheta_c", dtheta_c),
            )
        )
    )
    gs, e = first.system.gs_km, first.e
    radius = first.orbit.radius_km(nu)
    spin = first.orbit.nu_dot_rad_s(nu) * (1.0 + dth) * gs
    speed = first.orbit.mean_motion_rad_s * first.a_km / math.sqrt(1.0 - e * e)
    r = np.stack([radius + gs * np.cos(th), gs * np.sin(th)], axis=-1)
    v = np.stack(
        [
            -spin * np.sin(th) + speed * e * np.sin(nu),
            spin * np.cos(th) + speed * (1.0 + e * np.cos(nu)),
        ],
        axis=-1,
    )
    orbit = _orbit(elements(r, v), "the satellite after the second cut")
    return SecondCut(
        first, scalar_or_array(nu), scalar_or_array(th), scalar_or_array(dth), orbit, r, v
    )


def second_cut(
    first: FirstCut,
    nu_c_deg: float | np.ndarray,
    libration_solution: Libration | None = None,
    *,
    warn: bool = True,
) -> SecondCut:
    """Cut the tether at S at true anomaly ν_c: the satellite's final orbit.

    Parameters
    ----------
    first : FirstCut
    nu_c_deg : float or array_like
        True anomaly of G at the second cut, degrees (> ν_i, at most
        :data:`MAX_LIBRATION_ORBITS` orbits after it); a number or a 1-D array of up to
        :data:`MAX_CUTS` values.
    libration_solution : Libration, optional
        A libration already integrated from ``first`` covering every ν_c; integrated here otherwise.
    warn : bool
        Issue the :class:`ValidityWarning` when the tether goes slack (the flag is set either way).

    Returns
    -------
    SecondCut
        Scalars for a scalar ν_c, arrays otherwise. Its :attr:`~SecondCut.tension_factor_min` is
        the min of the tension factor G between the cuts and :attr:`~SecondCut.slack` flags
        min G ≤ 0: the tether went slack, so the rigid libration (and the final orbit) does not
        hold; a :class:`ValidityWarning` says where.
    """
    from .tension import slack_check

    check_instance("first", first, FirstCut)
    nu_c = np.radians(check_vector("nu_c_deg", nu_c_deg, max_size=MAX_CUTS, scalar=True))
    if np.any(nu_c <= first.nu_i_rad):
        raise ParameterError(
            f"nu_c = {np.degrees(np.min(nu_c)):.6g} deg is out of range: the second "
            f"cut must come after the first, nu_c > nu_i = "
            f"{math.degrees(first.nu_i_rad):.6g} deg"
        )
    if libration_solution is None:
        libration_solution = libration(first, math.degrees(float(np.max(nu_c))))
    else:
        check_instance("libration_solution", libration_solution, Libration)
        if libration_solution.first is not first:
            raise ParameterError("libration_solution was integrated from a different first cut")
    theta_c, dtheta_c = libration_solution.state(nu_c)
    tension = slack_check(libration_solution, nu_c)
    slack = ~np.asarray(tension.taut)
    if warn and np.any(slack):
        g_min = np.asarray(tension.tension_factor_min)
        worst = np.argmin(g_min)
        warnings.warn(
            f"the tether goes slack between the cuts for {np.count_nonzero(slack)} of "
            f"{slack.size} second cut(s): min tension factor G = {g_min.flat[worst]:.6g} at "
            f"nu = {math.degrees(np.asarray(tension.nu_min_rad).flat[worst]):.6g} deg "
            f"(theta_M = {first.theta_m_deg:g} deg is above the tension limit there); the rigid "
            "libration and the final orbit do not hold",
            ValidityWarning,
            stacklevel=2,
        )
    cut = release_satellite(first, nu_c, theta_c, dtheta_c)
    return replace(cut, tension=tension)


SQRT3 = math.sqrt(3.0)
FOURTEEN_L = 7.0 + 4.0 * SQRT3
"""Apogee gain per unit arm of an ideal slingshot release, 7 + 4√3 ≈ 13.93 (the "14L rule")."""


@dataclass(frozen=True)
class IdealCut:
    """The ideal two-cut injection (θ_M = 90°, δ = 0; second cut at apogee with θ_c = 0, θ'_c = √3).

    Attributes
    ----------
    first : FirstCut
        The ideal first cut, computed exactly.
    second : SecondCut
        The ideal second cut, computed exactly from the idealised libration state.
    """

    first: FirstCut
    second: SecondCut

    def rule(self) -> dict[str, float]:
        """First-order height gains of the 14L rule, km: Δh_pg = OG, Δh_ag = (7+4√3) OG,
        Δh_ps = OG + (7+4√3) GS, Δh_as = (7+4√3) OG + GS."""
        og, gs = self.first.system.og_km, self.first.system.gs_km
        return {
            "dh_pg_km": og,
            "dh_ag_km": FOURTEEN_L * og,
            "dh_ps_km": og + FOURTEEN_L * gs,
            "dh_as_km": FOURTEEN_L * og + gs,
        }

    def to_dict(self) -> dict:
        """JSON-ready exact ideal orbits and the 14L-rule gains."""
        return {
            "first_cut": self.first.to_dict(),
            "second_cut": self.second.to_dict(),
            "rule": self.rule(),
        }


def ideal_cut(system: TetherSystem) -> IdealCut:
    """The ideal two-cut injection, the upper bound that the real cuts approach.

    The first cut at the bottom of a swing of amplitude 90° (u = √3, δ = 0); the second cut at G's
    apogee (ν_c = π) with the tether vertical and spinning forward at θ'_c = √3.
    """
    check_instance("system", system, TetherSystem)
    first = _first_cut_from_rate(system, 90.0, 0.0, SQRT3)
    second = release_satellite(first, math.pi, 0.0, SQRT3)
    return IdealCut(first, second)
