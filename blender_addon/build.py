"""Build a workbook scene in Blender: meshes, materials, lights, camera, world.

What maps to what (Blender is Z-up; the scene is Y-up):

* **Axes.** Every object's matrix turns the scene's Y-up frame into Blender's Z-up
  one: (x, y, z) -> (x, -z, y), a quarter turn about X.  Mesh data stays in scene
  coordinates, so the scene's own SDF can be evaluated at its vertices.
* **Meshes.** One object per top-level node, built by manifold3d (raymarch_core/engines/mesh.py),
  or, with ``booleans`` = "MANIFOLD" or "EXACT", from one mesh per primitive combined
  by Blender's Boolean modifier with that solver (smooth CSG is always a level set).
  A CSG result that is empty (two disjoint spheres intersected) becomes an empty mesh
  object (``empty = "KEEP"``, the default) or no object (``"SKIP"``), with a warning
  naming its key path either way.
* **Shading.** Every face is smooth-shaded and every edge whose faces meet at more than
  ``sharp_angle`` degrees (default 30) is marked sharp, in Blender's own ``sharp_edge``
  attribute (Mesh.set_sharp_from_angle): planar pieces look flat, curved ones smooth, and
  the user can change either with Blender's own tools (Mark Sharp, Shade Auto Smooth).
* **Materials.** With the "match the marcher" look (the default, ``look = "MATCH"``) each
  material is the marcher's shading equation, term by term (see ``match_material`` and
  docs/BLENDER.md); with ``look = "PRINCIPLED"`` a Principled BSDF instead.  Each face
  takes the material the marcher would show there (the CSG rule, evaluated at its centre).
  A material already in the file with the same name and the same values is reused.
* **Lights.** A directional light is a Sun with strength pi * intensity, so a white
  Lambertian face square to it renders at ``intensity``, as in the marcher.  In the match
  look a point light has no falloff (its node tree takes the Light Falloff node's Constant
  output), as in the marcher; otherwise its power matches the marcher at the camera target.
* **Camera.** Position, target and up as the marcher's ray rule gives them; a
  vertical sensor fit with angle_y = fov; the scene's resolution.
* **Colour.** The view transform is Standard, the look None, exposure 0, so the
  rendered pixel values compare with the marcher's sRGB PNGs.

Where it goes, and what it changes (docs/BLENDER.md has the table):

* **A scene of its own.** With ``into = "AUTO"`` (the default) the match look builds into a
  Blender scene of its own, "raymarch NAME", with its camera and world, so the user's objects
  neither show in the comparison nor are touched; ``"NEW"`` always does, ``"CURRENT"`` builds
  into the given scene (and warns once when other objects there would show in the render).
  Importing the same file again rebuilds that scene.
* **The file's settings.** An import changes a setting only behind an option that names it:
  ``set_engine`` (Cycles, which the match look is built for; off, a warning says so),
  ``set_light_paths`` (Cycles' bounces, pixel filter, light threshold and caustics as the
  marcher's), ``set_resolution``, ``set_world`` (the file's world it replaces keeps a fake
  user, so saving never drops it), ``set_colour_management`` and ``set_camera``.  With all of
  them off and ``into = "CURRENT"``, no render, Cycles, view or world setting changes.
* **Again and again.** Importing a scene again replaces its previous import (the collection,
  scene and world that came from the same file) instead of adding a second copy; objects keep
  their names, and only the materials the objects use exist.
* **Slow builds.** ``import_scene(..., progress=hook)``: ``hook(fraction, what)`` is called as the
  build advances (between objects and inside the level sets); returning True stops it
  (``Cancelled``), leaving the file as it was.  The meshing (``prepare``) touches no bpy, so the
  add-on runs it on a worker thread while Blender reads Esc; ``place`` then makes the objects.
"""

from __future__ import annotations

import math
from array import array
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import bpy
from mathutils import Matrix, Vector

from ._core import camera, compile, mesh, scene, schema, vec

Y_UP_TO_Z_UP = Matrix(((1.0, 0.0, 0.0, 0.0), (0.0, 0.0, -1.0, 0.0), (0.0, 1.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0)))
SOLVERS = ("MANIFOLD3D", "MANIFOLD", "EXACT")
EMPTY_RESULTS = ("KEEP", "SKIP")
LOOKS = ("MATCH", "PRINCIPLED")
INTO = ("AUTO", "NEW", "CURRENT")
SOURCE = "raymarch_source"
"""The custom property on what an import made (collection, scene, world): the scene file it came from."""
NAME = "raymarch_name"
"""The custom property on each block an import made: the name it was made with (objects[k] -> "k_type")."""
NOT_RENDERED = {"CAMERA", "EMPTY", "ARMATURE", "LATTICE", "SPEAKER", "LIGHT_PROBE"}
PREPARED_SHARE = 0.9
"""The share of an import's progress bar that is the meshing (``prepare``); the rest is ``place``."""
Progress = Callable[[float, str], bool]
Cancelled = mesh.Cancelled


