"""The Explode panel: bombs as Empties, the settings, and the operator that writes the
mesh and a scene TOML, runs exploder in the background and imports its cache."""

import os
import re
import tempfile
from array import array
from typing import Any

import bpy
from bpy.props import (
    BoolProperty,
    EnumProperty,
    FloatProperty,
    IntProperty,
    PointerProperty,
    StringProperty,
)

from . import cache, importer, objio, scene_toml
from .job import Job

BOMB_TAG = "exploder_bomb"
BOMB_HELP = {
    "t": "Start time t, s",
    "ε": "Duration ε, s (> 0)",
    "a": "Attenuation 1 / (a d² + b d + c): a ≥ 0",
    "b": "Attenuation 1 / (a d² + b d + c): b ≥ 0",
    "c": "Attenuation 1 / (a d² + b d + c): c > 0",
    "p": "Expansion p: speed of the front (> 0)",
}

# The one background run (Blender runs one Explode at a time) and a Cancel request.
_state: dict[str, Any] = {"job": None, "cancel": False}


def running_job() -> Job | None:
    return _state["job"]


def _is_mesh(_self: Any, ob: bpy.types.Object) -> bool:
    return ob.type == "MESH"


class ExploderSettings(bpy.types.PropertyGroup):
    ground: PointerProperty(
        name="Ground",
        type=bpy.types.Object,
        poll=_is_mesh,
        description="A horizontal plane: the floor at its height (optional)",
    )
    rotation: BoolProperty(name="Rotation", description="Rigid fragments turned by the bombs")
    gravity: FloatProperty(name="Gravity", default=0.0, description="Downwards (−Z), m/s²")
    subdivision: IntProperty(
        name="Subdivision",
        default=2,
        min=1,
        max=64,
        description="Each triangle becomes n² fragments",
    )
    frame_start: IntProperty(name="Start", default=0, min=0)
    frame_end: IntProperty(name="End", default=60, min=0)
    format: EnumProperty(name="Cache", items=[("pc2", "PC2", ""), ("mdd", "MDD", "")])
    output_dir: StringProperty(
        name="Output",
        subtype="DIR_PATH",
        default="",
        description="Folder for the caches (empty: beside the .blend, else the temp folder)",
    )
    hide_source: BoolProperty(name="Hide source", default=True)


def _prefs(context: bpy.types.Context) -> tuple[str, str]:
    """The exploder binary and engine from the add-on's preferences. A bare name is
    left for PATH; a path may be `//`-relative to the .blend."""
    addon = context.preferences.addons.get(__package__)
    if addon is None:  # registered by hand, not through the add-on list
        return os.environ.get("EXPLODER_BIN", "exploder"), "auto"
    p = addon.preferences
    exe = p.exploder_path
    if os.sep in exe or exe.startswith("//"):
        exe = bpy.path.abspath(exe)
    return exe, p.engine


def bombs(scene: bpy.types.Scene) -> list[bpy.types.Object]:
    """The scene's bomb Empties by name: `bomb[i]` in exploder's errors is the i-th."""
    found = [o for o in scene.objects if o.type == "EMPTY" and o.get(BOMB_TAG)]
    return sorted(found, key=lambda o: o.name)


def add_bomb(context: bpy.types.Context) -> bpy.types.Object:
    ob = bpy.data.objects.new("Bomb", None)
    ob.empty_display_type = "SPHERE"
    ob.empty_display_size = 0.1
    ob.location = context.scene.cursor.location
    ob[BOMB_TAG] = True
    for sym, value in scene_toml.BOMB_DEFAULTS.items():
        ob[sym] = value
        ob.id_properties_ui(sym).update(description=BOMB_HELP[sym])
    context.collection.objects.link(ob)
    return ob


