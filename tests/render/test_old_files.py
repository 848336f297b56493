"""Tone against EEVEE on scenes built with what files from older Blenders carry.

Two output nodes:

Files saved by 2.8x often keep their materials' Cycles shaders on the untargeted Material Output (target
All, often the active one) and add a second output for EEVEE.  EEVEE draws the EEVEE output whichever is
active; the tone model read the active one, so such objects took the Cycles shaders' colour.  The lab
scene: two smooth-shaded low-poly spheres under a sun straight above an orthographic camera looking
down, each with a dark Cycles output and a white EEVEE output (left: the Cycles one targets All and is
active; right: it targets Cycles).  Compared as test_scene_tone.py compares (blurred display luminance
where EEVEE shows a surface), per object (each sphere has its half of the frame).

Mix shaders: 2.7x Cycles materials often mix a Diffuse BSDF with a Glossy BSDF by a constant factor.  The
tone model read no mix (the viewport display colour, often white, stood in); it now takes the diffuse
shader's share.  The glossy highlight is left out of the tone: under a sun straight above an orthographic
camera (where the highlight faces the camera) that leaves the tone darker than EEVEE, hence a looser bound
for that sphere.

Hatch Materials (EEVEE) puts its group before the output EEVEE draws, by the same rule.

Material override: 2.7x render layers' Material Override (a clay material, often) carries over into the
view layer's, which EEVEE and Cycles draw in place of every material, so that changing the objects'
materials changes nothing.  The tone model read the objects' own materials, so such files came out
lighter (white materials under the override) or darker than EEVEE, whatever their materials.

Lights hidden from diffuse rays: 2.7x Cycles lamps' ray visibility carries over into Object > Visibility
> Ray Visibility; a lamp with Diffuse off gives a diffuse surface no light in EEVEE and Cycles.  The tone
model took its light: under such a sun straight above, the spheres came out lit where EEVEE shows only
what the other lights give.

The view layer's World Override, beside its Material Override, lights EEVEE's frame in place of the
scene's world; the tone read the scene's.

Edit Mode: a file saved with an object in Edit Mode opens so; the engine drew nothing of that object.

Collapsed UV maps: low-poly models extruded from a mapped cube keep the UVs of the edges they grew from
(faces without UV area), and a map a script or importer added but never filled has every corner at one
point; hatched through such a map a face shows one texel of the TAM, paper at most tones, where EEVEE
shades.  Such a mesh is now hatched as one without a UV map.
"""

from __future__ import annotations

import numpy as np
import pytest

from helpers.blender import run_bpy
from helpers.render_scene import SCENE_PRELUDE, compare, read_png, tam_file
from helpers.snippets import snippet

pytestmark = pytest.mark.blender

RES = 160
MAX_ERROR = 0.05  # per object
MAX_ERROR_GLOSSY = 0.08  # the sphere whose mix has a Glossy BSDF (its highlight is not in the tone)

TOP_VIEW = SCENE_PRELUDE + snippet("old_files/top_view")

TWO_OUTPUTS = snippet("old_files/two_outputs")

OLD_OUTPUTS = TOP_VIEW + TWO_OUTPUTS + snippet("old_files/old_outputs")


def _per_half(b_ee: np.ndarray, b_tam: np.ndarray, mask: np.ndarray) -> list[float]:
    """Mean |blurred difference| over each half of the frame's surface pixels (one object each)."""
    half = mask.shape[1] // 2
    errors = []
    for cols in (slice(0, half), slice(half, None)):
        m = np.zeros_like(mask)
        m[:, cols] = mask[:, cols]
        errors.append(float(np.abs(b_ee - b_tam)[m].mean()))
    return errors


def _per_object(ee: str, tam: str, what: str = "") -> tuple[list[float], np.ndarray, np.ndarray, np.ndarray]:
    """The per-object errors of the engine's render against EEVEE's, printed and bounded by MAX_ERROR;
    with the blurred EEVEE and engine luminance and the surface mask.
    """
    err, b_ee, b_tam, mask = compare(ee, tam)
    errors = _per_half(b_ee, b_tam, mask)
    print(f"frame error {err:.4f}; per object{what} {errors[0]:.4f}, {errors[1]:.4f}")
    print(f"EEVEE mean {b_ee[mask].mean():.3f}, TAM mean {b_tam[mask].mean():.3f}")
    assert max(errors) <= MAX_ERROR, errors
    return errors, b_ee, b_tam, mask


