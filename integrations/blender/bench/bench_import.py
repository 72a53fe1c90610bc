"""Times the add-on's import of a point cache, and of a glTF of the same scene, in a
real Blender (issue 25's performance figures; docs/performance.md):

    blender -b --factory-startup --python bench_import.py -- --zip Z --cache C [--glb G]
    python bench_import.py -- --zip Z --cache C [--glb G]   (the bpy wheel)

Prints one `result:` line per measurement. Not a test: nothing here asserts a time.
"""

import argparse
import statistics
import sys
import time

try:
    import numpy

    # Debian 12's Blender 3.4 glTF add-on uses `numpy.bool`, which its numpy 1.24 removed.
    if not hasattr(numpy, "bool"):
        numpy.bool = bool
except ImportError:
    numpy = None  # the cache import needs none; Blender's glTF importer needs it

import bpy


def args() -> argparse.Namespace:
    argv = sys.argv[sys.argv.index("--") + 1 :] if "--" in sys.argv else sys.argv[1:]
    p = argparse.ArgumentParser()
    p.add_argument("--zip", required=True)
    p.add_argument("--cache", required=True)
    p.add_argument("--glb")
    p.add_argument("--changes", type=int, default=20)
    return p.parse_args(argv)


def result(what: str, value: float, unit: str) -> None:
    print(f"result: {bpy.app.version_string}: {what}: {value:.4f} {unit}", flush=True)


def frame_changes(scene: bpy.types.Scene, n: int) -> list[float]:
    """Seconds per frame change: `frame_set` evaluates the depsgraph, so the Mesh Cache
    modifier reads its frame, as in timeline playback."""
    first, last = scene.frame_start, scene.frame_end
    frames = [first + (k * 7919) % (last - first + 1) for k in range(n)]
    out = []
    for k in frames:
        t = time.perf_counter()
        scene.frame_set(k)
        out.append(time.perf_counter() - t)
    return out


def bare_modifier(ob: bpy.types.Object) -> bpy.types.Object:
    """The same vertices as a plain mesh (no faces' look) with a bare Mesh Cache modifier
    on the same file: the floor a frame change cannot go below."""
    co = [0.0] * (3 * len(ob.data.vertices))
    ob.data.vertices.foreach_get("co", co)
    me = bpy.data.meshes.new("bare")
    me.vertices.add(len(co) // 3)
    me.vertices.foreach_set("co", co)
    bare = bpy.data.objects.new("bare", me)
    bpy.context.scene.collection.objects.link(bare)
    src = next(m for m in ob.modifiers if m.type == "MESH_CACHE")
    mod = bare.modifiers.new("cache", "MESH_CACHE")
    for k in ("cache_format", "filepath", "time_mode", "play_mode", "frame_start", "frame_scale"):
        setattr(mod, k, getattr(src, k))
    return bare


def main() -> None:
    a = args()
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.preferences.addon_install(filepath=a.zip, overwrite=True)
    bpy.ops.preferences.addon_enable(module="exploder_blender")
    t = time.perf_counter()
    r = bpy.ops.import_scene.exploder_cache(filepath=a.cache)
    result("cache import", time.perf_counter() - t, "s")
    assert r == {"FINISHED"}, r
    ob = bpy.context.selected_objects[0]
    result("vertices", len(ob.data.vertices), "")
    changes = frame_changes(bpy.context.scene, a.changes)
    result("cache frame change (median)", statistics.median(changes), "s")
    result("cache frame change (max)", max(changes), "s")
    if a.changes > 1:
        bare = bare_modifier(ob)
        ob.hide_viewport = True
        bpy.data.objects.remove(ob)
        changes = frame_changes(bpy.context.scene, a.changes)
        result("bare Mesh Cache frame change (median)", statistics.median(changes), "s")
        assert len(bare.data.vertices) > 0
    if a.glb:
        bpy.ops.wm.read_factory_settings(use_empty=True)
        t = time.perf_counter()
        bpy.ops.import_scene.gltf(filepath=a.glb)
        result("glTF import", time.perf_counter() - t, "s")
        result("glTF objects", len(bpy.data.objects), "")


main()