class BuildError(RuntimeError):
    """The scene could not be built; the message names the scene and the key path."""


@dataclass
class Options:
    booleans: str = "MANIFOLD3D"
    tolerance: float = mesh.DEFAULT_TOLERANCE
    empty: str = "KEEP"
    look: str = "MATCH"
    sharp_angle: float = 30.0
    """degrees"""
    into: str = "AUTO"
    """AUTO: a scene of its own for the match look, the given one otherwise; NEW; CURRENT."""
    set_engine: bool = True
    set_light_paths: bool = True
    set_resolution: bool = True
    set_world: bool = True
    set_colour_management: bool = True
    set_camera: bool = True
    warnings: list[str] = field(default_factory=list)
    """Filled by the import: each warning names the scene and the key path."""
    scene: object = None
    """Filled by the import: the Blender scene it built into."""

    def check(self) -> None:
        for name, value, allowed in (("booleans", self.booleans, SOLVERS), ("empty", self.empty, EMPTY_RESULTS),
                                     ("look", self.look, LOOKS), ("into", self.into, INTO)):
            if value not in allowed:
                raise BuildError(f"{name} must be one of {', '.join(allowed)}, got {value!r}")

    def new_scene(self) -> bool:
        return self.into == "NEW" or (self.into == "AUTO" and self.look == "MATCH")


def to_blender(v) -> Vector:
    return Vector((v[0], -v[2], v[1]))


@dataclass
class Leaf:
    """One manifold3d mesh, to become one object."""

    name: str
    solid: object


@dataclass
class Combine:
    """Blender's Boolean modifier over its parts, left to right."""

    name: str
    operation: str
    parts: list


@dataclass
class Prepared:
    """A scene loaded, checked and meshed, with nothing made in Blender yet."""

    sc: object
    source: str
    parts: list
    """One Leaf or Combine per top-level object."""


def import_scene(path: str | Path, bl_scene=None, booleans: str = "MANIFOLD3D",
                 tolerance: float = mesh.DEFAULT_TOLERANCE, options: Options | None = None,
                 progress: Progress | None = None):
    """Load, validate and build a scene file: into ``bl_scene`` (default: the current one), or a
    scene of its own (``Options.into``).  Returns the new collection; ``options.scene`` is the
    scene it is in.  On any error or a stop nothing built is left behind and the file's settings
    are as they were; the error is a SceneError, MeshError or BuildError whose message names the
    scene and the key path, or Cancelled."""
    options = options or Options(booleans=booleans, tolerance=tolerance)
    share = None if progress is None else (lambda done, what: progress(PREPARED_SHARE * done, what))
    prepared = prepare(path, options, share)
    return place(prepared, bl_scene or bpy.context.scene, options, progress)


def prepare(path: str | Path, options: Options, progress: Progress | None = None) -> Prepared:
    """Load, check and mesh a scene: everything slow, and nothing of bpy (safe on a worker thread)."""
    import manifold3d

    options.check()
    sc = scene.load_scene(path)
    ticker = mesh.Ticker(progress) if progress else None
    ctx = mesh.context_for(sc, manifold3d, options.tolerance, batch=False, ticker=ticker)  # no numpy, no gl
    for k, node in enumerate(sc.objects):  # what no mesh can hold, refused before any is built
        mesh.check_tree(node, ctx, f"{sc.source}: objects[{k}]")
    parts = []
    for k, node in enumerate(sc.objects):
        name, where = f"{k}_{node.type_name}", f"{sc.source}: objects[{k}]"
        if ticker:
            ticker.piece(k / len(sc.objects), 1.0 / len(sc.objects), where)
        try:
            parts.append(Leaf(name, mesh.build(node, ctx, where)) if options.booleans == "MANIFOLD3D"
                         else boolean_parts(node, [], name, ctx, where))
        except (mesh.MeshError, BuildError, Cancelled):
            raise
        except Exception as err:
            raise BuildError(f"{where} ({node.type_name}): {type(err).__name__}: {err}") from err
    if ticker:
        ticker.report(1.0)
    return Prepared(sc, str(Path(path).resolve()), parts)


def place(prepared: Prepared, bl_scene, options: Options, progress: Progress | None = None):
    """Make the prepared scene's objects, camera, lights, materials and world in Blender."""
    made = Made()
    target, before = bl_scene, None
    try:
        made_now = False
        if options.new_scene():
            target, made_now = scene_for(prepared, made)
        before = None if made_now else Settings.capture(target)  # a scene made now is removed instead
        collection = build_into(prepared, target, options, made, progress)
        replace_previous(prepared.source, collection, target, made)
        if before is not None:
            keep_users_world(before.world, target)
    except (schema.SceneError, mesh.MeshError, BuildError, Cancelled):
        undo(made, before, target)
        raise
    except Exception as err:  # a bug or a Blender refusal: one message naming the scene, nothing left
        undo(made, before, target)
        raise BuildError(f"{prepared.sc.source}: the build failed: {type(err).__name__}: {err}") from err
    options.scene = target
    if not options.new_scene() and options.look == "MATCH":
        warn_of_others(prepared.sc, target, collection, options)
    select(collection, target)
    window = bpy.context.window
    if window is not None and options.new_scene():
        window.scene = target
    if progress:
        progress(1.0, prepared.sc.source)
    return collection


