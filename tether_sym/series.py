"""Truncated power series in a small parameter, with sympy coefficients.

A :class:`Series` c_0 + c_1 ε + … + c_N ε^N + O(ε^{N+1}) stores the coefficients known exactly; every
operation keeps only what is known (the order of a result is the smallest order of its operands), so
an expansion is built by plain arithmetic on states and elements instead of calling ``series()`` on
the final expression, which is orders of magnitude slower. Coefficients are kept expanded.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TypeAlias

import sympy as sp

Scalar: TypeAlias = sp.Expr | int


@dataclass(frozen=True)
class Series:
    """A power series c_0 + c_1 ε + … + c_N ε^N + O(ε^{N+1}) in an implicit small parameter ε.

    Attributes
    ----------
    coeffs : the exactly known coefficients c_0 … c_N (sympy expressions).
    """

    coeffs: tuple[sp.Expr, ...]

    def __post_init__(self) -> None:
        if not self.coeffs:
            raise ValueError("a series needs at least its leading coefficient")
        object.__setattr__(self, "coeffs", tuple(sp.expand(c) for c in self.coeffs))

    @classmethod
    def constant(cls, value: Scalar, order: int) -> Series:
        """The constant ``value`` as a series known to O(ε^{order+1})."""
        return cls((sp.sympify(value),) + (sp.S.Zero,) * order)

    @classmethod
    def polynomial(cls, expr: sp.Expr, eps: sp.Symbol, order: int) -> Series:
        """The polynomial ``expr`` in ``eps``, truncated after ε^order."""
        poly = sp.Poly(sp.expand(expr), eps)
        return cls(tuple(poly.coeff_monomial(eps**k) for k in range(order + 1)))

    @property
    def order(self) -> int:
        """Highest power of ε known exactly."""
        return len(self.coeffs) - 1

    def __getitem__(self, k: int) -> sp.Expr:
        return self.coeffs[k]

    def truncate(self, order: int) -> Series:
        """Keep the terms up to ε^order."""
        if order > self.order:
            raise ValueError(f"cannot truncate a series known to order {self.order} at {order}")
        return Series(self.coeffs[: order + 1])

    def map(self, f: Callable[[sp.Expr], sp.Expr]) -> Series:
        """Apply ``f`` to every coefficient (e.g. an identity-based reduction)."""
        return Series(tuple(f(c) for c in self.coeffs))

    def divide_by_parameter(self) -> Series:
        """The series divided by ε; the constant term must vanish. One order is lost."""
        if self.coeffs[0] != 0:
            raise ValueError(f"the constant term {self.coeffs[0]} does not vanish")
        return Series(self.coeffs[1:])

    def as_expr(self, eps: sp.Symbol) -> sp.Expr:
        """The truncated polynomial Σ c_k ε^k."""
        return sp.Add(*(c * eps**k for k, c in enumerate(self.coeffs)))

    def __add__(self, other: Series | Scalar) -> Series:
        other = _lift(other, self.order)
        n = min(self.order, other.order) + 1
        return Series(tuple(a + b for a, b in zip(self.coeffs[:n], other.coeffs[:n])))

    __radd__ = __add__

    def __neg__(self) -> Series:
        return Series(tuple(-c for c in self.coeffs))

    def __sub__(self, other: Series | Scalar) -> Series:
        return self + (-_lift(other, self.order))

    def __rsub__(self, other: Series | Scalar) -> Series:
        return _lift(other, self.order) - self

    def __mul__(self, other: Series | Scalar) -> Series:
        if not isinstance(other, Series):
            return Series(tuple(sp.sympify(other) * c for c in self.coeffs))
        n = min(self.order, other.order) + 1
        return Series(
            tuple(
                sp.Add(*(self.coeffs[j] * other.coeffs[k - j] for j in range(k + 1)))
                for k in range(n)
            )
        )

    __rmul__ = __mul__

    def __pow__(self, k: int) -> Series:
        if not (isinstance(k, int) and k >= 1):
            raise ValueError(f"use power() for the exponent {k!r}; ** takes integers >= 1")
        result = self
        for _ in range(k - 1):
            result = result * self
        return result


def _lift(x: Series | Scalar, order: int) -> Series:
    return x if isinstance(x, Series) else Series.constant(x, order)


def compose(f: Sequence[Scalar], g: Series) -> Series:
    """The series f(g(ε)) = Σ f_k g^k for a series g without constant term (Horner's scheme).

    Parameters
    ----------
    f : coefficients f_0, f_1, … of f(x) = Σ f_k x^k (at least g.order + 1 of them).
    g : the inner series; g_0 must vanish so that g^k = O(ε^k).
    """
    if g.coeffs[0] != 0:
        raise ValueError(
            f"the inner series must vanish at ε = 0, its constant term is {g.coeffs[0]}"
        )
    if len(f) <= g.order:
        raise ValueError(f"{len(f)} coefficients of f cannot give f∘g to order {g.order}")
    result = Series.constant(f[g.order], g.order)
    for fk in reversed(f[: g.order]):
        result = result * g + fk
    return result


def power(s: Series, p: sp.Rational | int, leading: sp.Expr | None = None) -> Series:
    """The series s^p for any rational exponent, with s_0 ≠ 0.

    Writes s = s_0 (1 + x), x = (s − s_0)/s_0 = O(ε), and composes the binomial series
    (1 + x)^p = Σ C(p, k) x^k with x.

    Parameters
    ----------
    s : the base.
    p : the exponent (e.g. −1, 1/2, −3/2).
    leading : the branch of s_0^p to use (default: sympy's principal ``s_0**p``). Passing a symbol
        keeps the result compact: 1/s_0 is then written as ``leading**(−1/p)``, which the caller
        vouches for (``leading**(1/p) == s_0``).
    """
    p = sp.Rational(p)
    if s.coeffs[0] == 0:
        raise ValueError("power() needs a nonzero constant term; factor the parameter out first")
    root = s.coeffs[0] ** p if leading is None else leading
    inverse_s0 = 1 / s.coeffs[0] if leading is None else leading ** (-1 / p)
    x = Series((sp.S.Zero,) + tuple(c * inverse_s0 for c in s.coeffs[1:]))
    return root * compose([sp.binomial(p, k) for k in range(s.order + 1)], x)


def reciprocal(s: Series) -> Series:
    """The series 1/s, for s_0 ≠ 0."""
    return power(s, -1)


def sqrt(s: Series, leading: sp.Expr | None = None) -> Series:
    """The series √s, for s_0 ≠ 0; ``leading`` chooses and names √s_0 (see :func:`power`)."""
    return power(s, sp.Rational(1, 2), leading)
