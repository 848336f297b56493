"""The TAM Hatching render engine (``TAM_HATCHING``): F12, animations and command-line renders draw through
render/pipeline.py; the viewport's Rendered mode through render/rendered_viewport.py.
"""

from __future__ import annotations

import math
from typing import Any

import bpy
import numpy as np

from . import color_management, pipeline
from . import rendered_viewport as viewport
from .pipeline import NoCameraError, display_to_linear, output_size, render_frame

ENGINE_ID = "TAM_HATCHING"
_REPORTED: set[str] = set()


class TAM_RenderEngine(bpy.types.RenderEngine):
    bl_idname = ENGINE_ID
    bl_label = "TAM Hatching"
    bl_use_gpu_context = True
    bl_use_preview = False
    bl_use_postprocess = True

    def render(self, depsgraph: Any) -> None:
        scene = depsgraph.scene
        width, height = output_size(scene)
        self.update_stats("", "TAM Hatching: drawing")
        try:
            frame = render_frame(depsgraph, width, height, camera=self.camera_override or scene.camera)
        except NoCameraError as e:
            self.report({"ERROR"}, str(e))
            raise
        for note in frame.notes:
            if note not in _REPORTED:  # once per process, not once per frame of an animation
                _REPORTED.add(note)
                self.report({"WARNING"}, f"TAM Hatching: {note}")
        halfs = int(depsgraph.scene_eval.tam_hatching.supersample) == 1
        rgba = display_to_linear(frame.pixels, halfs=halfs, curve=frame.curve)
        r = scene.render
        x0, y0, x1, y1 = 0, 0, width, height
        if r.use_border:
            x0, x1 = int(r.border_min_x * width), math.ceil(r.border_max_x * width)
            y0, y1 = int(r.border_min_y * height), math.ceil(r.border_max_y * height)
            x1, y1 = max(x1, x0 + 1), max(y1, y0 + 1)
        result = self.begin_result(x0, y0, x1 - x0, y1 - y0)
        # foreach_set copies in one go (assigning `rect` walks a Python sequence: 40x slower).
        result.layers[0].passes["Combined"].rect.foreach_set(np.ascontiguousarray(rgba[y0:y1, x0:x1]).ravel())
        self.end_result(result)

    # Viewport (Rendered shading) lives in rendered_viewport.py.
    def view_update(self, context: Any, depsgraph: Any) -> None:
        viewport.view_update(self, context, depsgraph)

    def view_draw(self, context: Any, depsgraph: Any) -> None:
        viewport.view_draw(self, context, depsgraph)


@bpy.app.handlers.persistent
def on_depsgraph_update(scene: Any, _depsgraph: Any = None) -> None:
    """Measure a hatched scene's view transform when it changes, here on the main thread, so that F12
    (whose render thread should not create data) and the viewport find it cached.
    """
    if scene.render.engine == ENGINE_ID and color_management.cached_curve(scene) is None:
        color_management.curve_for(scene)


@bpy.app.handlers.persistent
def on_save_pre(*_args: Any) -> None:
    """Save the default TAM of hatched scenes into the file, so a farm node never has to generate it."""
    pipeline.store_default_tams(ENGINE_ID)


# Built-in panels that should show under this engine (camera, light, object and output settings).
COMPAT_PANELS = (
    "DATA_PT_camera",
    "DATA_PT_camera_display",
    "DATA_PT_lens",
    "DATA_PT_context_light",
    "DATA_PT_light",
    "DATA_PT_EEVEE_light",
    "DATA_PT_spot",
    "DATA_PT_context_mesh",
    "DATA_PT_uv_texture",
    "DATA_PT_normals",
    "RENDER_PT_color_management",
    "RENDER_PT_format",
    "RENDER_PT_frame_range",
    "RENDER_PT_film",
)


def add_compat_panels() -> None:
    for name in COMPAT_PANELS:
        panel = getattr(bpy.types, name, None)
        if panel is not None and hasattr(panel, "COMPAT_ENGINES"):
            panel.COMPAT_ENGINES.add(ENGINE_ID)


def remove_compat_panels() -> None:
    for name in COMPAT_PANELS:
        panel = getattr(bpy.types, name, None)
        if panel is not None and hasattr(panel, "COMPAT_ENGINES"):
            panel.COMPAT_ENGINES.discard(ENGINE_ID)