def keep_users_world(world, bl_scene) -> None:
    """The file's own world, replaced by the import's, keeps a fake user: saving keeps it."""
    try:
        if world is not None and bl_scene.world != world and not world.get(SOURCE) and world.users == 0:
            world.use_fake_user = True
    except ReferenceError:  # the previous import's world, removed with it
        pass


def undo(made: Made, before: Settings | None, target) -> None:
    if before is not None:
        before.restore(target)
    made.remove_all()


def scene_for(prepared: Prepared, made: Made):
    """The scene an earlier import of this file made, or a new one; and whether it is new."""
    for existing in bpy.data.scenes:
        if existing.get(SOURCE) == prepared.source:
            return existing, False
    made_scene = made.new(bpy.data.scenes, f"raymarch {Path(prepared.source).stem}")
    made_scene[SOURCE] = prepared.source
    return made_scene, True


def build_into(prepared: Prepared, bl_scene, options: Options, made: Made, progress: Progress | None = None):
    sc, source = prepared.sc, prepared.source
    collection = made.new(bpy.data.collections, f"raymarch {Path(source).stem}")
    collection[SOURCE] = source
    bl_scene.collection.children.link(collection)
    materials = Materials(sc, options, made)
    for k, (node, part) in enumerate(zip(sc.objects, prepared.parts, strict=True)):
        where = f"{sc.source}: objects[{k}]"
        if progress and progress(PREPARED_SHARE + (1.0 - PREPARED_SHARE) * k / len(sc.objects), where):
            raise Cancelled(f"{where}: stopped")
        try:
            obj = realise(part, bl_scene, collection, made, options.booleans)
        except Exception as err:
            raise BuildError(f"{where} ({node.type_name}): {type(err).__name__}: {err}") from err
        if not obj.data.polygons:
            what = "an empty mesh object" if options.empty == "KEEP" else "no object"
            options.warnings.append(f"{where}: this {node.type_name} is empty (nothing is inside it); "
                                    f"imported as {what}")
            if options.empty == "SKIP":
                made.discard(obj)
                continue
        assign_materials(obj, node, sc, materials)
        shade(obj.data, options.sharp_angle)
        obj.matrix_world = Y_UP_TO_Z_UP
    cam = add_camera(sc, collection, made)
    if options.set_camera:
        bl_scene.camera = cam
    for k, light in enumerate(sc.lights):
        add_light(k, light, sc, collection, made, options.look == "MATCH")
    if options.set_world:
        set_world(sc, bl_scene, made, options.look == "MATCH", source)
    set_render(sc, bl_scene, options)
    return collection


def replace_previous(source: str, collection, bl_scene, made: Made) -> None:
    """Remove what an earlier import of the same file into this scene made (its collection, and the
    worlds and materials no one uses any more); the new blocks then take their names."""
    old = [c for c in bl_scene.collection.children if c != collection and c.get(SOURCE) == source]
    names: dict[tuple[str, str], str] = {}

    def remember(block) -> None:
        if block is not None and block.get(NAME):
            names[(type(block).__name__, block[NAME])] = block.name

    for previous in old:
        remember(previous)
        for obj in list(previous.objects):
            data = obj.data
            remember(obj)
            remember(data)
            bpy.data.objects.remove(obj)
            if data is not None and data.users == 0:
                for store in (bpy.data.meshes, bpy.data.lights, bpy.data.cameras):
                    if data.name in store and store[data.name] == data:
                        store.remove(data)
                        break
        bpy.data.collections.remove(previous)
    for store in (bpy.data.worlds, bpy.data.materials):
        for block in list(store):
            if block.users == 0 and (block.get(SOURCE) or block.get("raymarch_key")):
                if block.get(SOURCE) == source:
                    remember(block)
                store.remove(block)
    made.settle_names(names)


def warn_of_others(sc, bl_scene, collection, options: Options) -> None:
    """One warning when objects that are not the import's would show in the render."""
    ours = set(collection.objects)
    others = [o.name for o in bl_scene.objects if o not in ours and o.type not in NOT_RENDERED
              and not o.hide_render]
    if others:
        shown = ", ".join(others[:3]) + (f" and {len(others) - 3} more" if len(others) > 3 else "")
        options.warnings.append(f"{sc.source}: {len(others)} other object(s) in the scene '{bl_scene.name}' "
                                f"render with the import ({shown}): the picture will not match the marcher's; "
                                f"import into a new scene to leave them out")


