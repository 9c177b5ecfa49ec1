"""The optional parts (pyproject's extras), and the one line a command says when one is missing.

The reference marcher needs nothing beyond the standard library; every other feature names
its extra.  A command asks for what it needs before any work (``need``), so a bare install
says in one line what to install, exits 3 (MISSING_PART) and writes nothing.
"""

from __future__ import annotations

from importlib.util import find_spec

PACKAGE = "raymarch-workbook"

EXTRAS = {
    "images": ("writing PNG and EXR images", {"OpenImageIO": "OpenImageIO", "numpy": "numpy"}),
    "gl": ("the gl engine", {"moderngl": "moderngl", "numpy": "numpy"}),
    "mesh": ("building meshes", {"manifold3d": "manifold3d", "trimesh": "trimesh", "lib3mf": "lib3mf",
                                 "numpy": "numpy"}),
    "preview": ("the preview window", {"moderngl_window": "moderngl-window", "pyglet": "pyglet", "PIL": "Pillow",
                                       "moderngl": "moderngl", "numpy": "numpy"}),
    "study": ("the study's plots", {"matplotlib": "matplotlib"}),
    "workbook": ("the workbook's pages", {"markdown_it": "markdown-it-py", "matplotlib": "matplotlib"}),
}
"""extra -> (what needs it, {module imported: distribution to install})."""


class MissingPartError(RuntimeError):
    """A part the command needs is not installed: one line, exit code 3 (as a missing GL
    context, which is a RuntimeError too)."""


def missing(extra: str) -> list[str]:
    """The distributions of ``extra`` whose module cannot be imported here."""
    return [dist for module, dist in EXTRAS[extra][1].items() if find_spec(module) is None]


def need(*extras: str, command: str) -> None:
    """Raise MissingPartError, naming the extras and the exact commands, unless all are installed."""
    lacking = [extra for extra in extras if missing(extra)]
    if not lacking:
        return
    names = ",".join(lacking)
    dists = sorted({d for extra in lacking for d in missing(extra)})
    what = " and ".join(EXTRAS[extra][0] for extra in lacking)
    raise MissingPartError(f"{command} needs the {names} extra, for {what} ({', '.join(dists)} not installed): "
                      f"pip install '{PACKAGE}[{names}]', or with pipx: pipx inject {PACKAGE} {' '.join(dists)}")


def extra_of(module: str) -> str | None:
    """The extra that provides ``module`` (a top-level name), if one does."""
    top = module.split(".")[0]
    return next((extra for extra, (_, modules) in EXTRAS.items() if top in modules), None)
