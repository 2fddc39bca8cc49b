"""The tethered system: satellite S, uniform tether, end mass B, and the deploying orbit.

The tethered system (TS) is the satellite S (mass M) at one end of a uniform tether of mass ρL and
length L, and an end mass m at the other end B. Before the first cut B sits at the deploying craft O,
which moves on a circular orbit of radius R_O. The abscissa σ runs along the tether from the TS centre
of mass G toward S, in units of L (docs/model.md §1).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .constants import MU_KM3_S2, R_E_KM
from .errors import ParameterError
from .validation import check_number

MAX_LENGTH_FRACTION = 0.1
"""Largest tether length as a fraction of R_O: the rigid gravity-gradient model assumes L ≪ R_O."""

ABSCISSA_TOLERANCE = 1e-12
"""Rounding slack, in units of L, allowed when checking that σ lies on the tether."""


@dataclass(frozen=True)
class TetherSystem:
    """A tethered satellite system on its deployment orbit.

    Parameters
    ----------
    sat_mass_kg : float
        Satellite mass M at the tether end S, kg (> 0).
    end_mass_kg : float
        Mass m left at the other tether end B, kg (≥ 0).
    tether_mass_kg : float
        Tether mass ρL, kg (≥ 0).
    length_km : float
        Deployed tether length L, km (0 < L ≤ 0.1 R_O).
    orbit_radius_km : float
        Radius R_O of the circular orbit of the deploying craft O, km (> R_E).
    inclination_deg : float
        Orbit inclination i, degrees, in [0, 180].
    ballistic_kg_m2 : float
        Satellite ballistic coefficient M/(A_s C_D), kg/m² (> 0).
    exospheric_temperature_K : float
        Exospheric temperature T_e of the atmosphere model, K (> 0).
    """

    sat_mass_kg: float = 32.0
    end_mass_kg: float = 0.0
    tether_mass_kg: float = 6.6
    length_km: float = 20.0
    orbit_radius_km: float = 6675.39
    inclination_deg: float = 57.0
    ballistic_kg_m2: float = 118.0
    exospheric_temperature_K: float = 900.0

    def __post_init__(self) -> None:
        for name in self.__dataclass_fields__:
            value = getattr(self, name)
            object.__setattr__(self, name, check_number(name, value))
        _require(self.sat_mass_kg > 0, "sat_mass_kg", self.sat_mass_kg, "> 0")
        _require(self.end_mass_kg >= 0, "end_mass_kg", self.end_mass_kg, ">= 0")
        _require(self.tether_mass_kg >= 0, "tether_mass_kg", self.tether_mass_kg, ">= 0")
        _require(
            self.orbit_radius_km > R_E_KM,
            "orbit_radius_km",
            self.orbit_radius_km,
            f"> R_E = {R_E_KM} km",
        )
        limit = MAX_LENGTH_FRACTION * self.orbit_radius_km
        _require(
            0 < self.length_km <= limit,
            "length_km",
            self.length_km,
            f"in (0, {limit:.6g}] km (at most {MAX_LENGTH_FRACTION} R_O: the model assumes L << R_O)",
        )
        _require(
            0 <= self.inclination_deg <= 180, "inclination_deg", self.inclination_deg, "in [0, 180]"
        )
        _require(self.ballistic_kg_m2 > 0, "ballistic_kg_m2", self.ballistic_kg_m2, "> 0")
        _require(
            self.exospheric_temperature_K > 0,
            "exospheric_temperature_K",
            self.exospheric_temperature_K,
            "> 0",
        )

    def replace(self, **changes: float) -> TetherSystem:
        """Return a copy with some parameters changed (validated again)."""
        return replace(self, **changes)

    @property
    def total_mass_kg(self) -> float:
        """Total mass m_T = M + m + ρL, kg."""
        return self.sat_mass_kg + self.end_mass_kg + self.tether_mass_kg

    @property
    def sigma_s(self) -> float:
        """Abscissa of S from G in units of L: σ_S = (m + ρL/2)/m_T."""
        return (self.end_mass_kg + 0.5 * self.tether_mass_kg) / self.total_mass_kg

    @property
    def sigma_b(self) -> float:
        """Abscissa of B from G in units of L (negative): σ_B = −(M + ρL/2)/m_T."""
        return -(self.sat_mass_kg + 0.5 * self.tether_mass_kg) / self.total_mass_kg

    @property
    def og_km(self) -> float:
        """Distance OG = |σ_B| L from the cut point O (at B) to the centre of mass G, km."""
        return -self.sigma_b * self.length_km

    @property
    def gs_km(self) -> float:
        """Distance GS = σ_S L from the centre of mass G to the satellite S, km."""
        return self.sigma_s * self.length_km

    @property
    def epsilon(self) -> float:
        """Small parameter ε = OG/(2 R_O)."""
        return self.og_km / (2.0 * self.orbit_radius_km)

    @property
    def beta(self) -> float:
        """Tether length quotient β = GS/OG."""
        return self.gs_km / self.og_km

    @property
    def omega_o_rad_s(self) -> float:
        """Orbital rate ω_O = sqrt(μ/R_O³) of the deploying craft, rad/s."""
        return math.sqrt(MU_KM3_S2 / self.orbit_radius_km**3)

    @property
    def mass_ratios(self) -> tuple[float, float]:
        """End masses in units of the tether mass, (M/ρL, m/ρL), dimensionless.

        Raises
        ------
        ParameterError
            If ρL = 0: the tension scale ρ n² L² and the transverse modes need a massive tether.
        """
        if self.tether_mass_kg <= 0:
            raise ParameterError(
                f"tether_mass_kg = {self.tether_mass_kg!r} is out of range: the tension "
                "distribution and the transverse modes need a tether mass > 0 kg"
            )
        return self.sat_mass_kg / self.tether_mass_kg, self.end_mass_kg / self.tether_mass_kg

    @property
    def sigma_eq2(self) -> float:
        """Square of the zero-tension abscissa, σ_eq² = σ_S² + 2 (M/ρL) σ_S, units of L².

        σ_eq ≥ |σ_B|, with equality for a free end (m = 0) (docs/model.md §8).

        Raises
        ------
        ParameterError
            If ρL = 0 (see :attr:`mass_ratios`).
        """
        sat_ratio, _ = self.mass_ratios
        return self.sigma_s**2 + 2.0 * sat_ratio * self.sigma_s

    def tether_abscissa(self, sigma: ArrayLike) -> NDArray[np.float64]:
        """Check that abscissae lie on the tether and return them as a float array.

        Parameters
        ----------
        sigma : array_like
            Abscissae σ from the centre of mass G toward S, units of L.

        Returns
        -------
        ndarray
            σ as float64, units of L, clipped to [σ_B, σ_S] where it exceeds the ends by rounding
            only.

        Raises
        ------
        ParameterError
            If some σ is not finite or lies outside [σ_B, σ_S] (beyond a 1e-12 rounding slack).
        """
        values = np.asarray(sigma, dtype=float)
        low, high = self.sigma_b, self.sigma_s
        outside = (
            ~np.isfinite(values)
            | (values < low - ABSCISSA_TOLERANCE)
            | (values > high + ABSCISSA_TOLERANCE)
        )
        if np.any(outside):
            bad = float(values[outside].flat[0])
            raise ParameterError(
                f"sigma = {bad!r} is out of range: allowed [sigma_B, sigma_S] = "
                f"[{low:.15g}, {high:.15g}]"
            )
        return np.clip(values, low, high)

    def to_dict(self) -> dict[str, float]:
        """JSON-ready parameters and derived quantities (unit-suffixed keys)."""
        return {
            "M_kg": self.sat_mass_kg,
            "m_kg": self.end_mass_kg,
            "tether_mass_kg": self.tether_mass_kg,
            "L_km": self.length_km,
            "R_O_km": self.orbit_radius_km,
            "inclination_deg": self.inclination_deg,
            "ballistic_kg_m2": self.ballistic_kg_m2,
            "T_e_K": self.exospheric_temperature_K,
            "sigma_S": self.sigma_s,
            "sigma_B": self.sigma_b,
            "OG_km": self.og_km,
            "GS_km": self.gs_km,
            "epsilon": self.epsilon,
            "beta": self.beta,
        }

    def parameters(self) -> dict[str, float]:
        """The constructor arguments, for rebuilding the system (e.g. in a worker process)."""
        return asdict(self)


def _require(ok: bool, name: str, value: float, allowed: str) -> None:
    if not ok:
        raise ParameterError(f"{name} = {value!r} is out of range: allowed {allowed}")


SEDSAT = TetherSystem()
"""The SEDSAT configuration of the paper, with no end mass (m = 0)."""
