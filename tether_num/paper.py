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
from functools import lru_cache
from pathlib import Path

import numpy as np
from tqdm import tqdm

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


def reproduce(
    out: Path | str, names: Sequence[str] | None = None, progress: bool = True
) -> dict[str, list[Path]]:
    """Write the chosen paper items (default: all) into the folder ``out``.

    Returns
    -------
    dict
        The files written, by item name.
    """
    chosen = list(REGISTRY) if names is None else list(names)
    unknown = [n for n in chosen if n not in REGISTRY]
    if unknown:
        raise ParameterError(
            f"unknown paper item(s) {', '.join(unknown)}: allowed {', '.join(REGISTRY)}"
        )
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


def write_table(
    stem: Path, header: Sequence[str], rows: Sequence[Sequence], digits: int = 10
) -> list[Path]:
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
    ax1.set_title(
        f"Libration after the first cut: θ_M = {FIG3_THETA_M_DEG:g}°, "
        f"δ = {FIG3_DELTA_DEG:g}°, m = 0 (apogees dashed)"
    )
    return [
        save_figure(fig, out / "fig3.png"),
        write_csv(
            out / "fig3.csv", {"nu_deg": nu_deg, "theta_deg": np.degrees(theta), "dtheta": dtheta}
        ),
    ]


@paper_item(
    "injection",
    "Table: the two-cut injection for the SEDSAT defaults (m = 0, θ_M = 60°, δ = 2°, ν_c = 540°)",
)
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


@paper_item(
    "expansions",
    "Table: ε-expansions (orders 1–3) against the exact orbits for the SEDSAT "
    "defaults (m = 0, θ_M = 60°, δ = 2°, ν_c = 540°)",
)
def expansions_table(out: Path) -> list[Path]:
    """Exact orbits beside their truncated ε-expansions; "n/a" where an order is not derived."""
    from .approx import (
        FIRST_CUT_KEYS,
        ORDERS,
        SECOND_CUT_KEYS,
        approximate_injection,
        approximate_one_cut,
        exact_values,
    )
    from .injection import first_cut, one_cut, second_cut

    second = second_cut(first_cut(SEDSAT, 60.0, 2.0), 540.0)
    exact = exact_values(second)
    approx = [approximate_injection(second, k) for k in ORDERS]
    single = one_cut(SEDSAT, 60.0, 2.0)
    approx_single = [approximate_one_cut(SEDSAT, 60.0, 2.0, k) for k in ORDERS]

    def row(stage: str, key: str, exact_value: float, approximations: list) -> tuple:
        return (
            stage,
            key.removesuffix("_km"),
            exact_value,
            *approximations,
            "km" if key.endswith("_km") else "",
        )

    rows = [
        row("first cut", key, exact[key], [a.values()[key] for a in approx])
        for key in FIRST_CUT_KEYS
    ]
    rows += [
        row(
            "second cut",
            key,
            exact[key],
            [a.values()[key] if a.second.order == a.order else "n/a" for a in approx],
        )
        for key in SECOND_CUT_KEYS
    ]
    rows += [
        row("one cut", key, getattr(single, key), [getattr(a, key) for a in approx_single])
        for key in ("h_p_km", "h_a_km")
    ]
    header = ("stage", "quantity", "exact", *(f"order {k}" for k in ORDERS), "unit")
    return write_table(out / "expansions", header, rows)


# --- stability of the pendular motion (Figs. 12–14, map, claims) --------------------------------

STABILITY_MASSES_KG = (0.0, 3.0, 5.0, 10.0, 15.0)
STABILITY_THETA_M_DEG = tuple(float(t) for t in range(51, 62))
STABILITY_ORBITS = 100


@lru_cache(maxsize=1)
def _stability_grid() -> dict:
    """The paper's sweep (m × θ_M, 100 orbits, 6 modes, δ = 0), by (m, θ_M), on all cores like
    the lifetime optima; computed once."""
    from concurrent.futures import ProcessPoolExecutor

    from .stability import stability_sweep

    with ProcessPoolExecutor() as pool:
        results = stability_sweep(
            SEDSAT,
            STABILITY_MASSES_KG,
            STABILITY_THETA_M_DEG,
            executor=pool,
            orbits=STABILITY_ORBITS,
            n_modes=6,
            progress=False,
        )
    return {(r.first.system.end_mass_kg, r.first.theta_m_deg): r for r in results}


