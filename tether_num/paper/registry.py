"""The registry of the paper's items and the run that writes them.

An item is a function ``item(out: Path) -> list[Path]`` that computes its data with the library
and writes its files into the folder ``out`` (PNG for a figure, with the plotted data as CSV; CSV
and Markdown for a table). :func:`paper_item` registers one in :data:`REGISTRY`;
:func:`reproduce` runs every registered item, or a chosen few.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from tqdm import tqdm

from ..errors import ParameterError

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