def _control_fails(reference: str, tam: str, b_tam: np.ndarray, mask: np.ndarray, what: str) -> None:
    """The control: the engine's render against EEVEE's of the scene as the tone read it before the fix
    is off by more than 4 x MAX_ERROR on both objects.
    """
    _, b_ref, _, _ = compare(reference, tam)
    control = _per_half(b_ref, b_tam, mask)
    print(f"control: TAM against EEVEE {what} {control[0]:.4f}, {control[1]:.4f}")
    assert min(control) > 4 * MAX_ERROR


def test_eevee_output_of_two_gives_the_tone(tmp_path, blender_user_dirs):
    ee, tam, cycles_look, actives = run_bpy(
        OLD_OUTPUTS, args=[str(tmp_path), str(RES)], user_dirs=blender_user_dirs
    ).result
    assert actives[0] == ["ALL"]  # the Cycles output is the active one, as in such files
    err, b_ee, b_tam, mask = compare(ee, tam)
    errors = _per_half(b_ee, b_tam, mask)
    print(f"frame error {err:.4f}; per object (All, Cycles) {errors[0]:.4f}, {errors[1]:.4f}")
    print(f"EEVEE mean {b_ee[mask].mean():.3f}, TAM mean {b_tam[mask].mean():.3f}")
    assert max(errors) <= MAX_ERROR, errors
    # Control: the tone of the Cycles output is far off what EEVEE shows, so reading it fails the bound.
    _, b_cycles, _, _ = compare(cycles_look, tam)
    control = _per_half(b_cycles, b_tam, mask)[0]
    print(f"control: TAM against the left sphere's Cycles output {control:.4f}")
    assert control > 4 * MAX_ERROR


MIX_SHADERS = TOP_VIEW + snippet("old_files/mix_shaders")


def test_mix_with_glossy_takes_the_diffuse_share(tmp_path, blender_user_dirs):
    ee, tam, white = run_bpy(MIX_SHADERS, args=[str(tmp_path), str(RES)], user_dirs=blender_user_dirs).result
    err, b_ee, b_tam, mask = compare(ee, tam)
    glossy, empty = _per_half(b_ee, b_tam, mask)
    print(f"frame error {err:.4f}; per object (Glossy mix, empty mix) {glossy:.4f}, {empty:.4f}")
    assert glossy <= MAX_ERROR_GLOSSY and empty <= MAX_ERROR, (glossy, empty)
    # Control: the white the tone read before is far off what EEVEE shows, so reading it fails the bound.
    _, b_white, _, _ = compare(white, tam)
    control = _per_half(b_white, b_tam, mask)
    print(f"control: TAM against white diffuse spheres {control[0]:.4f}, {control[1]:.4f}")
    assert min(control) > 2 * MAX_ERROR_GLOSSY


HATCH_TWO_OUTPUTS = TOP_VIEW + TWO_OUTPUTS + snippet("old_files/hatch_two_outputs")


def test_hatch_materials_hatches_the_eevee_output(tmp_path, tmp_path_factory, blender_user_dirs):
    """Hatch Materials (EEVEE) puts its group before the output EEVEE draws, not the active one."""
    tam = tam_file(tmp_path_factory)
    r = run_bpy(
        HATCH_TWO_OUTPUTS,
        args=[str(tmp_path), str(RES), str(tam)],
        user_dirs=blender_user_dirs,
    ).result
    print(r)
    assert r["result"] == ["FINISHED"]
    assert r["hatched"] == ["EEVEE"]  # the group feeds the EEVEE output
    assert r["cycles_source"]  # the Cycles output keeps its shader


MATERIAL_OVERRIDE = TOP_VIEW + snippet("old_files/material_override")


def test_view_layer_material_override_gives_the_tone(tmp_path, blender_user_dirs):
    """A clay override (grey 0.12 Diffuse BSDF) over a white sphere and one without a slot.  Measured
    here: per object 0.014, 0.016; the control 0.475, 0.398.  With the override not read (the fix
    reverted) the tone was 0.487 and 0.412 off EEVEE's (TAM 0.738 where EEVEE shows 0.288).
    """
    ee, tam, own = run_bpy(
        MATERIAL_OVERRIDE, args=[str(tmp_path), str(RES)], user_dirs=blender_user_dirs
    ).result
    _, _, b_tam, mask = _per_object(ee, tam, " (white material, no slot)")
    # Control: the objects' own materials are far off what EEVEE shows, so reading them fails the bound.
    _control_fails(own, tam, b_tam, mask, "of the spheres' own materials")


DIFFUSE_HIDDEN = TOP_VIEW + snippet("old_files/diffuse_hidden")


