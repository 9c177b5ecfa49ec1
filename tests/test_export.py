"""`raymarch mesh`: each format written by the project's writers (trimesh, lib3mf) and read
back by a second library (meshio, pygltflib, trimesh), watertight, with manifold3d's volume to
1e-6 and the materials' colours where the format has them."""

from __future__ import annotations

import zipfile
from collections import Counter

import numpy as np
import pytest

from raymarch_core.cli import main
from raymarch_core.image import srgb_encode
from raymarch_core.paths import lesson_scenes
from raymarch_core.scene import load_scene

pytest.importorskip("manifold3d")
pytest.importorskip("trimesh")

SCENES = {p.stem: p for p in lesson_scenes()}


def closed_volume(points: np.ndarray, triangles: np.ndarray) -> tuple[bool, float]:
    """(every edge shared by exactly two triangles, with opposite directions; signed volume)."""
    edges = Counter()
    for a, b, c in triangles:
        for u, v in ((a, b), (b, c), (c, a)):
            edges[(u, v)] += 1
    watertight = all(n == 1 and edges.get((v, u)) == 1 for (u, v), n in edges.items())
    p = points[triangles]
    volume = float(np.einsum("ij,ij->i", p[:, 0], np.cross(p[:, 1], p[:, 2])).sum() / 6.0)
    return watertight, volume


def welded(points: np.ndarray, triangles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """STL repeats each vertex per triangle: merge equal coordinates."""
    unique, inverse = np.unique(points, axis=0, return_inverse=True)
    return unique, inverse.reshape(-1)[triangles]


def expected_volume(scene) -> float:
    import manifold3d

    from raymarch_core.engines.mesh import build_scene

    return sum(s.volume() for s in build_scene(scene, manifold3d))


def export(stem: str, suffix: str, tmp_path, capsys) -> tuple:
    out = tmp_path / f"{stem}.{suffix}"
    assert main(["mesh", str(SCENES[stem]), "-o", str(out)]) == 0
    assert f"{out}:" in capsys.readouterr().out
    return out, load_scene(SCENES[stem])


def read_with_meshio(path) -> list[tuple[np.ndarray, np.ndarray]]:
    meshio = pytest.importorskip("meshio")
    mesh = meshio.read(path)
    triangles = np.concatenate([c.data for c in mesh.cells if c.type == "triangle"])
    return [(np.asarray(mesh.points, dtype=np.float64), triangles)]


def read_with_pygltflib(path) -> tuple[list, list]:
    pygltflib = pytest.importorskip("pygltflib")
    gltf = pygltflib.GLTF2().load(str(path))
    blob = gltf.binary_blob()

    def array(index: int, dtype, width: int) -> np.ndarray:
        accessor = gltf.accessors[index]
        view = gltf.bufferViews[accessor.bufferView]
        start = (view.byteOffset or 0) + (accessor.byteOffset or 0)
        count = accessor.count * width
        return np.frombuffer(blob, dtype=dtype, count=count, offset=start).reshape(-1, width)

    meshes, colours = [], []
    for mesh in gltf.meshes:
        for primitive in mesh.primitives:
            kinds = {5125: np.uint32, 5123: np.uint16, 5121: np.uint8}
            indices = array(primitive.indices, kinds[gltf.accessors[primitive.indices].componentType], 1)
            meshes.append((array(primitive.attributes.POSITION, np.float32, 3).astype(np.float64),
                           indices.reshape(-1, 3).astype(np.int64)))
            colours.append(gltf.materials[primitive.material].pbrMetallicRoughness.baseColorFactor[:3])
    return meshes, colours


def read_3mf_with_trimesh(path) -> list[tuple[np.ndarray, np.ndarray]]:
    import trimesh

    scene = trimesh.load(str(path), force="scene")
    return [(np.asarray(g.vertices), np.asarray(g.faces)) for g in scene.geometry.values()]


@pytest.mark.parametrize("stem", ["sphere_union_cube", "mirrors"])
@pytest.mark.parametrize("suffix", ["stl", "obj", "glb", "3mf"])
def test_each_format_reads_back_watertight_with_the_same_volume(stem, suffix, tmp_path, capsys):
    out, scene = export(stem, suffix, tmp_path, capsys)
    if suffix in ("stl", "obj"):
        meshes = read_with_meshio(out)
        if suffix == "stl":
            meshes = [welded(*m) for m in meshes]
    elif suffix == "glb":
        meshes, colours = read_with_pygltflib(out)
        wanted = [scene.materials[scene.material_index(o.material)].color for o in scene.objects]
        # trimesh stores a base colour in 8 bits: within half a step of the material's
        assert np.allclose(sorted(map(tuple, colours)), sorted(map(tuple, wanted)), atol=0.5 / 255 + 1e-9)
    else:
        meshes = read_3mf_with_trimesh(out)
        assert len(meshes) == len(scene.objects)
    total = 0.0
    for points, triangles in meshes:
        watertight, volume = closed_volume(points, triangles)
        assert watertight
        total += volume
    assert total == pytest.approx(expected_volume(scene), rel=1e-6)


def test_a_3mf_carries_each_objects_colour_in_srgb(tmp_path, capsys):
    out, scene = export("mirrors", "3mf", tmp_path, capsys)
    with zipfile.ZipFile(out) as archive:
        model = archive.read("3D/3dmodel.model").decode()
    for obj in scene.objects:
        r, g, b = srgb_encode(np.asarray(scene.materials[scene.material_index(obj.material)].color))
        assert f'displaycolor="#{r:02X}{g:02X}{b:02X}FF"' in model


def test_an_unknown_format_is_refused_and_nothing_is_written(tmp_path, capsys):
    out = tmp_path / "scene.ply"
    assert main(["mesh", str(SCENES["sphere_union_cube"]), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert f"-o {out}" in err and ".3mf or .glb or .stl or .obj" in err
    assert not list(tmp_path.iterdir())


def test_a_bad_tolerance_is_refused(tmp_path, capsys):
    with pytest.raises(SystemExit) as caught:
        main(["mesh", str(SCENES["sphere_union_cube"]), "-o", str(tmp_path / "a.glb"), "--tolerance", "0"])
    assert caught.value.code == 2
    assert "expected a positive number" in capsys.readouterr().err


def test_writing_a_3mf_leaves_the_locale_as_it_was(tmp_path, capsys):
    """lib3mf sets the C locale to "C"; left so, Python would read text files as ASCII."""
    import locale

    before = locale.setlocale(locale.LC_ALL)
    export("sphere_union_cube", "3mf", tmp_path, capsys)
    assert locale.setlocale(locale.LC_ALL) == before


def test_an_infinite_repeat_past_the_copy_limit_is_refused_with_its_key_path(tmp_path, capsys):
    scene = tmp_path / "grid.toml"
    scene.write_text('format = 1\n[camera]\nposition = [0.0, 1.0, 5.0]\ntarget = [0.0, 0.0, 0.0]\n'
                     '[[objects]]\ntype = "repeat"\nperiod = [1.0, 0.0, 1.0]\n'
                     '[[objects.children]]\ntype = "sphere"\ncenter = [0, 0, 0]\nradius = 0.3\n')
    assert main(["mesh", str(scene), "-o", str(tmp_path / "grid.glb")]) == 2
    err = capsys.readouterr().err
    assert f"{scene}: objects[0]: a repeat would need" in err and "RAYMARCH_MAX_MESH_COPIES" in err
    assert "nothing was written" in err and not (tmp_path / "grid.glb").exists()
