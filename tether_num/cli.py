"""The ``tether`` command line: parse, call the library, print JSON or a summary, write files.

Each subcommand is a pair of functions registered in :data:`COMMANDS`: one adds its options to an
argparse parser, the other runs it and returns the JSON-ready payload (a dict) plus a readable
summary. No model code lives here. Errors raised by the library (:class:`TetherError`) and bad
options end the program with exit status 2 and a single line on stderr.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import warnings
from collections.abc import Callable, Sequence
from contextlib import nullcontext
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NoReturn

from .errors import TetherError, ValidityWarning
from .system import SEDSAT, TetherSystem

EXIT_USAGE = 2


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line and exit status 2."""

    def error(self, message: str) -> NoReturn:  # noqa: D401 - argparse API
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")


@dataclass(frozen=True)
class Command:
    """A subcommand: its help text, how it adds options, and how it runs.

    Attributes
    ----------
    help : str
        The subcommand's help text.
    configure : Callable[[argparse.ArgumentParser], None]
        Adds the subcommand's options to its parser.
    run : Callable[[argparse.Namespace], tuple[dict, str]]
        Runs the subcommand on the parsed arguments; returns ``(payload, summary)``: the
        JSON-ready dict and the readable text.
    """

    help: str
    configure: Callable[[argparse.ArgumentParser], None]
    run: Callable[[argparse.Namespace], tuple[dict, str]]


# --- shared options ------------------------------------------------------------------------------

_SYSTEM_OPTIONS = (
    # (flag, TetherSystem field, help)
    ("--m", "end_mass_kg", "end mass m at the tether end B, kg"),
    ("--sat-mass", "sat_mass_kg", "satellite mass M, kg"),
    ("--tether-mass", "tether_mass_kg", "tether mass rho*L, kg"),
    ("--length", "length_km", "tether length L, km"),
    ("--radius", "orbit_radius_km", "radius R_O of the deployer's circular orbit, km"),
    ("--inclination", "inclination_deg", "orbit inclination, deg"),
    ("--ballistic", "ballistic_kg_m2", "satellite ballistic coefficient M/(A_s C_D), kg/m^2"),
    ("--exo-temp", "exospheric_temperature_K", "exospheric temperature T_e, K"),
)


def add_system_options(parser: argparse.ArgumentParser, skip: tuple[str, ...] = ()) -> None:
    """Add the tethered-system options (SEDSAT defaults) to ``parser``, except the flags in ``skip``."""
    group = parser.add_argument_group("tethered system (defaults: SEDSAT)")
    for flag, name, text in _SYSTEM_OPTIONS:
        if flag not in skip:
            group.add_argument(
                flag,
                dest=name,
                type=float,
                default=getattr(SEDSAT, name),
                metavar="X",
                help=f"{text} (default {getattr(SEDSAT, name):g})",
            )


def system_from_args(args: argparse.Namespace, **overrides: float) -> TetherSystem:
    """The TetherSystem described by the parsed system options (plus ``overrides``)."""
    values = {name: getattr(args, name) for _, name, _ in _SYSTEM_OPTIONS if hasattr(args, name)}
    values.update(overrides)
    return TetherSystem(**values)


def add_json_option(parser: argparse.ArgumentParser) -> None:
    """Add ``--json`` (print the result as JSON instead of a summary)."""
    parser.add_argument("--json", action="store_true", help="print the result as JSON")


def add_sweep_options(parser: argparse.ArgumentParser, rows: str) -> None:
    """Add ``--workers`` and ``--table`` for commands that run several cases."""
    parser.add_argument(
        "--workers",
        type=int,
        default=None,
        metavar="W",
        help="processes for several cases (default: all cores)",
    )
    parser.add_argument(
        "--table",
        type=Path,
        default=None,
        metavar="CSV",
        help=f"also write the table of {rows} to this CSV file",
    )


def case_executor(args: argparse.Namespace, cases: int):
    """A process pool for several cases (``--workers``), or a null context (None) for one."""
    from concurrent.futures import ProcessPoolExecutor

    return ProcessPoolExecutor(max_workers=args.workers) if cases > 1 else nullcontext()


