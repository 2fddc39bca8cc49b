"""Transverse modes of a light tether with a free end: perturbation solution in P_n, Q_n (docs/model.md §9).

The problem
-----------
With no end mass (m = 0) the free end B carries no tension and, with x = σ/σ_eq, the mode equation
(P Ψ')' + λ Ψ = 0 becomes Legendre's equation on [−1, x_S],

    L_ν Ψ = ((1 − x²) Ψ_x)_x + ν(ν+1) Ψ = 0,     ν(ν+1) = 2λ,

with Ψ bounded at the free end x = −1 and, at the satellite S, the end-mass condition Ψ'' = 0, which
for Legendre's equation reads x_S Ψ_x(x_S) = λ Ψ(x_S). Only the position x_S = σ_S/σ_eq of the end S
depends on the masses: for m = 0, σ_eq = |σ_B| = 1 − σ_S, so x_S = h = GS/OG, and the small parameter
of the paper, s = GS/L = σ_S, is h/(1 + h). As s → 0 (a satellite much heavier than the tether) S
moves to x = 0, where Ψ must vanish: Ψ = P_n(−x), n = 2i − 1 odd for mode i, λ = n(n+1)/2.

The perturbation solution
-------------------------
Expand Ψ = Σ h^k Ψ_k and λ = Σ h^k λ_k about that limit, normalised Ψ(−1) = 1 at the free end (then
Ψ_k(−1) = 0 for k ≥ 1, and every Ψ_k stays finite as h → 0, unlike the normalisation at S). With
L = L_n, order k of the equation is

    L Ψ_k = f_k = −2 Σ_{j=1..k} λ_j Ψ_{k−j},      Ψ_k bounded at x = −1.

Its solutions are found in closed form from the degree derivatives D_j(x) = ∂^j P_ν(−x)/∂ν^j at ν = n,
which obey L D_j = −j(2n+1) D_{j−1} − j(j−1) D_{j−2} and D_j(−1) = 0 (:func:`degree_derivatives`):
each Ψ_k is a combination of D_1…D_k, and D_1, D_2 are written in P_n, Q_n, log(1 − x²) and the
dilogarithm Li_2((1+x)/2) (:func:`legendre_form`).

Compatibility conditions. By variation of parameters with the pair P_n, Q_n (Wronskian
(1 − x²)(P_n Q_n' − P_n' Q_n) = 1), the solution whose Q_n term vanishes at x = −1 is
Ψ_k = Q_n ∫_{−1}^x P_n f_k − P_n ∫_{−1}^x Q_n f_k (+ a multiple of P_n). Since P_n(0) = 0 for odd n,

    Ψ_k(0) = Q_n(0) ∫_{−1}^0 P_n f_k dx,

while the condition at S, Taylor-expanded about x = 0, demands λ_0 Ψ_k(0) = R_k, where R_k collects
the lower orders. The two together fix λ_k, using Ψ_0…Ψ_{k−1} only: the solution to O(h²) gives the
eigenvalues to O(h³) (:func:`perturbation_solution`).

Higher orders
-------------
The exact characteristic equation P_ν(0)/P_ν'(0) = ½ cot(πν/2) [Γ((ν+1)/2)/Γ(ν/2+1)]², matched to the
Taylor series of P_ν(−x) about x = 0, expands in ν − n with polygamma values at integers and
half-integers: :func:`exact_series` carries the eigenvalues (and the value of Ψ at S) to any order;
EIGENVALUE_ORDER = 8 is derived. Both routes agree to O(s³) (tests). The eigenvalue coefficients are
polynomials in ln 2 and the odd zeta values (ζ(3) from s⁴ on, ζ(5) from s⁶) with rational
coefficients: π, present in the intermediate steps, cancels.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cache

import sympy as sp
from sympy.polys.domains import QQ
from sympy.polys.ring_series import rs_exp, rs_mul, rs_series_inversion, rs_trunc
from sympy.polys.rings import PolyElement, ring

X = sp.Symbol("x", real=True)
"""x = σ/σ_eq, the abscissa in units of the zero-tension abscissa (−1 at the free end B)."""
S = sp.Symbol("s", positive=True)
"""s = GS/L = σ_S, the paper's small parameter; h = s/(1 − s)."""

