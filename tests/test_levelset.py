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
