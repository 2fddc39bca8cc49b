"""``claims.md``: the stability statements of the paper's numerical results, each next to what the
sweep of :mod:`tether_num.paper.stability` finds, with a verdict (agrees, partly, differs).

The statements are about SEDSAT; the sweep sets the end mass itself, so a base system that differs
from SEDSAT in anything else gets a note that the statements do not apply directly.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .._io import write_text
from ..system import SEDSAT, TetherSystem
from .registry import paper_item, system_label
from .stability import (
    STABILITY_MASSES_KG,
    STABILITY_ORBITS,
    STABILITY_THETA_M_DEG,
    _printed_stability_grid,
    _stability_grid,
)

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


PERSISTENT_SHARE = 0.5
"""A mode is *persistently* unstable at an end mass if it is unbounded at more than this share of
the sweep's θ_M (a resonance confined to one or two amplitudes is not)."""


def _persistent(found: dict[tuple[str, int], list[float]]) -> set[tuple[str, int]]:
    """The modes of :func:`_unstable_modes` that are unbounded at most amplitudes of the sweep."""
    least = PERSISTENT_SHARE * len(STABILITY_THETA_M_DEG)
    return {mode for mode, thetas in found.items() if len(thetas) > least}


def judge(paper: set, ours: set) -> str:
    """ "agrees" if the sets are equal, "partly" if they overlap, "differs" otherwise."""
    return "agrees" if paper == ours else "partly" if paper & ours else "differs"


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
    lines += [""] + (
        _printed_table_sections(system)
        if system.replace(end_mass_kg=SEDSAT.end_mass_kg) == SEDSAT
        else [
            "## The paper's printed Table 1",
            "",
            "Not evaluated: the printed eigenvalues belong to SEDSAT, not to this base system.",
        ]
    )
    path = out / "claims.md"
    write_text(path, "\n".join(lines) + "\n")
    return [path]


def _printed_table_sections(system: TetherSystem) -> list[str]:
    """claims.md's sections on Table 1: the printed eigenvalues against the model's, what explains
    the rows with an end mass, and the stability statements re-run with the printed eigenvalues."""
    from ..reference import end_mass_law, is_truncated, table1_comparison, table1_hypotheses

    comparison = table1_comparison(system)
    rel = comparison.relative_difference
    free = comparison.masses_kg.index(0.0)
    loaded = [i for i, m in enumerate(comparison.masses_kg) if m > 0]
    truncated = all(
        is_truncated(v, p) for v, p in zip(comparison.model[free], comparison.printed[free])
    )
    law = end_mass_law(system)
    outliers = [r for r in law.rows() if not r["fitted"]]
    hypotheses = {h.name: h for h in table1_hypotheses(system)}
    fitted_rows = [r for r in law.rows() if r["fitted"]]
    best_change = min(
        (h for h in hypotheses.values() if not h.parameters and h.name != "model"),
        key=lambda h: h.max_misfit(),
    )
    lines = [
        "## The paper's printed Table 1",
        "",
        "| statement | this computation | |",
        "|---|---|---|",
        (
            "| Table 1, m = 0: λ_2…λ_6 = "
            f"{', '.join(f'{v:g}' for v in comparison.printed[free])} | model "
            f"{', '.join(f'{v:.4f}' for v in comparison.model[free])}; every model value lies "
            f"within one unit of the last printed digit above the printed one (the digits are "
            f"cut, not rounded): {truncated} | {'agrees' if truncated else 'differs'} |"
        ),
        (
            "| Table 1, rows with an end mass (m = "
            f"{', '.join(f'{comparison.masses_kg[i]:g}' for i in loaded)} kg) | the printed "
            f"values exceed the model's by {100 * -rel[loaded].max():.1f}–"
            f"{100 * -rel[loaded].min():.1f} %; each row is the model at an effective end mass "
            f"m_eff = {law.slope:.4f} m + {law.offset_kg:.3f} kg (residual ≤ "
            f"{max(abs(r['residual_kg']) for r in fitted_rows):.3f} kg over the fitted rows)"
            + "".join(
                f", except m = {r['m_kg']:g} kg, which is the model at m_eff = "
                f"{r['m_eff_kg']:.2f} kg, i.e. the law's m = {r['implied_m_kg']:.2f} kg"
                for r in outliers
            )
            + f"; no change of the model's equations tried fits (best: "
            f"{best_change.description}, misfit {100 * best_change.max_misfit():.0f} %) | "
            "differs |"
        ),
        "",
        "The analysis is `tether_num.reference` (see docs/table1.md in the repository).",
        "",
    ]
    return lines + _printed_stability_section(system)


def _printed_stability_section(system: TetherSystem) -> list[str]:
    """Per end mass: the modes the paper reports growing, against the sweep with the model's and
    with the printed eigenvalues (persistent instabilities, then every unbounded mode)."""
    model, printed = _stability_grid(system), _printed_stability_grid(system)
    lines = [
        "## The stability statements with the paper's printed eigenvalues",
        "",
        "The same sweep run twice: with the model's λ_2…λ_6 and with the printed ones (λ_1 = 1). "
        f"*Persistent*: unbounded at more than {PERSISTENT_SHARE:.0%} of the "
        f"{len(STABILITY_THETA_M_DEG)} θ_M.",
        "",
        "| m (kg) | the paper reports growing | model λ: persistent | printed λ: persistent "
        "| model λ: all unbounded | printed λ: all unbounded |",
        "|---|---|---|---|---|---|",
    ]
    score: dict[str, list[str]] = {"model": [], "printed": []}
    for m in STABILITY_MASSES_KG:
        paper = PAPER_UNSTABLE_MODES[m]
        found = {"model": _unstable_modes(model, m), "printed": _unstable_modes(printed, m)}
        persistent = {k: _persistent(v) for k, v in found.items()}
        for k in score:
            score[k].append(judge(paper, persistent[k]))
        lines.append(
            f"| {m:g} | {_describe(paper)} | {_describe(persistent['model'])} "
            f"({score['model'][-1]}) | {_describe(persistent['printed'])} "
            f"({score['printed'][-1]}) | {_describe(set(found['model']))} | "
            f"{_describe(set(found['printed']))} |"
        )
    counts = {k: {w: v.count(w) for w in ("agrees", "partly", "differs")} for k, v in score.items()}
    changed = [
        f"{m:g} kg ({a} → {b})"
        for m, a, b in zip(STABILITY_MASSES_KG, score["model"], score["printed"])
        if a != b
    ]
    lines += [
        "",
        "Against the paper's lists, the persistent instabilities agree / partly agree / differ "
        f"at {counts['model']['agrees']} / {counts['model']['partly']} / "
        f"{counts['model']['differs']} masses with the model's eigenvalues and "
        f"{counts['printed']['agrees']} / {counts['printed']['partly']} / "
        f"{counts['printed']['differs']} with the printed ones"
        + (
            f"; the printed eigenvalues change the verdict at {', '.join(changed)}."
            if changed
            else "; the printed eigenvalues change no verdict."
        ),
    ]
    return lines