def _world_yup(co: Any, m: Any) -> list[float]:
    """Flat local xyz to world space, then Blender Z up to exploder's Y up:
    (x, y, z) → (x, z, −y)."""
    r0, r1, r2 = (tuple(m[r]) for r in range(3))
    out: list[float] = []
    for n in range(0, len(co), 3):
        x, y, z = co[n], co[n + 1], co[n + 2]
        wx = r0[0] * x + r0[1] * y + r0[2] * z + r0[3]
        wy = r1[0] * x + r1[1] * y + r1[2] * z + r1[3]
        wz = r2[0] * x + r2[1] * y + r2[2] * z + r2[3]
        out += (wx, wz, -wy)
    return out


def write_mesh(context: bpy.types.Context, ob: bpy.types.Object, path: str) -> int:
    """The evaluated mesh's triangles in world space, Y up, with UVs; the triangle count."""
    dg = context.evaluated_depsgraph_get()
    ev = ob.evaluated_get(dg)
    me = ev.to_mesh()
    try:
        me.calc_loop_triangles()
        co = array("f", [0.0]) * (len(me.vertices) * 3)
        me.vertices.foreach_get("co", co)
        tris = array("i", [0]) * (len(me.loop_triangles) * 3)
        me.loop_triangles.foreach_get("vertices", tris)
        uv = None
        if me.uv_layers.active is not None:
            loops = array("i", [0]) * len(tris)
            me.loop_triangles.foreach_get("loops", loops)
            per_loop = array("f", [0.0]) * (len(me.loops) * 2)
            me.uv_layers.active.data.foreach_get("uv", per_loop)
            uv = [per_loop[2 * lp + q] for lp in loops for q in (0, 1)]
        slots = None
        if len(ob.material_slots) > 0:
            slots = array("i", [0]) * len(me.loop_triangles)
            me.loop_triangles.foreach_get("material_index", slots)
        objio.write_obj(path, _world_yup(co, ob.matrix_world), tris, uv, slots)
        return len(tris) // 3
    finally:
        ev.to_mesh_clear()


def _output_base(s: ExploderSettings) -> str:
    if s.output_dir:
        return bpy.path.abspath(s.output_dir)
    if bpy.data.filepath:
        return bpy.path.abspath("//exploder")
    return os.path.join(tempfile.gettempdir(), "exploder")


def start(context: bpy.types.Context, ob: bpy.types.Object) -> tuple[Job, str]:
    """Writes the mesh and scene into a fresh folder and starts exploder there; the
    cache's path."""
    s: ExploderSettings = context.scene.exploder
    if s.frame_end < s.frame_start:
        raise ValueError(f"frame range {s.frame_start}..{s.frame_end} is empty")
    base = _output_base(s)
    os.makedirs(base, exist_ok=True)
    stem = re.sub(r"[^A-Za-z0-9_-]", "_", ob.name) or "mesh"
    work = tempfile.mkdtemp(prefix=stem + "_", dir=base)
    try:
        return _start_in(context, ob, work, stem)
    except BaseException:
        shutil_rm(work)
        raise


def _bomb(b: bpy.types.Object) -> scene_toml.Bomb:
    p = b.matrix_world.translation
    params = {}
    for k, v in scene_toml.BOMB_DEFAULTS.items():
        try:
            params[k] = float(b.get(k, v))
        except (TypeError, ValueError) as e:
            raise ValueError(f'bomb "{b.name}": {k} = {b.get(k)!r} is not a number') from e
    return scene_toml.Bomb((p.x, p.z, -p.y), params)


