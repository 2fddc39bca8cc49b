"""The paper's figures and tables, one function each, collected in a registry.

``tether reproduce --out DIR`` calls :func:`reproduce`, which runs every registered item (or a
chosen few). An item is a function ``item(out: Path) -> list[Path]`` that computes its data with
the library and writes its files (PNG for a figure, with the plotted data as CSV; CSV and Markdown
for a table). Register one with the :func:`paper_item` decorator.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from tqdm.auto import tqdm

from .errors import ParameterError
from .system import SEDSAT

ItemFunction = Callable[[Path], list[Path]]


@dataclass(frozen=True)
class PaperItem:
    """A figure or table of the paper: its name, caption and the function that writes it."""

    name: str
    title: str
    write: ItemFunction


REGISTRY: dict[str, PaperItem] = {}
"""Every reproducible item, by name (``fig3``, ``table1``, …), in registration order."""


def paper_item(name: str, title: str) -> Callable[[ItemFunction], ItemFunction]:
    """Register ``function`` as the paper item ``name`` with caption ``title``."""

    def register(function: ItemFunction) -> ItemFunction:
        if name in REGISTRY:
            raise ValueError(f"paper item {name!r} is registered twice")
        REGISTRY[name] = PaperItem(name, title, function)
        return function

    return register


def reproduce(out: Path | str, names: Sequence[str] | None = None,
              progress: bool = True) -> dict[str, list[Path]]:
    """Write the chosen paper items (default: all) into the folder ``out``.

    Returns
    -------
    dict
        The files written, by item name.
    """
    chosen = list(REGISTRY) if names is None else list(names)
    unknown = [n for n in chosen if n not in REGISTRY]
    if unknown:
        raise ParameterError(f"unknown paper item(s) {', '.join(unknown)}: allowed "
                             f"{', '.join(REGISTRY)}")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    written = {}
    for name in tqdm(chosen, desc="reproduce", disable=not progress):
        written[name] = REGISTRY[name].write(out)
    return written


# --- writers -------------------------------------------------------------------------------------

def write_csv(path: Path, columns: dict[str, Sequence]) -> Path:
    """Write equal-length ``columns`` (name → values) as a CSV file with a header row."""
    names = list(columns)
    rows = zip(*(np.asarray(columns[n]).tolist() for n in names))
    with open(path, "w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(names)
        writer.writerows(rows)
    return path


def write_table(stem: Path, header: Sequence[str], rows: Sequence[Sequence],
                digits: int = 10) -> list[Path]:
    """Write a table as ``stem.csv`` and ``stem.md`` (Markdown, numbers to ``digits`` digits)."""
    csv_path, md_path = stem.with_suffix(".csv"), stem.with_suffix(".md")
    with open(csv_path, "w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(header)
        writer.writerows(rows)

    def cell(x) -> str:
        return f"{x:.{digits}g}" if isinstance(x, float) else str(x)

    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(cell(x) for x in row) + " |" for row in rows]
    md_path.write_text("\n".join(lines) + "\n")
    return [csv_path, md_path]


def new_figure(nrows: int = 1, ncols: int = 1, **kwargs):
    """A matplotlib Figure and its axes, independent of pyplot and of any display."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=kwargs.pop("figsize", (7.0, 4.5 * nrows)), layout="constrained")
    return fig, fig.subplots(nrows, ncols, squeeze=True, **kwargs)


def save_figure(fig, path: Path) -> Path:
    """Save ``fig`` as a PNG at 150 dpi."""
    fig.savefig(path, dpi=150)
    return path


# --- items ---------------------------------------------------------------------------------------

FIG3_THETA_M_DEG, FIG3_DELTA_DEG = 60.0, 2.0


@paper_item("fig3", "Fig. 3: libration angle and rate between the cuts (SEDSAT, m = 0)")
def fig3(out: Path) -> list[Path]:
    """θ and θ' = dθ/dν versus ν over two orbits after the first cut (θ_M = 60°, δ = 2°)."""
    from .injection import first_cut, libration

    first = first_cut(SEDSAT, FIG3_THETA_M_DEG, FIG3_DELTA_DEG)
    lib = libration(first, 720.0)
    nu = np.linspace(first.nu_i_rad, lib.nu_end_rad, 1441)
    theta, dtheta = lib.state(nu)
    nu_deg = np.degrees(nu)
    fig, (ax1, ax2) = new_figure(2, 1, sharex=True, figsize=(7.0, 6.0))
    ax1.plot(nu_deg, np.degrees(theta))
    ax1.set_ylabel("θ (deg)")
    ax2.plot(nu_deg, dtheta)
    ax2.set_ylabel("θ' = dθ/dν")
    ax2.set_xlabel("true anomaly ν of G (deg)")
    for ax in (ax1, ax2):
        ax.axhline(0.0, color="0.6", lw=0.8)
        for apogee in (180.0, 540.0):
            ax.axvline(apogee, color="0.6", ls="--", lw=0.8)
    ax1.set_title(f"Libration after the first cut: θ_M = {FIG3_THETA_M_DEG:g}°, "
                  f"δ = {FIG3_DELTA_DEG:g}°, m = 0 (apogees dashed)")
    return [save_figure(fig, out / "fig3.png"),
            write_csv(out / "fig3.csv", {"nu_deg": nu_deg, "theta_deg": np.degrees(theta),
                                         "dtheta": dtheta})]


@paper_item("injection", "Table: the two-cut injection for the SEDSAT defaults "
            "(m = 0, θ_M = 60°, δ = 2°, ν_c = 540°)")
def injection_table(out: Path) -> list[Path]:
    """Exact first cut, second cut, one-cut baseline and ideal cut for the SEDSAT defaults."""
    from .injection import first_cut, ideal_cut, one_cut, second_cut

    first = first_cut(SEDSAT, 60.0, 2.0)
    second = second_cut(first, 540.0)
    single = one_cut(SEDSAT, 60.0, 2.0)
    ideal = ideal_cut(SEDSAT)
    rows = [
        ("first cut", "u", first.u, ""),
        ("first cut", "a", first.a_km, "km"),
        ("first cut", "e", first.e, ""),
        ("first cut", "nu_i", math.degrees(first.nu_i_rad), "deg"),
        ("first cut", "theta_0", math.degrees(first.theta0_rad), "deg"),
        ("first cut", "dtheta_0/dnu", first.dtheta0, ""),
        ("first cut", "h_pg", first.h_pg_km, "km"),
        ("first cut", "h_ag", first.h_ag_km, "km"),
        ("second cut", "theta_c", math.degrees(second.theta_c_rad), "deg"),
        ("second cut", "dtheta_c/dnu", second.dtheta_c, ""),
        ("second cut", "a_s", second.a_s_km, "km"),
        ("second cut", "e_s", second.e_s, ""),
        ("second cut", "h_ps", second.h_ps_km, "km"),
        ("second cut", "h_as", second.h_as_km, "km"),
        ("one cut", "a", single.a_km, "km"),
        ("one cut", "e", single.e, ""),
        ("one cut", "h_p", single.h_p_km, "km"),
        ("one cut", "h_a", single.h_a_km, "km"),
        ("ideal cut", "h_ps", ideal.second.h_ps_km, "km"),
        ("ideal cut", "h_as", ideal.second.h_as_km, "km"),
    ]
    return write_table(out / "injection", ("stage", "quantity", "value", "unit"), rows)