def _envelope_figure(
    out: Path, stem: str, title: str, panels: list[tuple[float, str, str, int]]
) -> list[Path]:
    """Envelopes vs orbit for every θ_M, one panel per (m, direction, solution, mode)."""
    grid = _stability_grid()
    fig, axes = new_figure(len(panels), 1, sharex=True, figsize=(7.0, 2.6 * len(panels)))
    axes = np.atleast_1d(axes)
    orbits = np.arange(1, STABILITY_ORBITS + 1)
    columns: dict[str, np.ndarray] = {"orbit": orbits}
    cmap = __import__("matplotlib").colormaps["viridis"]
    for ax, (m, direction, solution, mode) in zip(axes, panels):
        for k, theta in enumerate(STABILITY_THETA_M_DEG):
            env = grid[(m, theta)].envelope(direction, solution, mode)
            ax.semilogy(
                orbits,
                env,
                color=cmap(k / (len(STABILITY_THETA_M_DEG) - 1)),
                lw=1.0,
                label=f"{theta:g}°",
            )
            columns[f"m{m:g}_{direction}_{solution}_mode{mode}_theta{theta:g}"] = env
        ax.set_ylabel("max |X| per orbit")
        ax.set_title(
            f"mode {mode}, {direction.replace('_', '-')}, {solution.replace('_', ' ')}, "
            f"m = {m:g} kg",
            fontsize=9,
        )
    axes[0].legend(title="θ_M", ncols=4, fontsize=7)
    axes[-1].set_xlabel("orbits after the first cut")
    fig.suptitle(title)
    return [save_figure(fig, out / f"{stem}.png"), write_csv(out / f"{stem}.csv", columns)]


@paper_item("fig12", "Fig. 12: in-plane, initial-speed mode envelopes with a free end (m = 0)")
def fig12(out: Path) -> list[Path]:
    """The four behaviours with m = 0: mode 1 secular, 2 resonant, 3 exponential, 5 bounded."""
    return _envelope_figure(
        out,
        "fig12",
        "In-plane Z envelopes, initial speed, m = 0",
        [(0.0, "in_plane", "initial_speed", mode) for mode in (1, 2, 3, 5)],
    )


@paper_item("fig13", "Fig. 13: out-of-plane modes 2 and 3 with m = 3 kg (initial speed)")
def fig13(out: Path) -> list[Path]:
    """Out-of-plane E envelopes of modes 2 and 3 for m = 3 kg."""
    return _envelope_figure(
        out,
        "fig13",
        "Out-of-plane E envelopes, initial speed, m = 3 kg",
        [(3.0, "out_of_plane", "initial_speed", mode) for mode in (2, 3)],
    )


@paper_item("fig14", "Fig. 14: mode 2, in-plane for m = 5 kg and out-of-plane for m = 10 kg")
def fig14(out: Path) -> list[Path]:
    """Mode-2 envelopes: in-plane with m = 5 kg, out-of-plane with m = 10 kg (initial speed)."""
    return _envelope_figure(
        out,
        "fig14",
        "Mode 2 envelopes, initial speed",
        [(5.0, "in_plane", "initial_speed", 2), (10.0, "out_of_plane", "initial_speed", 2)],
    )


