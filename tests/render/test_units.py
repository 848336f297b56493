"""The renderer's pure-numpy parts, without Blender: tone model, uniform buffers, texture preparation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tam_hatching.core import display_curve, pack
from tam_hatching.core.generate import generate
from tam_hatching.render import gpu_textures, scene_tone, shaders


@pytest.fixture(scope="module")
def small_tam():
    return generate("hatch", tones=15, sizes=(32, 16), seed=3)


def test_sun_darkness_is_one_minus_cos():
    up = np.array([[0.0, 0.0, 1.0]])
    for theta in np.linspace(0.0, math.pi / 2, 7):
        light = scene_tone.SceneLight("SUN", (0, 0, 0), (0.0, math.sin(theta), -math.cos(theta)), 1.0)
        d = scene_tone.darkness_from_light(scene_tone.light_split(up, np.zeros((1, 3)), [light]))
        assert d[0] == pytest.approx(1.0 - math.cos(theta), abs=1e-12)
        assert scene_tone.sun_darkness(theta) == pytest.approx(d[0])
        assert scene_tone.sun_angle_for_darkness(d[0]) == pytest.approx(theta, abs=1e-6)


def test_light_normalization_and_cone():
    # A point light of 4 pi W at 1 m gives full light, like a sun of strength 1.
    e = scene_tone.normalized_strength("POINT", 4.0 * math.pi)
    p = scene_tone.SceneLight("POINT", (0.0, 0.0, 1.0), (0.0, 0.0, -1.0), e)
    up, origin = np.array([[0.0, 0.0, 1.0]]), np.zeros((1, 3))
    assert scene_tone.light_split(up, origin, [p])[0, 0] == pytest.approx(1.0)
    p.position = (0.0, 0.0, 2.0)
    assert scene_tone.light_split(up, origin, [p])[0, 0] == pytest.approx(0.25)
    # Spot: full inside the cone, none outside, smooth in the blend band.
    c, inv = scene_tone.spot_params(math.radians(60), 0.2)
    spot = scene_tone.SceneLight("SPOT", (0.0, 0.0, 1.0), (0.0, 0.0, -1.0), e, spot_cos=c, spot_inv_blend=inv)
    pts = np.array([[0.0, 0.0, 0.0], [math.tan(math.radians(40)), 0.0, 0.0]])
    lit = scene_tone.light_split(np.repeat(up, 2, axis=0), pts, [spot])[:, 0]
    assert lit[0] == pytest.approx(1.0) and lit[1] == 0.0
    # Colour: luminance weighting; area lights emit forward only.
    assert scene_tone.normalized_strength("SUN", 1.0, (1.0, 0.0, 0.0)) == pytest.approx(0.2126)
    area = scene_tone.SceneLight("AREA", (0.0, 0.0, 1.0), (0.0, 0.0, 1.0), 10.0)
    assert scene_tone.light_split(up, origin, [area])[0, 0] == 0.0


def test_key_light_is_split_off_and_tone_curve():
    up, origin = np.array([[0.0, 0.0, 1.0]]), np.zeros((1, 3))
    a = scene_tone.SceneLight("SUN", (0, 0, 0), (0.0, 0.0, -1.0), 0.3)
    b = scene_tone.SceneLight("SUN", (0, 0, 0), (0.0, 0.0, -1.0), 0.5, is_key=True)
    split = scene_tone.light_split(up, origin, [a, b])
    assert split[0] == pytest.approx([0.3, 0.5])
    assert scene_tone.darkness_from_light(split, shadow=0.0)[0] == pytest.approx(0.7)
    assert scene_tone.choose_shadow_lights([a, b], limit=1) == [1]
    assert scene_tone.choose_shadow_lights([b, a], limit=4) == [0, 1]
    # Six point lights, one with its shadow off: the four strongest of the others, in light order.
    points = [scene_tone.SceneLight("POINT", (0, 0, 1.0 + i), (0, 0, -1), 1.0) for i in range(6)]
    points[1].use_shadow = False
    assert scene_tone.choose_shadow_lights(points, (0, 0, 0), shaders.MAX_SHADOWS) == [0, 2, 3, 4]
    assert scene_tone.tone_curve(0.25) == pytest.approx(0.25)  # identity by default
    assert scene_tone.tone_curve(0.5, offset=0.1) == pytest.approx(0.6)
    assert scene_tone.tone_curve(0.25, contrast=2.0) == pytest.approx(0.0)
    assert scene_tone.tone_curve(0.75, gamma=2.0) == pytest.approx(1.0 - 0.25**2)
    rows = scene_tone.pack_lights([a, b])
    assert rows.shape == (2, scene_tone.LIGHT_ROWS)
    assert rows[1, 10] == 1.0 and rows[0, 7] == pytest.approx(0.3)


def test_scene_and_object_buffer_layout():
    m = np.arange(16, dtype=np.float64).reshape(4, 4)
    lights = scene_tone.pack_lights([scene_tone.SceneLight("POINT", (1, 2, 3), (0, 0, -1), 2.0)])
    data = shaders.pack_scene_data(m, (1, 2, 3), (0, 0, -1), True, (1, 0.5, 0.25), (0, 0, 0), lights)
    assert data.dtype == np.float32 and data.size == shaders.SCENE_DATA_FLOATS
    assert data.size * 4 % 16 == 0  # std140: whole vec4s
    assert np.array_equal(data[0:16], m.T.ravel())  # column-major
    assert list(data[shaders._OFF_INFO : shaders._OFF_INFO + 2]) == [1.0, 0.0]  # one light, no shadow map
    assert list(data[shaders._OFF_LIGHT_POS : shaders._OFF_LIGHT_POS + 4]) == [1, 2, 3, 1]
    # Shadow rows per light; a light whose views the buffer cannot hold gets none.
    two = np.concatenate([lights, lights])
    rows = np.array([[0, 1, 0.01, 0.5], [1, 6, 0.02, 0.1]])
    views = np.stack([np.identity(4) * (k + 1) for k in range(shaders.MAX_SHADOW_VIEWS + 1)])
    sd = shaders.ShadowData(rows, views[:3], np.zeros((3, 4)), (0.5, 0.25))
    data = shaders.pack_scene_data(m, (1, 2, 3), (0, 0, -1), True, (1, 1, 1), (0, 0, 0), two, sd, 0.7)
    off = shaders._OFF_LIGHT_SHADOW
    assert list(data[off : off + 8]) == pytest.approx([0, 1, 0.01, 0.5, -1, 6, 0.02, 0.1])
    assert list(data[shaders._OFF_SHADOW_PARAMS : shaders._OFF_SHADOW_PARAMS + 4]) == pytest.approx(
        [1, 0.5, 0.25, 0.7]
    )
    assert np.array_equal(
        data[shaders._OFF_SHADOW_VIEWS + 16 : shaders._OFF_SHADOW_VIEWS + 32], views[1].ravel()
    )
    assert data[shaders._OFF_INFO + 1] == 1.0
    obj = shaders.pack_object_data(
        np.identity(4) * 2.0,
        (1, 0, 0, 1),
        (1, 1, 0, 0),
        (1, 0, 0, 0),
        0.0,
        (64, 32),
        tile_vary=(1, 0.25, 0.5, 9),
        edge_tones=[np.linspace(0.0, 0.5, pack.EDGE_SAMPLES), np.linspace(0.0, 0.7, pack.EDGE_SAMPLES)],
    )
    assert obj.size == shaders.OBJECT_DATA_FLOATS and obj.size * 4 % 16 == 0
    assert list(obj[48:50]) == [64.0, 32.0] and list(obj[56:58]) == [0.0, 1.0]  # sizes, lods
    # The edge tones are the last vec4s: a row per level (levels not given: the darkness itself), zeros.
    edge, n = -4 * shaders.EDGE_VEC4S, pack.EDGE_SAMPLES
    assert list(obj[edge - 8 : edge - 4]) == [1.0, 0.25, 0.5, 9.0]  # tile_vary
    assert list(obj[edge - 4 : edge]) == [1.0, shaders.ALL_LIGHTS, 0.0, 0.0]  # octaves on, every light
    assert obj[edge : edge + n] == pytest.approx(np.linspace(0.0, 0.5, n))
    assert obj[edge + n : edge + 2 * n] == pytest.approx(np.linspace(0.0, 0.7, n))
    identity = np.tile(np.linspace(0.0, 1.0, n), shaders.MAX_LEVELS)
    assert obj[edge + 2 * n : edge + shaders.MAX_LEVELS * n] == pytest.approx(identity[2 * n :])
    assert not obj[edge + shaders.MAX_LEVELS * n :].any()
    plain = shaders.pack_object_data(np.identity(4), (1, 0, 0, 1), (1, 1, 0, 0), (1, 0, 0, 0), 0.0, (64,))
    assert plain[edge : edge + shaders.MAX_LEVELS * n] == pytest.approx(identity)
    # Scene model: light colour row, world SH, tone model; per-slot albedo (Blender's grey by default).
    light = scene_tone.SceneLight("AREA", (0, 0, 1), (0, 0, -1), 2.0, color=(0.5, 0.25, 1.0))
    light.axis_x, light.axis_y = (0.5, 0, 0), (0, 0.25, 0)
    sh = np.arange(27, dtype=np.float64).reshape(9, 3)
    data = shaders.pack_scene_data(
        m,
        (1, 2, 3),
        (0, 0, -1),
        True,
        (1, 1, 1),
        (0, 0, 0),
        scene_tone.pack_lights([light]),
        tone_model=1.0,
        world_sh=sh,
        display_black=0.01,
    )
    assert data[shaders._OFF_INFO + 3] == 1.0 and data[shaders._OFF_DISPLAY] == pytest.approx(0.01)
    assert list(data[shaders._OFF_WORLD_SH + 4 : shaders._OFF_WORLD_SH + 7]) == [3, 4, 5]
    color_row, ax_row = shaders._LIGHT_ROW_OFFSETS[3], shaders._LIGHT_ROW_OFFSETS[4]
    assert list(data[color_row : color_row + 3]) == [0.5, 0.25, 1.0] and data[ax_row] == 0.5
    obj = shaders.pack_object_data(np.identity(4), (1, 0, 0, 1), (1, 1, 0, 0), (1, 0, 0, 0), 0.0, (64, 32))
    last = 84 + 4 * (shaders.MAX_SLOTS - 1)
    assert np.allclose(obj[84:87], 0.8) and np.allclose(obj[last : last + 4], [0.8, 0.8, 0.8, 0.0])


def test_instance_buffer_packs_each_object_as_its_object_buffer():
    rng = np.random.default_rng(4)
    models = np.tile(np.identity(4), (5, 1, 1))
    models[:, :3, :] = rng.normal(size=(5, 3, 4))
    models[2, :3, :3] = 0.0  # singular: the identity as its normal matrix, as pack_object_data does
    tiles = rng.random((5, 4))
    data = shaders.pack_instance_data(models, tiles)
    assert data.size == shaders.INSTANCE_DATA_FLOATS and data.size * 4 <= 16384  # the least GL promises
    n = shaders.INSTANCES
    for k in range(5):
        one = shaders.pack_object_data(models[k], (1, 0, 0, 1), (1, 1, 0, 0), (1, 0, 0, 0), 0.0, (64,))
        assert np.array_equal(data[16 * k : 16 * k + 16], one[0:16])  # model
        assert np.array_equal(data[16 * (n + k) : 16 * (n + k) + 16], one[16:32])  # normal matrix
        assert np.array_equal(data[32 * n + 4 * k : 32 * n + 4 * k + 4], tiles[k].astype(np.float32))
    assert not data[16 * 5 : 16 * n].any() and not data[32 * n + 20 :].any()  # unused instances
    with pytest.raises(ValueError):
        shaders.pack_instance_data(np.tile(np.identity(4), (n + 1, 1, 1)), np.zeros((n + 1, 4)))


def _cube_edges():
    """The edges of a unit cube as mesh_batches.EdgeData: 12 edges, 6 faces, all creases."""
    from tam_hatching.render.mesh_batches import EdgeData

    corners = np.array([[x, y, z] for x in (-0.5, 0.5) for y in (-0.5, 0.5) for z in (-0.5, 0.5)])
    normals = np.array([[-1, 0, 0], [1, 0, 0], [0, -1, 0], [0, 1, 0], [0, 0, -1], [0, 0, 1]], np.float32)
    edges, faces = [], []
    for a in range(8):
        for b in range(a + 1, 8):
            axis = np.nonzero(corners[a] != corners[b])[0]
            if len(axis) == 1:  # an edge along one axis: between the two faces of the other two
                others = [i for i in range(3) if i != axis[0]]
                edges.append((a, b))
                faces.append([2 * i + int(corners[a][i] > 0) for i in others])
    return EdgeData(
        corners.astype(np.float32),
        np.array(edges, np.int32),
        np.array(faces, np.int32),
        np.full(12, np.pi / 2, np.float32),
        np.zeros(12, bool),
        normals,
        (normals * 0.5).astype(np.float32),
    )


def test_lines_of_many_instances_are_each_instance_lines():
    edges = _cube_edges()
    rng = np.random.default_rng(2)
    mats = np.tile(np.identity(4), (7, 1, 1))
    mats[:, :3, :] = rng.normal(size=(7, 3, 4))
    eye, view_dir = np.array([0.3, -4.0, 2.0]), np.array([0.0, 0.0, -1.0])
    for perspective, sil, crease in ((True, True, False), (False, True, False), (True, False, True)):
        args = (eye, view_dir, perspective, sil, crease, 1.0)
        each = np.concatenate([edges.select(m, *args) for m in mats])
        together = edges.select(mats, *args)
        assert together.shape == each.shape and len(each) > 0
        assert np.allclose(together, each)
    # A cube seen with three faces toward the eye: its outline is a hexagon of six edges.
    assert len(edges.select(np.identity(4), np.array([3.0, 4.0, 5.0]), view_dir, True, True, False, 1.0)) == 6
    assert len(edges.select(mats[0], eye, view_dir, True, False, True, 1.0)) == 12  # every crease
    assert len(edges.select(mats[0], eye, view_dir, True, False, True, 2.0)) == 0


def test_light_linking_reads_included_and_excluded_objects():
    links = scene_tone.LightLinks
    assert links(frozenset(), frozenset()).admits("any")  # nothing set: every object
    only = links(frozenset({"a", "b"}), frozenset())
    assert only.admits("a") and not only.admits("c")
    but = links(frozenset(), frozenset({"a"}))
    assert not but.admits("a") and but.admits("c")
    both = links(frozenset({"a", "b"}), frozenset({"b"}))  # included less excluded
    assert both.admits("a") and not both.admits("b") and not both.admits("c")
    lit = scene_tone.SceneLight("SUN", (0, 0, 0), (0, 0, -1), 1.0)
    linked = scene_tone.SceneLight("SUN", (0, 0, 0), (0, 0, -1), 1.0, receivers=only)
    assert scene_tone.light_mask([lit, linked, lit], "a") == 0b111
    assert scene_tone.light_mask([lit, linked, lit], "c") == 0b101
    data = shaders.pack_object_data(
        np.identity(4), (1, 0, 0, 1), (1, 1, 0, 0), (1, 0, 0, 0), 0.0, (64,), light_mask=5
    )
    assert data[-4 * shaders.EDGE_VEC4S - 3] == 5.0  # ObjectData.flags.y


def test_tone_lut_hits_slice_centres(small_tam):
    vp = pack.volume(small_tam, "full")
    tones = gpu_textures.volume_tones(vp)
    lut = gpu_textures.tone_lut(tones, size=4097)
    d = np.linspace(0.0, 1.0, 4097)
    for level, t in enumerate(tones):
        depth = len(t) + 1
        assert lut[level, 0] == pytest.approx(0.5 / depth)  # darkness 0: blank paper
        assert lut[level, -1] == pytest.approx((len(t) + 0.5) / depth, abs=1e-6)  # the darkest slice
        for i, ti in enumerate(t):
            r = np.interp(ti, d, lut[level])
            assert r == pytest.approx((i + 1.5) / depth, abs=2e-3)
        assert np.all(np.diff(lut[level]) >= 0)


def test_volume_arrays_paper_slice_flip_and_wrap(small_tam):
    vp = pack.volume(small_tam, "full")
    vols = gpu_textures.volume_arrays(vp)
    s = small_tam.sizes[0]
    assert vols[0].shape == (len(small_tam.tones) + 1, s + 2, s + 2, 1)
    assert np.all(vols[0][0] == 1.0)  # paper
    src = vp.levels[0][3, :, :, 0].astype(np.float32) / 255.0
    inner = vols[0][4, 1:-1, 1:-1, 0]
    assert np.array_equal(inner, src[::-1])  # texture row 0 = bottom of the tile (v = 0)
    assert np.array_equal(vols[0][4, 0, 1:-1, 0], inner[-1])  # wrapped border
    assert np.array_equal(vols[0][4, 1:-1, 0, 0], inner[:, -1])


def _tile_origin(sizes: tuple[int, ...], level: int) -> tuple[int, int]:
    """Where lib_tone.glsl's tile_coord looks for a level in the TAM atlas (same arithmetic)."""
    if level == 0:
        return 0, 0
    return sizes[0] + 2, sum(s + 2 for s in sizes[1:level])


