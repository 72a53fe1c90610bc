"""Exploder for Blender: File > Import > Exploder cache (.pc2/.mdd), and the Explode
panel (3D view sidebar, "Exploder" tab) that runs the `exploder` binary.

A legacy add-on (`bl_info`): Blender 3.4 needs it, and Blender 4.2+ still installs
such zips through Preferences > Add-ons > Install from Disk.
"""

import bpy
from bpy.props import EnumProperty, PointerProperty, StringProperty

from . import explode, importer

bl_info = {
    "name": "Exploder",
    "author": "Exploder contributors",
    "version": (0, 1, 0),
    "blender": (3, 4, 1),
    "location": "File > Import > Exploder cache; 3D View > Sidebar > Exploder",
    "description": "Import Exploder point caches and explode meshes with the exploder binary",
    "category": "Import-Export",
}


class ExploderPreferences(bpy.types.AddonPreferences):
    bl_idname = __package__

    exploder_path: StringProperty(
        name="exploder binary",
        subtype="FILE_PATH",
        default="exploder",
        description="Path of the exploder binary (a bare name is looked up on PATH)",
    )
    engine: EnumProperty(
        name="Engine",
        items=[
            ("auto", "Auto", "The GPU engine on a hardware GPU, else the CPU engine"),
            ("cpu", "CPU", ""),
            ("gpu", "GPU", ""),
        ],
    )

    def draw(self, _context: bpy.types.Context) -> None:
        self.layout.prop(self, "exploder_path")
        self.layout.prop(self, "engine")


classes = (ExploderPreferences, importer.EXPLODER_OT_import_cache, *explode.classes)


def register() -> None:
    for cls in classes:
        bpy.utils.register_class(cls)
    bpy.types.Scene.exploder = PointerProperty(type=explode.ExploderSettings)
    bpy.types.TOPBAR_MT_file_import.append(importer.menu_import)


def unregister() -> None:
    bpy.types.TOPBAR_MT_file_import.remove(importer.menu_import)
    del bpy.types.Scene.exploder
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