def select(collection, bl_scene) -> None:
    """Select what the import made and make its first object active, as Blender's importers do."""
    layer = bpy.context.view_layer if bpy.context.scene == bl_scene else bl_scene.view_layers[0]
    layer.update()
    for obj in layer.objects:
        obj.select_set(False, view_layer=layer)
    made = sorted(collection.objects, key=lambda o: (o.type != "MESH", o.name))
    for obj in made:
        obj.select_set(True, view_layer=layer)
    if made:
        layer.objects.active = made[0]


@dataclass
class Settings:
    """What an import may change in the file, to put back if it fails."""

    camera: object
    world: object
    resolution: tuple
    view: tuple
    engine: str
    engine_settings: dict

    @staticmethod
    def capture(bl_scene) -> Settings:
        r, v, c = bl_scene.render, bl_scene.view_settings, bl_scene.cycles
        cycles = {k: getattr(c, k) for k in CYCLES_KEYS}
        return Settings(bl_scene.camera, bl_scene.world, (r.resolution_x, r.resolution_y, r.resolution_percentage),
                        (v.view_transform, v.look, v.exposure, v.gamma, bl_scene.display_settings.display_device),
                        r.engine, cycles)

    def restore(self, bl_scene) -> None:
        r, v, c = bl_scene.render, bl_scene.view_settings, bl_scene.cycles
        try:
            bl_scene.camera = self.camera
        except ReferenceError:
            bl_scene.camera = None
        try:
            bl_scene.world = self.world
        except ReferenceError:
            bl_scene.world = None
        r.resolution_x, r.resolution_y, r.resolution_percentage = self.resolution
        v.view_transform, v.look, v.exposure, v.gamma, bl_scene.display_settings.display_device = self.view
        r.engine = self.engine
        for k, value in self.engine_settings.items():
            setattr(c, k, value)


CYCLES_KEYS = ("max_bounces", "diffuse_bounces", "glossy_bounces", "transmission_bounces", "volume_bounces",
               "transparent_max_bounces", "filter_width", "light_sampling_threshold", "caustics_reflective",
               "caustics_refractive")


class Made:
    """Every datablock built so far, to remove them all if the import fails; each carries the
    name it was made with (NAME), to give back once the previous import is gone."""

    def __init__(self) -> None:
        self.blocks: list = []

    def new(self, store, name: str, *args):
        """``store.new(name, *args)``, recorded with the name asked for (Blender adds .001 if taken)."""
        return self.add(store.new(name, *args), name)

    def add(self, block, name: str | None = None):
        self.blocks.append(block)
        block[NAME] = name or block.name
        return block

    def rename(self, block, name: str) -> None:
        block.name = name
        block[NAME] = name

    def discard(self, obj) -> None:
        """Remove an object and its mesh now (an empty result the user chose to skip)."""
        data = obj.data
        self.blocks = [b for b in self.blocks if b is not obj and b is not data]
        bpy.data.objects.remove(obj)
        bpy.data.meshes.remove(data)

    def settle_names(self, previous: dict[tuple[str, str], str]) -> None:
        """Each block the name its predecessor in the previous import had (``previous``: by type and
        the name it was made with), or the name it was made with: a re-import built them while the
        old blocks still had those names."""
        for block in self.blocks:
            try:
                name = block[NAME]
                wanted = previous.get((type(block).__name__, name), name)
                if block.name != wanted:
                    block.name = wanted
            except ReferenceError:  # removed since (a Boolean step's operand)
                pass

    def remove_all(self) -> None:
        stores = [(bpy.types.Object, bpy.data.objects), (bpy.types.Mesh, bpy.data.meshes),
                  (bpy.types.Material, bpy.data.materials), (bpy.types.Camera, bpy.data.cameras),
                  (bpy.types.Light, bpy.data.lights), (bpy.types.Collection, bpy.data.collections),
                  (bpy.types.World, bpy.data.worlds), (bpy.types.Scene, bpy.data.scenes)]
        for block in reversed(self.blocks):
            try:
                name = block.name
            except ReferenceError:  # removed already (a Boolean step's operand)
                continue
            for kind, store in stores:
                if isinstance(block, kind) and name in store and store[name] == block:
                    store.remove(block)
                    break
        self.blocks.clear()


def object_from_manifold(name: str, solid, collection, made: Made):
    """A Blender mesh object from a manifold, through flat buffers (no numpy here).  An empty
    manifold gives an object with an empty mesh (a zero-size buffer cannot be cast)."""
    data = solid.to_mesh()
    me = made.new(bpy.data.meshes, name)
    if solid.num_vert() > 0 and solid.num_tri() > 0:
        fill_mesh(me, data)
    obj = made.new(bpy.data.objects, name, me)
    collection.objects.link(obj)
    return obj