@pytest.fixture(scope="module")
def three_levels():
    return generate("hatch", tones=15, sizes=(32, 16, 8), seed=3)


def test_tam_atlas_is_where_the_shader_reads_it(three_levels):
    """Every level in one texture: each level's bordered tile lies where tile_coord reads it, whole, and
    nothing else is there but blank paper.
    """
    vp = pack.volume(three_levels, "full")
    vols = gpu_textures.volume_arrays(vp)
    atlas = gpu_textures.atlas(vols, 1, 2, fill=1.0)
    sizes = tuple(three_levels.sizes)
    assert atlas.shape[1:3] == (sizes[0] + 2, sizes[0] + sizes[1] + 4)
    for level, vol in enumerate(vols):
        x, y = _tile_origin(sizes, level)
        n = sizes[level] + 2
        assert np.array_equal(atlas[:, y : y + n, x : x + n], vol)
    covered = sum((s + 2) ** 2 for s in sizes)
    assert np.count_nonzero(atlas[1] != 1.0) <= covered  # the rest is blank


def test_tone_lut_of_a_shallower_level_stays_in_its_slices(three_levels):
    """The paper layout's levels have fewer slices than the atlas is deep: their r stops at their own
    darkest slice, never reaching the repeated ones above.
    """
    vp = pack.volume(three_levels, "paper")
    tones = gpu_textures.volume_tones(vp)
    depth = max(len(t) for t in tones) + 1
    assert len({len(t) for t in tones}) > 1
    lut = gpu_textures.tone_lut(tones, size=257, depth=depth)
    for level, t in enumerate(tones):
        assert lut[level, 0] == pytest.approx(0.5 / depth)
        assert lut[level, -1] == pytest.approx((len(t) + 0.5) / depth, abs=1e-6)


