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
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from .errors import TetherError, ValidityWarning
from .system import SEDSAT, TetherSystem

EXIT_USAGE = 2


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line and exit status 2."""

    def error(self, message: str) -> None:  # noqa: D401 - argparse API
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")


@dataclass(frozen=True)
class Command:
    """A subcommand: its help text, how it adds options, and how it runs.

    ``run`` returns ``(payload, summary)``: the JSON-ready dict and the readable text.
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
            group.add_argument(flag, dest=name, type=float, default=getattr(SEDSAT, name),
                               metavar="X", help=f"{text} (default {getattr(SEDSAT, name):g})")


def system_from_args(args: argparse.Namespace, **overrides: float) -> TetherSystem:
    """The TetherSystem described by the parsed system options (plus ``overrides``)."""
    values = {name: getattr(args, name) for _, name, _ in _SYSTEM_OPTIONS if hasattr(args, name)}
    values.update(overrides)
    return TetherSystem(**values)


def add_json_option(parser: argparse.ArgumentParser) -> None:
    """Add ``--json`` (print the result as JSON instead of a summary)."""
    parser.add_argument("--json", action="store_true", help="print the result as JSON")


def _format_table(rows: list[tuple[str, float, str]]) -> str:
    width = max(len(name) for name, _, _ in rows)
    return "\n".join(f"  {name:<{width}}  {value:>14.8g} {unit}" for name, value, unit in rows)


# --- tether orbit --------------------------------------------------------------------------------

def _configure_orbit(p: argparse.ArgumentParser) -> None:
    p.add_argument("--theta-m", type=float, default=60.0, metavar="DEG",
                   help="libration amplitude theta_M before the first cut, deg (default 60)")
    p.add_argument("--delta", type=float, default=2.0, metavar="DEG",
                   help="libration angle delta at the first cut, deg (default 2)")
    p.add_argument("--nu-c", type=float, default=540.0, metavar="DEG",
                   help="true anomaly of G at the second cut, deg (default 540)")
    add_system_options(p)
    add_json_option(p)


def _run_orbit(args: argparse.Namespace) -> tuple[dict, str]:
    from .injection import first_cut, one_cut, second_cut

    system = system_from_args(args)
    first = first_cut(system, args.theta_m, args.delta)
    second = second_cut(first, args.nu_c)
    single = one_cut(system, args.theta_m, args.delta)
    payload = {
        "system": system.to_dict(),
        "first_cut": first.to_dict(),
        "second_cut": second.to_dict(),
        "one_cut": single.to_dict(),
    }
    summary = "\n".join([
        f"Two-cut injection: m = {system.end_mass_kg:g} kg, theta_M = {args.theta_m:g} deg, "
        f"delta = {args.delta:g} deg, nu_c = {args.nu_c:g} deg",
        f"system: OG = {system.og_km:.6g} km, GS = {system.gs_km:.6g} km, "
        f"epsilon = {system.epsilon:.6g}, beta = {system.beta:.6g}",
        "orbit of G after the first cut:",
        _format_table([("a", first.a_km, "km"), ("e", first.e, ""),
                       ("perigee height", first.h_pg_km, "km"),
                       ("apogee height", first.h_ag_km, "km")]),
        "satellite after the second cut:",
        _format_table([("theta_c", math.degrees(second.theta_c_rad), "deg"),
                       ("dtheta/dnu at cut", second.dtheta_c, ""),
                       ("a_s", second.a_s_km, "km"), ("e_s", second.e_s, ""),
                       ("perigee height", second.h_ps_km, "km"),
                       ("apogee height", second.h_as_km, "km")]),
        "satellite after a single cut (baseline):",
        _format_table([("a", single.a_km, "km"), ("e", single.e, ""),
                       ("perigee height", single.h_p_km, "km"),
                       ("apogee height", single.h_a_km, "km")]),
    ])
    return payload, summary


# --- tether reproduce ----------------------------------------------------------------------------

def _configure_reproduce(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", type=Path, default=Path("results"), metavar="DIR",
                   help="folder to write the figures and tables into (default results/)")
    p.add_argument("--only", default=None, metavar="NAMES",
                   help="comma-separated item names to reproduce (default: all; see --list)")
    p.add_argument("--list", action="store_true", help="list the items and exit")
    add_json_option(p)


def _run_reproduce(args: argparse.Namespace) -> tuple[dict, str]:
    from . import paper

    if args.list:
        items = {name: item.title for name, item in paper.REGISTRY.items()}
        return {"items": items}, "\n".join(f"{n:<12} {t}" for n, t in items.items())
    names = None if args.only is None else [n.strip() for n in args.only.split(",") if n.strip()]
    written = paper.reproduce(args.out, names)
    files = {name: [str(p) for p in paths] for name, paths in written.items()}
    summary = "\n".join(f"{name}: " + ", ".join(paths) for name, paths in files.items())
    return {"out": str(args.out), "files": files}, summary


COMMANDS: dict[str, Command] = {
    "orbit": Command("final orbit of the two-cut injection (exact)", _configure_orbit, _run_orbit),
    "reproduce": Command("write the paper's figures and tables into a folder",
                         _configure_reproduce, _run_reproduce),
}


def build_parser() -> argparse.ArgumentParser:
    """The ``tether`` argument parser with every registered subcommand."""
    parser = _Parser(prog="tether", description="Tether-mediated two-cut slingshot injection "
                     "with a small end mass: orbits, lifetime, eigenmodes and stability.")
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
            print(f"tether {args.command}: error: the result contains a non-finite number",
                  file=sys.stderr)
            return EXIT_USAGE
    print(summary)
    return 0
