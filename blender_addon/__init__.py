"""Ray-march scene importer: File > Import > Ray-march scene (.toml).

Builds every top-level object of a workbook scene as one mesh made by manifold3d
(or, as an option, with Blender's own Boolean modifier), with the scene's camera,
lights, materials and world, so the meshes can be compared with the marcher's
images.  See build.py for what maps to what.
"""

import bpy
from bpy.props import EnumProperty, FloatProperty, StringProperty
from bpy_extras.io_utils import ImportHelper

from . import build
from ._core import mesh, schema


class IMPORT_SCENE_OT_raymarch(bpy.types.Operator, ImportHelper):  # noqa: N801 - Blender's naming rule
    """Import a ray-marching workbook scene as manifold3d meshes"""

    bl_idname = "import_scene.raymarch"
    bl_label = "Import Ray-march scene"
    bl_options = {"REGISTER", "UNDO"}  # noqa: RUF012 - the form Blender reads

    filename_ext = ".toml"
    filter_glob: StringProperty(default="*.toml", options={"HIDDEN"})
    booleans: EnumProperty(
        name="CSG with",
        items=[("MANIFOLD3D", "manifold3d", "manifold3d booleans (level sets for smooth CSG)"),
               ("MANIFOLD", "Boolean modifier (Manifold)", "Blender's Boolean modifier, Manifold solver"),
               ("EXACT", "Boolean modifier (Exact)", "Blender's Boolean modifier, Exact solver")],
        default="MANIFOLD3D")
    tolerance: FloatProperty(name="Tessellation tolerance", default=mesh.DEFAULT_TOLERANCE, min=1e-6, max=0.1,
                             description="Largest distance between the mesh and the true surface, relative to "
                                         "the camera's distance from its target")

    def execute(self, context):
        try:
            build.import_scene(self.filepath, context.scene, self.booleans, self.tolerance)
        except (schema.SceneError, mesh.MeshError, build.BuildError) as err:
            self.report({"ERROR"}, str(err))
            return {"CANCELLED"}
        return {"FINISHED"}


def menu_import(self, context):
    self.layout.operator(IMPORT_SCENE_OT_raymarch.bl_idname, text="Ray-march scene (.toml)")


def register():
    bpy.utils.register_class(IMPORT_SCENE_OT_raymarch)
    bpy.types.TOPBAR_MT_file_import.append(menu_import)


def unregister():
    bpy.types.TOPBAR_MT_file_import.remove(menu_import)
    bpy.utils.unregister_class(IMPORT_SCENE_OT_raymarch)
