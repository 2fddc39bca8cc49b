"""Physical constants of the Earth used throughout the package (km, s, rad)."""

MU_KM3_S2 = 398600.4418
"""Earth's gravitational parameter μ, km³/s²."""

R_E_KM = 6378.137
"""Earth's equatorial radius, km: heights are h = r − R_E."""

OMEGA_E_RAD_S = 7.2921159e-5
"""Earth's rotation rate Ω_E, rad/s."""

SECONDS_PER_DAY = 86400.0
