"""The batch level set (engines/levelset.py) against manifold3d's own, one Python call a point:
the same surface within the tolerance, watertight, on every level-set node of the registry."""

from __future__ import annotations

import pytest
from registry import registry_nodes

from raymarch_core.engines import levelset, mesh
from raymarch_core.paths import SCENES
from raymarch_core.scene import load_scene

m3d = pytest.importorskip("manifold3d")
pytestmark = pytest.mark.skipif(not levelset.available(), reason="needs numpy, moderngl and an OpenGL context")

TOLERANCE = 1e-2


class Recorded(mesh.MeshContext):
    """Keeps each level set's node and box, to mesh them again the other way."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.sets: list = []

    def level_set(self, node, bounds):
        self.sets.append((node, bounds))
        return super().level_set(node, bounds)


def level_sets():
    found = []
    for name, node in registry_nodes():
        if name.endswith("-moved"):
            continue
        ctx = Recorded(m3d, 1e-2, 100.0, (0.0, 0.8, 3.5), 1.0)
        mesh.build(node, ctx)
        found += [(f"{name}-{k}", pair) for k, pair in enumerate(ctx.sets)]
    return found


SETS = level_sets()


@pytest.mark.parametrize(("name", "pair"), SETS, ids=[name for name, _ in SETS])
def test_both_paths_mesh_the_same_surface(name, pair):
    node, bounds = pair
    ctx = mesh.MeshContext(m3d, TOLERANCE, 100.0, (0.0, 0.8, 3.5), 1.0, batch=False)
    edge = ctx.grid_edge(bounds)
    slow = ctx.level_set(node, bounds)
    fast = levelset.level_set(m3d, node, bounds, edge)
    assert fast.status() == m3d.Error.NoError and fast.genus() == slow.genus()
    assert fast.volume() > 0.0
    apart = (slow - fast).volume() + (fast - slow).volume()
    assert apart <= TOLERANCE * slow.surface_area(), f"{name}: {apart:.3g} of volume between them"


def test_the_mesh_face_takes_the_batch_where_it_can():
    scene = load_scene(SCENES / "lesson5" / "smooth_blend.toml")
    ctx = mesh.context_for(scene, m3d, 1e-2)
    mesh.build(scene.objects[0], ctx)
    assert ctx.batch is True  # chosen at the first level set: numpy and the gl engine are here
    fast, slow = mesh.build_scene(scene, m3d, 1e-2), mesh.build_scene(scene, m3d, 1e-2, batch=False)
    assert [s.genus() for s in fast] == [s.genus() for s in slow]
    for a, b in zip(fast, slow, strict=True):
        assert abs(a.volume() - b.volume()) <= 1e-2 * 5.0 * b.surface_area()


def test_a_level_set_after_the_gl_programs_are_forgotten_compiles_anew():
    """gl.forget_programs releases every cached program (a long run over many scenes calls
    it): the next level set must not draw with a released one."""
    from raymarch_core.engines import gl

    scene = load_scene(SCENES / "lesson5" / "smooth_blend.toml")
    before = mesh.build_scene(scene, m3d, 1e-2)
    gl.forget_programs()
    after = mesh.build_scene(scene, m3d, 1e-2)
    assert [s.volume() for s in after] == [s.volume() for s in before]


def test_the_grid_is_manifold3d_s():
    """n = floor(size / edge) + 1 points a side, from the low corner to the high one."""
    lo, step, counts = levelset.grid_of((0.0, -1.0, 2.0, 1.0, 1.0, 2.5), 0.3)
    assert counts == (4, 7, 2)
    assert [lo[k] + step[k] * (counts[k] - 1) for k in range(3)] == pytest.approx([1.0, 1.0, 2.5])


def test_a_forked_worker_takes_the_pure_path():
    """A fork of a process with a gl context cannot draw with it (llvmpipe's threads stay behind):
    a mesh built there must not try, or it waits for ever."""
    import os

    assert levelset.available()  # the context is open in this process
    pid = os.fork()
    if pid == 0:  # the copy
        os._exit(0 if not levelset.available() else 1)
    _, status = os.waitpid(pid, 0)
    assert os.WIFEXITED(status) and os.WEXITSTATUS(status) == 0


def closed_and_oriented(triangles) -> bool:
    """Every edge in exactly two triangles, once each way: a closed, consistently facing surface."""
    from collections import Counter

    directed = Counter((int(a), int(b)) for t in triangles for a, b in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0])))
    return all(n == 1 and directed.get((b, a)) == 1 for (a, b), n in directed.items())


@pytest.mark.parametrize("seed", range(1, 9))
def test_marching_cubes_closes_any_sign_pattern_even_noise(seed):
    """Noise makes every sign pattern and every ambiguous face, thin walls and gaps alike: the
    table's face rule must still close the surface and face it out (manifold3d takes it)."""
    import numpy as np

    values = np.random.default_rng(seed).normal(size=(9, 8, 7)).astype(np.float32)
    pairs, t, triangles, rings, (shape, lo, step) = levelset.march(values, np.zeros(3), np.full(3, 0.1))
    assert len(triangles) > 200 and closed_and_oriented(triangles)
    assert len(rings) > 0, "noise needs the centre vertices too"
    a, b = levelset._corner(pairs[:, 0], shape, lo, step), levelset._corner(pairs[:, 1], shape, lo, step)
    vertices = levelset.positions(a, b, t, rings)
    solid = m3d.Manifold(m3d.Mesh(vert_properties=vertices, tri_verts=triangles.astype(np.uint32)))
    assert solid.status() == m3d.Error.NoError and solid.volume() > 0.0  # facing out: a positive volume


def test_every_cube_pattern_keeps_its_cuts_off_the_faces():
    """Each of the 256 patterns, with each ambiguous face either way: its triangles use every
    crossed edge, no edge of two triangles joins two cube edges of one face unless the face
    pairs them (the neighbouring cube would draw it too), and each loop's boundary runs once."""
    from collections import Counter

    for code in range(256):
        faces = [f for f in range(6) if levelset.AMBIGUOUS[code, f]]
        for joined in range(1 << len(faces)):
            mask = sum(1 << f for k, f in enumerate(faces) if joined >> k & 1)
            triangles, centres = levelset.cube_triangles(code, mask)
            crossed = {e for e, (a, b) in enumerate(levelset.CUBE_EDGES) if (code >> a & 1) != (code >> b & 1)}
            assert {e for tri in triangles for e in tri if e < levelset.CENTRE} == crossed, (code, mask)
            directed = Counter((a, b) for t in triangles for a, b in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0])))
            assert max(directed.values(), default=1) == 1, (code, mask)
            boundary = {(a, b) for a, b in directed if (b, a) not in directed}  # the loops' sides: the face pairs
            inner = {(a, b) for a, b in directed if (b, a) in directed and a < b}
            centre = levelset.CENTRE
            assert all(a >= centre or b >= centre or not levelset.on_one_face(a, b) for a, b in inner), (code, mask)
            assert all(a < centre and b < centre and levelset.on_one_face(a, b) for a, b in boundary), (code, mask)
            assert len(centres) == len({t[2] for t in triangles if t[2] >= centre}), (code, mask)
