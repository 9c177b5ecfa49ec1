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

from . import build, marcher
from ._core import mesh, schema
from .job import Job

FAILURES = (schema.SceneError, mesh.MeshError, build.BuildError)


class IMPORT_SCENE_OT_raymarch(bpy.types.Operator, ImportHelper):  # noqa: N801 - Blender's naming rule
    """Import ray-marching workbook scenes as manifold3d meshes"""

    bl_idname = "import_scene.raymarch"
    bl_label = "Import Ray-march scene"
    bl_options = {"REGISTER", "UNDO", "PRESET"}  # noqa: RUF012 - the form Blender reads

    filename_ext = ".toml"
    filter_glob: StringProperty(default="*.toml", options={"HIDDEN"})
    files: CollectionProperty(type=bpy.types.OperatorFileListElement, options={"HIDDEN", "SKIP_SAVE"})
    directory: StringProperty(subtype="DIR_PATH", options={"HIDDEN", "SKIP_SAVE"})
    interactive: BoolProperty(default=False, options={"HIDDEN", "SKIP_SAVE"},
                              description="Started from the UI: mesh on a worker thread, Esc stops")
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
    into: EnumProperty(
        name="Import into",
        items=[("AUTO", "A new scene for the match look", "The match look gets a Blender scene of its own (the "
                                                          "file's objects would change the picture); Principled "
                                                          "goes into the current scene"),
               ("NEW", "A new scene", "A Blender scene of its own, with its camera and world: the file's objects "
                                      "neither show in it nor are touched"),
               ("CURRENT", "The current scene", "Beside the objects already there (a warning says when they "
                                                "would change the match)")],
        default="AUTO")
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
    set_engine: BoolProperty(name="Switch to Cycles", default=True,
                             description="Match look: set the render engine to Cycles, which the look is built "
                                         "for (off: a warning says the engine differs)")
    set_light_paths: BoolProperty(name="Set Cycles light paths", default=True,
                                  description="Match look: Cycles' bounces as the marcher's (max, glossy = its "
                                              "bounces; diffuse, transmission, volume, transparent = 0), caustics "
                                              "on, pixel filter 0.01 px, light threshold 0")
    set_resolution: BoolProperty(name="Set resolution", default=True,
                                 description="Set the render resolution to the scene's, at 100%")
    set_world: BoolProperty(name="Set world", default=True,
                            description="Replace the world with the scene's background (the file's own world keeps "
                                        "a fake user)")
    set_colour_management: BoolProperty(name="Set colour management", default=True,
                                        description="Standard view transform, no look, exposure 0, gamma 1, sRGB "
                                                    "display (needed to compare colours with the marcher)")
    set_camera: BoolProperty(name="Set active camera", default=True,
                             description="Make the scene's camera the active one")

    def paths(self) -> list[str]:
        names = [f.name for f in self.files if f.name]
        if names and self.directory:
            return [os.path.join(self.directory, name) for name in names]
        return [self.filepath]

    def build_options(self) -> build.Options:
        return build.Options(
            booleans=self.booleans, tolerance=self.tolerance, empty=self.empty, look=self.look,
            sharp_angle=self.sharp_angle * 180.0 / 3.141592653589793, into=self.into, set_engine=self.set_engine,
            set_light_paths=self.set_light_paths, set_resolution=self.set_resolution, set_world=self.set_world,
            set_colour_management=self.set_colour_management, set_camera=self.set_camera)

    def invoke(self, context, event):
        self.interactive = True
        return ImportHelper.invoke(self, context, event)

    def execute(self, context):
        self.queue, self.done, self.failed = self.paths(), [], []
        wm = context.window_manager
        if self.interactive and not bpy.app.background and context.window is not None:
            self.job = None
            self.timer = wm.event_timer_add(0.1, window=context.window)
            wm.modal_handler_add(self)
            wm.progress_begin(0, 1000)
            return {"RUNNING_MODAL"}
        wm.progress_begin(0, 1000)
        try:
            for k, path in enumerate(self.queue):
                def show(fraction, what, k=k):
                    wm.progress_update(int(1000 * (k + fraction) / len(self.queue)))
                    return False

                try:
                    options = self.build_options()
                    build.import_scene(path, context.scene, options=options, progress=show)
                except FAILURES as err:
                    self.failed.append((path, str(err)))
                else:
                    self.imported(path, options)
        finally:
            wm.progress_end()
        return self.summary()

    def modal(self, context, event):
        if event.type == "ESC" and self.job is not None:
            self.job.cancel()
            return {"RUNNING_MODAL"}
        if event.type != "TIMER":
            return {"RUNNING_MODAL"}  # the file stays as it is until the build is placed
        wm = context.window_manager
        if self.job is None:
            path, options = self.queue[len(self.done) + len(self.failed)], self.build_options()
            self.job = Job(lambda hook: build.prepare(path, options, hook), path, options).start()
        k = len(self.done) + len(self.failed)
        wm.progress_update(int(1000 * (k + build.PREPARED_SHARE * self.job.fraction) / len(self.queue)))
        if not self.job.finished():
            return {"RUNNING_MODAL"}
        job, self.job = self.job, None
        if isinstance(job.error, build.Cancelled):
            self.failed.append((job.path, f"{job.path}: stopped (Esc); nothing of it was imported"))
            self.queue = self.queue[:len(self.done) + len(self.failed)]
        elif job.error is not None:
            self.failed.append((job.path, str(job.error) if isinstance(job.error, FAILURES) else
                                f"{job.path}: the build failed: {type(job.error).__name__}: {job.error}"))
        else:
            try:
                build.place(job.result, context.scene, job.options)
            except FAILURES as err:
                self.failed.append((job.path, str(err)))
            else:
                self.imported(job.path, job.options)
        if len(self.done) + len(self.failed) < len(self.queue):
            return {"RUNNING_MODAL"}
        wm.event_timer_remove(self.timer)
        wm.progress_end()
        return self.summary()

    def imported(self, path: str, options: build.Options) -> None:
        self.done.append(path)
        for warning in options.warnings:
            self.report({"WARNING"}, warning)

    def summary(self) -> set[str]:
        """One message per failed file, then one line for the whole import."""
        for _, message in self.failed:
            self.report({"ERROR"}, message)
        if len(self.queue) > 1 or (self.failed and self.done):
            names = ", ".join(os.path.basename(path) for path, _ in self.failed)
            self.report({"ERROR"} if self.failed else {"INFO"},
                        f"Imported {len(self.done)} of {len(self.queue)} scene files"
                        + (f"; {len(self.failed)} failed: {names}" if self.failed else ""))
        return {"FINISHED"} if self.done else {"CANCELLED"}


