"""The Blender snippets of the tests, as files that ruff and mypy check.

A test runs one in a child Blender (helpers/blender.py run_bpy) after a prelude, in one namespace:
``run_bpy(SCENE_PRELUDE + snippet("pipeline/suzanne"), args=[...])``.  A snippet names what the prelude
and run_bpy define for it in an ``if TYPE_CHECKING:`` block (``from ..scene_prelude import add_plane``,
``from ..child import emit``): the checkers read it, and at run time the names are already there.
Python values reach a snippet as ``sys.argv[1:]`` (run_bpy's args), never pasted into its text.
A file named ``*prelude.py`` runs before others, which import from it: ruff leaves its unused imports.
"""

from __future__ import annotations

from pathlib import Path

FOLDER = Path(__file__).parent


def snippet(name: str) -> str:
    """The text of helpers/snippets/NAME.py (NAME as "pipeline/suzanne"), a newline before it."""
    return "\n" + (FOLDER / f"{name}.py").read_text(encoding="utf-8")
