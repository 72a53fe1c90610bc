"""The add-on's tests, run inside a real Blender:

    blender -b --factory-startup --python-exit-code 1 --python run_tests.py -- \
        --exploder BIN --zip exploder_blender.zip --work DIR
    python -c 'import bpy' ...  (the bpy wheel: python run_tests.py -- same arguments)

The add-on is installed from the zip. Caches are made with the real exploder binary and
read back here by an independent reader (numpy on the documented layouts), not by the
add-on's code (plain `struct`/`array`: Debian's Blender 3.4 has no numpy). Any failure
exits non-zero.
"""

import argparse
import os
import re
import shutil
import struct
import subprocess
import sys
import time
import traceback
from array import array
from collections.abc import Callable

import bpy
import mathutils

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))
FRAMES = 10


def args() -> argparse.Namespace:
    argv = sys.argv[sys.argv.index("--") + 1 :] if "--" in sys.argv else sys.argv[1:]
    p = argparse.ArgumentParser()
    p.add_argument("--exploder", required=True)
    p.add_argument("--zip", required=True)
    p.add_argument("--work", required=True)
    return p.parse_args(argv)


A = args()


def exploder(*argv: str) -> str:
    o = subprocess.run([A.exploder, *argv], cwd=REPO, capture_output=True, text=True)
    assert o.returncode == 0, f"exploder {argv}: {o.returncode}\n{o.stderr}"
    return o.stdout


def _floats(raw: bytes, big: bool) -> array:
    out = array("f", raw)
    if big != (sys.byteorder == "big"):
        out.byteswap()
    return out


def read_pc2(path: str) -> tuple[int, list[array]]:
    """Start frame and each sample's flat xyz, from the PC2 layout."""
    raw = open(path, "rb").read()
    assert raw[:12] == b"POINTCACHE2\0"
    version, points, start, rate, samples = struct.unpack("<iiffi", raw[12:32])
    assert (version, rate) == (1, 1.0)
    assert len(raw) == 32 + 12 * points * samples
    block = 12 * points
    frames = [_floats(raw[32 + k * block : 32 + (k + 1) * block], False) for k in range(samples)]
    return round(start), frames


def read_mdd(path: str) -> tuple[list[float], list[array]]:
    """Times and each frame's flat xyz, from the MDD layout."""
    raw = open(path, "rb").read()
    frames, points = struct.unpack(">ii", raw[:8])
    times = list(struct.unpack(f">{frames}f", raw[8 : 8 + 4 * frames]))
    at, block = 8 + 4 * frames, 12 * points
    assert len(raw) == at + block * frames
    data = [_floats(raw[at + k * block : at + (k + 1) * block], True) for k in range(frames)]
    return times, data


def fresh() -> None:
    """An empty scene at 60 fps with the panel's defaults (keeps the add-on enabled)."""
    for coll in (bpy.data.objects, bpy.data.meshes, bpy.data.materials, bpy.data.images):
        for item in list(coll):
            coll.remove(item)
    sc = bpy.context.scene
    sc.render.fps, sc.render.fps_base = 60, 1.0
    sc.frame_start, sc.frame_end = 1, 250
    for prop in (
        "ground",
        "rotation",
        "gravity",
        "subdivision",
        "frame_start",
        "frame_end",
        "format",
        "output_dir",
        "hide_source",
    ):
        sc.exploder.property_unset(prop)


def evaluated_co(ob: bpy.types.Object) -> array:
    dg = bpy.context.evaluated_depsgraph_get()
    ev = ob.evaluated_get(dg)
    me = ev.to_mesh()
    co = array("f", [0.0]) * (len(me.vertices) * 3)
    me.vertices.foreach_get("co", co)
    ev.to_mesh_clear()
    return co


