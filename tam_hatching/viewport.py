"""Rendered-mode viewport of the TAM Hatching engine (placeholder until implemented)."""

from __future__ import annotations

from typing import Any


def view_update(engine: Any, context: Any, depsgraph: Any) -> None:
    pass


def view_draw(engine: Any, context: Any, depsgraph: Any) -> None:
    pass