N_MODES = 6
"""Modes derived, i = 1…6 (degrees n = 1, 3, …, 11)."""
SOLUTION_ORDER = 2
"""Highest power of s (or h) of the perturbation solution Ψ_k."""
COMPATIBILITY_ORDER = SOLUTION_ORDER + 1
"""Highest power whose eigenvalue coefficient the compatibility conditions give."""
EIGENVALUE_ORDER = 8
"""Highest power of s of the eigenvalue series from the exact characteristic equation."""

LOG_END = sp.log((1 - X) / 2)
"""ℓ(x) = ln((1 − x)/2): zero at the free end, singular only at x = +1, off the tether."""
DILOG = sp.polylog(2, (1 + X) / 2)
"""Li_2((1 + x)/2): zero at the free end, analytic on [−1, 1)."""


def degree(mode: int) -> int:
    """Degree n = 2i − 1 of the Legendre polynomial of mode i in the limit s → 0."""
    if not 1 <= mode <= N_MODES:
        raise ValueError(f"mode = {mode!r} is out of range: allowed 1…{N_MODES}")
    return 2 * mode - 1


# --- Legendre functions of integer degree ------------------------------------------------------------


def legendre_p(n: int, x: sp.Expr = X) -> sp.Expr:
    """Legendre polynomial P_n(x)."""
    return sp.expand(sp.legendre(n, x))


@cache
def _legendre_q(n: int) -> sp.Expr:
    if n == 0:
        return sp.atanh(X)
    if n == 1:
        return sp.expand(X * sp.atanh(X) - 1)
    return sp.expand(((2 * n - 1) * X * _legendre_q(n - 1) - (n - 1) * _legendre_q(n - 2)) / n)


def legendre_q(n: int, x: sp.Expr = X) -> sp.Expr:
    """Ferrers function of the second kind Q_n(x), |x| < 1, from Bonnet's recurrence.

    Q_0 = atanh x, Q_1 = x atanh x − 1, (n+1) Q_{n+1} = (2n+1) x Q_n − n Q_{n−1}; so
    Q_n = P_n atanh x − W_{n−1} with a polynomial W_{n−1} (:func:`legendre_w`).
    """
    return _legendre_q(n).xreplace({X: x})


def legendre_w(n: int, x: sp.Expr = X) -> sp.Expr:
    """The polynomial W_{n−1} = P_n atanh x − Q_n (zero for n = 0)."""
    return sp.expand(legendre_p(n, X) * sp.atanh(X) - _legendre_q(n)).xreplace({X: x})


# --- functions u_0 + u_1 ℓ + u_2 Li_2 with polynomial coefficients ---------------------------------