def fill_mesh(me, data) -> None:
    verts = memoryview(data.vert_properties).cast("B").cast("f")
    tris = memoryview(data.tri_verts).cast("B").cast("I")
    width = data.vert_properties.shape[1] if hasattr(data.vert_properties, "shape") else 3
    if width != 3:
        verts = array("f", (verts[k] for k in range(len(verts)) if k % width < 3))
    n_verts, n_tris = len(verts) // 3, len(tris) // 3
    me.vertices.add(n_verts)
    me.vertices.foreach_set("co", verts)
    me.loops.add(3 * n_tris)
    me.loops.foreach_set("vertex_index", tris)
    me.polygons.add(n_tris)
    me.polygons.foreach_set("loop_start", array("i", range(0, 3 * n_tris, 3)))
    me.polygons.foreach_set("loop_total", array("i", [3]) * n_tris)
    me.update()
    if me.validate():
        raise BuildError(f"{me.name}: manifold3d gave a mesh Blender had to repair")


def shade(me, sharp_angle: float) -> None:
    """Smooth faces, with edges sharper than ``sharp_angle`` degrees marked sharp."""
    if not me.polygons:
        return
    me.shade_smooth()
    me.set_sharp_from_angle(angle=math.radians(sharp_angle))


def boolean_parts(node, chain: list, name: str, ctx, where: str = "node"):
    """The same CSG for Blender's Boolean modifier: one manifold3d mesh per primitive (placed by
    its own and its ancestors' transforms), combined left to right by ``realise``.  A node whose
    Blender face (``blender_boolean``) names no operation, or a smooth one, is one mesh."""
    operation = node.blender_boolean if getattr(node, "smooth", 0.0) == 0.0 else None
    if operation is None:
        solid = mesh.build(node, ctx, where)
        for outer in reversed(chain):
            solid = mesh.placed(outer, solid)
        return Leaf(name, solid)
    below = mesh.children_context(node, ctx)  # a boolean's sides at half the tolerance, as mesh.build
    return Combine(name, operation, [boolean_parts(child, [*chain, node], f"{name}.{k}", below,
                                                   f"{where}.children[{k}]")
                                     for k, child in enumerate(node.children)])


def realise(part, bl_scene, collection, made: Made, solver: str):
    """The object of a Leaf, or of a Combine with its Boolean modifiers applied."""
    if isinstance(part, Leaf):
        return object_from_manifold(part.name, part.solid, collection, made)
    objects = [realise(p, bl_scene, collection, made, solver) for p in part.parts]
    base = objects[0]
    for other in objects[1:]:
        modifier = base.modifiers.new("csg", "BOOLEAN")
        modifier.operation = part.operation
        modifier.solver = solver
        modifier.object = other
        with bpy.context.temp_override(scene=bl_scene, view_layer=bl_scene.view_layers[0]):
            depsgraph = bpy.context.evaluated_depsgraph_get()
            depsgraph.update()
            result = made.add(bpy.data.meshes.new_from_object(base.evaluated_get(depsgraph)))
        base.modifiers.clear()
        old = base.data
        base.data = result
        bpy.data.meshes.remove(old)
        other_mesh = other.data
        bpy.data.objects.remove(other)
        bpy.data.meshes.remove(other_mesh)
    triangulate(base.data)
    made.rename(base, part.name)
    made.rename(base.data, part.name)
    return base


def triangulate(me) -> None:
    """Blender's booleans leave n-gons, whose centres can fall in a hole (a box face with
    a round cut): split them into triangles, like manifold3d's output."""
    import bmesh

    bm = bmesh.new()
    bm.from_mesh(me)
    bmesh.ops.triangulate(bm, faces=bm.faces[:])
    bm.to_mesh(me)
    bm.free()


class Materials:
    """The scene's materials under this look, each made the first time a face takes it."""

    def __init__(self, sc, options: Options, made: Made) -> None:
        self.sc, self.options, self.made, self.made_for = sc, options, made, {}

    def __getitem__(self, k: int):
        if k not in self.made_for:
            self.made_for[k] = find_or_make_material(self.sc.materials[k], self.sc, self.options, self.made)
        return self.made_for[k]


def find_or_make_material(m, sc, options: Options, made: Made):
    """The material for ``m`` under this look; one already in the file with the same name
    and the same values (an earlier import) is reused."""
    key = repr((m, options.look, sc.render.shading if options.look == "MATCH" else "",
                sc.camera if sc.render.shading == "depth" else None))
    for existing in bpy.data.materials:
        if existing.get("raymarch_key") == key and (existing.name == m.name or
                                                     existing.name.rsplit(".", 1)[0] == m.name):
            return existing
    mat = made.new(bpy.data.materials, m.name)
    mat["raymarch_key"] = key
    if mat.node_tree is None:  # Blender before 5.0
        mat.use_nodes = True
    if options.look == "MATCH":
        match_material(mat, m, sc)
    else:
        principled_material(mat, m)
    mat.diffuse_color = (*m.color, 1.0)  # what Workbench and the viewport show
    return mat