def _shader_origin(base_w: int, base_h: int, k: int) -> tuple[int, int]:
    """Where lib_tone.glsl's modulation_level looks for level k (same arithmetic)."""
    if k == 0:
        return 0, 0
    y = sum(max(base_h >> j, 1) + 2 for j in range(1, k))
    return base_w + 2, y


@pytest.mark.parametrize("shape", [(32, 64), (20, 37), (1, 5)])
def test_modulation_pyramid_is_where_the_shader_reads_it(shape):
    rng = np.random.default_rng(1)
    lum = rng.random(shape).astype(np.float32)
    atlas = gpu_textures.modulation_pyramid(lum)
    h0, w0 = shape
    last = gpu_textures.modulation_levels(w0, h0)
    assert max(w0 >> last, 1) == 1 and max(h0 >> last, 1) == 1  # the last level is one texel
    for k in range(last + 1):
        w, h = max(w0 >> k, 1), max(h0 >> k, 1)
        x, y = _shader_origin(w0, h0, k)
        block = atlas[y : y + h + 2, x : x + w + 2]
        assert block.shape == (h + 2, w + 2)
        inner = block[1:-1, 1:-1]
        # Wrapped border: bilinear lookups near an edge blend with the opposite edge (the image repeats).
        assert np.array_equal(block[0, 1:-1], inner[-1]) and np.array_equal(block[1:-1, -1], inner[:, 0])
        if k == 0:
            assert np.array_equal(inner, lum)
        # Box filtering keeps the mean tone at every level (exactly for power-of-two sizes).
        assert inner.mean() == pytest.approx(lum.mean(), abs=1e-5 if shape == (32, 64) else 0.08)
    assert atlas.shape[0] >= h0 + 2


