"""Every size key of every node type at its legal extremes, through every face: the sweep that
tests/test_extremes.py runs in part and benchmarks/extremes.py runs whole.

Each case (registry.extreme_tables) is loaded; a refusal must name the key path.  An accepted
case goes through ``check``'s summary, a 4x3 render with the reference and with gl (float32),
and a mesh at a coarse tolerance.  Each face must finish (gl with finite colours) or refuse in
one line: a work budget, a gl limit, a mesh face.  The mesh runs in a forked child, so that a
crash inside manifold3d is reported as the case's failure instead of ending the sweep."""

from __future__ import annotations

import math
import os

from registry import extreme_scene

from raymarch_core.budget import BudgetError
from raymarch_core.engines.gl import GLLimitError
from raymarch_core.engines.mesh import MeshError
from raymarch_core.schema import SceneError

FACES = ("loader", "check", "reference", "gl", "mesh")
REFUSALS = (BudgetError, GLLimitError, MeshError)


def outcome(table: dict, face: str, source: str = "extreme.toml") -> str:
    """"ok", "refused" (cleanly), or what went wrong, for one case and one face."""
    from raymarch_core.scene import scene_from_dict

    try:
        scene = scene_from_dict(extreme_scene(table), source)
    except SceneError as err:
        text = str(err)
        return "refused" if text.startswith(f"{source}: objects[0]") and "\n" not in text else f"bad refusal: {text}"
    if face == "loader":
        return "ok"
    try:
        if face == "mesh":
            return in_child(lambda: mesh(scene))
        return _face(scene, face)
    except REFUSALS as err:
        text = str(err)
        return "refused" if "\n" not in text and (source in text or face == "gl") else f"bad refusal: {text}"
    except Exception as err:  # the bug this sweep looks for
        return f"{type(err).__name__}: {err}"


def _face(scene, face: str) -> str:
    from raymarch_core.image import frame_array

    if face == "check":
        from raymarch_core.commands.check import summary

        summary(scene)
    elif face == "reference":
        from raymarch_core.engines.registry import render

        render(scene, "reference", 1)
    elif face == "gl":
        from raymarch_core.engines import gl

        pixels = frame_array(gl.render_gl(scene))
        gl.forget_programs()
        if not all(math.isfinite(float(c)) for c in pixels[..., :3].ravel()):
            return "gl drew a colour that is not finite"
    return "ok"


def mesh(scene) -> None:
    import manifold3d

    from raymarch_core.engines.mesh import build_scene

    build_scene(scene, manifold3d, 1e-2)


def in_child(work) -> str:
    """``work()`` in a forked child: its outcome, or the signal that ended it."""
    read, write = os.pipe()
    pid = os.fork()
    if pid == 0:  # pragma: no cover - the child
        os.close(read)
        try:
            work()
            result = "ok"
        except REFUSALS as err:
            result = "refused" if "\n" not in str(err) and "objects[0]" in str(err) else f"bad refusal: {err}"
        except BaseException as err:
            result = f"{type(err).__name__}: {err}"
        os.write(write, result.encode()[:4000])
        os._exit(0)
    os.close(write)
    with os.fdopen(read, "rb") as pipe:
        result = pipe.read().decode()
    _, status = os.waitpid(pid, 0)
    if os.WIFSIGNALED(status):
        return f"the process died of signal {os.WTERMSIG(status)}"
    return result or "the child said nothing"