def principled_material(mat, m) -> None:
    """Principled BSDF: Base Color = color, Specular IOR Level = specular, Roughness =
    sqrt(2 / (shininess + 2)), Metallic = reflectivity.  Shapes match; the look does not."""
    bsdf = next(n for n in mat.node_tree.nodes if n.type == "BSDF_PRINCIPLED")
    bsdf.inputs["Base Color"].default_value = (*m.color, 1.0)
    bsdf.inputs["Metallic"].default_value = m.reflectivity
    bsdf.inputs["Roughness"].default_value = math.sqrt(2.0 / (m.shininess + 2.0))
    bsdf.inputs["Specular IOR Level"].default_value = min(m.specular, 1.0)


def blinn_phong_as_beckmann(shininess: float, cos_view: float = 1.0) -> tuple[float, float]:
    """(Roughness, weight) of a Beckmann Glossy BSDF that reproduces max(n.h, 0)^s: Beckmann's
    D is exp(-tan^2 / alpha^2), the Gaussian Blinn-Phong's lobe tends to, when
    alpha^2 = 2 / (s + 2); Cycles' Roughness is sqrt(alpha).  At its peak the lobe under a
    Sun of strength pi I gives I / (4 alpha^2 cos_view), so the weight 4 alpha^2 cos_view
    makes it I, the marcher's value (cos_view: n.v where the highlight is)."""
    alpha2 = min(1.0, 2.0 / (shininess + 2.0))
    return alpha2 ** 0.25, 4.0 * alpha2 * cos_view


def highlight_cos_view(sc) -> float:
    """n.v at the highlight of the first light, seen from the camera target: h.v."""
    if not sc.lights:
        return 1.0
    light = sc.lights[0]
    v = vec.unit(tuple(p - t for p, t in zip(sc.camera.position, sc.camera.target, strict=True)))
    if light.type == "directional":
        l = tuple(-c for c in light.direction)
    else:
        l = vec.unit(tuple(p - t for p, t in zip(light.position, sc.camera.target, strict=True)))
    half = tuple(a + b for a, b in zip(l, v, strict=True))
    if max(abs(c) for c in half) == 0.0:
        return 1.0
    h = vec.unit(half)
    return max(0.05, sum(a * b for a, b in zip(h, v, strict=True)))


def match_material(mat, m, sc) -> None:
    """The marcher's shading, term by term (light.py, reflect.py):

    lit:   Emission(ambient * albedo)                    the ambient term, never occluded
         + Diffuse BSDF(diffuse * albedo)                Lambert, n.l, shadowed by Cycles
         + Glossy BSDF(Beckmann, weight, roughness)      the Blinn-Phong highlight
         mixed with a sharp Glossy BSDF by reflectivity  the mirror, (1 - rho) local + rho mirror
    flat, mask, normals, depth: an Emission of the marcher's debug colour."""
    tree = mat.node_tree
    nodes, links = tree.nodes, tree.links
    nodes.clear()
    out = nodes.new("ShaderNodeOutputMaterial")
    shading = sc.render.shading
    if shading != "lit":
        emit = nodes.new("ShaderNodeEmission")
        emit.inputs["Strength"].default_value = 1.0
        links.new(emit.outputs["Emission"], out.inputs["Surface"])
        debug_colour(tree, emit.inputs["Color"], m, sc)
        return
    ambient = nodes.new("ShaderNodeEmission")
    ambient.inputs["Color"].default_value = (*(m.ambient * c for c in m.color), 1.0)
    seen_by(tree, ambient.inputs["Strength"], mirrors=sc.render.max_bounces > 0)
    if hasattr(mat, "cycles"):
        mat.cycles.emission_sampling = "NONE"  # the ambient term lights nothing else
    diffuse = nodes.new("ShaderNodeBsdfDiffuse")
    diffuse.inputs["Color"].default_value = (*(m.diffuse * c for c in m.color), 1.0)
    diffuse.inputs["Roughness"].default_value = 0.0
    local = nodes.new("ShaderNodeAddShader")
    links.new(ambient.outputs[0], local.inputs[0])
    links.new(diffuse.outputs[0], local.inputs[1])
    if m.specular > 0.0:
        roughness, weight = blinn_phong_as_beckmann(m.shininess, highlight_cos_view(sc))
        gloss = nodes.new("ShaderNodeBsdfGlossy")
        gloss.distribution = "BECKMANN"
        gloss.inputs["Roughness"].default_value = roughness
        gloss.inputs["Color"].default_value = (*(m.specular * weight,) * 3, 1.0)
        both = nodes.new("ShaderNodeAddShader")
        links.new(local.outputs[0], both.inputs[0])
        links.new(gloss.outputs[0], both.inputs[1])
        local = both
    if m.reflectivity > 0.0 and sc.render.max_bounces > 0:
        mirror = nodes.new("ShaderNodeBsdfGlossy")
        mirror.distribution = "SHARP" if "SHARP" in _enum_items(mirror, "distribution") else "GGX"
        mirror.inputs["Roughness"].default_value = 0.0
        mirror.inputs["Color"].default_value = (1.0, 1.0, 1.0, 1.0)
        mix = nodes.new("ShaderNodeMixShader")
        mix.inputs["Fac"].default_value = m.reflectivity
        links.new(local.outputs[0], mix.inputs[1])
        links.new(mirror.outputs[0], mix.inputs[2])
        local = mix
    links.new(local.outputs[0], out.inputs["Surface"])