@dataclass(frozen=True)
class LogPolynomial:
    """A function u_0(x) + u_1(x) ℓ(x) + u_2(x) Li_2((1+x)/2) with polynomials u_j in X.

    Every such function is analytic on [−1, 1), hence bounded at the free end; the class holds the
    perturbation solution to second order. The u_j may carry unknown coefficients (for an ansatz).
    """

    u0: sp.Expr
    u1: sp.Expr = sp.S.Zero
    u2: sp.Expr = sp.S.Zero

    def __post_init__(self) -> None:
        for name in ("u0", "u1", "u2"):
            object.__setattr__(self, name, sp.expand(getattr(self, name)))

    @property
    def parts(self) -> tuple[sp.Expr, sp.Expr, sp.Expr]:
        return self.u0, self.u1, self.u2

    def legendre(self, n: int) -> LogPolynomial:
        """L_n applied. With (1 − x²) ℓ' = −(1 + x) and (1 − x²) d Li_2/dx = −(1 − x) ℓ:

        L[u ℓ] = ℓ L u − 2(1 + x) u' − u,    L[u Li_2] = Li_2 L u + ℓ (u − 2(1 − x) u') + u.
        """

        def op(u: sp.Expr) -> sp.Expr:
            return sp.diff((1 - X**2) * sp.diff(u, X), X) + n * (n + 1) * u

        u0, u1, u2 = self.parts
        return LogPolynomial(
            op(u0) - 2 * (1 + X) * sp.diff(u1, X) - u1 + u2,
            op(u1) + u2 - 2 * (1 - X) * sp.diff(u2, X),
            op(u2),
        )

    def __add__(self, other: LogPolynomial) -> LogPolynomial:
        return LogPolynomial(*(a + b for a, b in zip(self.parts, other.parts)))

    def __rmul__(self, c: sp.Expr) -> LogPolynomial:
        return LogPolynomial(*(c * u for u in self.parts))

    def as_expr(self) -> sp.Expr:
        """The function as a sympy expression in X, with ℓ and Li_2 written out."""
        return self.u0 + self.u1 * LOG_END + self.u2 * DILOG

    def at_free_end(self) -> sp.Expr:
        """Value at x = −1, where ℓ and Li_2 vanish."""
        return self.u0.subs(X, -1)

    def taylor(self, order: int) -> list[sp.Expr]:
        """Taylor coefficients Ψ^{(l)}(0)/l!, l = 0…order, about x = 0 (the limit position of S).

        ℓ = −ln 2 − Σ x^m/m, and Li_2((1+x)/2) = Li_2(½) − ∫_0^x ℓ(y)/(1 + y) dy with
        Li_2(½) = π²/12 − ln²2/2.
        """
        log_end = [-sp.log(2)] + [sp.Rational(-1, m) for m in range(1, order + 1)]
        slope = [-sum(log_end[j] * (-1) ** (m - j) for j in range(m + 1)) for m in range(order)]
        dilog = [sp.pi**2 / 12 - sp.log(2) ** 2 / 2] + [slope[m] / (m + 1) for m in range(order)]
        coeffs = [sp.S.Zero] * (order + 1)
        for u, series in zip(self.parts, ([sp.S.One] + [sp.S.Zero] * order, log_end, dilog)):
            poly = sp.Poly(u, X)
            for (m,), c in poly.terms():
                for j in range(order + 1 - m):
                    coeffs[m + j] += c * series[j]
        return [sp.expand(c) for c in coeffs]

    def moment(self, weight: sp.Expr) -> sp.Expr:
        """∫_{−1}^{0} w(x) Ψ(x) dx for a polynomial weight w, in closed form.

        With t = (1 + x)/2 ∈ [0, a], a = ½:
        ∫ t^m ln(1 − t) dt = [(a^{m+1} − 1) ln(1 − a) − Σ_{j=1}^{m+1} a^j/j]/(m + 1) and
        ∫ t^m Li_2(t) dt = [a^{m+1} Li_2(a) + ∫ t^m ln(1 − t) dt]/(m + 1).
        """
        t, a = sp.Symbol("t"), sp.Rational(1, 2)

        def plain(m: int) -> sp.Expr:
            return a ** (m + 1) / (m + 1)

        def logarithmic(m: int) -> sp.Expr:
            return (-(a ** (m + 1) - 1) * sp.log(2) - sum(a**j / j for j in range(1, m + 2))) / (
                m + 1
            )

        def dilogarithmic(m: int) -> sp.Expr:
            return (a ** (m + 1) * (sp.pi**2 / 12 - sp.log(2) ** 2 / 2) + logarithmic(m)) / (m + 1)

        total = sp.S.Zero
        for u, integral in zip(self.parts, (plain, logarithmic, dilogarithmic)):
            integrand = sp.Poly(sp.expand(2 * (weight * u).subs(X, 2 * t - 1)), t)
            total += sum(c * integral(m) for (m,), c in integrand.terms())
        return sp.expand(total)


