"""The Drawer: draws items (shadow atlas, depth prepass, hatch pass, lines) with GPU resources cached on
data, and the render targets kept between frames.
"""

from __future__ import annotations

import math
import struct
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import gpu_textures, mesh_batches, scene_shading, shaders, surfaces
from .display import cached_standard_curve, display_to_linear, modulation_texture
from .items import DrawItem, albedo_coords, world_bounds
from .lights import ShadowAtlas, ShadowView
from .view import View, stroke_size_factor

_IDENTITY = np.identity(4)


@dataclass
class _Draw:
    """A draw of the camera passes: one item, or several drawn instanced (``instances`` set)."""

    items: list[DrawItem]
    tex: Any  # gpu_textures.TamTextures
    mod: Any  # modulation or albedo texture
    alpha_images: bool
    opaque: bool
    packing: tuple  # (pack_object_data args, kwargs, kwargs shared by a group or None)
    cull: bool = False  # an instanced group's culling
    obj_ubo: Any = None
    instances: list[tuple[Any, int]] = field(default_factory=list)  # (InstanceData buffer, count)


class Drawer:
    """Draws items with GPU resources cached on data: batches per mesh key, textures per TAM content.

    ``between_frames`` (render_image's drawer, kept for the next frame): batches are keyed by the mesh
    arrays' content, so a mesh that did not change from one frame to the next is not uploaded again, and
    the shadow map is drawn into a target kept for the next frame.
    """

    def __init__(self, between_frames: bool = False) -> None:
        self.batches: dict[Any, tuple[Any, Any]] = {}  # key -> (arrays, batch)
        self.keep_targets = between_frames
        self.shadow_drawn: tuple[Any, Any] | None = None  # (shadow_key, colour target) of the kept atlas
        # ObjectData buffers by their packing arguments: those of the last draw_items, and this one's.
        self.object_ubos: dict[Any, Any] = {}
        self.object_ubos_used: dict[Any, Any] = {}
        self.hatch_draws = 0  # draw calls of the last hatch pass (an instanced call counts one)

    def batch_key(self, item: DrawItem) -> Any:
        return item.arrays.digest() if self.keep_targets else item.key

    def batch(self, item: DrawItem) -> Any:
        key = self.batch_key(item)
        hit = self.batches.get(key)
        if hit is not None and (self.keep_targets or hit[0] is item.arrays):
            return hit[1]
        b = mesh_batches.make_batch(item.arrays)
        self.batches[key] = (item.arrays, b)
        return b

    def clear(self) -> None:
        """Drop the GPU resources kept for the next draw (batches, object buffers, the drawn shadow map)."""
        self.shadow_drawn = None
        self.batches.clear()
        self.object_ubos.clear()
        self.object_ubos_used.clear()

    def prune(self, keys: set) -> None:
        for k in list(self.batches):
            if k not in keys:
                del self.batches[k]

    @staticmethod
    def shadow_key(items: list[DrawItem], atlas: ShadowAtlas) -> tuple | None:
        """Everything the shadow atlas's texels depend on: the tiles (light views, projections, sizes,
        places) and per caster its mesh content, world matrix and its slots' shadow settings, in drawing
        order.  None when a caster's shadow reads an alpha image (its pixels are not in the key).
        """
        casters = []
        # What items share (a mesh's arrays, objects' slot surfaces: surfaces.SurfaceCache) is read once,
        # by identity (held, so not reused within the call).
        by_slots: dict[int, tuple[Any, tuple]] = {}
        by_arrays: dict[int, tuple[Any, Any, tuple]] = {}
        for it in items:
            hs = by_slots.get(id(it.slot_surfaces))
            if hs is None or hs[0] is not it.slot_surfaces:
                slots = []
                for sf in it.slot_surfaces:
                    if sf.shadow and sf.shadow_alpha.src is not None:
                        return None
                    slots.append((sf.shadow, sf.cull_shadow, surfaces.SlotSurface.alpha_map(sf.shadow_alpha)))
                hs = by_slots[id(it.slot_surfaces)] = (it.slot_surfaces, tuple(slots))
            ha = by_arrays.get(id(it.arrays))
            if ha is None or ha[0] is not it.arrays:
                ranges = tuple(map(tuple, it.arrays.slot_ranges().tolist()))
                ha = by_arrays[id(it.arrays)] = (it.arrays, it.arrays.digest(), ranges)
            casters.append((ha[1], np.asarray(it.matrix).tobytes(), hs[1], ha[2]))
        views = tuple(
            (np.asarray(v.view).tobytes(), np.asarray(v.proj).tobytes(), v.size) for v in atlas.views
        )
        # Shadow linking: which casters each view draws.
        linked = (tuple(atlas.blockers), tuple(it.name for it in items)) if any(atlas.blockers) else None
        return (atlas.width, atlas.height, views, tuple(atlas.pixel_rects), tuple(casters), linked)

    def draw_shadow_map(self, items: list[DrawItem], atlas: ShadowAtlas) -> tuple[Any, Any]:
        """Draw every view's tile; returns (linear depth texture, its depth buffer).  The drawer that
        keeps targets between frames draws only when ``shadow_key`` changed (a still light and still
        casters: a camera move, a change of material colour, a frame of other objects' animation).
        """
        import gpu

        color, depth = shadow_targets(atlas.width, atlas.height, self.keep_targets)
        key = self.shadow_key(items, atlas) if self.keep_targets else None
        if key is not None and self.shadow_drawn is not None and self.shadow_drawn == (key, color):
            return color, depth
        self.shadow_drawn = None
        white = gpu_textures.white_texture()
        fb = gpu.types.GPUFrameBuffer(depth_slot=depth, color_slots=color)
        viewport = gpu.state.viewport_get()
        alone, groups = self._shadow_groups(items)
        with fb.bind():
            fb.clear(color=(1.0, 1.0, 1.0, 1.0), depth=1.0)
            gpu.state.depth_test_set("LESS_EQUAL")
            gpu.state.depth_mask_set(True)
            blockers = atlas.blockers or [None] * len(atlas.views)
            for view, rect, links in zip(atlas.views, atlas.pixel_rects, blockers, strict=True):
                gpu.state.viewport_set(*rect)
                if links is not None:  # shadow linking: only the light's blockers cast, each alone
                    for it in items:
                        if links.admits(it.name):
                            self._draw_slots(it, None, white, shadow=view)
                    continue
                for it in alone:
                    self._draw_slots(it, None, white, shadow=view)
                if groups:
                    # The order does not matter: a LESS_EQUAL pass keeps the nearest depth whatever it is.
                    sh = shaders.get_depth_shader(alpha_image=False, opaque=True, instanced=True)
                    sh.bind()
                    sh.uniform_float("shadow_proj", view.proj_params)
                    sh.uniform_float("light_model_view", view.view)
                    for (_key, _flipped, cull), (first, instances) in groups.items():
                        self._draw_instances(first, sh, instances, cull)
            gpu.state.face_culling_set("NONE")
            gpu.state.front_facing_set(False)
            gpu.state.depth_test_set("NONE")
            gpu.state.depth_mask_set(False)
        gpu.state.viewport_set(*viewport)
        if key is not None:
            self.shadow_drawn = (key, color)
        return color, depth

    def _shadow_groups(self, items: list[DrawItem]) -> tuple[list[DrawItem], dict[Any, tuple]]:
        """The shadow pass's casters: those drawn alone, and groups of at least two that share a mesh,
        handedness and culling and cast with the whole mesh and no cut (key -> (first item, instance
        buffers)), drawn instanced in every light view.
        """
        alone: list[DrawItem] = []
        grouped: dict[Any, list[DrawItem]] = {}
        for it in items:
            sf = _whole_slot(it, shadow=True)
            if sf is None or not self.instancing or not sf.shadow_alpha.cuts_nothing:
                alone.append(it)
                continue
            flipped = it.matrix.to_3x3().determinant() < 0.0
            grouped.setdefault((self.batch_key(it), flipped, sf.cull_shadow), []).append(it)
        groups = {}
        for key, members in grouped.items():
            if len(members) == 1:
                alone.append(members[0])
            else:
                groups[key] = (members[0], self._instance_ubos(members))
        return alone, groups

    def _draw_slots(
        self,
        it: DrawItem,
        sh: Any,
        white: Any,
        shadow: ShadowView | None = None,
        alpha_images: bool = False,
        opaque: bool = False,
        depth_only: bool = False,
    ) -> None:
        """Draw an item's material slots with their culling and alpha: the camera's with the bound hatch
        shader ``sh`` (``alpha_images``: its variant that reads alpha images; ``depth_only``: ``sh`` is the
        depth prepass's), or with ``shadow`` (a light's view) the shadow pass's, with the depth shader
        variant each slot's alpha needs.
        """
        import gpu

        batch = self.batch(it)
        if batch is None:
            return
        gpu.state.front_facing_set(it.matrix.to_3x3().determinant() < 0.0)
        for sf, first, count in it.draw_ranges():
            if not (sf.shadow if shadow is not None else sf.draw):
                continue
            alpha = sf.alpha if shadow is None else sf.shadow_alpha
            if shadow is not None:
                opaque = alpha.cuts_nothing
                sh = shaders.get_depth_shader(alpha_image=alpha.src is not None, opaque=opaque)
                sh.bind()
                sh.uniform_float("shadow_proj", shadow.proj_params)
                sh.uniform_float("light_model_view", shadow.view @ it.matrix)
            gpu.state.face_culling_set("BACK" if (sf.cull if shadow is None else sf.cull_shadow) else "NONE")
            if not opaque:
                sh.uniform_float("alpha_map", surfaces.SlotSurface.alpha_map(alpha))
            if alpha.src is not None or (shadow is None and alpha_images and not opaque):
                sh.uniform_sampler("alpha_image", _image_texture(alpha.src.image) if alpha.src else white)
            if shadow is None and not depth_only:
                sh.uniform_float("holdout", 1.0 if sf.holdout else 0.0)
            batch.draw_range(sh, elem_start=first, elem_count=count)

    def draw_items(
        self, items: list[DrawItem], ubo: Any, shadow_tex: Any, curve: Any = None, luma_lut: Any = None
    ) -> None:
        """Draw into the bound framebuffer (depth test on).  ``curve``: the scene's display curve
        (core.display_curve.DisplayCurve; None: the 'Standard' view); ``luma_lut``: the colour lookup of
        its display luma (color_management.luma_correction; None: none, as the scene buffer says).

        A depth prepass of the surfaces that cut nothing comes first: the hatch pass then shades only the
        fragments that end up in front, where it shaded every surface drawn before the one in front of it
        (a third of the demo's hatch pass).  The pixels are the same: with LESS_EQUAL each pixel keeps the
        last-drawn of its nearest fragments either way, and the prepass's depths are the hatch pass's own
        (lib_position.glsl).

        Objects that share a mesh, a shader, textures and all their ObjectData but the matrices and tile
        offset (linked duplicates, scattered instances) draw in one instanced call per INSTANCES of them,
        in both passes, at the place of the first of them (fewer calls, buffers and binds; on llvmpipe the
        pixels' shading, not the calls, is most of a frame of 2,000 cubes: docs/costs.md).
        """
        import gpu

        white = gpu_textures.white_texture()
        curve_tex = gpu_textures.display_curve_texture(curve or cached_standard_curve())
        lut_tex = gpu_textures.luma_lut_texture(luma_lut)
        draws = self._camera_draws([it for it in items if it.drawn], white)
        self.object_ubos, self.object_ubos_used = self.object_ubos_used, {}
        gpu.state.depth_test_set("LESS_EQUAL")
        gpu.state.depth_mask_set(True)
        prepass = shaders.get_prepass_shader()
        gpu.state.color_mask_set(False, False, False, False)
        try:
            for d in draws:
                if not d.opaque:
                    continue
                if d.instances:
                    sh = shaders.get_prepass_shader(instanced=True)
                    sh.bind()
                    sh.uniform_block("scene", ubo)
                    self._draw_instances(d.items[0], sh, d.instances, d.cull)
                else:
                    prepass.bind()
                    prepass.uniform_block("scene", ubo)
                    prepass.uniform_block("obj", d.obj_ubo)
                    self._draw_slots(d.items[0], prepass, white, opaque=True, depth_only=True)
        finally:
            gpu.state.color_mask_set(True, True, True, True)
        bound = None
        self.hatch_draws = sum(
            len(d.instances) if d.instances else len(d.items[0].draw_ranges()) for d in draws
        )
        for d in draws:
            it = d.items[0]
            sh = shaders.get_hatch_shader(
                it.scheme,
                len(d.tex.sizes),
                alpha_image=d.alpha_images,
                modulation=it.modulation_strength > 0.0,
                opaque=d.opaque,
                instanced=bool(d.instances),
            )
            # Objects in a row with the same shader and textures (kitbashed parts) bind once.
            if bound is None or bound[0] is not sh or bound[1] is not d.tex or bound[2] is not d.mod:
                sh.bind()
                sh.uniform_block("scene", ubo)
                d.tex.bind(sh)
                sh.uniform_sampler("shadow_map", shadow_tex if shadow_tex is not None else white)
                sh.uniform_sampler("display_curve", curve_tex)
                sh.uniform_sampler("luma_lut", lut_tex)
                sh.uniform_sampler("modulation_image", d.mod)
                bound = (sh, d.tex, d.mod)
            sh.uniform_block("obj", d.obj_ubo)
            if d.instances:
                sh.uniform_float("holdout", 0.0)  # holdout slots draw alone (_instance_group)
                self._draw_instances(it, sh, d.instances, d.cull)
            else:
                self._draw_slots(it, sh, white, alpha_images=d.alpha_images, opaque=d.opaque)
        gpu.state.face_culling_set("NONE")
        gpu.state.front_facing_set(False)
        gpu.state.depth_test_set("NONE")
        gpu.state.depth_mask_set(False)

    # Draw objects of one mesh and ObjectData instanced (off: each alone, as a test's reference).
    instancing = True

    def _camera_draws(self, items: list[DrawItem], white: Any) -> list[_Draw]:
        """The camera passes' draws, in the items' order: an item alone, or a group of items that
        ``_instance_group`` and all ObjectData but the matrices and tile offset share (their instance
        buffers made), at the place of its first item.
        """
        draws: list[_Draw] = []
        groups: dict[Any, _Draw] = {}
        shadings: dict[int, tuple[Any, Any]] = {}  # id -> (shading, its arrays' key), for this call
        read: dict = {}  # _instance_group's, for this call
        for it in items:
            args, kwargs, tex, mod, alpha_images, opaque = self._object_args(it, white)
            group = self._instance_group(it, read) if opaque and self.instancing else None
            if group is not None:
                key = (group, id(tex), id(mod), _group_key(it.shading, args, kwargs, shadings))
                d = groups.get(key)
                if d is not None:
                    d.items.append(it)
                    continue
                shared_kwargs = {**kwargs, "tile_vary": (it.tile_vary[0], 0.0, 0.0, 0.0)}
                d = _Draw([it], tex, mod, alpha_images, opaque, (args, kwargs, shared_kwargs), group[2])
                groups[key] = d
            else:
                d = _Draw([it], tex, mod, alpha_images, opaque, (args, kwargs, None))
            draws.append(d)
        for d in draws:
            args, kwargs, shared_kwargs = d.packing
            if len(d.items) > 1:
                d.obj_ubo = self._object_ubo((_IDENTITY, *args[1:]), shared_kwargs)
                d.instances = self._instance_ubos(d.items)
            else:
                d.obj_ubo = self._object_ubo(args, kwargs)
        return draws

    def _instance_group(self, it: DrawItem, read: dict | None = None) -> tuple | None:
        """What an opaque item shares with the others it can draw with in one instanced call: its mesh,
        its handedness and its one drawn range's culling; None when its drawn triangles are not the whole
        mesh in one range (only whole batches draw instanced) or are a holdout.  ``read``: the ranges'
        verdict by arrays and slot surfaces, for the items of one call (read once for items sharing them).
        """
        key = (id(it.arrays), id(it.slot_surfaces))
        hit = read.get(key) if read is not None else None
        if hit is None or hit[0] is not it.arrays or hit[1] is not it.slot_surfaces:
            sf = _whole_slot(it, shadow=False)
            hit = (it.arrays, it.slot_surfaces, sf.cull if sf is not None and not sf.holdout else None)
            if read is not None:
                read[key] = hit
        if hit[2] is None:
            return None
        return (self.batch_key(it), it.matrix.to_3x3().determinant() < 0.0, hit[2])

    def _instance_ubos(self, items: list[DrawItem]) -> list[tuple[Any, int]]:
        """(InstanceData uniform buffer, count) per INSTANCES of ``items``; a buffer of the same floats
        as the last draw's is kept (still objects cost no packing or upload).
        """
        import gpu

        out = []
        for start in range(0, len(items), shaders.INSTANCES):
            chunk = items[start : start + shaders.INSTANCES]
            data = shaders.pack_instance_data(
                [np.asarray(it.matrix) for it in chunk], [it.tile_vary for it in chunk]
            )
            key = ("instances", data.tobytes())
            hit = self._kept_ubo(key)
            if hit is None:
                hit = gpu.types.GPUUniformBuf(gpu.types.Buffer("FLOAT", data.size, data))
            self.object_ubos_used[key] = hit
            out.append((hit, len(chunk)))
        return out

    def _draw_instances(self, it: DrawItem, sh: Any, instances: list[tuple[Any, int]], cull: bool) -> None:
        """Draw ``it``'s whole batch once per object of ``instances`` with the bound shader ``sh``."""
        import gpu

        batch = self.batch(it)
        if batch is None:
            return
        gpu.state.front_facing_set(it.matrix.to_3x3().determinant() < 0.0)
        gpu.state.face_culling_set("BACK" if cull else "NONE")
        for ubo, count in instances:
            sh.uniform_block("inst", ubo)
            batch.draw_instanced(sh, instance_count=count)

    def _object_args(self, it: DrawItem, white: Any) -> tuple[tuple, dict, Any, Any, bool, bool]:
        """(pack_object_data's arguments and keyword arguments, TAM textures, modulation or albedo
        texture, whether a drawn slot reads an alpha image, whether the drawn slots cut nothing) of an
        item.
        """
        tex = gpu_textures.get_textures(it.tam, it.scheme, it.layout, it.threshold_seed)
        alpha_images = any(sf.alpha.src is not None for sf in it.slot_surfaces if sf.draw)
        # Without a discard in the shader llvmpipe tests and writes depth before shading (about 5 % of
        # the demo's frame, measured with the caches cleared).
        opaque = all(sf.alpha.cuts_nothing for sf in it.slot_surfaces if sf.draw)
        shading = it.shading
        texture = shading.texture if shading is not None else scene_shading.NO_TEXTURE
        albedo_kind = "checker" if texture.checker != 0.0 else ""
        mod = white
        modulation = None
        if it.modulation_strength > 0.0:
            modulation = modulation_texture(it.modulation_image)
            mod = modulation.texture if modulation is not None else white
        elif texture.image is not None:
            albedo = _image_texture(texture.image)  # unloadable: its slots keep their tint
            if albedo is not None:
                mod, albedo_kind = albedo, "image"
        coords = albedo_coords(texture.coords, it.arrays) if albedo_kind else None
        options = (
            1.0 if it.per_pixel else 0.0,
            0.0 if it.arrays.has_uv else 1.0,
            it.lod_bias + math.log2(self.scale),
            1.0 if tex.is_color else 0.0,
        )
        args = (
            it.matrix,
            it.uv_xform,
            it.tone_params,
            options,
            (
                (it.modulation_strength, *modulation.size, modulation.last_level)
                if modulation is not None
                else (0.0, 1.0, 1.0, 0.0)
            ),
            tex.sizes,
            tex.six_tones,
        )
        kwargs = {
            "slot_albedo": shading.slot_albedo if shading is not None else None,
            "slot_add": shading.slot_add if shading is not None else None,
            "slot_emission": shading.slot_emission if shading is not None else None,
            "slot_lamp_share": shading.slot_lamp_share if shading is not None else None,
            "albedo": albedo_kind,
            "albedo_coords": coords,
            "checker_scale": texture.checker if albedo_kind else 0.0,
            "tile_vary": it.tile_vary,
            "edge_tones": tex.edge_tones,
            "octaves": self.octaves,
            "light_mask": it.light_mask,
        }
        return args, kwargs, tex, mod, alpha_images, opaque

    def _kept_ubo(self, key: Any) -> Any | None:
        """The buffer of ``key`` kept from the last draw or made earlier in this one."""
        hit = self.object_ubos.get(key)
        return self.object_ubos_used.get(key) if hit is None else hit

    @staticmethod
    def _ubo_key(args: tuple, kwargs: dict) -> tuple:
        return (tuple(kwargs), *map(_hashable, args), *map(_hashable, kwargs.values()))

    def _object_ubo(self, args: tuple, kwargs: dict) -> Any:
        """The ObjectData uniform buffer of ``shaders.pack_object_data(*args, **kwargs)``: the one kept
        from the last draw when the arguments are the same (a still object costs no packing or upload).
        """
        import gpu

        key = self._ubo_key(args, kwargs)
        hit = self._kept_ubo(key)
        if hit is None:
            data = shaders.pack_object_data(*args, **kwargs)
            hit = gpu.types.GPUUniformBuf(gpu.types.Buffer("FLOAT", data.size, data))
        self.object_ubos_used[key] = hit
        return hit

    # Pixels drawn per output pixel of stroke or line width: supersampling (at N x N the resolution a
    # pixel covers 1/N the texels, and one level coarser per doubling keeps strokes their size in the
    # output) times the stroke size factor.  Its log2 is added to every object's level bias.
    scale = 1.0

    # Octaves of the TAM beyond its levels' range (hatch_frag.glsl), off with World stroke size.
    octaves = True

    def size_for(self, settings: Any, height: float, supersample: int = 1) -> None:
        """Strokes and lines for an image ``height`` output pixels tall, drawn at ``supersample`` x."""
        self.scale = supersample * stroke_size_factor(settings, height)
        self.octaves = getattr(settings, "stroke_size", "RELATIVE") != "WORLD"

    def draw_lines(
        self,
        items: list[DrawItem],
        view: View,
        settings: Any,
        width: int,
        height: int,
        linear_output: bool = False,
        curve: Any = None,
    ) -> int:
        """Silhouette, boundary and crease lines over the drawn surfaces (depth tested); returns the count.

        Segments are pulled 0.2 % of the way toward the eye so they win the depth test against the
        surface they lie on, and lose it against surfaces in front.
        """
        import gpu
        from gpu_extras.batch import batch_for_shader

        if not settings.use_lines or not (settings.use_silhouettes or settings.use_creases):
            return 0
        eye = np.asarray(view.position, dtype=np.float64)
        view_dir = np.asarray(view.direction, dtype=np.float64)
        by_mesh: dict[int, tuple[Any, list[np.ndarray]]] = {}  # instances of a mesh select in one go
        for it in items:
            if it.arrays.edges is not None and it.drawn:
                entry = by_mesh.setdefault(id(it.arrays.edges), (it.arrays.edges, []))
                entry[1].append(np.asarray(it.matrix))
        chunks = []
        for edges, matrices in by_mesh.values():
            seg = edges.select(
                np.array(matrices),
                eye,
                view_dir,
                view.perspective,
                settings.use_silhouettes,
                settings.use_creases,
                settings.crease_angle,
            )
            if len(seg):
                chunks.append(seg)
        if not chunks:
            return 0
        seg = np.concatenate(chunks).reshape(-1, 3)
        if view.perspective:
            seg += (eye[None, :] - seg) * 0.002
        else:
            bounds = world_bounds(items)
            size = float(np.linalg.norm(bounds[1] - bounds[0])) if bounds else 1.0
            seg -= view_dir[None, :] * 0.002 * size
        color = np.array([*settings.line_color, 1.0], dtype=np.float32)
        if linear_output:
            color = display_to_linear(color[None], curve=curve)[0]
        shader = gpu.shader.from_builtin("POLYLINE_UNIFORM_COLOR")
        batch = batch_for_shader(shader, "LINES", {"pos": seg.astype(np.float32)})
        gpu.state.depth_test_set("LESS_EQUAL")
        gpu.state.depth_mask_set(False)
        gpu.state.blend_set("ALPHA")
        with gpu.matrix.push_pop(), gpu.matrix.push_pop_projection():
            gpu.matrix.load_matrix(view.view)
            gpu.matrix.load_projection_matrix(view.proj)
            shader.uniform_float("viewportSize", (float(width), float(height)))
            shader.uniform_float("lineWidth", float(settings.line_width) * self.scale)
            shader.uniform_float("color", tuple(float(c) for c in color))
            batch.draw(shader)
        gpu.state.blend_set("NONE")
        gpu.state.depth_test_set("NONE")
        return len(seg) // 2