def seen_by(tree, socket, mirrors: bool) -> None:
    """1 for camera rays (and mirror rays when the scene has mirrors), 0 for every other ray:
    the marcher's ambient term and background colour what is seen, and light nothing."""
    path = tree.nodes.new("ShaderNodeLightPath")
    if not mirrors:
        tree.links.new(path.outputs["Is Camera Ray"], socket)
        return
    seen = tree.nodes.new("ShaderNodeMath")
    seen.operation = "MAXIMUM"
    tree.links.new(path.outputs["Is Camera Ray"], seen.inputs[0])
    tree.links.new(path.outputs["Is Glossy Ray"], seen.inputs[1])
    tree.links.new(seen.outputs[0], socket)


def _enum_items(node, prop: str) -> set[str]:
    return {item.identifier for item in node.bl_rna.properties[prop].enum_items}


def debug_colour(tree, socket, m, sc) -> None:
    """The marcher's debug shadings as node maths: flat = albedo, mask = white,
    normals = (n + 1) / 2 in the scene's Y-up frame, depth = focus / (focus + t).
    steps has no counterpart (Blender does not march): it shows as the mask."""
    nodes, links = tree.nodes, tree.links
    shading = sc.render.shading
    if shading == "flat":
        socket.default_value = (*m.color, 1.0)
        return
    if shading in ("mask", "steps"):
        socket.default_value = (1.0, 1.0, 1.0, 1.0)
        return
    if shading == "normals":
        geometry = nodes.new("ShaderNodeNewGeometry")
        split = nodes.new("ShaderNodeSeparateXYZ")
        links.new(geometry.outputs["Normal"], split.inputs[0])
        join = nodes.new("ShaderNodeCombineXYZ")
        # scene (x, y, z) = Blender (x, z, -y); then (n + 1) / 2
        for axis, (source, sign) in zip("XYZ", (("X", 1.0), ("Z", 1.0), ("Y", -1.0)), strict=True):
            half = nodes.new("ShaderNodeMath")
            half.operation = "MULTIPLY_ADD"
            links.new(split.outputs[source], half.inputs[0])
            half.inputs[1].default_value = 0.5 * sign
            half.inputs[2].default_value = 0.5
            links.new(half.outputs[0], join.inputs[axis])
        links.new(join.outputs[0], socket)
        return
    focus = math.dist(sc.camera.target, sc.camera.position)
    camera_data = nodes.new("ShaderNodeCameraData")
    plus = nodes.new("ShaderNodeMath")
    plus.operation = "ADD"
    links.new(camera_data.outputs["View Distance"], plus.inputs[0])
    plus.inputs[1].default_value = focus
    ratio = nodes.new("ShaderNodeMath")
    ratio.operation = "DIVIDE"
    ratio.inputs[0].default_value = focus
    links.new(plus.outputs[0], ratio.inputs[1])
    links.new(ratio.outputs[0], socket)


def assign_materials(obj, node, sc, materials) -> None:
    """Each face takes the material the marcher shows at its centre."""
    me = obj.data
    material_at = compile.compile_material(node, sc)
    centres = array("f", [0.0]) * (3 * len(me.polygons))
    me.polygons.foreach_get("center", centres)
    indices = [material_at(centres[3 * k], centres[3 * k + 1], centres[3 * k + 2]) for k in range(len(me.polygons))]
    used = sorted(set(indices))
    me.materials.clear()  # a Boolean modifier leaves empty slots behind
    for k in used:
        me.materials.append(materials[k])
    slot = {k: s for s, k in enumerate(used)}
    me.polygons.foreach_set("material_index", array("i", [slot[k] for k in indices]))


def camera_matrix(sc) -> Matrix:
    cam = sc.camera
    view = camera.make_view(cam.position, cam.target, cam.up, cam.fov, sc.render.width, sc.render.height)
    x, y, z = to_blender(view.right), to_blender(view.true_up), -to_blender(view.forward)
    origin = to_blender(view.origin)
    return Matrix(((x[0], y[0], z[0], origin[0]), (x[1], y[1], z[1], origin[1]),
                   (x[2], y[2], z[2], origin[2]), (0.0, 0.0, 0.0, 1.0)))


