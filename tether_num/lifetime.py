"""Orbital lifetime of the satellite under atmospheric drag (docs/model.md §6).

Two methods, the same physics: tangential drag f = ½ δ_a ρ v² opposing the velocity relative to a
rotating atmosphere, with the drag parameter

    δ_a = (A_s C_D / M) (1 − cos i · Ω_E / n_s)²   km²/kg,   n_s = sqrt(μ/a_s³).

* :func:`king_hele` — King-Hele's closed form (Eq. 3) for e < 0.02 in an exponential atmosphere of
  constant density scale height H, taken at perigee. Vectorised; exponentially scaled Bessel
  functions ``ive`` are used, so e^z I_k(z) never overflows.
* :func:`decay` — the orbit-averaged Gauss equations integrated numerically until the perigee falls
  to a re-entry height: any eccentricity (e < 1), any atmosphere (height-dependent H). With
  means ⟨·⟩ over the eccentric anomaly E (weight dE), r = a(1 − e cos E) and
  q = (1 + e cos E)/(1 − e cos E), ::

      da/dt = −δ_a sqrt(μ a) ⟨ρ (1 + e cos E) q^{1/2}⟩
      de/dt = −δ_a (1 − e²) sqrt(μ/a) ⟨ρ cos E q^{1/2}⟩.

  The semimajor axis is the independent variable (a falls monotonically), so the run-away of the
  final descent does not make the problem stiff.

King-Hele's t_L is the time to complete decay, :func:`decay`'s the time until the perigee reaches
the re-entry height (default 100 km); below it a satellite has hours left at most. Units: km, kg, s;
lifetimes are also given in days.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike
from scipy.integrate import solve_ivp
from scipy.special import ive

from ._results import jsonable, scalar_or_array
from .atmosphere import Atmosphere, ExponentialAtmosphere, height_span, heights_in_range
from .constants import MU_KM3_S2, OMEGA_E_RAD_S, R_E_KM, SECONDS_PER_DAY
from .errors import IntegrationError, OrbitError, ParameterError, ValidityWarning
from .injection import Orbit, SecondCut, ideal_cut
from .system import TetherSystem

KING_HELE_MAX_E = 0.02
"""Largest eccentricity for which King-Hele's Eq. 3 is claimed accurate."""

REENTRY_HEIGHT_KM = 100.0
"""Perigee height at which the satellite is taken as re-entered, km; lower perigees have no life."""

ECCENTRIC_ANOMALY_INTERVALS = 256
"""Trapezoidal intervals N on [0, π] for the orbit means (a 2N-point periodic rule): relative error
~exp(−(2N)²/2z) for ρ ∝ exp(z cos E), below 1e-11 up to z = ae/H = 5000."""

Method = Literal["king-hele", "numerical", "auto"]


def drag_parameter_km2_kg(
    a_km: ArrayLike, ballistic_kg_m2: float, inclination_deg: float
) -> np.ndarray:
    """Drag parameter δ_a with the atmospheric rotation factor, km²/kg.

    Parameters
    ----------
    a_km : array_like
        Semimajor axis, km (sets the mean motion n_s).
    ballistic_kg_m2 : float
        Ballistic coefficient M/(A_s C_D), kg/m² (> 0).
    inclination_deg : float
        Orbit inclination i, degrees.

    Returns
    -------
    ndarray
        δ_a = (A_s C_D/M)(1 − cos i Ω_E/n_s)², km²/kg.
    """
    if not (math.isfinite(ballistic_kg_m2) and ballistic_kg_m2 > 0):
        raise ParameterError(f"ballistic_kg_m2 = {ballistic_kg_m2!r} is out of range: allowed > 0")
    area_per_mass_km2_kg = 1.0 / (ballistic_kg_m2 * 1e6)
    n = np.sqrt(MU_KM3_S2 / np.asarray(a_km, dtype=float) ** 3)
    return (
        area_per_mass_km2_kg
        * (1.0 - math.cos(math.radians(inclination_deg)) * OMEGA_E_RAD_S / n) ** 2
    )