def check_frames(ob: bpy.types.Object, data: list[array], start: int) -> None:
    """At Blender frame k the evaluated mesh is the cache's frame k, and the object
    turns the Y-up points Z up."""
    n = len(data)
    for k in (start, start + n // 2, start + n - 1):
        bpy.context.scene.frame_set(k)
        co = evaluated_co(ob)
        want = data[k - start]
        assert len(co) == len(want)
        err = max(abs(a - b) for a, b in zip(co, want, strict=True))
        assert err <= 1e-6, f"frame {k}: max error {err}"
        for v in range(4):
            x, y, z = want[3 * v : 3 * v + 3]
            world = ob.matrix_world @ mathutils.Vector(co[3 * v : 3 * v + 3])
            assert (world - mathutils.Vector((x, -z, y))).length <= 1e-6, (world, x, y, z)


def check_modifier(ob: bpy.types.Object, fmt: str, path: str, start: int) -> None:
    mods = [m for m in ob.modifiers if m.type == "MESH_CACHE"]
    assert len(mods) == 1, list(ob.modifiers)
    m = mods[0]
    assert (m.cache_format, m.time_mode, m.play_mode) == (fmt, "FRAME", "SCENE")
    assert (m.frame_start, m.frame_scale) == (start, 1.0)
    assert os.path.samefile(bpy.path.abspath(m.filepath), path)


def import_one(path: str) -> bpy.types.Object:
    before = set(bpy.data.objects)
    r = bpy.ops.import_scene.exploder_cache(filepath=path)
    assert r == {"FINISHED"}, r
    new = [o for o in bpy.data.objects if o not in before]
    assert len(new) == 1, new
    return new[0]


def check_auto_smooth_limit(path: str) -> None:
    """The same cache imported with the limit below its face count."""
    from exploder_blender import importer

    limit = importer.AUTO_SMOOTH_FACES
    importer.AUTO_SMOOTH_FACES = 1000
    try:
        ob = import_one(path)
    finally:
        importer.AUTO_SMOOTH_FACES = limit
    me = ob.data
    assert me.has_custom_normals
    if bpy.app.version < (4, 1, 0):
        assert not me.use_auto_smooth
    else:
        assert not hasattr(me, "use_auto_smooth")
    bpy.data.objects.remove(ob)


def test_import_pc2_textured() -> None:
    """A chunk (frames 4..=9) of the textured scene: look and frames."""
    fresh()
    path = os.path.join(A.work, "textured.pc2")
    out = exploder(
        "export",
        "assets/scenes/textured.toml",
        "-o",
        path,
        "--engine",
        "cpu",
        "--frames",
        str(FRAMES),
        "--start-frame",
        "4",
        "--overwrite",
    )
    fragments = int(re.search(r"exported\s+(\d+) fragments", out).group(1))
    assert fragments == 19872, out
    start, data = read_pc2(path)
    assert (start, len(data), len(data[0])) == (4, 6, 9 * fragments)
    ob = import_one(path)
    me = ob.data
    assert (len(me.vertices), len(me.polygons)) == (3 * fragments, fragments)
    check_modifier(ob, "PC2", path, 4)
    sc = bpy.context.scene
    assert (sc.frame_start, sc.frame_end) == (4, 9), (sc.frame_start, sc.frame_end)
    check_frames(ob, data, 4)
    # Vertex 3i+j is the cache's point: loops in order, nothing merged.
    loops = array("i", [0]) * len(me.loops)
    me.loops.foreach_get("vertex_index", loops)
    assert loops == array("i", range(3 * fragments))
    # The look: UVs as the OBJ's vt per corner, custom normals, the material with its
    # texture bound to every face.
    assert len(me.uv_layers) == 1
    vt = [ln.split()[1:3] for ln in open(path[:-4] + ".obj") if ln.startswith("vt ")]
    uv = array("f", [0.0]) * (2 * len(me.loops))
    me.uv_layers[0].data.foreach_get("uv", uv)
    assert len(vt) == len(me.loops)
    for c in (0, 1, len(vt) - 1):
        assert abs(uv[2 * c] - float(vt[c][0])) + abs(uv[2 * c + 1] - float(vt[c][1])) < 1e-6
    assert me.has_custom_normals
    # Blender < 4.1: Auto Smooth on at this size (19 872 faces); above the importer's
    # limit the normals stay but Auto Smooth starts off (fast frame changes).
    assert getattr(me, "use_auto_smooth", True)
    check_auto_smooth_limit(path)
    mats = [m for m in me.materials if m is not None]
    assert len(mats) >= 1, list(me.materials)
    tex = [n for n in mats[0].node_tree.nodes if n.type == "TEX_IMAGE"]
    assert len(tex) == 1 and tex[0].image is not None, tex
    assert tex[0].image.size[0] > 0, "texture loads"
    idx = array("i", [0]) * len(me.polygons)
    me.polygons.foreach_get("material_index", idx)
    assert max(idx) < len(me.materials)
    mtl = open(path[:-4] + ".mtl").read()
    assert len(me.materials) == mtl.count("newmtl"), (len(me.materials), mtl)


def test_import_mdd() -> None:
    """The two-bombs scene as MDD: frame rate from the times, frames 0..=9."""
    fresh()
    bpy.context.scene.render.fps = 24
    path = os.path.join(A.work, "two_bombs.mdd")
    exploder(
        "export",
        "assets/scenes/two_bombs.toml",
        "-o",
        path,
        "--engine",
        "cpu",
        "--frames",
        str(FRAMES),
        "--overwrite",
    )
    times, data = read_mdd(path)
    assert (len(data), len(data[0])) == (FRAMES, 9 * 58784)
    assert abs(times[1] - 1 / 60) < 1e-7
    ob = import_one(path)
    assert len(ob.data.vertices) == 3 * 58784
    check_modifier(ob, "MDD", path, 0)
    sc = bpy.context.scene
    assert (sc.render.fps, sc.render.fps_base, sc.frame_start, sc.frame_end) == (60, 1.0, 0, 9)
    check_frames(ob, data, 0)


def test_mismatched_cache() -> None:
    fresh()
    src = os.path.join(A.work, "two_bombs.mdd")
    bad = os.path.join(A.work, "bad.mdd")
    shutil.copy(src, bad)
    with open(os.path.join(A.work, "bad.obj"), "w") as f:
        f.write("o x\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    try:
        bpy.ops.import_scene.exploder_cache(filepath=bad)
    except RuntimeError as e:
        assert "bad.mdd has 176352 points but bad.obj has 3 vertices" in str(e), e
    else:
        raise AssertionError("a mismatched cache must be refused")


def tiny_scene(eps: float = 0.3) -> bpy.types.Object:
    """An icosphere (20 triangles) above a plane, with two bombs."""
    fresh()
    bpy.ops.mesh.primitive_plane_add(size=6, location=(0, 0, -1.5))
    plane = bpy.context.active_object
    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=1, radius=1.0, location=(0.2, 0.1, 0.3))
    ob = bpy.context.active_object
    ob.data.materials.append(bpy.data.materials.new("Stone"))
    bpy.ops.exploder.add_bomb()
    bomb = bpy.context.scene.objects["Bomb"]
    bomb.location = (0.3, -0.2, 0.1)
    bomb["ε"] = eps
    bomb["p"] = 10.0
    bpy.ops.exploder.add_bomb()  # a second one, later, with the model's defaults
    second = bpy.context.scene.objects["Bomb.001"]
    second.location, second["t"] = (-0.4, 0.3, 0.5), 0.1
    s = bpy.context.scene.exploder
    s.ground, s.rotation, s.gravity, s.subdivision = plane, True, 9.81, 2
    s.frame_start, s.frame_end, s.output_dir = 0, 12, os.path.join(A.work, "explode")
    bpy.context.view_layer.objects.active = ob
    return ob


def test_explode() -> None:
    """Explode end to end; the result equals the CLI run of the scene it wrote."""
    ob = tiny_scene()
    assert bpy.ops.exploder.explode() == {"FINISHED"}
    res = bpy.context.scene.objects[f"{ob.name}_exploded"]
    assert len(res.data.vertices) == 3 * 20 * 4
    path = bpy.path.abspath(res.modifiers[0].filepath)
    work = os.path.dirname(path)
    toml = open(os.path.join(work, "scene.toml")).read()
    assert "[ground]\nheight = -1.5" in toml and "gravity = [0.0, -9.81, 0.0]" in toml, toml
    assert "start = 0.0\nduration = 0.3\na = 1.0\nb = 0.0\nc = 0.05\nexpansion = 10.0" in toml
    assert "position = [0.3, 0.1, 0.2]" in toml and toml.count("[[bomb]]") == 2
    assert "position = [-0.4, 0.5, -0.3]\nstart = 0.1\nduration = 0.4\na = 1.0" in toml
    cli = os.path.join(A.work, "cli.pc2")
    exploder(
        "export",
        os.path.join(work, "scene.toml"),
        "-o",
        cli,
        "--engine",
        "cpu",
        "--frames",
        "13",
        "--overwrite",
    )
    assert open(cli, "rb").read() == open(path, "rb").read()
    start, data = read_pc2(path)
    assert (len(data), len(data[0])) == (13, 720)
    check_frames(res, data, start)
    # The mesh was written in world space, Y up: the sphere's centre (0.2, 0.1, 0.3).
    v = [ln.split()[1:] for ln in open(os.path.join(work, "mesh.obj")) if ln[:2] == "v "]
    mean = [sum(float(p[i]) for p in v) / len(v) for i in range(3)]
    assert max(abs(m - w) for m, w in zip(mean, (0.2, 0.3, -0.1), strict=True)) < 1e-6, mean
    assert ob.hide_get()
    # The source's material, not exploder's stand-in, is on the fragments.
    assert list(res.data.materials) == [bpy.data.materials["Stone"]], list(res.data.materials)
    assert not [m for m in bpy.data.materials if m.name.startswith("slot_")]


def test_explode_error() -> None:
    """exploder's `error:` line comes back as the operator's error report."""
    tiny_scene(eps=-1.0)
    base = os.path.join(A.work, "explode")
    before = set(os.listdir(base)) if os.path.isdir(base) else set()
    try:
        bpy.ops.exploder.explode()
    except RuntimeError as e:
        msg = str(e)
        assert "exploder failed: error:" in msg and 'bomb[0] ("Bomb").duration' in msg, msg
    else:
        raise AssertionError("a bad bomb must fail")
    assert set(os.listdir(base)) == before, "the failed run's folder is removed"
    # A bomb property that is not a number, and a missing binary: reported, no folder left.
    bomb = bpy.context.scene.objects["Bomb"]
    bomb["ε"] = "soon"
    expect_error("bomb \"Bomb\": ε = 'soon' is not a number")
    bomb["ε"] = 0.3
    prefs = bpy.context.preferences.addons["exploder_blender"].preferences
    prefs.exploder_path = os.path.join(A.work, "no-such-exploder")
    try:
        expect_error("cannot run exploder (")
    finally:
        prefs.exploder_path = A.exploder
    assert set(os.listdir(base)) == before, "no folder is left behind"


def expect_error(text: str) -> None:
    try:
        bpy.ops.exploder.explode()
    except RuntimeError as e:
        assert text in str(e), e
    else:
        raise AssertionError(f"expected an error report with {text!r}")


def test_cancel() -> None:
    """Cancel stops a long run (with progress seen first) and removes its folder."""
    from exploder_blender import explode

    ob = tiny_scene()
    s = bpy.context.scene.exploder
    s.subdivision, s.frame_end = 16, 20000
    job, path = explode.start(bpy.context, ob)
    end = time.monotonic() + 60
    while job.done == 0 and job.poll() is None and time.monotonic() < end:
        time.sleep(0.05)
    assert job.poll() is None, job.stderr_text()
    assert job.done > 0 and job.total == 20001, (job.done, job.total, job.stderr_text())
    job.cancel()
    assert job.proc.returncode is not None
    assert not os.path.exists(os.path.dirname(path))


def install() -> None:
    """Installs and enables the add-on from the zip, pointed at the exploder binary."""
    bpy.ops.preferences.addon_install(filepath=A.zip, overwrite=True)
    bpy.ops.preferences.addon_enable(module="exploder_blender")
    prefs = bpy.context.preferences.addons["exploder_blender"].preferences
    prefs.exploder_path, prefs.engine = A.exploder, "cpu"


def main() -> None:
    print(f"Blender {bpy.app.version_string}, Python {sys.version.split()[0]}")
    os.makedirs(A.work, exist_ok=True)
    install()
    tests: list[Callable[[], None]] = [
        test_import_pc2_textured,
        test_import_mdd,
        test_mismatched_cache,
        test_explode,
        test_explode_error,
        test_cancel,
    ]
    failed = []
    for t in tests:
        t0 = time.monotonic()
        try:
            t()
            print(f"ok   {t.__name__} ({time.monotonic() - t0:.1f} s)")
        except Exception:
            traceback.print_exc()
            print(f"FAIL {t.__name__}")
            failed.append(t.__name__)
    print(f"{len(tests) - len(failed)} passed, {len(failed)} failed")
    sys.exit(1 if failed else 0)


main()