def table_output(args: argparse.Namespace, header: list[str], rows: list[list]) -> str:
    """Write the rows to ``--table`` (if given) and return them as aligned text."""
    if args.table is not None:
        from .paper import write_csv

        write_csv(args.table, {name: [row[k] for row in rows] for k, name in enumerate(header)})
    width = max(len(h) for h in header)

    def cell(x) -> str:
        return f"{x:>{width}.10g}" if isinstance(x, float) else f"{str(x):>{width}}"

    return "\n".join(
        ["  ".join(f"{h:>{width}}" for h in header)]
        + ["  ".join(cell(x) for x in row) for row in rows]
    )


def parse_values(text: str) -> list[float]:
    """Numbers from "0,3,5" or inclusive ranges "51:61:1" (start:stop:step), mixed freely."""
    values: list[float] = []
    for part in text.split(","):
        fields = part.strip().split(":")
        try:
            numbers = [float(f) for f in fields]
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"{part!r} is not a number or a range start:stop:step"
            ) from None
        if len(numbers) == 1:
            values.extend(numbers)
        elif len(numbers) == 3 and numbers[2] > 0 and numbers[1] >= numbers[0]:
            count = int(math.floor((numbers[1] - numbers[0]) / numbers[2] + 1e-9)) + 1
            values.extend(numbers[0] + k * numbers[2] for k in range(count))
        else:
            raise argparse.ArgumentTypeError(
                f"range {part!r} must be start:stop:step with step > 0 and stop >= start"
            )
    return values