@paper_item("stability_map", "Stability map: verdict of every mode over the m × θ_M grid")
def stability_map(out: Path) -> list[Path]:
    """Verdicts (worse of the two fundamental solutions) per direction and mode on m × θ_M."""
    from matplotlib.colors import ListedColormap

    from .stability import DIRECTIONS, VERDICTS, stability_table

    grid = _stability_grid()
    masses, thetas = STABILITY_MASSES_KG, STABILITY_THETA_M_DEG
    fig, axes = new_figure(2, 6, sharex=True, sharey=True, figsize=(13.0, 5.0))
    cmap = ListedColormap(["#4daf4a", "#ffcc33", "#e41a1c", "#999999"])
    for d, direction in enumerate(DIRECTIONS):
        for mode in range(1, 7):
            worst = np.array(
                [
                    [VERDICTS.index(grid[(m, t)].verdict(direction, mode=mode)) for t in thetas]
                    for m in masses
                ]
            )
            ax = axes[d, mode - 1]
            ax.imshow(
                worst,
                cmap=cmap,
                vmin=-0.5,
                vmax=3.5,
                aspect="auto",
                origin="lower",
                extent=(thetas[0] - 0.5, thetas[-1] + 0.5, -0.5, len(masses) - 0.5),
            )
            ax.set_yticks(range(len(masses)), [f"{m:g}" for m in masses])
            ax.set_title(f"{direction.replace('_', '-')}, mode {mode}", fontsize=8)
        axes[d, 0].set_ylabel("m (kg)")
    for ax in axes[-1]:
        ax.set_xlabel("θ_M (deg)")
    fig.suptitle(
        "Verdicts over 100 orbits: green bounded, yellow secular, red unbounded, "
        "grey invalid (slack)"
    )
    header, rows = stability_table([grid[(m, t)] for m in masses for t in thetas])
    return [
        save_figure(fig, out / "stability_map.png"),
        *write_table(out / "stability_map", header, rows),
    ]


PAPER_UNSTABLE_MODES = {
    0.0: {("in_plane", 2), ("in_plane", 3), ("in_plane", 4)},
    3.0: {("out_of_plane", 2), ("out_of_plane", 3)},
    5.0: {("in_plane", 2)},
    10.0: {("out_of_plane", 2)},
    15.0: set(),
}
"""Modes 2–6 that the paper's "Numerical Results" report as growing, per end mass (kg)."""


def _unstable_modes(grid: dict, m: float) -> dict[tuple[str, int], list[float]]:
    """Modes ≥ 2 with an unbounded envelope (either solution), and the θ_M where they are."""
    from .stability import DIRECTIONS

    found: dict[tuple[str, int], list[float]] = {}
    for theta in STABILITY_THETA_M_DEG:
        run = grid[(m, theta)]
        for direction in DIRECTIONS:
            for mode in range(2, run.n_modes + 1):
                if run.verdict(direction, mode=mode) == "unbounded":
                    found.setdefault((direction, mode), []).append(theta)
    return found


def _describe(modes) -> str:
    return ", ".join(f"{d.replace('_', '-')} {k}" for d, k in sorted(modes)) or "none"


def _growth(grid: dict, m: float, direction: str, mode: int) -> np.ndarray:
    """Largest growth rate of the two solutions (e-folds/orbit) at each θ_M of the sweep."""
    return np.array([grid[(m, t)].growth(direction, mode=mode) for t in STABILITY_THETA_M_DEG])


def _orbits_to_grow(envelope: np.ndarray, factor: float) -> int | None:
    above = np.flatnonzero(envelope >= factor * envelope[0])
    return int(above[0]) + 1 if above.size else None


