"""Blender snippet of tests/install/test_extension.py (test_package_imports_without_bpy())."""

import importlib
import pkgutil
import sys
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..child import emit

sys.modules["bpy"] = None  # any `import bpy` now raises ImportError
import tam_hatching  # noqa: E402  (after the bpy block above)
import tam_hatching.core  # noqa: E402

names = [m.name for m in pkgutil.walk_packages(tam_hatching.core.__path__, "tam_hatching.core.")]
for name in names:
    importlib.import_module(name)
emit({"file": tam_hatching.__file__, "core_modules": names})