def _hashable(value: Any) -> Any:
    """A hashable stand-in for a value (numbers, strings, None, arrays, matrices, nested sequences), equal
    only for values that pack to the same floats (numbers by their exact bits, so -0.0 is not 0.0).
    """
    if value is None or isinstance(value, bool | int | str):
        return value
    if isinstance(value, float):
        return value.hex()
    try:
        a = np.asarray(value)  # arrays, matrices, sequences of numbers
    except ValueError:  # ragged: (flag, array, array)
        a = None
    if a is None or a.dtype.kind not in "biuf":
        return tuple(_hashable(v) for v in value)
    return (a.dtype.str, a.shape, a.tobytes())


def _whole_slot(it: DrawItem, shadow: bool) -> Any | None:
    """The slot surface of an item whose drawn (``shadow``: shadow-casting) triangles are its whole mesh in
    one range, which alone draws instanced; None for any other item.
    """
    ranges = [
        (sf, first, count) for sf, first, count in it.draw_ranges() if (sf.shadow if shadow else sf.draw)
    ]
    whole = len(ranges) == 1 and ranges[0][1] == 0 and ranges[0][2] == it.arrays.indices.size
    return ranges[0][0] if whole else None


def _group_key(shading: Any, args: tuple, kwargs: dict, shadings: dict[int, tuple[Any, Any]]) -> tuple:
    """What ``_ubo_key((_IDENTITY, *args[1:]), kwargs)`` tells of items of one ``_camera_draws`` with the
    same TAM textures (their arrays are in the key by the textures' identity): equal for two items just
    when that key is, but made at the cost of one ``struct.pack`` per item.  The shading's arrays are keyed
    once per shading object (``shadings``: by identity, holding it; objects with the same materials share
    one, items.shared_shading).  A tile-varying item's offsets are left out, as the group's packing has it.
    """
    hit = shadings.get(id(shading))
    if hit is None or hit[0] is not shading:
        names = ("slot_albedo", "slot_add", "slot_emission", "slot_lamp_share")
        hit = shadings[id(shading)] = (shading, tuple(_hashable(kwargs[n]) for n in names))
    coords = kwargs["albedo_coords"]
    floats = (*args[1], *args[2], *args[3], *args[4], kwargs["checker_scale"], kwargs["tile_vary"][0])
    return (
        hit[1],
        struct.pack(f"<{len(floats)}d", *floats),  # exact bits, as _hashable keys numbers
        kwargs["albedo"],
        None if coords is None else _hashable(coords),
        kwargs["octaves"],
        kwargs["light_mask"],
    )