@paper_item("claims", "claims.md: the paper's stability statements against this computation")
def claims(out: Path) -> list[Path]:
    """Each stability statement of the paper's numerical results next to what the sweep finds."""
    from .stability import DIRECTIONS, SOLUTIONS

    grid = _stability_grid()
    thetas = STABILITY_THETA_M_DEG
    rows: list[tuple[str, str, str]] = []

    def judge(paper: set, ours: set) -> str:
        return "agrees" if paper == ours else "partly" if paper & ours else "differs"

    first = [grid[(0.0, t)].verdict("in_plane", "initial_speed", mode=1) for t in thetas]
    first_deviation = {
        grid[(0.0, t)].verdict("in_plane", "initial_deviation", mode=1) for t in thetas
    }
    rows.append(
        (
            "m = 0: in-plane mode 1 (a perturbation of the rigid libration) grows steadily "
            "at every θ_M",
            f"in-plane mode 1, initial speed: {', '.join(sorted(set(first)))} at all "
            f"θ_M = 51–61°; the initial-deviation solution stays "
            f"{', '.join(sorted(first_deviation))} (a cut "
            "at θ = 0 leaves the libration energy unchanged to first order)",
            "agrees" if set(first) == {"secular"} else "differs",
        )
    )
    g2 = _growth(grid, 0.0, "in_plane", 2)
    unstable2 = [t for t in thetas if grid[(0.0, t)].verdict("in_plane", mode=2) == "unbounded"]
    rows.append(
        (
            "m = 0: in-plane mode 2 grows moderately at intermediate θ_M, most near 55° "
            "(a resonance), less beyond",
            f"unbounded at θ_M = {', '.join(f'{t:g}' for t in unstable2) or 'none'}°; largest "
            f"growth {g2.max():.3f} e-folds/orbit at {thetas[int(np.argmax(g2))]:g}°",
            "agrees"
            if unstable2
            and abs(thetas[int(np.argmax(g2))] - 55.0) <= 1.0
            and 51.0 not in unstable2
            and 61.0 not in unstable2
            else "partly",
        )
    )
    g3, g4 = _growth(grid, 0.0, "in_plane", 3), _growth(grid, 0.0, "in_plane", 4)
    all34 = all(
        grid[(0.0, t)].verdict("in_plane", mode=k) == "unbounded" for t in thetas for k in (3, 4)
    )
    rising = bool(np.all(np.diff(g3) > 0))
    rows.append(
        (
            "m = 0: in-plane modes 3 and 4 grow exponentially at every θ_M, faster as θ_M "
            "rises; mode 4 less than mode 3",
            f"both unbounded at every θ_M: {all34}; mode-3 growth {g3[0]:.3f} → {g3[-1]:.3f} "
            f"e-folds/orbit from 51° to 61° (rising throughout: {rising}); mode 4 slower at "
            f"{int(np.sum(g4 < g3))} of {len(thetas)} θ_M",
            "agrees" if all34 and rising and np.all(g4 < g3) else "partly",
        )
    )
    for m in STABILITY_MASSES_KG:
        ours = _unstable_modes(grid, m)
        paper = PAPER_UNSTABLE_MODES[m]
        where = "; ".join(
            f"{d.replace('_', '-')} {k} at {', '.join(f'{t:g}' for t in ts)}°"
            for (d, k), ts in sorted(ours.items())
        )
        rows.append(
            (
                f"m = {m:g} kg: the modes 2–6 that grow are: {_describe(paper)}",
                f"unbounded modes 2–6: {_describe(set(ours))}" + (f" ({where})" if where else ""),
                judge(paper, set(ours)),
            )
        )
    fastest = max(
        ((k, t) for k in range(2, 7) for t in thetas),
        key=lambda kt: _growth(grid, 0.0, "in_plane", kt[0])[thetas.index(kt[1])],
    )
    env = grid[(0.0, fastest[1])].envelope("in_plane", "initial_speed", fastest[0])
    rows.append(
        (
            "m = 0: the fastest-growing mode needs about four orbits to develop (the "
            "injection needs about 1.5)",
            f"fastest: in-plane mode {fastest[0]} at θ_M = {fastest[1]:g}°, "
            f"{_growth(grid, 0.0, 'in_plane', fastest[0])[thetas.index(fastest[1])]:.2f} "
            f"e-folds/orbit; ×10 after {_orbits_to_grow(env, 10.0)} orbits, ×100 after "
            f"{_orbits_to_grow(env, 100.0)}",
            "agrees" if (_orbits_to_grow(env, 10.0) or 99) >= 2 else "differs",
        )
    )
    same = [
        grid[key].verdict(d, SOLUTIONS[0], mode=k) == grid[key].verdict(d, SOLUTIONS[1], mode=k)
        for key in grid
        for d in DIRECTIONS
        for k in range(1, 7)
    ]
    rows.append(
        (
            "Initial speed and initial deviation give the same picture",
            f"the verdicts of the {SOLUTIONS[0].replace('_', ' ')} and "
            f"{SOLUTIONS[1].replace('_', ' ')} solutions coincide in "
            f"{100.0 * np.mean(same):.0f} % of the {len(same)} (case, direction, mode) "
            "entries",
            "agrees" if np.mean(same) > 0.9 else "partly",
        )
    )
    lines = [
        "# The paper's stability claims against this computation",
        "",
        f"Sweep: SEDSAT, m ∈ {{{', '.join(f'{m:g}' for m in STABILITY_MASSES_KG)}}} kg, "
        f"θ_M = 51…61°, δ = 0, {STABILITY_ORBITS} orbits, 6 modes, both directions and "
        "solutions. Verdicts as defined in `tether_num.stability.verdict`. Mode 1 is left out "
        "of the per-mass lists (it is the libration's own perturbation).",
        "",
        "| paper | this computation | |",
        "|---|---|---|",
    ]
    lines += [f"| {a} | {b} | {c} |" for a, b, c in rows]
    path = out / "claims.md"
    path.write_text("\n".join(lines) + "\n")
    return [path]


