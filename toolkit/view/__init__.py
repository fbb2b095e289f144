"""Self-contained HTML pages of plans, simulations, crowds and evaluations, and the pictures' colours.

``document`` turns the stages' results into a plain view document (its format is in that module's
docstring); ``page`` renders one document to a single HTML file with the viewer inlined (nothing is
fetched; it opens from ``file://``); ``roles`` decides what each clip of a plan does and its colour,
for the pages and the matplotlib pictures alike; ``plots`` draws those pictures.

    from toolkit.view import simulation_document, write_page
    write_page("run.html", simulation_document(tables, level, path.points, path.flags, path.corridor,
                                               plan, sim, "soldier on courtyard"))

An evaluation links its worst scenarios: ``evaluate_document([scenario(name, figures, doc), ...], title)``.
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from .document import (
        Scenario,
        crowd_document,
        evaluate_document,
        level_document,
        plan_document,
        scenario,
        simulation_document,
    )
    from .page import render_page, write_page
    from .palette import COLOURS, Role
    from .roles import role

# Loaded on first use, so that the graph command can read the palette without the planner's imports.
_WHERE = {"Scenario": "document", "crowd_document": "document", "evaluate_document": "document",
          "level_document": "document", "plan_document": "document", "scenario": "document",
          "simulation_document": "document", "render_page": "page", "write_page": "page", "COLOURS": "palette",
          "Role": "palette", "role": "roles"}


def __getattr__(name: str) -> Any:
    if name in _WHERE:
        return getattr(import_module(f".{_WHERE[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = ["COLOURS", "Role", "Scenario", "crowd_document", "evaluate_document", "level_document",
           "plan_document", "render_page", "role", "scenario", "simulation_document", "write_page"]