def _start_in(
    context: bpy.types.Context, ob: bpy.types.Object, work: str, stem: str
) -> tuple[Job, str]:
    s: ExploderSettings = context.scene.exploder
    write_mesh(context, ob, os.path.join(work, "mesh.obj"))
    r = context.scene.render
    fps = r.fps / r.fps_base
    found = [_bomb(b) for b in bombs(context.scene)]
    ground = s.ground.matrix_world.translation.z if s.ground else None
    text = scene_toml.to_toml(
        scene_toml.Scene(
            "mesh.obj",
            s.subdivision,
            fps,
            s.frame_end / fps,
            found,
            s.rotation,
            s.gravity,
            ground,
        )
    )
    with open(os.path.join(work, "scene.toml"), "w", encoding="utf-8") as f:
        f.write(text)
    exe, engine = _prefs(context)
    out = f"{stem}.{s.format}"
    argv = [
        exe,
        "export",
        "scene.toml",
        "-o",
        out,
        "--engine",
        engine,
        "--frames",
        str(s.frame_end + 1),
        "--start-frame",
        str(s.frame_start),
        "--end-frame",
        str(s.frame_end),
    ]
    try:
        job = Job(argv, work)
        job.labels = [b.name for b in bombs(context.scene)]
    except OSError as e:
        raise ValueError(
            f"cannot run exploder ({exe}): {e.strerror or e}; set its path in "
            "the add-on's preferences"
        ) from e
    return job, os.path.join(work, out)


def name_bombs(job: Job) -> str:
    """exploder's error with each `bomb[i]` followed by its Empty's name."""
    labels = job.labels

    def named(m: re.Match) -> str:
        i = int(m.group(1))
        return f'{m.group(0)} ("{labels[i]}")' if i < len(labels) else m.group(0)

    return re.sub(r"bomb\[(\d+)\]", named, job.error_message())


def shutil_rm(path: str) -> None:
    import shutil

    shutil.rmtree(path, ignore_errors=True)


def _reuse_materials(result: bpy.types.Object, source: bpy.types.Object) -> None:
    """The source's own materials on the fragments, in place of exploder's `slot_K`
    stand-ins (which only carry the slot through the export)."""
    mats = result.data.materials
    for i, m in enumerate(list(mats)):
        name = m.name.split(".")[0] if m is not None else ""
        if not name.startswith(objio.SLOT) or not name[len(objio.SLOT) :].isdigit():
            continue
        k = int(name[len(objio.SLOT) :])
        if k < len(source.material_slots) and source.material_slots[k].material is not None:
            mats[i] = source.material_slots[k].material
            bpy.data.materials.remove(m)


class EXPLODER_OT_add_bomb(bpy.types.Operator):
    """Add an Empty at the 3D cursor as a bomb, with the model's default parameters"""

    bl_idname = "exploder.add_bomb"
    bl_label = "Add bomb"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context: bpy.types.Context) -> set[str]:
        add_bomb(context)
        return {"FINISHED"}


class EXPLODER_OT_cancel(bpy.types.Operator):
    """Stop the running exploder and discard its output"""

    bl_idname = "exploder.cancel"
    bl_label = "Cancel"

    def execute(self, _context: bpy.types.Context) -> set[str]:
        _state["cancel"] = True
        return {"FINISHED"}