# --- lifetime and the optimum cuts (Figs. 4–8) ---------------------------------------------------

LIFETIME_MASSES_KG = tuple(float(m) for m in range(41))
"""End masses of the optimisation sweep (Figs. 4, 5), kg."""

TENSION_LIMIT_MASSES_KG = tuple(float(m) for m in range(0, 41, 5))
"""End masses at which Fig. 5 shows the tension limit, kg."""

SCAN_MASSES_KG = (0.0, 1.0, 3.0, 5.0, 10.0, 15.0, 32.0)
"""End masses of the ν_c scans (Figs. 6–8), kg."""

SCAN_THETA_M_DEG, SCAN_DELTA_DEG, SCAN_POINTS = 60.0, 2.0, 2000


@lru_cache(maxsize=1)
def _optima() -> tuple:
    """Optimum cuts for every m of LIFETIME_MASSES_KG (two orbits), on all cores; computed once."""
    from concurrent.futures import ProcessPoolExecutor

    from .optimize import sweep

    with ProcessPoolExecutor() as pool:
        return tuple(sweep(LIFETIME_MASSES_KG, executor=pool, progress=False))


@lru_cache(maxsize=1)
def _scans() -> tuple:
    """(ν_c grid, one-cut orbit, scans per m) at θ_M = 60°, δ = 2° over two orbits."""
    from .injection import one_cut
    from .optimize import scan_masses

    nu_c = np.linspace(0.0, 720.0, SCAN_POINTS + 1)[1:]
    return (
        nu_c,
        one_cut(SEDSAT, SCAN_THETA_M_DEG, SCAN_DELTA_DEG),
        tuple(scan_masses(SCAN_MASSES_KG, nu_c, SCAN_THETA_M_DEG, SCAN_DELTA_DEG)),
    )


@paper_item("fig4", "Fig. 4: maximum lifetime over the cuts and the ideal maximum vs end mass")
def fig4(out: Path) -> list[Path]:
    """Optimum and ideal lifetimes (with the one-cut baseline) and apsidal heights vs m."""
    optima = _optima()
    m = np.array([o.system.end_mass_kg for o in optima])
    columns = {
        "m_kg": m,
        "lifetime_days": [o.lifetime_days for o in optima],
        "ideal_lifetime_days": [float(o.ideal.lifetime_days) for o in optima],
        "one_cut_lifetime_days": [float(o.one_cut.lifetime_days) for o in optima],
        "h_ps_km": [float(o.second.h_ps_km) for o in optima],
        "h_as_km": [float(o.second.h_as_km) for o in optima],
        "ideal_h_ps_km": [float(o.ideal.orbit.h_p_km) for o in optima],
        "ideal_h_as_km": [float(o.ideal.orbit.h_a_km) for o in optima],
    }
    fig, (ax1, ax2) = new_figure(2, 1, sharex=True, figsize=(7.0, 7.0))
    ax1.plot(m, columns["lifetime_days"], label="maximum over (θ_M, δ, ν_c)")
    ax1.plot(m, columns["ideal_lifetime_days"], "--", label="ideal cuts")
    ax1.plot(m, columns["one_cut_lifetime_days"], ":", label="one cut (same θ_M, δ)")
    ax1.set_ylabel("lifetime (days)")
    ax1.legend()
    for key, style, text in (
        ("h_as_km", "-", "apogee"),
        ("h_ps_km", "-", "perigee"),
        ("ideal_h_as_km", "--", "ideal apogee"),
        ("ideal_h_ps_km", "--", "ideal perigee"),
    ):
        ax2.plot(m, columns[key], style, label=text)
    ax2.set_ylabel("height of the final orbit (km)")
    ax2.set_xlabel("end mass m (kg)")
    ax2.legend(ncols=2)
    ax1.set_title("Longest satellite life after two cuts (SEDSAT, second cut within two orbits)")
    return [save_figure(fig, out / "fig4.png"), write_csv(out / "fig4.csv", columns)]


