"""The scene's manifold3d meshes (engines/mesh.py) written to a file: 3MF, GLB, STL or OBJ.

Each top-level object is one mesh, named after it, coloured with its material where the
format has colours.  The writers are maintained libraries, each chosen for its format:

* GLB, STL, OBJ: trimesh (https://trimesh.org; numpy only).  GLB gets a PBR material per
  object whose base colour is the material's (linear, as glTF's is).  STL has no colours;
  OBJ keeps them in a separate .mtl file, which a one-file export leaves out.
* 3MF: lib3mf, the 3MF Consortium's own library (trimesh writes 3MF without colours): a base
  material per object, its display colour the material's in sRGB, coordinates to 9 digits.

Vertices are shared between triangles (manifold3d's mesh, as it is), so every edge of a
closed solid has exactly two triangles and a reader that checks finds the mesh watertight.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..scene import Scene
from .mesh import DEFAULT_TOLERANCE, build_scene

FORMATS = {".3mf": "3mf", ".glb": "glb", ".stl": "stl", ".obj": "obj"}
"""File suffix -> trimesh's file type."""


@dataclass(frozen=True)
class Exported:
    name: str
    triangles: int
    volume: float
    """manifold3d's volume of the solid, before writing."""


def object_names(scene: Scene) -> list[str]:
    """objects[0]-sphere, objects[1]-union, ...: unique, and readable in a mesh viewer."""
    return [f"objects[{k}]-{obj.type_name}" for k, obj in enumerate(scene.objects)]


def write_meshes(scene: Scene, path: str | Path, file_type: str,
                 tolerance: float = DEFAULT_TOLERANCE) -> list[Exported]:
    """Build every top-level object with manifold3d and write them all to ``path``."""
    import manifold3d
    import numpy as np

    solids = build_scene(scene, manifold3d, tolerance)
    parts, report = [], []
    for name, obj, solid in zip(object_names(scene), scene.objects, solids, strict=True):
        mesh = solid.to_mesh64()
        vertices = np.asarray(mesh.vert_properties, dtype=np.float64)[:, :3]
        faces = np.asarray(mesh.tri_verts, dtype=np.int64)
        material = scene.materials[scene.material_index(obj.material)]
        parts.append((name, vertices, faces, material))
        report.append(Exported(name, len(faces), float(solid.volume())))
    if file_type == "3mf":
        write_3mf(parts, Path(path))
    else:
        write_with_trimesh(parts, Path(path), file_type)
    return report


def write_with_trimesh(parts: list, path: Path, file_type: str) -> None:
    import trimesh

    meshes = {}
    for name, vertices, faces, material in parts:
        mesh = trimesh.Trimesh(vertices=vertices, faces=faces, process=False)
        if file_type == "glb":
            mesh.visual = trimesh.visual.TextureVisuals(material=trimesh.visual.material.PBRMaterial(
                name=material.name, baseColorFactor=[*material.color, 1.0], metallicFactor=0.0, roughnessFactor=1.0))
        meshes[name] = mesh
    data = trimesh.Scene(meshes).export(file_type=file_type)
    path.write_bytes(data if isinstance(data, bytes) else data.encode())


def write_3mf(parts: list, path: Path) -> None:
    """lib3mf's writer; it sets the C library's locale to "C" (for its decimal points) and leaves it
    so, which would turn Python's default text encoding to ASCII: the locale is put back."""
    import locale

    saved = locale.setlocale(locale.LC_ALL)
    try:
        _write_3mf(parts, path)
    finally:
        locale.setlocale(locale.LC_ALL, saved)


def _write_3mf(parts: list, path: Path) -> None:
    import lib3mf
    import numpy as np

    from ..image import srgb_encode

    wrapper = lib3mf.get_wrapper()
    model = wrapper.CreateModel()
    group = model.AddBaseMaterialGroup()
    for name, vertices, faces, material in parts:
        obj = model.AddMeshObject()
        obj.SetName(name)
        positions, triangles = [], []
        for v in vertices:
            position = lib3mf.Position()
            position.Coordinates[0], position.Coordinates[1], position.Coordinates[2] = (float(c) for c in v)
            positions.append(position)
        for f in faces:
            triangle = lib3mf.Triangle()
            triangle.Indices[0], triangle.Indices[1], triangle.Indices[2] = (int(i) for i in f)
            triangles.append(triangle)
        obj.SetGeometry(positions, triangles)
        r, g, b = (int(c) for c in srgb_encode(np.asarray(material.color)))
        obj.SetObjectLevelProperty(group.GetResourceID(),
                                   group.AddMaterial(material.name, wrapper.RGBAToColor(r, g, b, 255)))
        model.AddBuildItem(obj, wrapper.GetIdentityTransform())
    writer = model.QueryWriter("3mf")
    writer.SetDecimalPrecision(9)
    write_through_python(lib3mf, writer, path)


def write_through_python(lib3mf, writer, path: Path) -> None:
    """lib3mf's bytes, written to ``path`` by Python: lib3mf's own WriteToFile ends the whole
    process (a C++ terminate, exit 134) when the disk is full; here the first OSError is kept,
    the rest of lib3mf's bytes are dropped, and the error is raised once lib3mf is done."""
    import ctypes

    failed: list[OSError] = []
    with open(path, "wb") as handle:
        def write(data: int, count: int, user) -> None:
            if not failed:
                try:
                    handle.write(ctypes.string_at(data, count))
                except OSError as err:
                    failed.append(err)

        def seek(position: int, user) -> None:
            if not failed:
                try:
                    handle.seek(position)
                except OSError as err:
                    failed.append(err)

        callbacks = lib3mf.WriteCallback(write), lib3mf.SeekCallback(seek)  # kept alive through the call
        writer.WriteToCallback(*callbacks, None)
        if failed:
            raise failed[0]