@cache
def degree_derivatives(n: int) -> tuple[LogPolynomial, LogPolynomial, LogPolynomial]:
    """D_j = ∂^j P_ν(−x)/∂ν^j at ν = n, j = 0, 1, 2, found by undetermined coefficients.

    Differentiating L_ν P_ν(−x) = 0 in ν gives L_n D_j = −j(2n+1) D_{j−1} − j(j−1) D_{j−2}, and
    P_ν(1) = 1 for every ν gives D_j(−1) = 0. The ansatz u_0 + u_1 ℓ + u_2 Li_2, polynomials of degree
    ≤ n, has exactly one solution (two would differ by a bounded solution of L_n Ψ = 0 that vanishes
    at −1, which is zero). It comes out with u_1 = P_n(−x) for D_1 and u_2 = −2 P_n(−x) for D_2.
    """
    found = [LogPolynomial(legendre_p(n, -X))]
    for j in (1, 2):
        target = (-j * (2 * n + 1)) * found[j - 1]
        if j >= 2:
            target = target + (-j * (j - 1)) * found[j - 2]
        unknowns = sp.symbols(f"c0:{3 * (n + 1)}")
        trial = LogPolynomial(
            *(sum(unknowns[(n + 1) * p + m] * X**m for m in range(n + 1)) for p in range(3))
        )
        equations = [trial.at_free_end()]
        for got, want in zip(trial.legendre(n).parts, target.parts):
            equations += sp.Poly(got - want, X).all_coeffs()
        solutions = sp.linsolve(equations, unknowns)
        if len(solutions) != 1:
            raise ArithmeticError(f"no unique D_{j} of degree n = {n} in the ansatz")
        (values,) = solutions
        if any(v.free_symbols for v in values):
            raise ArithmeticError(f"D_{j} of degree n = {n} is not determined by the ansatz")
        found.append(LogPolynomial(*(u.xreplace(dict(zip(unknowns, values))) for u in trial.parts)))
    d0, d1, d2 = found
    return d0, d1, d2


def legendre_coefficients(poly: sp.Expr) -> dict[int, sp.Expr]:
    """Coefficients a_m of a polynomial in X written as Σ a_m P_m(x)."""
    poly, coeffs = sp.Poly(poly, X), {}
    while not poly.is_zero:
        m = poly.degree()
        coeffs[m] = poly.LC() / sp.Poly(legendre_p(m), X).LC()
        poly = poly - sp.Poly(coeffs[m] * legendre_p(m), X)
    return dict(sorted(coeffs.items()))


LEGENDRE_P = sp.Function("P")
"""Placeholder P(m, x) for P_m(x) in :func:`legendre_form`."""
LEGENDRE_Q = sp.Function("Q")
"""Placeholder Q(m, x) for Q_m(x) in :func:`legendre_form`."""


def legendre_form(f: LogPolynomial) -> sp.Expr:
    """``f`` written in Legendre functions P_m(x), Q_m(x) (placeholders P(m, x), Q(m, x)).

    ℓ = ln((1−x)/2) = ½ ln((1 − x²)/4) − atanh x and P_m atanh x = Q_m + W_{m−1}: each term
    b_m P_m ℓ of u_1 ℓ becomes b_m [½ P_m ln((1 − x²)/4) − Q_m − W_{m−1}]; the logarithm makes the
    Q_m singularity at the free end cancel. Polynomials go into the P_m basis; Li_2 stays.
    """
    u1 = legendre_coefficients(f.u1)
    polynomial = f.u0 - sum(b * legendre_w(m) for m, b in u1.items())
    log_weight = sp.log((1 - X**2) / 4) / 2

    def in_p(coeffs: dict[int, sp.Expr]) -> sp.Expr:
        return sum((c * LEGENDRE_P(m, X) for m, c in coeffs.items()), sp.S.Zero)

    return (
        in_p(legendre_coefficients(polynomial))
        + in_p(u1) * log_weight
        - sum((b * LEGENDRE_Q(m, X) for m, b in u1.items()), sp.S.Zero)
        + in_p(legendre_coefficients(f.u2)) * DILOG
    )


