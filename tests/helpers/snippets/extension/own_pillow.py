"""Blender snippet of tests/install/test_extension.py
(test_this_platforms_zip_installs_and_imports_its_own_pillow()), run after extension/leak_probe.

argv: the installed extension's module name.  Emits where Pillow came from and a PNG it wrote and read.
"""

import importlib.metadata
import io
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..child import emit
    from .leak_probe import check_lists, enable, snapshot, sys

module = sys.argv[1]
mod = enable(module)
report = {
    "file": mod.__file__,
    "class_count": check_lists(module, True),
    "classes": snapshot(module)["classes"],
}
from PIL import Image  # noqa: E402  (after enable, as it ran)

png = io.BytesIO()
Image.new("L", (3, 2), 77).save(png, format="PNG")
back = Image.open(io.BytesIO(png.getvalue()))
emit(
    {
        **report,
        "pil": sys.modules["PIL"].__file__,
        "version": importlib.metadata.version("pillow"),
        "png": [back.size, back.mode, back.getpixel((2, 1))],
    }
)