def king_hele_s(
    a_km: ArrayLike,
    e: ArrayLike,
    density_kg_km3: ArrayLike,
    scale_height_km: ArrayLike,
    drag_km2_kg: ArrayLike,
) -> np.ndarray:
    """King-Hele's lifetime, Eq. 3, in seconds (no checks; broadcasts).

    t_L = H e^z I_0 {1 + 2e I_1/I_0 − 9ez/40 + H/2a} / (δ_a ρ_p sqrt(μa) [I_0 − I_2][I_0 + 2e I_1]),
    z = ae/H. Written with I_k = e^z ive_k the factors e^{2z} cancel exactly. The expansion in e
    breaks down once 9ez/40 approaches 1 (e ≳ 0.15 for H/a ≈ 0.006): the bracket, and t_L, can then
    turn negative.

    Parameters
    ----------
    a_km, e : array_like
        Semimajor axis (km) and eccentricity.
    density_kg_km3, scale_height_km : array_like
        Density ρ_p (kg/km³) and density scale height H (km) at the perigee height.
    drag_km2_kg : array_like
        Drag parameter δ_a, km²/kg.
    """
    a, e, H = (np.asarray(x, dtype=float) for x in (a_km, e, scale_height_km))
    z = a * e / H
    i0, i1, i2 = ive(0, z), ive(1, z), ive(2, z)
    bracket = 1.0 + 2.0 * e * i1 / i0 - 9.0 * e * z / 40.0 + H / (2.0 * a)
    return (
        H
        * i0
        * bracket
        / (
            drag_km2_kg
            * np.asarray(density_kg_km3)
            * np.sqrt(MU_KM3_S2 * a)
            * (i0 - i2)
            * (i0 + 2.0 * e * i1)
        )
    )


@dataclass(frozen=True)
class Lifetime:
    """Remaining lifetime of a satellite orbit (scalars, or arrays over a batch of orbits).

    Attributes
    ----------
    lifetime_s : float or ndarray
        Lifetime, s (0 where the perigee is already below the re-entry height).
    orbit : Orbit
        The initial orbit (a_km, e).
    method : str
        "king-hele" or "numerical".
    valid : bool or ndarray
        True where the method and the atmosphere model are within their validity ranges.
    """

    lifetime_s: float | np.ndarray
    orbit: Orbit
    method: str
    valid: bool | np.ndarray

    @property
    def lifetime_days(self) -> float | np.ndarray:
        """Lifetime in days."""
        return self.lifetime_s / SECONDS_PER_DAY

    def to_dict(self) -> dict:
        """JSON-ready {lifetime_days, a_km, e, h_p_km, h_a_km, method, valid}."""
        out = {"lifetime_days": jsonable(self.lifetime_days)}
        out.update(self.orbit.to_dict())
        out.update(method=self.method, valid=jsonable(self.valid))
        return out


def _checked_elements(orbit: Orbit) -> tuple[np.ndarray, np.ndarray]:
    a, e = np.broadcast_arrays(
        np.asarray(orbit.a_km, dtype=float), np.asarray(orbit.e, dtype=float)
    )
    if not (np.all(np.isfinite(a)) and np.all(np.isfinite(e))):
        raise OrbitError("orbital elements must be finite numbers")
    if np.any((e < 0) | (e >= 1)):
        raise OrbitError(
            f"eccentricity e = {e[(e < 0) | (e >= 1)].flat[0]!r} is out of range: "
            f"allowed [0, 1) (elliptic orbit)"
        )
    if np.any(a * (1.0 - e) <= R_E_KM):
        raise OrbitError(
            f"perigee height {np.min(a * (1.0 - e)) - R_E_KM:.6g} km is below the "
            f"Earth's surface: allowed > 0"
        )
    return a, e


