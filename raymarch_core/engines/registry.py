"""The engines: every way this project turns a scene into a :class:`~raymarch_core.render.Frame`.

One registry, one entry point: ``render(scene, engine)``.  Each entry says whether it
can run here and, if not, why (``missing()``), so commands refuse a missing engine with
one message and the tests parametrise over the engines this machine has (the
``engine`` fixture in tests/conftest.py), Mitsuba-variant style.

=============  ==============================================================
reference      the pure-Python marcher, float64 (render.py)
gl-single      the generated GLSL through moderngl, float32 (gl.py)
gl-double      the same in float64 (GL_ARB_gpu_shader_fp64)
mesh           the manifold3d meshes, ray cast: A, Z, and a white mask as RGB
blender        Cycles in the "match the marcher" look (RGB), over the mesh's A and Z
=============  ==============================================================
"""

from __future__ import annotations

import importlib.util
from collections.abc import Callable
from dataclasses import dataclass

from ..render import Frame
from ..scene import Scene


@dataclass(frozen=True)
class Engine:
    name: str
    what: str
    draw: Callable[..., Frame]
    missing: Callable[[], str | None]
    """None when the engine can run here; otherwise the reason it cannot."""
    extra: str | None = None
    """The extra (extras.py) it needs installed, asked before ``missing``."""


def _reference(scene: Scene, workers: int | None = None, progress=None) -> Frame:
    from ..render import render as march

    return march(scene, workers, progress)


def _gl(precision: str) -> Callable[..., Frame]:
    def draw(scene: Scene, workers: int | None = None, progress=None) -> Frame:
        from .gl import render_gl

        return render_gl(scene, precision)

    return draw


def _gl_missing(precision: str) -> Callable[[], str | None]:
    def missing() -> str | None:
        try:
            from .gl import FP64, context

            ctx = context()
        except RuntimeError as err:
            return str(err)
        if precision == "double" and FP64 not in ctx.extensions:
            return f"the GL driver does not offer {FP64}"
        return None

    return missing


def _mesh_missing() -> str | None:
    return None if importlib.util.find_spec("manifold3d") else "the mesh engine needs manifold3d (the mesh extra)"


def _mesh(scene: Scene, workers: int | None = None, progress=None) -> Frame:
    import manifold3d

    from .mesh import build_scene
    from .raycast import mesh_frame

    return mesh_frame(scene, build_scene(scene, manifold3d))


def _blender_missing() -> str | None:
    from .blender import blender_python

    try:
        blender_python()
    except RuntimeError as err:
        return str(err)
    return _mesh_missing()


def _blender(scene: Scene, workers: int | None = None, progress=None) -> Frame:
    from .blender import blender_frame

    return blender_frame(scene)


ENGINES: dict[str, Engine] = {e.name: e for e in (
    Engine("reference", "the pure-Python marcher, float64", _reference, lambda: None),
    Engine("gl-single", "the GLSL fast path, float32", _gl("single"), _gl_missing("single"), "gl"),
    Engine("gl-double", "the GLSL fast path, float64", _gl("double"), _gl_missing("double"), "gl"),
    Engine("mesh", "manifold3d meshes, ray cast (A and Z; RGB is the mask)", _mesh, _mesh_missing, "mesh"),
    Engine("blender", "Blender's Cycles in the match look (RGB; A and Z from the meshes)", _blender,
           _blender_missing, "mesh"),
)}
MARCHERS = ("reference", "gl-single", "gl-double")
"""The engines that march, with every channel: the ones stress and study compare."""


def engine(name: str) -> Engine:
    if name not in ENGINES:
        raise ValueError(f"unknown engine {name!r}: expected one of {', '.join(ENGINES)}")
    return ENGINES[name]


def available(names=None) -> list[str]:
    """The engines (of ``names``, default all) that can run here."""
    return [n for n in (names or ENGINES) if ENGINES[n].missing() is None]


def render(scene: Scene, name: str = "reference", workers: int | None = None, progress=None) -> Frame:
    """Render ``scene`` with the named engine: the one entry point of every command.  A scene
    past the work budget (budget.py) is refused before any work."""
    from ..budget import check_render

    chosen = engine(name)
    check_render(scene, name)
    return chosen.draw(scene, workers, progress)