def add_camera(sc, collection, made: Made):
    data = made.new(bpy.data.cameras, "camera")
    data.sensor_fit = "VERTICAL"
    data.angle_y = math.radians(sc.camera.fov)
    data.clip_end = max(sc.render.max_distance, 100.0)
    data.clip_start = min(0.01, sc.render.max_distance * 1e-4)
    obj = made.new(bpy.data.objects, "camera", data)
    collection.objects.link(obj)
    obj.matrix_world = camera_matrix(sc)
    return obj


def add_light(k: int, light, sc, collection, made: Made, match: bool = True):
    """A Sun (strength pi * intensity) or a point light.  Soft shadows: the marcher's
    penumbra min(k d / t) opens over an angle of about 1/k radians, so the Sun's angle is
    1/k, and a point light's radius subtends 1/k at the camera target."""
    soft = sc.render.shadows == "soft"
    k_angle = 1.0 / sc.render.soft_shadow_k if soft else 0.0
    if light.type == "directional":
        data = made.new(bpy.data.lights, f"light {k}", "SUN")
        data.energy = math.pi * light.intensity
        data.angle = min(k_angle, math.pi)
        placement = to_blender(light.direction).to_track_quat("-Z", "Y").to_matrix().to_4x4()
    else:
        data = made.new(bpy.data.lights, f"light {k}", "POINT")
        d = max(math.dist(light.position, sc.camera.target), 1e-3)
        data.shadow_soft_size = 0.5 * d * k_angle
        if match:  # no falloff, as in the marcher: E = P / (4 pi) with the Constant output
            data.energy = 4.0 * math.pi**2 * light.intensity
            no_falloff(data)
        else:  # the marcher's value at the camera target, falling off elsewhere
            data.energy = 4.0 * math.pi**2 * d**2 * light.intensity
        placement = Matrix.Translation(to_blender(light.position))
    data.color = light.color
    if sc.render.shadows == "none" and hasattr(data, "use_shadow"):
        data.use_shadow = False
    obj = made.new(bpy.data.objects, f"light {k}", data)
    collection.objects.link(obj)
    obj.matrix_world = placement
    return obj


def no_falloff(data) -> None:
    if data.node_tree is None:
        data.use_nodes = True
    nodes, links = data.node_tree.nodes, data.node_tree.links
    emission = next(n for n in nodes if n.type == "EMISSION")
    falloff = nodes.new("ShaderNodeLightFalloff")
    falloff.inputs["Strength"].default_value = 1.0
    links.new(falloff.outputs["Constant"], emission.inputs["Strength"])


def set_world(sc, bl_scene, made: Made, match: bool = True, source: str = "") -> None:
    """The background colour.  In the match look only camera rays and mirror rays see it,
    as in the marcher (a world lighting diffuse surfaces would be a light it does not have)."""
    world = made.new(bpy.data.worlds, "raymarch world")
    world[SOURCE] = source
    if world.node_tree is None:  # Blender before 5.0
        world.use_nodes = True
    nodes = world.node_tree.nodes
    background = next(n for n in nodes if n.type == "BACKGROUND")
    background.inputs["Color"].default_value = (*sc.render.background, 1.0)
    background.inputs["Strength"].default_value = 1.0
    if match:
        mirrors = sc.render.max_bounces > 0 and any(m.reflectivity > 0.0 for m in sc.materials)
        seen_by(world.node_tree, background.inputs["Strength"], mirrors)
    if match and hasattr(world, "cycles"):
        world.cycles.sampling_method = "NONE"  # not a light: every light sample goes to the scene's lights
    world.color = sc.render.background
    bl_scene.world = world


def set_render(sc, bl_scene, options: Options) -> None:
    if options.set_resolution:
        r = bl_scene.render
        r.resolution_x, r.resolution_y, r.resolution_percentage = sc.render.width, sc.render.height, 100
    if options.set_colour_management:
        view = bl_scene.view_settings
        view.view_transform = "Standard"
        view.look = "None"
        view.exposure = 0.0
        view.gamma = 1.0
        bl_scene.display_settings.display_device = "sRGB"
    if options.look != "MATCH":
        return
    if options.set_light_paths:
        match_cycles(sc, bl_scene)
    if bl_scene.render.engine != "CYCLES":
        if options.set_engine:
            bl_scene.render.engine = "CYCLES"
        else:
            options.warnings.append(f"{sc.source}: the match look is built for Cycles, and the render engine is "
                                    f"{bl_scene.render.engine}: switch to Cycles to compare with the marcher")


def match_cycles(sc, bl_scene) -> None:
    """Light paths as the marcher's: no indirect diffuse light, mirror bounces up to
    max_bounces, and a pixel filter so narrow that each pixel is sampled at its centre."""
    c = bl_scene.cycles
    c.max_bounces = sc.render.max_bounces
    c.diffuse_bounces = 0
    c.glossy_bounces = sc.render.max_bounces
    c.transmission_bounces = c.volume_bounces = c.transparent_max_bounces = 0
    c.caustics_reflective = c.caustics_refractive = True
    c.filter_width = 0.01
    c.light_sampling_threshold = 0.0