def _validity(
    h_p: np.ndarray,
    e: np.ndarray,
    atmosphere: Atmosphere,
    reentry_height_km: float,
    max_e: float,
    warn: bool = True,
) -> tuple[np.ndarray, np.ndarray]:
    """(alive, valid) masks; if ``warn``, warn once, naming what is out of range."""
    alive = h_p > reentry_height_km
    in_range = heights_in_range(atmosphere, h_p)
    low_e = e < max_e
    problems = []
    if not np.all(alive):
        problems.append(
            f"perigee {height_span(h_p[~alive])} at or below the re-entry height "
            f"{reentry_height_km:.6g} km (lifetime 0)"
        )
    if not np.all(in_range | ~alive):
        problems.append(
            f"perigee {height_span(h_p[~in_range & alive])} outside the atmosphere "
            f"range [{atmosphere.h_min_km:.6g}, {atmosphere.h_max_km:.6g}] km"
        )
    if not np.all(low_e):
        problems.append(f"e = {np.max(e):.6g} beyond King-Hele's range e < {max_e:g}")
    if problems and warn:
        warnings.warn(
            "lifetime outside its validity range: " + "; ".join(problems),
            ValidityWarning,
            stacklevel=3,
        )
    return alive, alive & in_range & low_e


def king_hele(
    orbit: Orbit,
    system: TetherSystem,
    atmosphere: Atmosphere | None = None,
    reentry_height_km: float = REENTRY_HEIGHT_KM,
    warn: bool = True,
) -> Lifetime:
    """King-Hele's lifetime (Eq. 3) of the satellite of ``system`` on ``orbit`` (vectorised).

    ρ_p and the density scale height H are the atmosphere's values at the perigee height.

    Parameters
    ----------
    orbit : Orbit
        Initial orbit(s): a_km (km), e; scalars or arrays.
    system : TetherSystem
        Supplies the ballistic coefficient M/(A_s C_D), the inclination and, for the default
        atmosphere, T_e.
    atmosphere : Atmosphere, optional
        Default: :class:`ExponentialAtmosphere` at the system's exospheric temperature.
    reentry_height_km : float
        Perigees at or below this height get lifetime 0 (flagged).
    warn : bool
        Issue the :class:`ValidityWarning` (the flags are set either way).

    Returns
    -------
    Lifetime
        Flagged invalid (and a :class:`ValidityWarning` issued) where e ≥ 0.02, the perigee is
        outside the atmosphere's range or below the re-entry height. Where Eq. 3 turns negative
        (far beyond e = 0.02) the lifetime is set to 0; use :func:`decay` there.

    Raises
    ------
    OrbitError
        If e is not in [0, 1) or the perigee is below the surface.
    ParameterError
        For a non-positive ballistic coefficient.
    """
    atmosphere = atmosphere or ExponentialAtmosphere(system.exospheric_temperature_K)
    a, e = _checked_elements(orbit)
    h_p = a * (1.0 - e) - R_E_KM
    drag = drag_parameter_km2_kg(a, system.ballistic_kg_m2, system.inclination_deg)
    alive, valid = _validity(h_p, e, atmosphere, reentry_height_km, KING_HELE_MAX_E, warn)
    t = king_hele_s(a, e, atmosphere.density_kg_km3(h_p), atmosphere.scale_height_km(h_p), drag)
    t = np.where(alive, np.maximum(t, 0.0), 0.0)
    return Lifetime(
        scalar_or_array(t),
        Orbit(scalar_or_array(a), scalar_or_array(e)),
        "king-hele",
        scalar_or_array(valid),
    )


@dataclass(frozen=True)
class Decay:
    """A numerically integrated orbital decay.

    Attributes
    ----------
    lifetime : Lifetime
        The resulting lifetime (method "numerical").
    t_s, a_km, e : ndarray
        The decay history at the integrator's steps (time s, semimajor axis km, e).
    """

    lifetime: Lifetime
    t_s: np.ndarray = field(repr=False)
    a_km: np.ndarray = field(repr=False)
    e: np.ndarray = field(repr=False)

    @property
    def final(self) -> Orbit:
        """The orbit at re-entry (perigee at the re-entry height)."""
        return Orbit(float(self.a_km[-1]), float(self.e[-1]))

    def to_dict(self) -> dict:
        """JSON-ready lifetime plus the history {t_days, h_p_km, h_a_km}."""
        history = Orbit(self.a_km, self.e)
        return {
            **self.lifetime.to_dict(),
            "history": {
                "t_days": (self.t_s / SECONDS_PER_DAY).tolist(),
                "h_p_km": jsonable(history.h_p_km),
                "h_a_km": jsonable(history.h_a_km),
            },
        }


