# How the Blender figures in docs/performance.md were measured: imports an
# `exploder export` .glb into an empty scene and times the import and frame changes
# (which evaluate every animated object, as timeline playback does).
#   blender -b --factory-startup --python docs/blender_import.py -- FILE.glb
import sys
import time

import numpy

# Debian 12's Blender 3.4 glTF add-on uses `numpy.bool`, which its numpy 1.24 removed.
if not hasattr(numpy, "bool"):
    numpy.bool = bool

import bpy  # noqa: E402

path = sys.argv[sys.argv.index("--") + 1]
bpy.ops.wm.read_factory_settings(use_empty=True)
t0 = time.time()
bpy.ops.import_scene.gltf(filepath=path)
t1 = time.time()
scene = bpy.context.scene
meshes = [o for o in scene.objects if o.type == "MESH"]
frames = 30
t2 = time.time()
for f in range(1, frames + 1):
    scene.frame_set(f * 5)
t3 = time.time()
print(
    f"RESULT meshes {len(meshes)} import {t1 - t0:.1f} s, "
    f"frame_set {(t3 - t2) / frames * 1000:.0f} ms/frame"
)