@paper_item("fig5", "Fig. 5: cut parameters (θ_M, δ, ν_c) of maximum lifetime vs end mass")
def fig5(out: Path) -> list[Path]:
    """Optimum θ_M (with the tension limit), δ and ν_c vs m."""
    from .tension import tension_limit

    optima = _optima()
    m = np.array([o.system.end_mass_kg for o in optima])
    columns = {
        "m_kg": m,
        "theta_m_deg": [o.theta_m_deg for o in optima],
        "delta_deg": [o.delta_deg for o in optima],
        "nu_c_deg": [o.nu_c_deg for o in optima],
        "apogee_passage": [o.apogee_passage for o in optima],
    }
    by_mass = {o.system.end_mass_kg: o for o in optima}
    limits = [
        tension_limit(SEDSAT.replace(end_mass_kg=mk), by_mass[mk].delta_deg, 720.0)
        for mk in TENSION_LIMIT_MASSES_KG
    ]
    fig, axes = new_figure(3, 1, sharex=True, figsize=(7.0, 8.0))
    axes[0].plot(m, columns["theta_m_deg"], label="optimum")
    axes[0].plot(
        TENSION_LIMIT_MASSES_KG,
        [x.theta_m_deg for x in limits],
        "o--",
        label="tension limit (two orbits)",
    )
    axes[0].set_ylabel("θ_M (deg)")
    axes[0].legend()
    axes[1].plot(m, columns["delta_deg"])
    axes[1].set_ylabel("δ (deg)")
    axes[2].plot(m, columns["nu_c_deg"])
    axes[2].axhline(540.0, color="0.6", ls="--", lw=0.8)
    axes[2].set_ylabel("ν_c (deg; second apogee dashed)")
    axes[2].set_xlabel("end mass m (kg)")
    axes[0].set_title("Cut parameters of the longest life")
    limit_csv = write_csv(
        out / "fig5_tension_limit.csv",
        {
            "m_kg": TENSION_LIMIT_MASSES_KG,
            "delta_deg": [x.delta_deg for x in limits],
            "theta_m_limit_deg": [x.theta_m_deg for x in limits],
        },
    )
    return [save_figure(fig, out / "fig5.png"), write_csv(out / "fig5.csv", columns), limit_csv]


def _scan_figure(
    out: Path, stem: str, title: str, ylabel: str, column: str, values, one_cut_value: float
) -> list[Path]:
    """One curve per m against ν_c, with the one-cut value as a reference line."""
    nu_c, _, scans = _scans()
    fig, ax = new_figure(figsize=(8.0, 4.8))
    columns = {"nu_c_deg": nu_c}
    for mk, scan in zip(SCAN_MASSES_KG, scans):
        columns[f"{column}_m{mk:g}"] = values(scan)
        ax.plot(nu_c, columns[f"{column}_m{mk:g}"], lw=1.0, label=f"m = {mk:g} kg")
    columns[f"one_cut_{column}"] = np.full(nu_c.size, one_cut_value)
    ax.axhline(one_cut_value, color="k", ls="--", lw=1.0, label="one cut")
    for apogee in (180.0, 540.0):
        ax.axvline(apogee, color="0.6", ls=":", lw=0.8)
    ax.set_xlabel("true anomaly ν_c of the second cut (deg; apogees dotted)")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.legend(ncols=4, fontsize=8, loc="best")
    return [save_figure(fig, out / f"{stem}.png"), write_csv(out / f"{stem}.csv", columns)]


