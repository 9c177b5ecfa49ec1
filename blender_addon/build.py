"""Build a workbook scene in Blender: meshes, materials, lights, camera, world.

What maps to what (Blender is Z-up; the scene is Y-up):

* **Axes.** Every object's matrix turns the scene's Y-up frame into Blender's Z-up
  one: (x, y, z) -> (x, -z, y), a quarter turn about X.  Mesh data stays in scene
  coordinates, so the scene's own SDF can be evaluated at its vertices.
* **Meshes.** One object per top-level node, built by manifold3d (raymarch_core/mesh.py),
  or, with ``booleans`` = "MANIFOLD" or "EXACT", from one mesh per primitive combined
  by Blender's Boolean modifier with that solver (smooth CSG is always a level set).
* **Materials.** Principled BSDF: Base Color = color, Specular IOR Level = specular,
  Roughness = sqrt(2 / (shininess + 2)) (the Beckmann roughness whose highlight
  matches a Blinn-Phong exponent), Metallic = reflectivity.  Each face takes the
  material the marcher would show there (the CSG rule, evaluated at its centre).
* **Lights.** A directional light is a Sun with strength pi * intensity, so a white
  Lambertian face square to it renders at ``intensity``, as in the marcher.  A point
  light falls off in Blender but not in the marcher: its power is
  4 pi^2 d^2 * intensity watts, d its distance to the camera target, which matches
  the marcher there.  The marcher's ambient term has no counterpart; the world
  colour (the scene's background) lights the scene instead.
* **Camera.** Position, target and up as the marcher's ray rule gives them; a
  vertical sensor fit with angle_y = fov; the scene's resolution.
* **Colour.** The view transform is Standard, the look None, exposure 0, so the
  rendered pixel values compare with the marcher's sRGB PNGs.
"""

from __future__ import annotations

import math
from array import array
from pathlib import Path

import bpy
from mathutils import Matrix, Vector

from ._core import camera, compile, mesh, scene

Y_UP_TO_Z_UP = Matrix(((1.0, 0.0, 0.0, 0.0), (0.0, 0.0, -1.0, 0.0), (0.0, 1.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0)))
SOLVERS = ("MANIFOLD3D", "MANIFOLD", "EXACT")


class BuildError(RuntimeError):
    pass


def to_blender(v) -> Vector:
    return Vector((v[0], -v[2], v[1]))


def import_scene(path: str | Path, bl_scene=None, booleans: str = "MANIFOLD3D",
                 tolerance: float = mesh.DEFAULT_TOLERANCE):
    """Load, validate and build a scene file into ``bl_scene`` (default: the current one).
    Returns the new collection.  On any error nothing built is left behind."""
    import manifold3d

    if booleans not in SOLVERS:
        raise BuildError(f"booleans must be one of {', '.join(SOLVERS)}, got {booleans!r}")
    bl_scene = bl_scene or bpy.context.scene
    sc = scene.load_scene(path)
    ctx = mesh.context_for(sc, manifold3d, tolerance)
    solids = mesh.build_scene(sc, manifold3d, tolerance) if booleans == "MANIFOLD3D" else None
    made = Made()
    try:
        collection = made.add(bpy.data.collections.new(f"raymarch {Path(path).stem}"))
        bl_scene.collection.children.link(collection)
        materials = [made.add(material(m)) for m in sc.materials]
        for k, node in enumerate(sc.objects):
            name = f"{k}_{node.type_name}"
            if solids is not None:
                obj = object_from_manifold(name, solids[k], collection, made)
            else:
                obj = boolean_modifier_build(node, [], name, ctx, collection, made, booleans)
            assign_materials(obj, node, sc, materials)
            obj.matrix_world = Y_UP_TO_Z_UP
        cam = add_camera(sc, collection, made)
        bl_scene.camera = cam
        for k, light in enumerate(sc.lights):
            add_light(k, light, sc, collection, made)
        set_world(sc, bl_scene, made)
        set_render(sc, bl_scene)
    except Exception:
        made.remove_all()
        raise
    return collection


class Made:
    """Every datablock built so far, to remove them all if the import fails."""

    def __init__(self) -> None:
        self.blocks: list = []

    def add(self, block):
        self.blocks.append(block)
        return block

    def remove_all(self) -> None:
        stores = [(bpy.types.Object, bpy.data.objects), (bpy.types.Mesh, bpy.data.meshes),
                  (bpy.types.Material, bpy.data.materials), (bpy.types.Camera, bpy.data.cameras),
                  (bpy.types.Light, bpy.data.lights), (bpy.types.Collection, bpy.data.collections),
                  (bpy.types.World, bpy.data.worlds)]
        for block in reversed(self.blocks):
            for kind, store in stores:
                if isinstance(block, kind) and block.name in store and store[block.name] == block:
                    store.remove(block)
                    break
        self.blocks.clear()


