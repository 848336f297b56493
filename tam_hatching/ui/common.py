"""Drawing helpers the panels share."""

from __future__ import annotations

from typing import Any

import bpy

from ..core import pack


def _prop(layout: bpy.types.UILayout, data: Any, name: str, **kwargs: Any) -> None:
    """Draw a setting of data that may be absent (no active object, say)."""
    if data is not None:
        layout.prop(data, name, **kwargs)


def draw_cost(
    layout: bpy.types.UILayout, sizes: Any, tones: int, color: bool = False, file_bytes: int = 0
) -> None:
    """What a TAM of this shape takes on the GPU and, where known, in the .blend."""
    layout.label(text=f"GPU: {pack.memory_text(sizes, tones, color)}", icon="MEMORY")
    if file_bytes:
        layout.label(text=f"{file_bytes / 1e6:.1f} MB in the .blend", icon="FILE_BLEND")