@paper_item("fig6", "Fig. 6: apogee height of the final orbit vs ν_c (θ_M = 60°, δ = 2°)")
def fig6(out: Path) -> list[Path]:
    """h_as against ν_c for several m, with the one-cut apogee."""
    _, single, _ = _scans()
    return _scan_figure(
        out,
        "fig6",
        "Apogee after the second cut (θ_M = 60°, δ = 2°)",
        "apogee height h_as (km)",
        "h_as_km",
        lambda s: s.second.h_as_km,
        float(single.h_a_km),
    )


@paper_item("fig7", "Fig. 7: perigee height of the final orbit vs ν_c (θ_M = 60°, δ = 2°)")
def fig7(out: Path) -> list[Path]:
    """h_ps against ν_c for several m, with the one-cut perigee."""
    _, single, _ = _scans()
    return _scan_figure(
        out,
        "fig7",
        "Perigee after the second cut (θ_M = 60°, δ = 2°)",
        "perigee height h_ps (km)",
        "h_ps_km",
        lambda s: s.second.h_ps_km,
        float(single.h_p_km),
    )


@paper_item("fig8", "Fig. 8: satellite lifetime vs ν_c for several end masses (θ_M = 60°, δ = 2°)")
def fig8(out: Path) -> list[Path]:
    """King-Hele lifetime against ν_c for several m, with the one-cut lifetime."""
    from .lifetime import king_hele

    _, single, _ = _scans()
    return _scan_figure(
        out,
        "fig8",
        "Lifetime after the second cut (θ_M = 60°, δ = 2°)",
        "lifetime (days)",
        "lifetime_days",
        lambda s: s.lifetime.lifetime_days,
        float(king_hele(single, SEDSAT).lifetime_days),
    )


# --- tension and transverse eigenmodes (Figs. 9–11, Table 1) -------------------------------------

TENSION_MASSES_KG = (0.0, 1.0, 3.0, 5.0, 10.0, 15.0)
"""End masses of the tension profiles (Fig. 9), kg."""

EIGEN_MASSES_KG = tuple(np.linspace(0.0, 15.0, 151).tolist())
"""End masses of the eigenvalue curves (Fig. 10), kg."""

TABLE1_MASSES_KG = (0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 10.0, 15.0)
"""End masses of Table 1, kg."""

EIGENFUNCTION_MASSES_KG = (0.0, 1.0, 5.0, 15.0)
"""End masses of the eigenfunction panels (Fig. 11), kg."""


@paper_item(
    "fig9", "Fig. 9: tension distribution P(σ) along the 20 km tether (M = 32 kg) for several m"
)
def fig9(out: Path) -> list[Path]:
    """P(σ) for several end masses, sampled at the same fractions of the tether from B."""
    from .tension import tension_distribution

    fraction = np.linspace(0.0, 1.0, 201)
    columns: dict[str, np.ndarray] = {"distance_from_B_km": fraction * SEDSAT.length_km}
    fig, ax = new_figure()
    for m in TENSION_MASSES_KG:
        system = SEDSAT.replace(end_mass_kg=m)
        sigma = system.sigma_b + fraction
        columns[f"sigma_m{m:g}"] = sigma
        columns[f"P_m{m:g}"] = tension_distribution(system, sigma)
        ax.plot(sigma, columns[f"P_m{m:g}"], label=f"m = {m:g} kg")
    ax.set_xlabel("σ (units of L from the centre of mass G toward S)")
    ax.set_ylabel("P(σ) = ½(σ_eq² − σ²)")
    ax.set_title("Space-dependent tension (SEDSAT: L = 20 km, M = 32 kg, ρL = 6.6 kg)")
    ax.legend()
    return [save_figure(fig, out / "fig9.png"), write_csv(out / "fig9.csv", columns)]