def orbit_mean_rates(
    a_km: float, e: float, atmosphere: Atmosphere, drag_km2_kg: float
) -> tuple[float, float]:
    """Orbit-averaged drag rates (da/dt in km/s, de/dt in 1/s) of Gauss's equations.

    Means over the eccentric anomaly by the trapezoidal rule on [0, π] (the integrands are even
    and periodic in E, so the rule converges faster than any power of the step).
    """
    E = np.linspace(0.0, np.pi, ECCENTRIC_ANOMALY_INTERVALS + 1)
    weights = np.full(E.size, 1.0 / ECCENTRIC_ANOMALY_INTERVALS)
    weights[[0, -1]] *= 0.5
    cos_e = np.cos(E)
    rho = atmosphere.density_kg_km3(a_km * (1.0 - e * cos_e) - R_E_KM)
    root_q = np.sqrt((1.0 + e * cos_e) / (1.0 - e * cos_e))
    mean_a = np.dot(weights, rho * (1.0 + e * cos_e) * root_q)
    mean_e = np.dot(weights, rho * cos_e * root_q)
    return (
        -drag_km2_kg * math.sqrt(MU_KM3_S2 * a_km) * mean_a,
        -drag_km2_kg * (1.0 - e * e) * math.sqrt(MU_KM3_S2 / a_km) * mean_e,
    )


def decay(
    orbit: Orbit,
    system: TetherSystem,
    atmosphere: Atmosphere | None = None,
    reentry_height_km: float = REENTRY_HEIGHT_KM,
    rtol: float = 1e-10,
) -> Decay:
    """Integrate the orbit-averaged decay until the perigee reaches the re-entry height.

    The state (t, e) is integrated against the falling semimajor axis with
    dt/da = 1/(da/dt) and de/da = (de/dt)/(da/dt); δ_a follows the current mean motion.

    Parameters
    ----------
    orbit : Orbit
        Initial orbit (scalar a_km, e), 0 ≤ e < 1.
    system : TetherSystem
        Ballistic coefficient, inclination and (for the default atmosphere) T_e.
    atmosphere : Atmosphere, optional
        Any model, height-dependent scale height allowed. Default as in :func:`king_hele`.
    reentry_height_km : float
        Perigee height that ends the integration, km.
    rtol : float
        Relative tolerance of the integration.

    Returns
    -------
    Decay
        Lifetime flagged invalid if the initial perigee is outside the atmosphere's range or at or
        below the re-entry height (lifetime 0).
    """
    atmosphere = atmosphere or ExponentialAtmosphere(system.exospheric_temperature_K)
    a, e = (float(x) for x in _checked_elements(orbit))
    alive, valid = _validity(
        np.asarray(a * (1.0 - e) - R_E_KM), np.asarray(e), atmosphere, reentry_height_km, math.inf
    )
    r_reentry = R_E_KM + reentry_height_km
    if not alive:
        return Decay(
            Lifetime(0.0, Orbit(a, e), "numerical", False),
            np.zeros(1),
            np.array([a]),
            np.array([e]),
        )

    def rhs(a_km: float, y: np.ndarray) -> list[float]:
        ecc = max(y[1], 0.0)
        drag = float(drag_parameter_km2_kg(a_km, system.ballistic_kg_m2, system.inclination_deg))
        a_dot, e_dot = orbit_mean_rates(a_km, ecc, atmosphere, drag)
        return [1.0 / a_dot, e_dot / a_dot]

    def reentry(a_km: float, y: np.ndarray) -> float:
        return a_km * (1.0 - y[1]) - r_reentry

    reentry.terminal, reentry.direction = True, -1  # type: ignore[attr-defined]
    sol = solve_ivp(
        rhs,
        (a, r_reentry),
        [0.0, e],
        method="DOP853",
        rtol=rtol,
        atol=[1e-6, 1e-14],
        events=reentry,
    )
    if sol.status < 0:
        raise IntegrationError(f"decay integration failed: {sol.message}")
    t, ecc = sol.y[0], np.maximum(sol.y[1], 0.0)
    life = Lifetime(float(t[-1]), Orbit(a, e), "numerical", bool(valid))
    return Decay(life, t, sol.t, ecc)