def explicit_legendre(expr: sp.Expr) -> sp.Expr:
    """Replace the placeholders P(m, x), Q(m, x) of :func:`legendre_form` by the functions."""
    return expr.replace(LEGENDRE_P, lambda m, x: legendre_p(int(m), x)).replace(
        LEGENDRE_Q, lambda m, x: legendre_q(int(m), x)
    )


def in_gs_over_l(coeffs: tuple[sp.Expr, ...]) -> tuple[sp.Expr, ...]:
    """Re-expand Σ c_k h^k in s = GS/L: h^j = (s/(1 − s))^j = Σ_{k≥j} C(k−1, j−1) s^k."""
    return tuple(
        sp.expand(
            coeffs[0] * (k == 0)
            + sum(sp.binomial(k - 1, j - 1) * coeffs[j] for j in range(1, k + 1))
        )
        for k in range(len(coeffs))
    )


# --- the perturbation solution -------------------------------------------------------------------


@dataclass(frozen=True)
class PerturbationSolution:
    """Mode i of the free-end tether to O(h^SOLUTION_ORDER), eigenvalue to O(h^COMPATIBILITY_ORDER).

    Attributes
    ----------
    mode : the mode number i (degree n = 2i − 1).
    eigenvalue : λ_0…λ_3, the coefficients of h^k in λ.
    components : Ψ_0…Ψ_2, each as its coefficients over the degree derivatives D_0, D_1, …
    conditions : the compatibility conditions of orders 1…3, each an equation linear in λ_k.
    """

    mode: int
    eigenvalue: tuple[sp.Expr, ...]
    components: tuple[tuple[sp.Expr, ...], ...]
    conditions: tuple[sp.Equality, ...]

    @property
    def degree(self) -> int:
        return degree(self.mode)

    def psi(self, k: int) -> LogPolynomial:
        """Ψ_k, the coefficient of h^k in the eigenfunction normalised Ψ(σ_B) = 1."""
        return _combination(self.components[k], degree_derivatives(self.degree))

    def eigenvalue_in_s(self) -> tuple[sp.Expr, ...]:
        """c_0…c_3 of λ = Σ c_k s^k, s = GS/L."""
        return in_gs_over_l(self.eigenvalue)

    def components_in_s(self) -> tuple[tuple[sp.Expr, ...], ...]:
        """φ_k = Σ_j b_kj D_j of Ψ = Σ φ_k(x) s^k (normalised Ψ(σ_B) = 1): the b_kj, k, j = 0…2."""
        size = SOLUTION_ORDER + 1
        padded = [tuple(c) + (sp.S.Zero,) * (size - len(c)) for c in self.components]
        return tuple(zip(*(in_gs_over_l(tuple(column)) for column in zip(*padded))))

    def eigenfunction_in_s(self) -> tuple[sp.Expr, ...]:
        """φ_0…φ_2 of Ψ = Σ φ_k(x) s^k (normalised Ψ(σ_B) = 1), as expressions in X."""
        derivatives = degree_derivatives(self.degree)
        return tuple(_combination(b, derivatives).as_expr() for b in self.components_in_s())


def _combination(
    coeffs: tuple[sp.Expr, ...], functions: tuple[LogPolynomial, ...]
) -> LogPolynomial:
    total = LogPolynomial(sp.S.Zero)
    for c, f in zip(coeffs, functions):
        total = total + c * f
    return total