def test_light_hidden_from_diffuse_rays_gives_no_tone(tmp_path, blender_user_dirs):
    """The sun straight above hidden from diffuse rays, a second sun from the side seen.  Measured here:
    per object 0.031, 0.023; the control 0.403, 0.403.  With the hidden sun's light taken (the fix
    reverted) the tone was 0.424 and 0.414 off EEVEE's (TAM 0.876 where EEVEE shows 0.457).
    """
    ee, tam, shown = run_bpy(
        DIFFUSE_HIDDEN, args=[str(tmp_path), str(RES)], user_dirs=blender_user_dirs
    ).result
    _, _, b_tam, mask = _per_object(ee, tam)
    # Control: with the sun above giving diffuse light EEVEE is far off, so taking it fails the bound.
    _control_fails(shown, tam, b_tam, mask, "with the sun above seen")


WORLD_OVERRIDE = TOP_VIEW + snippet("old_files/world_override")


def test_view_layer_world_override_lights_the_tone(tmp_path, blender_user_dirs):
    """The view layer's World Override (grey 0.35) in place of the scene's black world, under a low sun.
    Measured here: per object 0.020, 0.020; the control 0.404, 0.403.  With the scene's world read (the
    fix reverted) the tone was 0.402 and 0.395 off EEVEE's (TAM 0.331 where EEVEE shows 0.729).
    """
    ee, tam, own = run_bpy(WORLD_OVERRIDE, args=[str(tmp_path), str(RES)], user_dirs=blender_user_dirs).result
    _, _, b_tam, mask = _per_object(ee, tam)
    # Control: the scene's own world is far off what EEVEE shows, so reading it fails the bound.
    _control_fails(own, tam, b_tam, mask, "lit by the scene's world")


EDIT_MODE = TOP_VIEW + snippet("old_files/edit_mode")


def test_mesh_in_edit_mode_is_drawn(tmp_path, blender_user_dirs):
    """A file saved in Edit Mode opens so (3 of the 33 public files from 2.59 to 4.0 looked at): the
    evaluated mesh of the object being edited reads as empty, and the engine drew nothing of it where
    EEVEE draws it.  Measured here: per object 0.022, 0.020; with the fix reverted the edited sphere had
    no pixel (0.762 off EEVEE's tone, the film left transparent).
    """
    ee, tam, mode = run_bpy(EDIT_MODE, args=[str(tmp_path), str(RES)], user_dirs=blender_user_dirs).result
    assert mode == "EDIT"
    _, _, _, mask = _per_object(ee, tam, " (object mode, edit mode)")
    # The edited sphere is drawn: the engine's alpha covers EEVEE's surface on its half.
    alpha = read_png(tam)[..., 3] > 250
    half = mask.shape[1] // 2
    covered = float(alpha[:, half:][mask[:, half:]].mean())
    print(f"edited sphere: {covered:.3f} of EEVEE's surface drawn")
    assert covered > 0.95


COLLAPSED_UVS = TOP_VIEW + snippet("old_files/collapsed_uvs")


def test_collapsed_uv_map_keeps_the_tone(tmp_path, blender_user_dirs):
    """A UV map with every corner at one point samples one texel of the TAM across each face: paper at
    most tones, where EEVEE shades.  Such a mesh is hatched as one without a UV map (a box projection,
    lapped patches on render).  Found in a public 2.80 file: a sword extruded from the default cube, 44
    of its 47 faces without UV area, 0.109 lighter than EEVEE (one sun above, white), 0.002 now.
    Measured here: per object (mapped, collapsed) 0.020, 0.023; the control 0.020, 0.229, as with the fix
    reverted (TAM 0.753 where EEVEE shows 0.636 over the frame).
    """
    ee, tam, uv_max, as_mapped = run_bpy(
        COLLAPSED_UVS, args=[str(tmp_path), str(RES)], user_dirs=blender_user_dirs
    ).result
    assert uv_max == 0.0  # the map is there, collapsed
    _, b_ee, _, mask = _per_object(ee, tam, " (mapped, collapsed)")
    # Control: hatched through the collapsed map, the sphere is far off EEVEE and fails the bound.
    _, _, b_as_mapped, _ = compare(ee, as_mapped)
    control = _per_half(b_ee, b_as_mapped, mask)
    print(f"control: the collapsed map hatched as it is {control[0]:.4f}, {control[1]:.4f}")
    assert control[0] <= MAX_ERROR and control[1] > 4 * MAX_ERROR