class EXPLODER_OT_explode(bpy.types.Operator):
    """Explode the active mesh with exploder and import the result (Esc cancels).
    From a script (execute) it runs synchronously; from the panel (invoke) in the
    background with a modal timer"""

    bl_idname = "exploder.explode"
    bl_label = "Explode"
    bl_options = {"REGISTER", "UNDO"}

    _timer = None

    @classmethod
    def poll(cls, context: bpy.types.Context) -> bool:
        ob = context.active_object
        return ob is not None and ob.type == "MESH" and running_job() is None

    def _begin(self, context: bpy.types.Context) -> bool:
        self.source = context.active_object
        try:
            self.job, self.cache_path = start(context, self.source)
        except (ValueError, OSError) as e:
            self.report({"ERROR"}, str(e))
            return False
        _state["job"], _state["cancel"] = self.job, False
        return True

    def _finish(self, context: bpy.types.Context, rc: int) -> set[str]:
        _state["job"] = None
        if rc != 0:
            self.job.cleanup()
            self.report({"ERROR"}, f"exploder failed: {name_bombs(self.job)}")
            return {"CANCELLED"}
        r = context.scene.render
        try:
            ob = importer.import_cache(
                context, self.cache_path, r.fps / r.fps_base, name=f"{self.source.name}_exploded"
            )
        except (importer.ImportError_, cache.CacheError, OSError) as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        _reuse_materials(ob, self.source)
        if context.scene.exploder.hide_source:
            self.source.hide_set(True)
        self.report(
            {"INFO"},
            f"Exploded {self.source.name}: {len(ob.data.vertices) // 3} "
            f"fragments in {self.cache_path}",
        )
        return {"FINISHED"}

    def execute(self, context: bpy.types.Context) -> set[str]:
        if not self._begin(context):
            return {"CANCELLED"}
        return self._finish(context, self.job.wait())

    def invoke(self, context: bpy.types.Context, _event: Any) -> set[str]:
        if context.window is None:  # no event loop (background): run it through
            return self.execute(context)
        if not self._begin(context):
            return {"CANCELLED"}
        wm = context.window_manager
        self._timer = wm.event_timer_add(0.1, window=context.window)
        wm.modal_handler_add(self)
        wm.progress_begin(0, 100)
        return {"RUNNING_MODAL"}

    def _end_ui(self, context: bpy.types.Context) -> None:
        wm = context.window_manager
        wm.event_timer_remove(self._timer)
        wm.progress_end()
        context.workspace.status_text_set(None)
        for area in context.screen.areas if context.screen else []:
            area.tag_redraw()

    def modal(self, context: bpy.types.Context, event: Any) -> set[str]:
        if event.type == "ESC" or _state["cancel"]:
            self._end_ui(context)
            self.job.cancel()
            _state["job"], _state["cancel"] = None, False
            self.report({"WARNING"}, "Explode cancelled")
            return {"CANCELLED"}
        if event.type != "TIMER":
            return {"PASS_THROUGH"}
        rc = self.job.poll()
        if rc is not None:
            self._end_ui(context)
            return self._finish(context, rc)
        frac = self.job.fraction()
        if frac is None:
            text = "Exploder: starting…  (Esc to cancel)"
        else:
            context.window_manager.progress_update(int(frac * 100))
            text = f"Exploder: {self.job.done}/{self.job.total} frames simulated  (Esc to cancel)"
        context.workspace.status_text_set(text)
        for area in context.screen.areas:
            if area.type == "VIEW_3D":
                area.tag_redraw()
        return {"PASS_THROUGH"}


class EXPLODER_PT_panel(bpy.types.Panel):
    bl_label = "Explode"
    bl_idname = "EXPLODER_PT_panel"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Exploder"

    def draw(self, context: bpy.types.Context) -> None:
        layout = self.layout
        s = context.scene.exploder
        ob = context.active_object
        layout.operator(EXPLODER_OT_add_bomb.bl_idname, icon="EMPTY_AXIS")
        if ob is not None and ob.get(BOMB_TAG):
            box = layout.box()
            box.label(text=f"Bomb {ob.name}")
            for sym in scene_toml.BOMB_DEFAULTS:
                box.prop(ob, f'["{sym}"]', text=sym)
        layout.label(text=f"{len(bombs(context.scene))} bomb(s) in the scene")
        layout.prop(s, "ground")
        col = layout.column(align=True)
        col.prop(s, "rotation")
        col.prop(s, "gravity")
        layout.prop(s, "subdivision")
        row = layout.row(align=True)
        row.prop(s, "frame_start")
        row.prop(s, "frame_end")
        layout.prop(s, "format")
        layout.prop(s, "output_dir")
        layout.prop(s, "hide_source")
        job = running_job()
        if job is None:
            text = f"Explode {ob.name}" if ob is not None and ob.type == "MESH" else "Explode"
            layout.operator(EXPLODER_OT_explode.bl_idname, text=text, icon="FORCE_FORCE")
        else:
            frac = job.fraction()
            layout.label(text=f"{job.done}/{job.total} frames" if frac is not None else "running")
            layout.operator(EXPLODER_OT_cancel.bl_idname, icon="CANCEL")


classes = (
    ExploderSettings,
    EXPLODER_OT_add_bomb,
    EXPLODER_OT_cancel,
    EXPLODER_OT_explode,
    EXPLODER_PT_panel,
)