def _image_texture(image: Any) -> Any | None:
    """The GPU texture of a bpy Image; None when it cannot be loaded (drawn as if it were absent)."""
    import gpu

    try:
        return gpu.texture.from_image(image)
    except Exception:  # missing file, unsupported format
        return None


_KEPT: dict[str, Any] = {}


def kept_offscreen(purpose: str, width: int, height: int, fmt: str) -> Any:
    """The GPUOffScreen kept for ``purpose``, replaced when the size or format changes."""
    import gpu

    off = _KEPT.get(purpose)
    if off is not None and (off.width, off.height, off.texture_color.format) == (width, height, fmt):
        return off
    if off is not None:
        off.free()
    off = _KEPT[purpose] = gpu.types.GPUOffScreen(width, height, format=fmt)
    return off


def shadow_targets(width: int, height: int, keep: bool) -> tuple[Any, Any]:
    """(R32F linear depth texture, depth buffer) of a shadow atlas; the pair is kept when ``keep``.

    Only textures are kept: a framebuffer belongs to one GPU context, so each frame makes its own.
    """
    import gpu

    hit = _KEPT.get("shadow")
    if keep and hit is not None and (hit[0].width, hit[0].height) == (width, height):
        return hit
    pair = (
        gpu.types.GPUTexture((width, height), format="R32F"),
        gpu.types.GPUTexture((width, height), format="DEPTH_COMPONENT32F"),
    )
    if keep:
        _KEPT["shadow"] = pair
    return pair
