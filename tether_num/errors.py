"""Exception and warning classes of the package.

Every error raised on purpose derives from :class:`TetherError` (itself a
``ValueError``), so a caller can catch the package's complaints without catching
programming errors. Messages name the offending value and the allowed range.
"""


class TetherError(ValueError):
    """Base class of all errors raised deliberately by tether_num."""


class ParameterError(TetherError):
    """An input parameter is outside its allowed range."""


class OrbitError(TetherError):
    """An orbit is not elliptic or its perigee is below the Earth's surface."""


class IntegrationError(TetherError):
    """A numerical integration or root search failed."""


class ValidityWarning(UserWarning):
    """A result was computed outside the validity range of the model used."""


class PerformanceWarning(RuntimeWarning):
    """A slower path computes the result (e.g. numpy instead of the compiled integrator)."""
