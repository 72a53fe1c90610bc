"""File > Import > Exploder cache: the base OBJ as one mesh built with `foreach_set`,
its materials, and a Mesh Cache modifier that streams the PC2/MDD."""

import math
import os
from typing import Any

import bpy
from bpy.props import FloatProperty, StringProperty
from bpy_extras.io_utils import ImportHelper

from . import cache, objio

# Blender < 4.1 recomputes custom split normals (Auto Smooth) at every evaluation, so each
# frame change of a big cache pays for them (docs/decisions.md, "Custom normals on
# Blender 3.x"); above this many faces they are kept but Auto Smooth starts off.
AUTO_SMOOTH_FACES = 20_000


class ImportError_(Exception):
    """An import that cannot go on, with the message for the user."""


def _base_paths(cache_path: str) -> str:
    obj = os.path.splitext(cache_path)[0] + ".obj"
    if not os.path.isfile(obj):
        raise ImportError_(f"{obj}: the base mesh of {os.path.basename(cache_path)} is missing")
    return obj


def _build_mesh(name: str, m: objio.ObjMesh) -> bpy.types.Mesh:
    me = bpy.data.meshes.new(name)
    me.vertices.add(m.vertex_count)
    me.vertices.foreach_set("co", m.co)
    me.loops.add(len(m.loops))
    me.loops.foreach_set("vertex_index", m.loops)
    me.polygons.add(m.face_count)
    me.polygons.foreach_set("loop_start", m.loop_start)
    if bpy.app.version < (4, 0, 0):
        # Blender 3.x stores each face's corner count; 4.0 derives it from the offsets
        # and made `loop_total` read-only.
        me.polygons.foreach_set("loop_total", m.loop_total)
    me.polygons.foreach_set("material_index", m.face_material)
    if m.uv is not None:
        me.uv_layers.new(name="UVMap").data.foreach_set("uv", m.uv)
    me.update(calc_edges=True)
    if m.normal is not None:
        me.polygons.foreach_set("use_smooth", [True] * m.face_count)
        if bpy.app.version < (4, 1, 0):
            # Blender < 4.1 uses custom normals only with Auto Smooth on (removed in 4.1);
            # they are set either way, so ticking it brings the look back.
            me.use_auto_smooth = True
        me.normals_split_custom_set(
            m.normal.reshape(-1, 3)
            if hasattr(m.normal, "reshape")
            else [m.normal[i : i + 3] for i in range(0, len(m.normal), 3)]
        )
        if bpy.app.version < (4, 1, 0) and m.face_count > AUTO_SMOOTH_FACES:
            me.use_auto_smooth = False
    return me


def _material(mat: objio.Material) -> bpy.types.Material:
    out = bpy.data.materials.new(mat.name)
    out.diffuse_color = (*mat.color, mat.alpha)
    if not getattr(out, "use_nodes", True):
        # Blender 5.0 deprecates `use_nodes` (materials always have a node tree);
        # 3.4 creates new materials without one.
        out.use_nodes = True
    tree = out.node_tree
    bsdf = next((n for n in tree.nodes if n.type == "BSDF_PRINCIPLED"), None)
    if bsdf is None:
        return out
    bsdf.inputs["Base Color"].default_value = (*mat.color, 1.0)
    bsdf.inputs["Alpha"].default_value = mat.alpha
    if mat.texture and os.path.isfile(mat.texture):
        tex = tree.nodes.new("ShaderNodeTexImage")
        tex.image = bpy.data.images.load(mat.texture, check_existing=True)
        tex.location = (bsdf.location.x - 320, bsdf.location.y)
        tree.links.new(tex.outputs["Color"], bsdf.inputs["Base Color"])
    if mat.alpha < 1.0 and hasattr(out, "blend_method"):
        out.blend_method = "BLEND"
    return out


def _materials(obj_path: str, m: objio.ObjMesh) -> list[bpy.types.Material | None]:
    found: dict[str, objio.Material] = {}
    for lib in m.mtllibs:
        path = os.path.join(os.path.dirname(obj_path), lib)
        if os.path.isfile(path):
            found.update(objio.read_mtl(path))
    return [_material(found.get(n, objio.Material(n))) for n in m.material_names]


