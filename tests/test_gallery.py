"""The gallery scenes (scenes/gallery: the features beyond the seed) render in both engines
within the parity rule, and build as meshes (the Blender build's, and `raymarch mesh`'s)."""

from __future__ import annotations

import pytest

from raymarch_core.checks.compare import compare_frames
from raymarch_core.engines.registry import render
from raymarch_core.paths import SCENES
from raymarch_core.scene import load_scene

GALLERY = sorted((SCENES / "gallery").glob("*.toml"))


def test_the_gallery_shows_every_node_type_beyond_the_seed():
    from raymarch_core import operators, shapes

    used = {node.type_name for path in GALLERY for node in load_scene(path).nodes()}
    beyond = {cls.type_name for module in (shapes, operators) for cls in vars(module).values()
              if isinstance(cls, type) and getattr(cls, "type_name", "") and cls.__module__ == module.__name__}
    assert beyond - {"repeat"} <= used and "repeat" in used, beyond - used
    renders = [load_scene(p).render for p in GALLERY]
    assert any(r.ambient_occlusion for r in renders) and any(r.samples > 1 for r in renders)


@pytest.mark.parametrize("path", GALLERY, ids=lambda p: p.stem)
def test_a_gallery_scene_renders_alike_in_both_engines(path):
    scene = load_scene(path).with_render(width=48, height=36)
    comparison, _ = compare_frames(render(scene, "reference", workers=1), render(scene, "gl-single"), "single")
    assert comparison.passed, comparison.report()


@pytest.mark.parametrize("path", GALLERY, ids=lambda p: p.stem)
def test_a_gallery_scene_builds_as_meshes(path):
    manifold3d = pytest.importorskip("manifold3d")
    from raymarch_core.engines.mesh import build_scene

    scene = load_scene(path)
    solids = build_scene(scene, manifold3d)
    assert len(solids) == len(scene.objects) and all(s.volume() > 0 for s in solids)
