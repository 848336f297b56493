"""What the snippet run before form/torus_view_prelude and form/principal_directions_prelude defines (each
test's own start: its argv read, setup_render, load_tam), for ruff and mypy only: those preludes import
these names under ``if TYPE_CHECKING:``; this file never runs in Blender.
"""

from typing import Any

tam: Any  # the TAM data-block add_torus() gives the torus
res: int  # the image size in px, which principal_directions() casts its rays over