def lifetime(
    orbit: Orbit,
    system: TetherSystem,
    atmosphere: Atmosphere | None = None,
    method: Method = "auto",
    reentry_height_km: float = REENTRY_HEIGHT_KM,
) -> Lifetime:
    """Lifetime by the chosen method.

    ``"king-hele"`` is Eq. 3 (the paper's method), ``"numerical"`` the decay integration (per orbit
    in a batch), ``"auto"`` King-Hele if every e < 0.02 and the integration otherwise.

    Returns
    -------
    Lifetime
    """
    if method not in ("king-hele", "numerical", "auto"):
        raise ParameterError(f"method = {method!r} is not one of 'king-hele', 'numerical', 'auto'")
    if method == "auto":
        method = "king-hele" if np.all(np.asarray(orbit.e) < KING_HELE_MAX_E) else "numerical"
    if method == "king-hele":
        return king_hele(orbit, system, atmosphere, reentry_height_km)
    a, e = _checked_elements(orbit)
    runs = [
        decay(Orbit(float(ai), float(ei)), system, atmosphere, reentry_height_km).lifetime
        for ai, ei in zip(a.ravel(), e.ravel())
    ]
    if a.ndim == 0:
        return runs[0]
    return Lifetime(
        np.reshape([r.lifetime_s for r in runs], a.shape),
        Orbit(a, e),
        "numerical",
        np.reshape([r.valid for r in runs], a.shape),
    )


@dataclass(frozen=True)
class InjectionLifetimes:
    """Lifetimes of the orbits of one injection, all by the same method.

    Attributes
    ----------
    two_cut : Lifetime
        The satellite after the second cut.
    one_cut : Lifetime
        The satellite released alone at the first cut (baseline).
    g_orbit : Lifetime
        A satellite left on G's orbit (no second cut).
    ideal : Lifetime
        The satellite after the ideal cuts (docs/model.md §5).
    """

    two_cut: Lifetime
    one_cut: Lifetime
    g_orbit: Lifetime
    ideal: Lifetime

    @property
    def method(self) -> str:
        """The lifetime method used for all four orbits."""
        return self.two_cut.method

    @property
    def valid(self) -> bool:
        """True if all four lifetimes are within their validity ranges."""
        return all(
            bool(np.all(x.valid)) for x in (self.two_cut, self.one_cut, self.g_orbit, self.ideal)
        )

    def to_dict(self) -> dict:
        """JSON-ready {two_cut_days, one_cut_days, g_orbit_days, ideal_days, method, valid}."""
        return {
            "two_cut_days": float(self.two_cut.lifetime_days),
            "one_cut_days": float(self.one_cut.lifetime_days),
            "g_orbit_days": float(self.g_orbit.lifetime_days),
            "ideal_days": float(self.ideal.lifetime_days),
            "method": self.method,
            "valid": self.valid,
        }


def injection_lifetimes(
    second: SecondCut,
    one_cut_orbit: Orbit,
    atmosphere: Atmosphere | None = None,
    method: Method = "auto",
) -> InjectionLifetimes:
    """Lifetimes after a two-cut injection, of its one-cut baseline, of G's orbit and of the ideal.

    Parameters
    ----------
    second : SecondCut
        A (scalar) second cut; its first cut gives G's orbit and the system.
    one_cut_orbit : Orbit
        The one-cut baseline orbit (:func:`tether_num.injection.one_cut`).
    atmosphere : Atmosphere, optional
        Default: the exponential model at the system's T_e.
    method : {"auto", "king-hele", "numerical"}
        ``"auto"``: King-Hele if all four orbits have e < 0.02, else the numerical decay for all.
    """
    system = second.first.system
    orbits = (second.orbit, one_cut_orbit, second.first.orbit, ideal_cut(system).second.orbit)
    if method == "auto":
        method = "king-hele" if all(float(o.e) < KING_HELE_MAX_E for o in orbits) else "numerical"
    return InjectionLifetimes(*(lifetime(o, system, atmosphere, method) for o in orbits))
