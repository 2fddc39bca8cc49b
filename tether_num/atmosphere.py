"""Atmosphere models for the drag lifetime: density and density scale height versus height.

Any object with the :class:`Atmosphere` interface can be passed to :mod:`tether_num.lifetime`.
Units are fixed throughout: heights h above R_E in km, densities in **kg/km³**
(1 kg/m³ = 1e9 kg/km³, the unit that makes King-Hele's formula come out in seconds with km and
km²/kg), scale heights in km.

The scale height that drag theory needs is the *density* scale height H = −ρ/(dρ/dh), the e-folding
length of ρ itself. A model written as ρ = ρ_0 exp(−(h − h_0)/H_T(h)) has H ≠ H_T as soon as H_T
varies with height (docs/model.md §6); every model here returns the density scale height.

Each model has a validity range [h_min_km, h_max_km]. Outside it the density is continued as an
isothermal exponential from the nearest end of the range (the end's density and scale height), so
it stays finite, positive and smooth; :func:`heights_in_range` and :func:`flag_heights` say when
that happened. Models:

* :class:`ExponentialAtmosphere` — the simple T_e-dependent model of docs/model.md §6 (default, 180–500 km);
* :class:`IsothermalAtmosphere` — constant scale height (King-Hele's assumption; cross-checks);
* :class:`MsisAtmosphere` — NRLMSIS 2.1 through the optional ``pymsis`` package (extra ``msis``),
  averaged over local time and over the latitudes an inclined orbit visits.
"""

from __future__ import annotations

import math
import warnings
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike
from scipy.interpolate import CubicSpline

from .errors import ParameterError, ValidityWarning
from .validation import check_number

KG_M3_TO_KG_KM3 = 1e9
"""Density conversion: 1 kg/m³ = 1e9 kg/km³."""

EXOSPHERIC_TEMPERATURE_RANGE_K = (500.0, 2500.0)
"""Exospheric temperatures T_e the exponential model accepts, K: the thermosphere's range, from
≈ 600 K at deep solar minimum to ≈ 2000 K in severe storms, with some margin. Far outside it the
model's scale heights (18 km at 180 km for 500 K) mean nothing."""

F107_RANGE_SFU = (50.0, 500.0)
"""F10.7 solar flux accepted by the NRLMSIS wrapper, sfu (observed daily values: ≈ 60–450)."""

AP_RANGE = (0.0, 400.0)
"""Geomagnetic Ap index accepted by the NRLMSIS wrapper (the Ap scale ends at 400)."""


@runtime_checkable
class Atmosphere(Protocol):
    """What the lifetime code needs from an atmosphere model.

    Attributes
    ----------
    h_min_km, h_max_km : float
        Height range in which the model is valid, km above R_E.
    """

    h_min_km: float
    h_max_km: float

    def density_kg_km3(self, h_km: ArrayLike) -> np.ndarray:
        """Mass density at height h (km), kg/km³; finite and positive at every height."""
        ...

    def scale_height_km(self, h_km: ArrayLike) -> np.ndarray:
        """Density scale height H = −ρ/(dρ/dh) at height h (km), km."""
        ...


def heights_in_range(atmosphere: Atmosphere, h_km: ArrayLike) -> np.ndarray:
    """Boolean mask: which heights lie inside the model's validity range."""
    h = np.asarray(h_km, dtype=float)
    return (h >= atmosphere.h_min_km) & (h <= atmosphere.h_max_km)


def height_span(h_km: ArrayLike) -> str:
    """The heights' range for a message: "250 km" or "150..620 km"."""
    low, high = float(np.min(h_km)), float(np.max(h_km))
    return f"{low:.6g} km" if low == high else f"{low:.6g}..{high:.6g} km"


def flag_heights(atmosphere: Atmosphere, h_km: ArrayLike, what: str = "height") -> np.ndarray:
    """Like :func:`heights_in_range`, and warn (:class:`ValidityWarning`) if any is outside."""
    inside = heights_in_range(atmosphere, h_km)
    if not np.all(inside):
        warnings.warn(
            f"{what} {height_span(np.asarray(h_km, dtype=float)[~inside])} is outside "
            f"the atmosphere model's range [{atmosphere.h_min_km:.6g}, "
            f"{atmosphere.h_max_km:.6g}] km: density continued isothermally",
            ValidityWarning,
            stacklevel=2,
        )
    return inside