@cache
def perturbation_solution(mode: int) -> PerturbationSolution:
    """Solve the perturbation hierarchy of mode i order by order (see the module docstring).

    At order k: the forcing f_k = −2 Σ λ_j Ψ_{k−j} (with λ_k still unknown) gives the value
    Ψ_k(0) = Q_n(0) ∫_{−1}^0 P_n f_k dx of the bounded solution; the boundary condition at S,
    h Ψ_x(h) = λ Ψ(h) with both sides Taylor-expanded about x = 0, has the coefficient
    Σ_{i+l=k} l τ_{il} − Σ_{j+i+l=k} λ_j τ_{il} = 0 at h^k (τ_{il} = Ψ_i^{(l)}(0)/l!), in which Ψ_k
    enters only through τ_{k0} = Ψ_k(0). That compatibility condition is linear in λ_k. Then, in the
    basis D_j, L Ψ_k = f_k is triangular: L D_j = −j(2n+1) D_{j−1} − j(j−1) D_{j−2}.
    """
    n = degree(mode)
    derivatives = degree_derivatives(n)
    moments = [d.moment(legendre_p(n)) for d in derivatives]
    taylor = [d.taylor(COMPATIBILITY_ORDER) for d in derivatives]
    q_at_s = legendre_q(n, sp.S.Zero)
    lam = [sp.Rational(n * (n + 1), 2)]
    components: list[tuple[sp.Expr, ...]] = [(sp.S.One,)]
    conditions = []
    for k in range(1, COMPATIBILITY_ORDER + 1):
        unknown = sp.Symbol(f"lambda_{k}")
        lambdas = lam + [unknown]
        forcing = [sp.S.Zero] * k  # f_k over D_0 … D_{k−1}
        for j in range(1, k + 1):
            for i, c in enumerate(components[k - j]):
                forcing[i] += -2 * lambdas[j] * c
        value_at_s = q_at_s * sum(f * m for f, m in zip(forcing, moments))
        tau = [
            [
                sum(c * taylor[j][p] for j, c in enumerate(components[i]))
                for p in range(COMPATIBILITY_ORDER + 1)
            ]
            for i in range(k)
        ] + [[value_at_s]]
        boundary = sp.expand(
            sum(p * tau[k - p][p] for p in range(1, k + 1))
            - sum(lambdas[j] * tau[i][k - j - i] for j in range(k + 1) for i in range(k + 1 - j))
        )
        conditions.append(sp.Eq(boundary, 0))
        lam.append(sp.expand(-boundary.subs(unknown, 0) / sp.diff(boundary, unknown)))
        if k <= SOLUTION_ORDER:
            forcing = [sp.expand(f.subs(unknown, lam[k])) for f in forcing]
            coeffs = [sp.S.Zero] * (k + 2)  # Ψ_k over D_0 … D_k, Ψ_k(−1) = 0
            for i in reversed(range(k)):
                coeffs[i + 1] = sp.expand(
                    -(forcing[i] + (i + 2) * (i + 1) * coeffs[i + 2]) / ((i + 1) * (2 * n + 1))
                )
            components.append(tuple(coeffs[: k + 1]))
    return PerturbationSolution(mode, tuple(lam), tuple(components), tuple(conditions))


# --- the eigenvalue series to higher order, from the exact characteristic equation ----------------


def _polygamma_gap(m: int, k: int) -> sp.Expr:
    """ψ^{(m)}(k + 1) − ψ^{(m)}(k + 3/2), exactly (ψ the digamma function).

    ψ(k+1) = −γ + H_k, ψ(k+3/2) = −γ − 2 ln 2 + Σ_{j=0}^{k} 2/(2j+1); for m ≥ 1,
    ψ^{(m)}(k+1) = (−1)^{m+1} m! [ζ(m+1) − Σ_{j=1}^{k} j^{−m−1}] and
    ψ^{(m)}(k+3/2) = (−1)^{m+1} m! [(2^{m+1} − 1) ζ(m+1) − Σ_{j=0}^{k} (j + ½)^{−m−1}].
    """
    odd = sum(sp.Rational(2, 2 * j + 1) ** (m + 1) for j in range(k + 1))
    whole = sum(sp.Rational(1, j) ** (m + 1) for j in range(1, k + 1))
    if m == 0:
        return whole - odd + 2 * sp.log(2)
    return (-1) ** (m + 1) * sp.factorial(m) * ((2 - 2 ** (m + 1)) * sp.zeta(m + 1) - whole + odd)