def parse_lambdas(text: str) -> list[float]:
    """Eigenvalues λ_2,…,λ_N from "5.43,13.45,...", checked by the library (for ``--lambdas``)."""
    from .stability import check_lambdas

    try:
        values = [float(part) for part in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a list of numbers L2,L3,...") from None
    try:
        return check_lambdas(values).tolist()
    except TetherError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _format_table(rows: Sequence[tuple[str, Any, str]]) -> str:
    width = max(len(name) for name, _, _ in rows)
    return "\n".join(f"  {name:<{width}}  {value:>14.8g} {unit}" for name, value, unit in rows)


# --- tether orbit --------------------------------------------------------------------------------


def _configure_orbit(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--theta-m",
        type=float,
        default=60.0,
        metavar="DEG",
        help="libration amplitude theta_M before the first cut, deg (default 60)",
    )
    p.add_argument(
        "--delta",
        type=float,
        default=2.0,
        metavar="DEG",
        help="libration angle delta at the first cut, deg (default 2)",
    )
    p.add_argument(
        "--nu-c",
        type=float,
        default=540.0,
        metavar="DEG",
        help="true anomaly of G at the second cut, deg (default 540)",
    )
    p.add_argument(
        "--order",
        type=int,
        default=1,
        metavar="K",
        help="truncation order of the epsilon-expansions in the 'approx' block: 1, 2 or 3 "
        "(default 1); the second cut is expanded to order 2 at most, and the order "
        "it used is reported as second_cut_order",
    )
    p.add_argument(
        "--lifetime",
        action="store_true",
        help="add the lifetimes (two-cut, one-cut, G's orbit, ideal) in a 'lifetime' block",
    )
    p.add_argument(
        "--lifetime-method",
        choices=("auto", "king-hele", "numerical"),
        default="auto",
        help="King-Hele's Eq. 3, the numerical decay, or auto: King-Hele if every "
        "e < 0.02 (default auto)",
    )
    add_system_options(p)
    add_json_option(p)


def _run_orbit(args: argparse.Namespace) -> tuple[dict, str]:
    from .approx import approximate_injection
    from .injection import first_cut, one_cut, second_cut

    system = system_from_args(args)
    first = first_cut(system, args.theta_m, args.delta)
    second = second_cut(first, args.nu_c)
    single = one_cut(system, args.theta_m, args.delta)
    approx = approximate_injection(second, args.order)
    payload = {
        "system": system.to_dict(),
        "first_cut": first.to_dict(),
        "second_cut": second.to_dict(),
        "one_cut": single.to_dict(),
        "approx": approx.to_dict(),
    }
    summary = "\n".join(
        [
            f"Two-cut injection: m = {system.end_mass_kg:g} kg, theta_M = {args.theta_m:g} deg, "
            f"delta = {args.delta:g} deg, nu_c = {args.nu_c:g} deg",
            f"system: OG = {system.og_km:.6g} km, GS = {system.gs_km:.6g} km, "
            f"epsilon = {system.epsilon:.6g}, beta = {system.beta:.6g}",
            "orbit of G after the first cut:",
            _format_table(
                [
                    ("a", first.a_km, "km"),
                    ("e", first.e, ""),
                    ("perigee height", first.h_pg_km, "km"),
                    ("apogee height", first.h_ag_km, "km"),
                ]
            ),
            "satellite after the second cut:",
            _format_table(
                [
                    ("theta_c", math.degrees(second.theta_c_rad), "deg"),
                    ("dtheta/dnu at cut", second.dtheta_c, ""),
                    ("a_s", second.a_s_km, "km"),
                    ("e_s", second.e_s, ""),
                    ("perigee height", second.h_ps_km, "km"),
                    ("apogee height", second.h_as_km, "km"),
                ]
            ),
            "satellite after a single cut (baseline):",
            _format_table(
                [
                    ("a", single.a_km, "km"),
                    ("e", single.e, ""),
                    ("perigee height", single.h_p_km, "km"),
                    ("apogee height", single.h_a_km, "km"),
                ]
            ),
            f"epsilon-expansion (order {approx.order}; second cut order {approx.second.order}):",
            _format_table(
                [
                    ("G perigee height", approx.first.h_p_km, "km"),
                    ("G apogee height", approx.first.h_a_km, "km"),
                    ("satellite perigee height", approx.second.h_p_km, "km"),
                    ("satellite apogee height", approx.second.h_a_km, "km"),
                ]
            ),
        ]
    )
    if args.lifetime:
        from .lifetime import injection_lifetimes

        lives = injection_lifetimes(second, single, method=args.lifetime_method)
        payload["lifetime"] = lives.to_dict()
        summary += "\n" + "\n".join(
            [
                f"lifetime ({lives.method}{'' if lives.valid else ', outside its validity range'}):",
                _format_table(
                    [
                        ("two cuts", lives.two_cut.lifetime_days, "days"),
                        ("one cut", lives.one_cut.lifetime_days, "days"),
                        ("G's orbit", lives.g_orbit.lifetime_days, "days"),
                        ("ideal cuts", lives.ideal.lifetime_days, "days"),
                    ]
                ),
            ]
        )
    return payload, summary


# --- tether reproduce ----------------------------------------------------------------------------


def _configure_reproduce(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--out",
        type=Path,
        default=Path("results"),
        metavar="DIR",
        help="folder to write the figures and tables into (default results/)",
    )
    p.add_argument(
        "--only",
        default=None,
        metavar="NAMES",
        help="comma-separated item names to reproduce (default: all; see --list)",
    )
    p.add_argument("--list", action="store_true", help="list the items and exit")
    add_system_options(p)
    add_json_option(p)


def _run_reproduce(args: argparse.Namespace) -> tuple[dict, str]:
    from . import paper

    if args.list:
        items = {name: item.title for name, item in paper.REGISTRY.items()}
        return {"items": items}, "\n".join(f"{n:<12} {t}" for n, t in items.items())
    names = None if args.only is None else [n.strip() for n in args.only.split(",") if n.strip()]
    written = paper.reproduce(args.out, names, system=system_from_args(args))
    files = {name: [str(p) for p in paths] for name, paths in written.items()}
    summary = "\n".join(f"{name}: " + ", ".join(paths) for name, paths in files.items())
    return {"out": str(args.out), "files": files}, summary


# --- tether derive -------------------------------------------------------------------------------


def _configure_derive(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--check",
        action="store_true",
        help="regenerate in memory and fail with a diff if the committed code is stale",
    )
    add_json_option(p)


def _stale_message(codegen) -> str:
    """Why ``derive --check`` failed: a changed derivation, or possibly only another sympy."""
    import sympy

    versions = codegen.recorded_sympy_versions(codegen.GENERATED_DIR).values()
    recorded = {v for v in versions if v != sympy.__version__}
    where = f"the generated code in {codegen.GENERATED_DIR}"
    if recorded:
        return (
            f"{where} differs from a fresh derivation (diff above), but it was generated with "
            f"sympy {', '.join(sorted(map(str, recorded)))} and sympy {sympy.__version__} is "
            "installed: the difference may come from sympy alone; check with the recorded "
            "version, or run `tether derive` to regenerate with this one"
        )
    return f"{where} is stale (diff above): run `tether derive`"


def _run_derive(args: argparse.Namespace) -> tuple[dict, str]:
    import time

    from tether_sym import codegen  # sympy is needed by this command only

    start = time.perf_counter()
    if args.check:
        diff = codegen.check()
        if diff:
            sys.stderr.write(diff)
            raise TetherError(_stale_message(codegen))
        files, summary = [], f"generated code in {codegen.GENERATED_DIR} is current"
    else:
        files = [str(path) for path in codegen.write()]
        summary = "wrote " + ", ".join(files)
    seconds = time.perf_counter() - start
    return (
        {"check": args.check, "files": files, "seconds": seconds},
        f"{summary} ({seconds:.1f} s)",
    )


# --- tether stability ----------------------------------------------------------------------------


def _configure_stability(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--m",
        type=parse_values,
        default=[0.0],
        metavar="KG",
        help="end mass(es) m, kg: a value, a list 0,3,5 or a range 0:15:5 (default 0)",
    )
    p.add_argument(
        "--theta-m",
        type=parse_values,
        default=[55.0],
        metavar="DEG",
        help="libration amplitude(s) theta_M before the first cut (delta = 0), deg (default 55)",
    )
    p.add_argument("--orbits", type=int, default=100, metavar="K", help="orbits of G (default 100)")
    p.add_argument(
        "--modes",
        type=int,
        default=None,
        metavar="N",
        help="transverse modes (default 6, or one more than the --lambdas given)",
    )
    p.add_argument(
        "--lambdas",
        type=parse_lambdas,
        default=None,
        metavar="L2,L3,...",
        help="use these eigenvalues lambda_2,...,lambda_N (as in the paper's Table 1; "
        "lambda_1 = 1) instead of computed ones",
    )
    p.add_argument(
        "--integrator",
        choices=("auto", "numba", "numpy"),
        default="auto",
        help="compiled DOP853 (numba) or solve_ivp with numpy (default auto)",
    )
    add_sweep_options(p, "verdicts")
    add_system_options(p, skip=("--m",))
    add_json_option(p)


def _run_stability(args: argparse.Namespace) -> tuple[dict, str]:
    from .stability import stability_sweep, stability_table

    system = system_from_args(args)
    cases = len(args.m) * len(args.theta_m)
    with case_executor(args, cases) as pool:
        results = stability_sweep(
            system,
            args.m,
            args.theta_m,
            executor=pool,
            progress=cases > 1,
            orbits=args.orbits,
            n_modes=args.modes,
            integrator=args.integrator,
            lambdas=args.lambdas,
        )
    summary = table_output(args, *stability_table(results))
    payload = results[0].to_dict() if cases == 1 else {"cases": [r.to_dict() for r in results]}
    return payload, summary


# --- tether tension-limit ------------------------------------------------------------------------


def _configure_tension_limit(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--delta",
        type=float,
        default=2.0,
        metavar="DEG",
        help="libration angle delta at the first cut, deg (default 2)",
    )
    p.add_argument(
        "--orbits",
        type=int,
        default=2,
        metavar="N",
        help="orbits of G after the first cut in which the tether must stay taut (default 2)",
    )
    add_system_options(p)
    add_json_option(p)


def _run_tension_limit(args: argparse.Namespace) -> tuple[dict, str]:
    from .tension import CIRCULAR_TENSION_LIMIT_DEG, tension_limit

    system = system_from_args(args)
    limit = tension_limit(system, args.delta, 360.0 * args.orbits)
    payload = {**limit.to_dict(), "circular_theta_m_deg": CIRCULAR_TENSION_LIMIT_DEG}
    summary = (
        f"tension limit: theta_M = {limit.theta_m_deg:.6f} deg (m = "
        f"{system.end_mass_kg:g} kg, delta = {args.delta:g} deg, {args.orbits} orbits; "
        f"G first vanishes at nu = "
        f"{limit.nu_slack_deg:.2f} deg)\ncircular orbit: arcsin sqrt(5/6) = "
        f"{CIRCULAR_TENSION_LIMIT_DEG:.6f} deg"
    )
    return payload, summary


# --- tether optimize -----------------------------------------------------------------------------

_OPTIMUM_COLUMNS = (
    "m_kg",
    "theta_m_deg",
    "delta_deg",
    "nu_c_deg",
    "lifetime_days",
    "one_cut_lifetime_days",
    "ideal_lifetime_days",
    "h_ps_km",
    "h_as_km",
    "valid",
)


def _configure_optimize(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--m",
        type=parse_values,
        default=[0.0],
        metavar="KG",
        help="end mass(es) m, kg: a value, a list 0,3,5 or a range 0:40:1 (default 0)",
    )
    p.add_argument(
        "--orbits",
        type=int,
        default=2,
        metavar="N",
        help="search the second cut over N orbits of G after the first (default 2)",
    )
    p.add_argument(
        "--theta-m",
        type=float,
        default=60.0,
        metavar="DEG",
        help="start theta_M of the search (fixed with --reduced), deg (default 60)",
    )
    p.add_argument(
        "--delta",
        type=float,
        default=2.0,
        metavar="DEG",
        help="start delta of the search (fixed with --reduced), deg (default 2)",
    )
    p.add_argument(
        "--reduced", action="store_true", help="hold theta_M and delta fixed and optimise nu_c only"
    )
    add_sweep_options(p, "optima")
    add_system_options(p, skip=("--m",))
    add_json_option(p)


def _run_optimize(args: argparse.Namespace) -> tuple[dict, str]:
    from .optimize import optimize_masses

    system = system_from_args(args)
    with case_executor(args, len(args.m)) as pool:
        optima = optimize_masses(
            args.m,
            system,
            args.orbits,
            args.reduced,
            (args.theta_m, args.delta),
            executor=pool,
            progress=len(args.m) > 1,
        )
    rows = [[o.to_dict()[k] for k in _OPTIMUM_COLUMNS] for o in optima]
    summary = table_output(args, list(_OPTIMUM_COLUMNS), rows)
    payload = optima[0].to_dict() if len(optima) == 1 else {"optima": [o.to_dict() for o in optima]}
    return payload, summary


# --- tether eigen --------------------------------------------------------------------------------


def _configure_eigen(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--modes",
        type=int,
        default=6,
        metavar="N",
        help="number of transverse modes, from lambda_1 (default 6)",
    )
    p.add_argument(
        "--method",
        default="spectral",
        metavar="NAME",
        help="eigen-solver: spectral, shooting, legendre, or perturbation (the series in "
        "GS/L, m = 0 only) (default spectral)",
    )
    p.add_argument(
        "--order",
        type=int,
        default=3,
        metavar="K",
        help="perturbation only: truncation order in GS/L, 0-8 (default 3)",
    )
    p.add_argument(
        "--eigenfunctions",
        type=int,
        default=None,
        metavar="K",
        help="also sample every eigenfunction (Psi(sigma_S) = 1) at K equally spaced sigma",
    )
    add_system_options(p)
    add_json_option(p)


def _run_eigen(args: argparse.Namespace) -> tuple[dict, str]:
    from .modes import Eigenfunctions, Eigenmodes, eigenfunctions, eigenvalues

    system = system_from_args(args)
    result: Eigenmodes | Eigenfunctions
    if args.eigenfunctions is None:
        result = modes = eigenvalues(system, args.modes, args.method, order=args.order)
    else:
        result = eigenfunctions(
            system, args.modes, args.method, n_points=args.eigenfunctions, order=args.order
        )
        modes = result.modes
    lines = [
        f"transverse eigenvalues ({modes.method}): m = {system.end_mass_kg:g} kg, "
        f"M = {system.sat_mass_kg:g} kg, rho*L = {system.tether_mass_kg:g} kg"
    ]
    lines += [f"  lambda_{i} = {value:.15g}" for i, value in enumerate(modes.lambdas, start=1)]
    if args.eigenfunctions is not None:
        lines.append(f"eigenfunctions sampled at {args.eigenfunctions} sigma: see --json")
    return result.to_dict(), "\n".join(lines)


# --- tether table1 -------------------------------------------------------------------------------


def _configure_table1(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--method",
        default="legendre",
        choices=("legendre", "spectral", "shooting"),
        help="eigen-solver of the model's values (default legendre: the exact equation)",
    )
    add_system_options(p)
    add_json_option(p)


def _run_table1(args: argparse.Namespace) -> tuple[dict, str]:
    from .reference import end_mass_law, table1_comparison

    system = system_from_args(args)
    comparison = table1_comparison(system, args.method)
    law = end_mass_law(system)
    lines = [
        f"Table 1, printed / model ({args.method}) / relative difference, "
        f"M = {system.sat_mass_kg:g} kg, rho*L = {system.tether_mass_kg:g} kg",
        comparison.markdown(),
        f"rows with an end mass fit the model at m_eff = {law.slope:.4f} m + "
        f"{law.offset_kg:.4f} kg (rows left out of the fit: "
        f"{', '.join(f'{m:g} kg' for m in law.excluded_kg) or 'none'})",
    ]
    return {**comparison.to_dict(), "end_mass_law": law.to_dict()}, "\n".join(lines)


# --- tether floquet ------------------------------------------------------------------------------


def _configure_floquet(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--theta-l",
        required=True,
        metavar="DEG",
        help="libration amplitude(s) theta_L about G, deg, in [0, 90): a value, a list or a "
        "range 0:65:0.25",
    )
    p.add_argument(
        "--lambda",
        dest="lambda_values",
        required=True,
        metavar="X",
        help="eigenvalue(s) lambda >= 0 of the mode (lambda_1 = 1): a value, a list or a range "
        "0:70:0.05",
    )
    p.add_argument(
        "--direction",
        choices=("in_plane", "out_of_plane"),
        default="in_plane",
        help="time equation: in_plane (Z) or out_of_plane (E) (default in_plane)",
    )
    p.add_argument("--force", action="store_true", help="allow a chart of more than 10^7 points")
    add_json_option(p)


def _run_floquet(args: argparse.Namespace) -> tuple[dict, str]:
    from .errors import ParameterError
    from .floquet import MAX_CHART_POINTS, floquet_chart, monodromy

    def axis(flag: str, text: str) -> list[float]:
        count = 0  # the values a range would list, counted before listing them
        for part in text.split(","):
            try:
                start, stop, step = map(float, part.split(":"))
            except ValueError:  # a single value, or a malformed part parse_values rejects
                start, stop, step = 0.0, 0.0, 1.0
            count += int(max(stop - start, 0.0) / step) + 1 if step > 0 else 1
        if count > MAX_CHART_POINTS and not args.force:
            raise ParameterError(
                f"{flag} {text} has {count} values (> {MAX_CHART_POINTS}): use --force"
            )
        try:
            return parse_values(text)
        except argparse.ArgumentTypeError as exc:
            raise ParameterError(f"{flag}: {exc}") from None

    thetas = axis("--theta-l", args.theta_l)
    lambdas = axis("--lambda", args.lambda_values)
    if len(thetas) == 1 and len(lambdas) == 1:
        point = monodromy(thetas[0], lambdas[0], args.direction)
        rho = ", ".join(f"{r.real:.10g}{r.imag:+.10g}i" for r in point.multipliers)
        summary = (
            f"{args.direction} Hill equation, theta_L = {thetas[0]:g} deg, lambda = "
            f"{lambdas[0]:g}: period T = {point.period_rad:.12g} rad\n"
            f"  trace = {point.trace:.12g}, multipliers {rho}\n"
            f"  {'stable' if point.stable else 'not stable'}, growth per orbit = "
            f"{point.growth_per_orbit:.6g} e-folds"
        )
        return point.to_dict(), summary
    chart = floquet_chart(thetas, lambdas, args.direction, force=args.force)
    summary = (
        f"{args.direction} Ince-Strutt chart: {len(thetas)} theta_L x {len(lambdas)} lambda, "
        f"{chart.unstable.mean():.1%} unstable, largest growth per orbit "
        f"{chart.growth_per_orbit.max():.6g} e-folds, max |det M - 1| = "
        f"{chart.determinant_error:.1e} (the grid: see --json)"
    )
    return chart.to_dict(), summary


# --- tether map ----------------------------------------------------------------------------------


def _configure_map(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--kind",
        default="floquet",
        metavar="KIND",
        help="floquet (e = 0 Floquet growth) or elliptic (e > 0 growth over --orbits) "
        "(default floquet)",
    )
    p.add_argument(
        "--m",
        dest="map_m",
        default="0:40:0.25",
        metavar="KG",
        help="end masses m, kg: a range start:stop:step or a list (default 0:40:0.25)",
    )
    p.add_argument(
        "--theta-m",
        default="50:62:0.1",
        metavar="DEG",
        help="amplitudes theta_M before the first cut (delta = 0), deg (default 50:62:0.1)",
    )
    p.add_argument("--modes", type=int, default=6, metavar="N", help="modes 1..N (default 6)")
    p.add_argument(
        "--orbits", type=int, default=40, metavar="K", help="orbits per case, elliptic (default 40)"
    )
    p.add_argument(
        "--out", type=Path, required=True, metavar="DIR", help="folder of the map (created)"
    )
    p.add_argument(
        "--engine",
        choices=("dask", "processes", "serial"),
        default="dask",
        help="dask.distributed (a LocalCluster unless --scheduler), a process pool, or serial "
        "(default dask)",
    )
    p.add_argument(
        "--workers", type=int, default=None, metavar="W", help="workers (default: all cores)"
    )
    p.add_argument(
        "--scheduler",
        default=None,
        metavar="tcp://HOST:PORT",
        help="use the dask cluster of this scheduler instead of a LocalCluster",
    )
    p.add_argument(
        "--chunk-size",
        type=int,
        default=None,
        metavar="N",
        help="cases per chunk (default one row of theta_M)",
    )
    p.add_argument(
        "--resume", action="store_true", help="continue the map in --out: compute missing chunks"
    )
    p.add_argument("--force", action="store_true", help="allow a map of more than 10^7 cases")
    add_system_options(p, skip=("--m",))
    add_json_option(p)


def _run_map(args: argparse.Namespace) -> tuple[dict, str]:
    from .errors import ParameterError
    from .maps import MAX_MAP_CASES, run_map

    def count(text: str) -> float:  # the values of an axis, counted before listing them
        total = 0.0
        for part in text.split(","):
            try:
                start, stop, step = map(float, part.split(":"))
            except ValueError:  # a single value, or a malformed part parse_values rejects
                total += 1
                continue
            ok = step > 0 and stop >= start and math.isfinite(stop - start)
            total += math.floor((stop - start) / step) + 1 if ok else 1
        return total

    cases = count(args.map_m) * count(args.theta_m)
    if cases > MAX_MAP_CASES and not args.force:
        raise ParameterError(f"the map has {cases:.0f} cases (> {MAX_MAP_CASES}): use --force")
    axes = {}
    for flag, text in (("--m", args.map_m), ("--theta-m", args.theta_m)):
        try:
            axes[flag] = parse_values(text)
        except argparse.ArgumentTypeError as exc:
            raise ParameterError(f"{flag}: {exc}") from None
    run = run_map(
        system_from_args(args),
        args.kind,
        axes["--m"],
        axes["--theta-m"],
        args.out,
        n_modes=args.modes,
        orbits=args.orbits,
        engine=args.engine,
        workers=args.workers,
        scheduler=args.scheduler,
        chunk_size=args.chunk_size,
        resume=args.resume,
        force=args.force,
    )
    result = run.to_dict()
    summary = (
        f"{args.kind} growth map: {result['cases']} cases in {result['chunks']} chunks "
        f"({len(run.chunks_computed)} computed, {result['chunks_reused']} reused) on "
        f"{run.engine} in {run.seconds:.1f} s; largest growth {result['max_growth_per_orbit']} "
        f"e-folds per orbit, {result['slack_cases']} slack, {result['failed_cases']} failed\n"
        f"  {run.files['dataset']}\n  {run.files['figure']}"
    )
    return result, summary


COMMANDS: dict[str, Command] = {
    "orbit": Command("final orbit of the two-cut injection (exact)", _configure_orbit, _run_orbit),
    "derive": Command(
        "derive the expansions and write tether_num/_generated (sympy)",
        _configure_derive,
        _run_derive,
    ),
    "stability": Command(
        "stability of the transverse modes over K orbits (Eq. 9)",
        _configure_stability,
        _run_stability,
    ),
    "tension-limit": Command(
        "theta_M at which the tether first goes slack between the cuts",
        _configure_tension_limit,
        _run_tension_limit,
    ),
    "optimize": Command(
        "cut parameters (theta_M, delta, nu_c) of maximum lifetime",
        _configure_optimize,
        _run_optimize,
    ),
    "eigen": Command(
        "eigenvalues (and eigenfunctions) of the tether's transverse modes",
        _configure_eigen,
        _run_eigen,
    ),
    "table1": Command(
        "the eigenvalues printed in the paper's Table 1 against the model's",
        _configure_table1,
        _run_table1,
    ),
    "floquet": Command(
        "Floquet multipliers of the time equations in a circular orbit (Ince-Strutt chart)",
        _configure_floquet,
        _run_floquet,
    ),
    "map": Command(
        "maps of every mode's growth exponent over m x theta_M (NetCDF + PNG, dask)",
        _configure_map,
        _run_map,
    ),
    "reproduce": Command(
        "write the paper's figures and tables into a folder", _configure_reproduce, _run_reproduce
    ),
}


def build_parser() -> argparse.ArgumentParser:
    """The ``tether`` argument parser with every registered subcommand."""
    parser = _Parser(
        prog="tether",
        description="Tether-mediated two-cut slingshot injection "
        "with a small end mass: orbits, lifetime, eigenmodes and stability.",
    )
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for name, command in COMMANDS.items():
        command.configure(sub.add_parser(name, help=command.help, description=command.help))
    return parser


def _one_line_warning(message, category, filename, lineno, file=None, line=None) -> None:
    print(f"tether: warning: {message}", file=sys.stderr if file is None else file)


def main(argv: list[str] | None = None) -> int:
    """Run the ``tether`` command; returns the exit status."""
    args = build_parser().parse_args(argv)
    warnings.showwarning = _one_line_warning
    warnings.simplefilter("always", ValidityWarning)
    try:
        payload, summary = COMMANDS[args.command].run(args)
    except TetherError as exc:
        print(f"tether {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    if args.json:
        try:
            summary = json.dumps(payload, indent=2, allow_nan=False)
        except ValueError:
            print(
                f"tether {args.command}: error: the result contains a non-finite number",
                file=sys.stderr,
            )
            return EXIT_USAGE
    print(summary)
    return 0