class _BoundedAtmosphere:
    """A model given by ln ρ(h) and H(h) inside its range, continued isothermally outside."""

    h_min_km: float
    h_max_km: float

    def _log_density(self, h: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def _scale_height(self, h: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def density_kg_km3(self, h_km: ArrayLike) -> np.ndarray:
        """Mass density at height h (km), kg/km³ (isothermal continuation outside the range)."""
        h = np.asarray(h_km, dtype=float)
        end = np.clip(h, self.h_min_km, self.h_max_km)
        return np.exp(self._log_density(end) - (h - end) / self._scale_height(end))

    def scale_height_km(self, h_km: ArrayLike) -> np.ndarray:
        """Density scale height −ρ/(dρ/dh) at height h (km), km (constant outside the range)."""
        h = np.asarray(h_km, dtype=float)
        return self._scale_height(np.clip(h, self.h_min_km, self.h_max_km))


class ExponentialAtmosphere(_BoundedAtmosphere):
    """The simple exponential model with a T_e-dependent, height-dependent exponent (docs/model.md §6).

    ρ(h) = 6e-10 exp(−(h − 175)/H_T(h)) kg/m³ with H_T(h) = T_e/(27 − 0.012 (h − 200)) km. Its
    density scale height follows from d ln ρ/dh = −(27 − 0.012 (2h − 375))/T_e:

        H(h) = T_e / (27 − 0.012 (2h − 375)) km.

    Parameters
    ----------
    temperature_K : float
        Exospheric temperature T_e, K, in [500, 2500] (:data:`EXOSPHERIC_TEMPERATURE_RANGE_K`).
    h_min_km, h_max_km : float
        Validity range, km (default 180–500 km).
    """

    RHO_175_KG_M3 = 6e-10

    def __init__(
        self, temperature_K: float = 900.0, h_min_km: float = 180.0, h_max_km: float = 500.0
    ) -> None:
        low, high = EXOSPHERIC_TEMPERATURE_RANGE_K
        if not (
            isinstance(temperature_K, (int, float, np.integer, np.floating))
            and not isinstance(temperature_K, bool)
            and low <= temperature_K <= high
        ):
            raise ParameterError(
                f"exospheric temperature temperature_K = {temperature_K!r} K is out of range: "
                f"the exponential atmosphere allows [{low:g}, {high:g}] K"
            )
        _check_range(h_min_km, h_max_km)
        if 27.0 - 0.012 * (2.0 * h_max_km - 375.0) <= 0:
            raise ParameterError(
                f"h_max_km = {h_max_km!r} is out of range: the model's scale "
                f"height diverges at 1312.5 km, allowed < 1312.5"
            )
        self.temperature_K = float(temperature_K)
        self.h_min_km, self.h_max_km = float(h_min_km), float(h_max_km)

    def temperature_scale_height_km(self, h_km: ArrayLike) -> np.ndarray:
        """The model's H_T(h) = T_e/(27 − 0.012 (h − 200)), km — not the density scale height."""
        return self.temperature_K / (27.0 - 0.012 * (np.asarray(h_km, dtype=float) - 200.0))

    def _log_density(self, h: np.ndarray) -> np.ndarray:
        return math.log(self.RHO_175_KG_M3 * KG_M3_TO_KG_KM3) - (
            h - 175.0
        ) / self.temperature_scale_height_km(h)

    def _scale_height(self, h: np.ndarray) -> np.ndarray:
        return self.temperature_K / (27.0 - 0.012 * (2.0 * h - 375.0))

    def __repr__(self) -> str:
        return (
            f"ExponentialAtmosphere(temperature_K={self.temperature_K!r}, "
            f"h_min_km={self.h_min_km!r}, h_max_km={self.h_max_km!r})"
        )


class IsothermalAtmosphere(_BoundedAtmosphere):
    """Exponential atmosphere of constant scale height: ρ(h) = ρ_ref exp(−(h − h_ref)/H).

    Parameters
    ----------
    density_kg_km3 : float
        Density ρ_ref at the reference height, kg/km³ (> 0).
    reference_height_km : float
        Reference height h_ref, km.
    scale_height_km : float
        Constant density scale height H, km (> 0).
    h_min_km, h_max_km : float
        Validity range, km (default: everywhere above the surface).
    """

    def __init__(
        self,
        density_kg_km3: float,
        reference_height_km: float,
        scale_height_km: float,
        h_min_km: float = 0.0,
        h_max_km: float = math.inf,
    ) -> None:
        check_number("density_kg_km3", density_kg_km3, 0.0, closed=False)
        check_number("reference_height_km", reference_height_km)
        check_number("scale_height_km", scale_height_km, 0.0, closed=False)
        _check_range(h_min_km, h_max_km)
        self.rho_ref_kg_km3 = float(density_kg_km3)
        self.h_ref_km = float(reference_height_km)
        self.H_km = float(scale_height_km)
        self.h_min_km, self.h_max_km = float(h_min_km), float(h_max_km)

    def _log_density(self, h: np.ndarray) -> np.ndarray:
        return math.log(self.rho_ref_kg_km3) - (h - self.h_ref_km) / self.H_km

    def _scale_height(self, h: np.ndarray) -> np.ndarray:
        return np.full_like(h, self.H_km)

    def __repr__(self) -> str:
        return (
            f"IsothermalAtmosphere(density_kg_km3={self.rho_ref_kg_km3!r}, "
            f"reference_height_km={self.h_ref_km!r}, scale_height_km={self.H_km!r})"
        )


class MsisAtmosphere(_BoundedAtmosphere):
    """NRLMSIS 2.1 (via ``pymsis``), orbit-averaged, with the solar and geomagnetic indices given.

    The density is averaged over local time (longitude at a fixed UT) and over the latitudes a
    circular orbit of inclination i visits (sin φ = sin i sin u, u uniform), tabulated on a 1 km
    grid and interpolated in ln ρ by a cubic spline; the scale height is −1/(d ln ρ/dh) of that
    spline. Heights are treated as geodetic altitudes (spherical Earth). No data are downloaded: the
    indices are explicit.

    Parameters
    ----------
    f107_sfu : float
        Daily F10.7 solar flux of the previous day, sfu, in [50, 500].
    ap : float
        Daily geomagnetic Ap index, in [0, 400].
    f107a_sfu : float, optional
        81-day mean F10.7, sfu; defaults to ``f107_sfu``.
    date : str
        UTC date and time (ISO 8601), sets season and UT; default the 2000 March equinox.
    inclination_deg : float
        Inclination of the orbits the average is meant for, degrees.
    h_min_km, h_max_km : float
        Tabulated and valid range, km (MSIS covers 0–1000 km; default 100–1000 km).

    Raises
    ------
    ImportError
        If ``pymsis`` is not installed (``pip install 'tether[msis]'``).
    """

    SAMPLES = 12
    """Local times and arguments of latitude in the average."""

    def __init__(
        self,
        f107_sfu: float,
        ap: float,
        f107a_sfu: float | None = None,
        date: str = "2000-03-20T12:00",
        inclination_deg: float = 57.0,
        h_min_km: float = 100.0,
        h_max_km: float = 1000.0,
    ) -> None:
        try:
            import pymsis
        except ImportError as exc:
            raise ImportError(
                "MsisAtmosphere needs the optional package pymsis: install it with "
                "`pip install pymsis` (extra `msis`)"
            ) from exc
        f107a_sfu = f107_sfu if f107a_sfu is None else f107a_sfu
        for name, value in (("f107_sfu", f107_sfu), ("f107a_sfu", f107a_sfu)):
            check_number(name, value, *F107_RANGE_SFU)
        check_number("ap", ap, *AP_RANGE)
        check_number("inclination_deg", inclination_deg, 0.0, 180.0)
        _check_range(h_min_km, h_max_km)
        if h_min_km < 0 or h_max_km > 1000:
            raise ParameterError(
                f"heights {h_min_km!r}..{h_max_km!r} km are out of range: NRLMSIS "
                f"allows [0, 1000] km"
            )
        self.f107_sfu, self.f107a_sfu, self.ap = float(f107_sfu), float(f107a_sfu), float(ap)
        self.date, self.inclination_deg = date, float(inclination_deg)
        self.h_min_km, self.h_max_km = float(h_min_km), float(h_max_km)

        u = 2.0 * np.pi * (np.arange(self.SAMPLES) + 0.5) / self.SAMPLES
        latitudes = np.degrees(np.arcsin(math.sin(math.radians(inclination_deg)) * np.sin(u)))
        longitudes = 360.0 * np.arange(self.SAMPLES) / self.SAMPLES
        heights = np.linspace(h_min_km, h_max_km, max(int(round(h_max_km - h_min_km)), 2) + 1)
        out = pymsis.calculate(
            np.datetime64(date),
            longitudes,
            latitudes,
            heights,
            f107s=[self.f107_sfu],
            f107as=[self.f107a_sfu],
            aps=[[self.ap] * 7],
        )
        rho = out[..., pymsis.Variable.MASS_DENSITY].reshape(-1, heights.size).mean(axis=0)
        self._log_rho = CubicSpline(heights, np.log(rho * KG_M3_TO_KG_KM3))
        self._dlog_rho = self._log_rho.derivative()

    def _log_density(self, h: np.ndarray) -> np.ndarray:
        return self._log_rho(h)

    def _scale_height(self, h: np.ndarray) -> np.ndarray:
        return -1.0 / self._dlog_rho(h)

    def __repr__(self) -> str:
        return (
            f"MsisAtmosphere(f107_sfu={self.f107_sfu!r}, ap={self.ap!r}, "
            f"f107a_sfu={self.f107a_sfu!r}, date={self.date!r}, "
            f"inclination_deg={self.inclination_deg!r})"
        )


def _check_range(h_min_km: float, h_max_km: float) -> None:
    check_number("h_min_km", h_min_km)
    if isinstance(h_max_km, bool) or not isinstance(
        h_max_km, (int, float, np.integer, np.floating)
    ):
        raise ParameterError(f"h_max_km = {h_max_km!r} is not a number")
    if not h_min_km < h_max_km:
        raise ParameterError(
            f"validity range [{h_min_km!r}, {h_max_km!r}] km is empty or not "
            f"finite at the bottom: allowed h_min_km < h_max_km"
        )