def object_from_manifold(name: str, solid, collection, made: Made):
    """A Blender mesh object from a manifold, through flat buffers (no numpy here)."""
    data = solid.to_mesh()
    verts = memoryview(data.vert_properties).cast("B").cast("f")
    tris = memoryview(data.tri_verts).cast("B").cast("I")
    width = data.vert_properties.shape[1] if hasattr(data.vert_properties, "shape") else 3
    if width != 3:
        verts = array("f", (verts[k] for k in range(len(verts)) if k % width < 3))
    n_verts, n_tris = len(verts) // 3, len(tris) // 3
    me = made.add(bpy.data.meshes.new(name))
    me.vertices.add(n_verts)
    me.vertices.foreach_set("co", verts)
    me.loops.add(3 * n_tris)
    me.loops.foreach_set("vertex_index", tris)
    me.polygons.add(n_tris)
    me.polygons.foreach_set("loop_start", array("i", range(0, 3 * n_tris, 3)))
    me.polygons.foreach_set("loop_total", array("i", [3]) * n_tris)
    me.update()
    if me.validate():
        raise BuildError(f"{name}: manifold3d gave a mesh Blender had to repair")
    obj = made.add(bpy.data.objects.new(name, me))
    collection.objects.link(obj)
    return obj


def boolean_modifier_build(node, chain: list, name: str, ctx, collection, made: Made, solver: str):
    """The same CSG with Blender's Boolean modifier: one mesh per primitive (placed by its
    own and its ancestors' transforms), combined left to right, modifiers applied."""
    is_csg = bool(node.children) and getattr(node, "smooth", 0.0) == 0.0
    if not is_csg:
        solid = mesh.build(node, ctx)
        for outer in reversed(chain):
            solid = mesh.place(solid, outer)
        return object_from_manifold(name, solid, collection, made)
    parts = [boolean_modifier_build(child, [*chain, node], f"{name}.{k}", ctx, collection, made, solver)
             for k, child in enumerate(node.children)]
    base = parts[0]
    operation = {"union": "UNION", "intersection": "INTERSECT", "difference": "DIFFERENCE"}[node.type_name]
    for other in parts[1:]:
        modifier = base.modifiers.new("csg", "BOOLEAN")
        modifier.operation = operation
        modifier.solver = solver
        modifier.object = other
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
    base.name = name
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


def material(m):
    mat = bpy.data.materials.new(m.name)
    if mat.node_tree is None:  # Blender before 5.0
        mat.use_nodes = True
    bsdf = next(n for n in mat.node_tree.nodes if n.type == "BSDF_PRINCIPLED")
    bsdf.inputs["Base Color"].default_value = (*m.color, 1.0)
    bsdf.inputs["Metallic"].default_value = m.reflectivity
    bsdf.inputs["Roughness"].default_value = math.sqrt(2.0 / (m.shininess + 2.0))
    bsdf.inputs["Specular IOR Level"].default_value = min(m.specular, 1.0)
    mat.diffuse_color = (*m.color, 1.0)  # what Workbench shows
    return mat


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
    data = made.add(bpy.data.cameras.new("camera"))
    data.sensor_fit = "VERTICAL"
    data.angle_y = math.radians(sc.camera.fov)
    data.clip_end = max(sc.render.max_distance, 100.0)
    data.clip_start = min(0.01, sc.render.max_distance * 1e-4)
    obj = made.add(bpy.data.objects.new("camera", data))
    collection.objects.link(obj)
    obj.matrix_world = camera_matrix(sc)
    return obj


def add_light(k: int, light, sc, collection, made: Made):
    if light.type == "directional":
        data = made.add(bpy.data.lights.new(f"light {k}", "SUN"))
        data.energy = math.pi * light.intensity
        data.angle = 0.0
        rotation = to_blender(light.direction).to_track_quat("-Z", "Y").to_matrix().to_4x4()
        placement = rotation
    else:
        data = made.add(bpy.data.lights.new(f"light {k}", "POINT"))
        d = math.dist(light.position, sc.camera.target)
        data.energy = 4.0 * math.pi**2 * max(d, 1e-3) ** 2 * light.intensity
        data.shadow_soft_size = 0.0
        placement = Matrix.Translation(to_blender(light.position))
    data.color = light.color
    obj = made.add(bpy.data.objects.new(f"light {k}", data))
    collection.objects.link(obj)
    obj.matrix_world = placement
    return obj


def set_world(sc, bl_scene, made: Made) -> None:
    world = bl_scene.world or made.add(bpy.data.worlds.new("raymarch world"))
    if world.node_tree is None:
        world.use_nodes = True
    background = next(n for n in world.node_tree.nodes if n.type == "BACKGROUND")
    background.inputs["Color"].default_value = (*sc.render.background, 1.0)
    background.inputs["Strength"].default_value = 1.0
    world.color = sc.render.background
    bl_scene.world = world


def set_render(sc, bl_scene) -> None:
    r = bl_scene.render
    r.resolution_x, r.resolution_y, r.resolution_percentage = sc.render.width, sc.render.height, 100
    view = bl_scene.view_settings
    view.view_transform = "Standard"
    view.look = "None"
    view.exposure = 0.0
    view.gamma = 1.0
    bl_scene.display_settings.display_device = "sRGB"
