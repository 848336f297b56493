"""Blender snippet of tests/authoring/test_scripting.py (test_scripting_contract_as_installed_extension()),
run after scripting/installed_prelude, scripting/contract.
"""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..child import bpy, emit
    from .installed_prelude import (
        tam_assets,
    )

bpy.ops.tam.add_builtin(builtin="hatch", tones=4, resolution=16, levels=1)
res2 = {"files": sorted(str(p) for p in tam_assets.cache_dir().glob("*.tam"))}
emit(res2)