def set_scene_time(scene: bpy.types.Scene, info: cache.CacheInfo, fps: float | None) -> None:
    """Frame range of the cache and, when known, its frame rate."""
    if fps:
        scene.render.fps = max(1, round(fps))
        scene.render.fps_base = scene.render.fps / fps
    scene.frame_start = info.start_frame
    scene.frame_end = info.start_frame + info.frames - 1


def import_cache(
    context: bpy.types.Context, path: str, fps: float = 0.0, name: str | None = None
) -> bpy.types.Object:
    """Imports the cache at `path` with its base mesh; raises ImportError_ or
    cache.CacheError with the user's message."""
    path = os.path.abspath(bpy.path.abspath(path))  # `//` is the .blend's folder
    info = cache.read_header(path)
    obj_path = _base_paths(path)
    m = objio.read_obj(obj_path)
    if m.vertex_count != info.points:
        raise ImportError_(
            f"{os.path.basename(path)} has {info.points} points but "
            f"{os.path.basename(obj_path)} has {m.vertex_count} vertices: "
            "they are not from the same export"
        )
    name = name or os.path.splitext(os.path.basename(path))[0]
    me = _build_mesh(name, m)
    for mat in _materials(obj_path, m):
        me.materials.append(mat)
    ob = bpy.data.objects.new(name, me)
    # The cache's points are Y up; the object turns them Z up (+90° about X), as
    # Blender's OBJ importer does, so mesh data and cache stay byte-identical.
    ob.rotation_euler = (math.pi / 2, 0.0, 0.0)
    context.collection.objects.link(ob)
    _add_modifier(ob, path, info)
    set_scene_time(context.scene, info, fps or info.fps)
    for o in context.view_layer.objects:
        o.select_set(False)
    ob.select_set(True)
    context.view_layer.objects.active = ob
    return ob


def _add_modifier(ob: bpy.types.Object, path: str, info: cache.CacheInfo) -> Any:
    mod = ob.modifiers.new("Exploder cache", "MESH_CACHE")
    mod.cache_format = info.format
    mod.filepath = path
    # Frame mode: the cache index is (scene frame × scale) − frame start, so with the
    # chunk's first frame as start, Blender frame k shows the cache's frame k.
    mod.time_mode = "FRAME"
    mod.play_mode = "SCENE"
    mod.frame_start = float(info.start_frame)
    mod.frame_scale = 1.0
    mod.deform_mode = "OVERWRITE"
    mod.interpolation = "LINEAR"
    # No axis change in the modifier: the object's rotation does the Y-up conversion.
    mod.forward_axis = "POS_Y"
    mod.up_axis = "POS_Z"
    return mod


class EXPLODER_OT_import_cache(bpy.types.Operator, ImportHelper):
    """Import an Exploder point cache (.pc2/.mdd with its base .obj beside it)"""

    bl_idname = "import_scene.exploder_cache"
    bl_label = "Import Exploder cache"
    bl_options = {"REGISTER", "UNDO"}

    filename_ext = ".pc2"
    filter_glob: StringProperty(default="*.pc2;*.mdd", options={"HIDDEN"})
    fps: FloatProperty(
        name="Frame rate",
        description="Scene frame rate to set (0: the MDD's, else keep the scene's; PC2 has none)",
        default=0.0,
        min=0.0,
    )

    def execute(self, context: bpy.types.Context) -> set[str]:
        try:
            ob = import_cache(context, self.filepath, self.fps)
        except (ImportError_, cache.CacheError, OSError, ValueError) as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        note = ""
        if getattr(ob.data, "has_custom_normals", False) and not getattr(
            ob.data, "use_auto_smooth", True
        ):
            note = " (Auto Smooth off for fast frame changes: tick it for the source's normals)"
        self.report({"INFO"}, f"Imported {ob.name}: {len(ob.data.vertices) // 3} fragments{note}")
        return {"FINISHED"}


def menu_import(self: Any, _context: bpy.types.Context) -> None:
    self.layout.operator(EXPLODER_OT_import_cache.bl_idname, text="Exploder cache (.pc2/.mdd)")