class RENDER_OT_raymarch_as_marcher(bpy.types.Operator):  # noqa: N801 - Blender's naming rule
    """Render the scene's camera with Cycles one light at a time and sum the passes, as the marcher sums its
    lights: the match look's picture without the speckle of several lights (into the image "Render as the
    marcher")"""

    bl_idname = "render.raymarch_as_marcher"
    bl_label = "Render as the Marcher"

    @classmethod
    def poll(cls, context):
        return context.scene is not None and context.scene.camera is not None

    def execute(self, context):
        wm = context.window_manager
        lights = len(marcher.lights_of(context.scene))
        passes = lights + 1 if lights > 1 else 1
        wm.progress_begin(0, passes)
        try:
            image = marcher.render_as_marcher(context.scene, lambda done, total: wm.progress_update(done))
        finally:
            wm.progress_end()
        for area in (context.screen.areas if context.screen else []):
            if area.type == "IMAGE_EDITOR":
                area.spaces.active.image = image
                break
        self.report({"INFO"}, f"Rendered {passes} pass(es) into the image '{image.name}' "
                              "(Image Editor; Image > Save As to keep it)")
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


def menu_render(self, context):
    self.layout.operator(RENDER_OT_raymarch_as_marcher.bl_idname, icon="RENDER_STILL")


CLASSES = (IMPORT_SCENE_OT_raymarch, RENDER_OT_raymarch_as_marcher, IO_FH_raymarch)


def register():
    for cls in CLASSES:
        bpy.utils.register_class(cls)
    bpy.types.TOPBAR_MT_file_import.append(menu_import)
    bpy.types.TOPBAR_MT_render.append(menu_render)


def unregister():
    bpy.types.TOPBAR_MT_render.remove(menu_render)
    bpy.types.TOPBAR_MT_file_import.remove(menu_import)
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