@paper_item("fig10", "Fig. 10: the first six eigenvalues λ_1…λ_6 vs end mass m (0–15 kg)")
def fig10(out: Path) -> list[Path]:
    """λ_1…λ_6 against m by the spectral solver."""
    from .modes import eigenvalues

    lambdas = np.array(
        [eigenvalues(SEDSAT.replace(end_mass_kg=m), 6, "spectral").lambdas for m in EIGEN_MASSES_KG]
    )
    columns = {"m_kg": EIGEN_MASSES_KG, **{f"lambda_{i + 1}": lambdas[:, i] for i in range(6)}}
    fig, ax = new_figure()
    for i in range(6):
        ax.plot(EIGEN_MASSES_KG, lambdas[:, i], label=f"λ_{i + 1}")
    ax.set_xlabel("end mass m (kg)")
    ax.set_ylabel("eigenvalue λ")
    ax.set_title("Transverse eigenvalues (SEDSAT)")
    ax.legend(ncols=2)
    return [save_figure(fig, out / "fig10.png"), write_csv(out / "fig10.csv", columns)]


@paper_item("fig11", "Fig. 11: eigenfunctions Ψ_1…Ψ_6 (Ψ(σ_S) = 1) for several end masses")
def fig11(out: Path) -> list[Path]:
    """Ψ_1…Ψ_6 by the spectral solver, against the distance σ − σ_B from B."""
    from .modes import eigenfunctions

    fraction = np.linspace(0.0, 1.0, 201)
    columns: dict[str, np.ndarray] = {"sigma_minus_sigma_B": fraction}
    fig, axes = new_figure(2, 3, sharex=True, figsize=(10.0, 6.0))
    for m in EIGENFUNCTION_MASSES_KG:
        system = SEDSAT.replace(end_mass_kg=m)
        shapes = eigenfunctions(system, 6, "spectral", sigma=system.sigma_b + fraction)
        columns[f"sigma_m{m:g}"] = shapes.sigma
        for i, ax in enumerate(axes.flat):
            columns[f"psi{i + 1}_m{m:g}"] = shapes.psi[i]
            ax.plot(fraction, shapes.psi[i], lw=1.0, label=f"m = {m:g} kg")
    for i, ax in enumerate(axes.flat):
        ax.axhline(0.0, color="0.6", lw=0.6)
        ax.set_title(f"Ψ_{i + 1}", fontsize=9)
    for ax in axes[1]:
        ax.set_xlabel("σ − σ_B (B at 0, S at 1)")
    axes[0, 0].legend(fontsize=7)
    fig.suptitle("Transverse eigenfunctions, normalised Ψ(σ_S) = 1 (SEDSAT)")
    return [save_figure(fig, out / "fig11.png"), write_csv(out / "fig11.csv", columns)]


@paper_item("table1", "Table 1: eigenvalues λ_2…λ_6 for end masses m = 0–15 kg")
def table1(out: Path) -> list[Path]:
    """λ_2…λ_6 (λ_1 = 1) from the exact characteristic equation in Ferrers functions."""
    from .modes import eigenvalues

    rows = [
        (m, *eigenvalues(SEDSAT.replace(end_mass_kg=m), 6, "legendre").lambdas[1:])
        for m in TABLE1_MASSES_KG
    ]
    header = ("m_kg", *(f"lambda_{i}" for i in range(2, 7)))
    return write_table(out / "table1", header, rows)


@paper_item(
    "perturbation",
    "Table: perturbation series in GS/L (orders 0–8) against the exact "
    "eigenvalues, SEDSAT with a free end (m = 0)",
)
def perturbation_table(out: Path) -> list[Path]:
    """λ_1…λ_6 exact (Ferrers functions) and at order 3, with the relative error of every order."""
    from .modes import eigenvalues
    from .perturbation import EIGENVALUE_ORDERS, eigenvalue_series

    exact = eigenvalues(SEDSAT, 6, "legendre").lambdas
    series = [eigenvalue_series(SEDSAT.sigma_s, k) for k in EIGENVALUE_ORDERS]
    rows = [
        (i + 1, exact[i], float(series[3][i]), *(float(s[i] / exact[i] - 1.0) for s in series))
        for i in range(6)
    ]
    header = (
        "mode",
        "lambda_exact",
        "lambda_order3",
        *(f"rel_error_order{k}" for k in EIGENVALUE_ORDERS),
    )
    return write_table(out / "perturbation", header, rows)
