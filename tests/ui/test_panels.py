"""Every setting the panels draw exists on the add-on's property groups (a typo would show as an error)."""

from __future__ import annotations

import re

import pytest

from helpers.blender import REPO_ROOT
from helpers.snippets import snippet

pytestmark = pytest.mark.blender


def test_panel_settings_exist(bpy_run):
    source = "\n".join(p.read_text() for p in sorted((REPO_ROOT / "tam_hatching" / "ui").glob("*.py")))
    names = set(re.findall(r'_prop\([^"\n]*"([a-z_0-9]+)"', source))
    for group in re.findall(r"for name in \(([^)]*)\)", source):
        names |= set(re.findall(r'"([a-z_0-9]+)"', group))
    assert len(names) > 20
    run = bpy_run(snippet("panels/settings_exist"))
    assert sorted(names - set(run.result)) == []


def test_sidebar_stroke_fields_mirror_the_generate_operator(bpy_run):
    """The sidebar's gen_<name> fields are the generate operator's custom-stroke options, same kind, range
    and default, so what the sidebar passes to the operator is what the operator accepts.
    """
    run = bpy_run(snippet("panels/sidebar_fields"))
    fields = run.result
    assert len(fields) == 12
    for name, (op, wm) in fields.items():
        assert op == wm, name
