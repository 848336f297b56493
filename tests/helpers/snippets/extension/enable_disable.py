"""Blender snippet of tests/install/test_extension.py
(test_installed_extension_enables_and_disables_cleanly()), run after extension/leak_probe.

argv: the installed extension's module name.  Emits cycle()'s report with the Pillow wheel's files.
"""

import pathlib
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..child import bpy, emit
    from .leak_probe import cycle, disable, enable, sys

module = sys.argv[1]
local = pathlib.Path(bpy.utils.user_resource("EXTENSIONS", path=".local"))


def wheel_files():
    return sorted(str(p.relative_to(local)) for p in local.glob("lib/python*/site-packages/PIL/__init__.py"))


report = cycle(module, 3)
enable(module)
report["wheels_enabled"] = wheel_files()
disable(module)
report["wheels_disabled"] = wheel_files()
emit(report)
