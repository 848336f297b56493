"""What helpers/blender.py run_bpy defines in the child before every snippet, for ruff and mypy only:
snippets import these names under ``if TYPE_CHECKING:``; this file never runs in Blender.
"""

from typing import Any

import bpy

__all__ = ["bpy", "emit"]


def emit(value: Any) -> None:
    """Send a JSON-serialisable value back to the test (``run.result``)."""
