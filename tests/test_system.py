import math

import pytest

from tether_num import SEDSAT, ParameterError, TetherSystem


def test_mass_geometry_puts_g_at_the_centre_of_mass():
    s = TetherSystem(end_mass_kg=3.0)
    # first moment about G of S, B and the uniform tether vanishes
    moment = (
        s.sat_mass_kg * s.sigma_s
        + s.end_mass_kg * s.sigma_b
        + s.tether_mass_kg * 0.5 * (s.sigma_s + s.sigma_b)
    )
    assert abs(moment) < 1e-14
    assert s.sigma_s - s.sigma_b == pytest.approx(1.0, abs=1e-15)
    assert s.og_km + s.gs_km == pytest.approx(s.length_km, rel=1e-15)


def test_sedsat_derived_quantities():
    assert SEDSAT.epsilon == pytest.approx(SEDSAT.og_km / (2 * SEDSAT.orbit_radius_km))
    assert SEDSAT.beta == pytest.approx(SEDSAT.gs_km / SEDSAT.og_km)
    # with m = M the centre of mass is mid-tether: beta = 1
    assert TetherSystem(end_mass_kg=SEDSAT.sat_mass_kg).beta == pytest.approx(1.0)
    assert SEDSAT.omega_o_rad_s == pytest.approx(math.sqrt(398600.4418 / 6675.39**3))


def test_mass_ratios_and_zero_tension_abscissa():
    s = TetherSystem(sat_mass_kg=32.0, end_mass_kg=3.0, tether_mass_kg=8.0)
    assert s.mass_ratios == (4.0, 0.375)
    assert s.sigma_eq2 == pytest.approx(s.sigma_s**2 + 8.0 * s.sigma_s, rel=1e-15)
    assert math.sqrt(SEDSAT.sigma_eq2) == pytest.approx(-SEDSAT.sigma_b, rel=1e-14)  # free end


@pytest.mark.parametrize(
    "changes",
    [
        {"sat_mass_kg": 0.0},
        {"end_mass_kg": -1.0},
        {"tether_mass_kg": -0.1},
        {"length_km": 0.0},
        {"length_km": 700.0},
        {"orbit_radius_km": 6000.0},
        {"inclination_deg": 190.0},
        {"ballistic_kg_m2": 0.0},
        {"exospheric_temperature_K": -5.0},
        {"length_km": float("nan")},
        {"end_mass_kg": "3"},
    ],
)
def test_bad_parameters_name_the_field(changes):
    (name,) = changes
    with pytest.raises(ParameterError, match=name):
        SEDSAT.replace(**changes)


def test_frozen():
    with pytest.raises(AttributeError):
        SEDSAT.length_km = 10.0
