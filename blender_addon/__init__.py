"""Ray-march scene importer: File > Import > Ray-march scene (.toml), or drag a .toml
into the 3D viewport.

Builds every top-level object of a workbook scene as one mesh made by manifold3d
(or, as an option, with Blender's own Boolean modifier), with the scene's camera,
lights, materials and world, so the meshes can be compared with the marcher's
images.  See build.py for what maps to what.
"""

import os

import bpy
from bpy.props import BoolProperty, CollectionProperty, EnumProperty, FloatProperty, StringProperty
from bpy_extras.io_utils import ImportHelper

from . import build
from ._core import mesh, schema


class IMPORT_SCENE_OT_raymarch(bpy.types.Operator, ImportHelper):  # noqa: N801 - Blender's naming rule
    """Import ray-marching workbook scenes as manifold3d meshes"""

    bl_idname = "import_scene.raymarch"
    bl_label = "Import Ray-march scene"
    bl_options = {"REGISTER", "UNDO", "PRESET"}  # noqa: RUF012 - the form Blender reads

    filename_ext = ".toml"
    filter_glob: StringProperty(default="*.toml", options={"HIDDEN"})
    files: CollectionProperty(type=bpy.types.OperatorFileListElement, options={"HIDDEN", "SKIP_SAVE"})
    directory: StringProperty(subtype="DIR_PATH", options={"HIDDEN", "SKIP_SAVE"})
    booleans: EnumProperty(
        name="CSG with",
        items=[("MANIFOLD3D", "manifold3d", "manifold3d booleans (level sets for smooth CSG)"),
               ("MANIFOLD", "Boolean modifier (Manifold)", "Blender's Boolean modifier, Manifold solver"),
               ("EXACT", "Boolean modifier (Exact)", "Blender's Boolean modifier, Exact solver")],
        default="MANIFOLD3D")
    look: EnumProperty(
        name="Look",
        items=[("MATCH", "Match the marcher", "The marcher's shading equation term by term, for comparison "
                                              "(Cycles: ambient as emission, no indirect diffuse light)"),
               ("PRINCIPLED", "Principled BSDF", "Ordinary Principled materials: the shapes match, the look "
                                                 "does not")],
        default="MATCH")
    empty: EnumProperty(
        name="Empty results",
        items=[("KEEP", "Keep as empty objects", "A CSG result with nothing inside becomes an empty mesh object"),
               ("SKIP", "Skip them", "A CSG result with nothing inside is left out")],
        default="KEEP", description="What to do with a CSG result that is empty (a warning names it either way)")
    tolerance: FloatProperty(name="Tessellation tolerance", default=mesh.DEFAULT_TOLERANCE,
                             min=mesh.FINEST_TOLERANCE, max=0.1,
                             description="Largest distance between the mesh and the true surface, relative to "
                                         "the camera's distance from its target")
    sharp_angle: FloatProperty(name="Sharp edges above", default=0.5235988, min=0.0, max=3.1415927,
                               subtype="ANGLE", description="Edges whose faces meet at a larger angle are marked "
                                                            "sharp; planar pieces then look flat, curved ones smooth")
    set_resolution: BoolProperty(name="Set resolution", default=True,
                                 description="Set the render resolution to the scene's")
    set_world: BoolProperty(name="Set world", default=True, description="Replace the world with the scene's "
                                                                         "background")
    set_colour_management: BoolProperty(name="Set colour management", default=True,
                                        description="Standard view transform, no look, exposure 0 (needed to "
                                                    "compare colours with the marcher)")
    set_camera: BoolProperty(name="Set active camera", default=True,
                             description="Make the scene's camera the active one")

    def paths(self) -> list[str]:
        names = [f.name for f in self.files if f.name]
        if names and self.directory:
            return [os.path.join(self.directory, name) for name in names]
        return [self.filepath]

    def execute(self, context):
        for imported, path in enumerate(self.paths()):
            options = build.Options(
                booleans=self.booleans, tolerance=self.tolerance, empty=self.empty, look=self.look,
                sharp_angle=self.sharp_angle * 180.0 / 3.141592653589793, set_resolution=self.set_resolution,
                set_world=self.set_world, set_colour_management=self.set_colour_management,
                set_camera=self.set_camera)
            try:
                build.import_scene(path, context.scene, options=options)
            except (schema.SceneError, mesh.MeshError, build.BuildError) as err:
                self.report({"ERROR"}, str(err))
                return {"CANCELLED"} if not imported else {"FINISHED"}
            for warning in options.warnings:
                self.report({"WARNING"}, warning)
        return {"FINISHED"}


class IO_FH_raymarch(bpy.types.FileHandler):  # noqa: N801 - Blender's naming rule
    """Drag and drop .toml scene files into the viewport."""

    bl_idname = "IO_FH_raymarch"
    bl_label = "Ray-march scene"
    bl_import_operator = IMPORT_SCENE_OT_raymarch.bl_idname
    bl_file_extensions = ".toml"

    @classmethod
    def poll_drop(cls, context):
        return context.area is not None and context.area.type == "VIEW_3D"


def menu_import(self, context):
    self.layout.operator(IMPORT_SCENE_OT_raymarch.bl_idname, text="Ray-march scene (.toml)")


CLASSES = (IMPORT_SCENE_OT_raymarch, IO_FH_raymarch)


def register():
    for cls in CLASSES:
        bpy.utils.register_class(cls)
    bpy.types.TOPBAR_MT_file_import.append(menu_import)


def unregister():
    bpy.types.TOPBAR_MT_file_import.remove(menu_import)
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