def _constants(order: int) -> dict[sp.Expr, sp.Symbol]:
    """The transcendental constants of the coefficients to s^order: ln 2, π and ζ(3), ζ(5), …"""
    constants = [sp.log(2), sp.pi] + [sp.zeta(j) for j in range(3, order + 1, 2)]
    return {c: sp.Symbol(f"const{j}") for j, c in enumerate(constants)}


@dataclass(frozen=True)
class ExactSeries:
    """Series in s = GS/L from the exact characteristic equation, for one mode.

    Attributes
    ----------
    eigenvalue : c_0…c_K of λ = Σ c_k s^k.
    end_value : e_0…e_K of Ψ(σ_S) = Σ e_k s^k for the eigenfunction normalised Ψ(σ_B) = 1
        (e_0 = 0 for the higher modes: S tends to a node as s → 0).
    """

    eigenvalue: tuple[sp.Expr, ...]
    end_value: tuple[sp.Expr, ...]


@cache
def exact_series(mode: int, order: int = EIGENVALUE_ORDER) -> ExactSeries:
    """Expand the exact free-end solution Ψ = P_ν(−x) of mode i in s = GS/L to s^order.

    Ψ = P_ν(−x) = Σ a_m x^m about x = 0 has a_{m+2}/a_m = (m(m+1) − 2λ)/((m+1)(m+2)), so with
    E(h) = Σ_even (m − λ) (a_m/a_0) h^m and O(h) = Σ_odd (m − λ) (a_m/a_1) h^m the boundary form at S is
    h Ψ_x(h) − λ Ψ(h) = a_0 E(h) + a_1 O(h): it vanishes when r(ν) = P_ν(0)/P_ν'(0) = O(h)/E(h). Here ::

        r(ν) = ½ cot(πν/2) [Γ((ν+1)/2)/Γ(ν/2+1)]²,
        a_1 = −P_ν'(0) = −2 sin(πν/2) Γ(ν/2+1)/(√π Γ((ν+1)/2)).

    For ν = n + δ, n = 2k + 1: cot(π(n+δ)/2) = −tan(πδ/2), sin(π(n+δ)/2) = (−1)^k cos(πδ/2), and
    g(δ) = ln Γ(k+1+δ/2) − ln Γ(k+3/2+δ/2) is a Taylor series with the coefficients of
    :func:`_polygamma_gap`; r = r_1 δ + O(δ²) with r_1 rational. The iteration
    δ ← δ + [O/E − r(n + δ)]/r_1 gains one power of h per pass; then λ = ν(ν+1)/2, the end value is
    Ψ(h) = a_1 [Σ_odd (a_m/a_1) h^m − r Σ_even (a_m/a_0) h^m], and h = s/(1 − s). The arithmetic runs
    in truncated power series over Q[ln 2, π, ζ(3), ζ(5), …] (sympy.polys.ring_series), orders of
    magnitude faster than on expressions.
    """
    n, k = degree(mode), (degree(mode) - 1) // 2
    constants = _constants(order)
    ring_, h, d, *_ = ring(["h", "d"] + [str(c) for c in constants.values()], QQ)

    def element(expr: sp.Expr) -> PolyElement:
        return ring_(sp.expand(expr).xreplace(constants))

    def in_delta(f: Callable[[sp.Symbol], sp.Expr]) -> PolyElement:
        """The Taylor series of f(δ) to δ^order."""
        z = sp.Symbol("z")
        poly = sp.Poly(sp.series(f(z), z, 0, order + 1).removeO(), z)
        return sum((element(poly.coeff_monomial(z**j)) * d**j for j in range(order + 1)), ring_(0))

    def evaluate(series: PolyElement, shift: PolyElement, prec: int) -> PolyElement:
        """series(δ) at δ = shift(h), truncated at h^prec (Horner)."""
        value = series.coeff_wrt(d, order)
        for j in reversed(range(order)):
            value = rs_mul(value, shift, h, prec) + series.coeff_wrt(d, j)
        return value

    g = sum(
        (
            element(_polygamma_gap(j - 1, k) / (2**j * sp.factorial(j))) * d**j
            for j in range(1, order + 1)
        ),
        ring_(0),
    )
    gamma_ratio = sp.gamma(k + 1) / sp.gamma(k + sp.Rational(3, 2))  # exp(g(0)), rational/√π
    ratio = rs_mul(
        in_delta(lambda z: sp.tan(sp.pi * z / 2) / sp.pi), rs_exp(2 * g, d, order + 1), d, order + 1
    ) * element(-sp.pi * gamma_ratio**2 / 2)
    slope = QQ(1) / QQ(ratio.coeff_wrt(d, 1).LC)
    linear = rs_mul(
        in_delta(lambda z: sp.cos(sp.pi * z / 2)), rs_exp(-g, d, order + 1), d, order + 1
    ) * element(-2 * (-1) ** k / (sp.sqrt(sp.pi) * gamma_ratio))  # a_1

    def taylor_sums(lam: PolyElement, prec: int) -> tuple[PolyElement, ...]:
        """Σ_even (a_m/a_0) h^m, Σ_odd (a_m/a_1) h^m and the boundary sums E, O, to h^(prec−1)."""
        even = odd = ring_(1)
        sums = [ring_(1), rs_mul(odd, h, h, prec), -lam, rs_mul(1 - lam, h, h, prec)]
        for m in range(2, prec):
            step = ((m - 2) * (m - 1) - 2 * lam) * QQ(1, (m - 1) * m)
            if m % 2 == 0:
                even = rs_mul(even, step, h, prec)
                sums[0] += rs_trunc(even * h**m, h, prec)
                sums[2] += rs_trunc((m - lam) * even * h**m, h, prec)
            else:
                odd = rs_mul(odd, step, h, prec)
                sums[1] += rs_trunc(odd * h**m, h, prec)
                sums[3] += rs_trunc((m - lam) * odd * h**m, h, prec)
        return tuple(sums)

    def eigenvalue(shift: PolyElement, prec: int) -> PolyElement:
        return rs_mul(n + shift, n + 1 + shift, h, prec) * QQ(1, 2)

    shift = ring_(0)
    for prec in range(2, order + 2):
        *_, e_sum, o_sum = taylor_sums(eigenvalue(shift, prec), prec)
        target = rs_mul(o_sum, rs_series_inversion(e_sum, h, prec), h, prec)
        shift += (target - evaluate(ratio, shift, prec)) * slope
    prec = order + 1
    lam = eigenvalue(shift, prec)
    even_sum, odd_sum, *_ = taylor_sums(lam, prec)
    end = rs_mul(
        evaluate(linear, shift, prec),
        odd_sum - rs_mul(evaluate(ratio, shift, prec), even_sum, h, prec),
        h,
        prec,
    )
    names = {symbol: c for c, symbol in constants.items()}

    def coefficients(series: PolyElement) -> tuple[sp.Expr, ...]:
        return in_gs_over_l(
            tuple(
                sp.expand(series.coeff_wrt(h, j).as_expr().xreplace(names))
                for j in range(order + 1)
            )
        )

    return ExactSeries(coefficients(lam), coefficients(end))


def eigenvalue_series(mode: int, order: int = EIGENVALUE_ORDER) -> tuple[sp.Expr, ...]:
    """Coefficients c_0…c_order of λ_i = Σ c_k s^k (s = GS/L), exact (see :func:`exact_series`)."""
    return exact_series(mode, order).eigenvalue
