"""``claims.md``: the stability statements of the paper's numerical results, each next to what the
sweep of :mod:`tether_num.paper.stability` finds, with a verdict (agrees, partly, differs).

The statements are about SEDSAT; the sweep sets the end mass itself, so a base system that differs
from SEDSAT in anything else gets a note that the statements do not apply directly.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..system import SEDSAT, TetherSystem
from .registry import paper_item, system_label
from .stability import STABILITY_MASSES_KG, STABILITY_ORBITS, STABILITY_THETA_M_DEG, _stability_grid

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
    from ..stability import DIRECTIONS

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
def claims(out: Path, system: TetherSystem) -> list[Path]:
    """Each stability statement of the paper's numerical results next to what the sweep finds."""
    from ..stability import DIRECTIONS, SOLUTIONS

    grid = _stability_grid(system)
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
    lines = ["# The paper's stability claims against this computation", ""]
    if system.replace(end_mass_kg=SEDSAT.end_mass_kg) != SEDSAT:
        lines += [
            "**The base system differs from the paper's SEDSAT: the paper's statements do not "
            "apply directly.**",
            "",
        ]
    lines += [
        f"Sweep: {system_label(system)}, "
        f"m ∈ {{{', '.join(f'{m:g}' for m in STABILITY_MASSES_KG)}}} kg, "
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