# Scene Lighting units: the numbers are EEVEE's, measured from renders (bpy 5.0.1, white Diffuse BSDF).
def _one(li):
    return scene_tone.scene_light_rgb(np.array([[0, 0, 1.0]]), np.zeros((1, 3)), [li])[0, 0, 0]


def test_scene_light_units_match_eevee_measurements():
    sun = scene_tone.SceneLight("SUN", (0, 0, 0), (0, 0, -1.0), scene_tone.scene_strength("SUN", 1.0))
    assert _one(sun) == pytest.approx(0.3184, rel=2e-3)
    e = scene_tone.scene_strength("POINT", 1000)
    point = scene_tone.SceneLight("POINT", (0, 0, 4.0), (0, 0, -1.0), e)
    point.soft_r2 = 0.1**2
    assert _one(point) == pytest.approx(1.582, rel=2e-3)
    point.position, point.soft_r2 = (0, 0, 2.0), 1.0  # radius 1 m, soft falloff, at 2 m: EEVEE 5.056
    assert _one(point) == pytest.approx(5.056, rel=5e-3)
    for size, eevee in ((0.1, 6.3256), (1.0, 6.1969), (4.0, 4.7638)):
        area = scene_tone.SceneLight(
            "AREA", (0, 0, 4.0), (0, 0, -1.0), scene_tone.scene_strength("AREA", 1000, size * size)
        )
        area.axis_x, area.axis_y = (size / 2, 0, 0), (0, size / 2, 0)
        assert _one(area) == pytest.approx(eevee, rel=5e-3), size
    # Behind an area light: nothing.
    area.position = (0, 0, -1.0)
    assert _one(area) == 0.0


def test_scene_darkness_through_a_display_curve():
    c = display_curve.standard_curve()
    light = np.zeros((2, 2, 3))
    light[:, 1] = 1.0 / 0.8  # the key light alone brings 0.8 grey to white
    d = scene_tone.scene_darkness(np.full(3, 0.8), light, c, shadow=np.array([1.0, 0.0]))
    assert d[0] == pytest.approx(0.0, abs=1e-3) and d[1] == pytest.approx(1.0)
    d = scene_tone.scene_darkness(np.full(3, 1.0), np.zeros((1, 2, 3)), c, world=np.full((1, 3), 0.18))
    assert d[0] == pytest.approx(1.0 - display_curve.srgb_encode(0.18), abs=1e-3)
    assert math.isclose(display_curve.display_luma(np.array([1.0, 1.0, 1.0])), 1.0)
