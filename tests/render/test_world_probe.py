"""The world as Blender's renderer evaluates it (render/world_probe.py): cached by the world's content in
memory and on disk, evaluated again when a value changes; a sky's sun taken out as EEVEE does.  And the
render panel's notes on missing images (scene_shading.missing_images, what the panel draws).
"""

from __future__ import annotations

import math

import pytest

from helpers.snippets import snippet

pytestmark = pytest.mark.blender

PROBE = snippet("world_probe/probe")


@pytest.mark.slow  # six Cycles renders: 8 s here
def test_world_evaluated_once_per_content(bpy_run):
    r = bpy_run(PROBE).result
    print(r)
    n_first, n_again, n_disk, n_lower = r["renders"]
    assert n_first == 2  # the panorama and the sun's view
    assert n_again == n_first and n_disk == n_first  # from memory, then from the disk
    assert n_lower == n_first + 2  # a changed elevation: evaluated again
    first, disk, lower, without = r["suns"]
    assert first == disk
    # The sun lies where the Sky Texture puts it (elevation 40, rotation 30: toward +Y turned to +X).
    e, a = math.radians(40.0), math.radians(30.0)
    toward = [math.cos(e) * math.sin(a), math.cos(e) * math.cos(a), math.sin(e)]
    assert sum(-d * t for d, t in zip(first[0], toward, strict=True)) > math.cos(math.radians(1.0))
    assert lower[1] < first[1]  # lower, through more air: weaker
    # Without its disc only the glow about the sun passes the threshold of 10: 6 against 143.
    assert without is not None and without[1] < 0.1 * lower[1]
    assert not any(r["notes"])
    red, green, blue = r["magenta"]
    assert red > 0.5 and blue > 0.5 and green < 0.01 * red
    # Light Path as a diffuse ray: white light 1 (read as the camera sees it, it was black).
    assert r["light_path"] == pytest.approx([1.0, 1.0, 1.0], abs=0.01)


MISSING = snippet("world_probe/missing")


def test_missing_image_noted_for_the_panel(bpy_run):
    present, missing = bpy_run(MISSING).result
    print(present, missing)
    assert present == []  # control: the same material with its image
    assert len(missing) == 1 and "'brick'" in missing[0] and "'bricks.png'" in missing[0]
