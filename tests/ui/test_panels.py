"""Every setting the panels draw exists on the add-on's property groups (a typo would show as an error)."""

from __future__ import annotations

import re

import pytest

from helpers.blender import REPO_ROOT

pytestmark = pytest.mark.blender


def test_panel_settings_exist(bpy_run):
    source = "\n".join(p.read_text() for p in sorted((REPO_ROOT / "tam_hatching" / "ui").glob("*.py")))
    names = set(re.findall(r'_prop\([^"\n]*"([a-z_0-9]+)"', source))
    for group in re.findall(r"for name in \(([^)]*)\)", source):
        names |= set(re.findall(r'"([a-z_0-9]+)"', group))
    assert len(names) > 20
    run = bpy_run(
        """
        import addon_utils
        addon_utils.enable("tam_hatching", default_set=False)
        have = set()
        for owner in (bpy.types.Scene, bpy.types.Object, bpy.types.WindowManager):
            group = getattr(owner, "tam_hatching", None)
            if group is not None:
                have |= set(group.keywords["type"].bl_rna.properties.keys())
        emit(sorted(have))
        addon_utils.disable("tam_hatching")
        """
    )
    assert sorted(names - set(run.result)) == []


def test_sidebar_stroke_fields_mirror_the_generate_operator(bpy_run):
    """The sidebar's gen_<name> fields are the generate operator's custom-stroke options, same kind, range
    and default, so what the sidebar passes to the operator is what the operator accepts.
    """
    run = bpy_run(
        """
        import addon_utils
        addon_utils.enable("tam_hatching", default_set=False)
        from tam_hatching.assets import operators

        def spec(prop):
            keys = ("type", "subtype", "default", "hard_min", "hard_max", "name")
            return {k: getattr(prop, k, None) for k in keys}

        op = bpy.ops.tam.generate.get_rna_type().properties
        wm = bpy.types.WindowManager.tam_hatching.keywords["type"].bl_rna.properties
        emit({name: [spec(op[name]), spec(wm["gen_" + name])] for name in operators.STROKE_FIELDS})
        addon_utils.disable("tam_hatching")
        """
    )
    fields = run.result
    assert len(fields) == 12
    for name, (op, wm) in fields.items():
        assert op == wm, name
