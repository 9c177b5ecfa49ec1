"""The ``raymarch`` command.

    raymarch                      render the lesson scenes into out/ (the default job)
    raymarch render SCENE -o OUT  render one scene to PNG or EXR
    raymarch check SCENE          validate a scene and summarise it
    raymarch compare SCENE        reference against gl, pixel for pixel
    raymarch mesh SCENE -o OUT    the meshes, as 3MF, GLB, STL or OBJ
    raymarch stress               the stiff and extreme cases, on every engine
    raymarch study SCENE -o DIR   error against run time, sweeping the accuracy knobs
    raymarch preview SCENE        the scene live in a window: orbit, switch stages and views
    raymarch lesson N [--check]   a lesson's scenes on both engines, or grade its exercise
    raymarch lesson N --new DIR   start (or grow) your own marcher, DIR/mymarcher.py
    raymarch workbook -o DIR      the lessons as HTML pages, every scene live in WebGL2
    raymarch init DIR             start your own course folder
    raymarch progress [DIR]       every exercise: passed, failed or not started

Exit codes: 0 done, 1 failed a check (or a shader failed to compile, or a bug), 2 bad
input (nothing written), 3 a needed part is missing (an optional extra, no OpenGL
context, no display),
130 interrupted (Ctrl-C), 143 terminated (SIGTERM).
"""

from __future__ import annotations

import argparse
import signal
import sys
import threading

from .commands.blender import run_blender
from .commands.check import run_check
from .commands.common import (
    BAD_INPUT,
    FAILED,
    INTERRUPTED,
    MISSING_PART,
    TERMINATED,
    UsageError,
    lesson_scenes,  # noqa: F401 - the benchmarks' import
    parse_size,  # noqa: F401 - the benchmarks' import
    workers_count,
)
from .commands.compare import run_compare
from .commands.course import run_init, run_progress
from .commands.lesson import run_lesson
from .commands.mesh import run_mesh, tolerance_value
from .commands.preview import run_preview
from .commands.render import run_render
from .commands.stress import run_stress
from .commands.study import run_study
from .commands.walk import run_default
from .commands.workbook import run_workbook
from .engines.mesh import DEFAULT_TOLERANCE
from .schema import SceneError, printable


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised like Ctrl-C so that the same clean-up runs (workers stopped, temporary
    files removed), then exit 143."""


def _terminate(signum, frame) -> None:
    raise Terminated


def main(argv: list[str] | None = None) -> int:
    from . import files

    args = build_parser().parse_args(argv)
    files.forget()
    if threading.current_thread() is threading.main_thread():
        previous = signal.signal(signal.SIGTERM, _terminate)
    try:
        return run_command(args)
    finally:
        if threading.current_thread() is threading.main_thread():
            signal.signal(signal.SIGTERM, previous)


def run_command(args: argparse.Namespace) -> int:
    """Run one parsed command; every failure becomes one line on stderr and an exit code."""
    from .budget import BudgetError
    from .engines.blender import BlenderError
    from .engines.gl import GLLimitError
    from .extras import MissingPartError, extra_of, need
    from .files import OutputError, kept_summary
    from .image import ImageError
    from .render import WorkerError, WorkerKilledError

    try:
        return args.run(args)
    except MissingPartError as err:
        error(str(err))
        return MISSING_PART
    except ModuleNotFoundError as err:  # an optional part a command did not ask for first
        extra = extra_of(err.name or "")
        if extra is None:
            return internal_error(err)
        try:
            name = getattr(args.run, "__name__", "").removeprefix("run_")
            need(extra, command="raymarch" if name in ("", "default") else f"raymarch {name}")
        except MissingPartError as missing:
            error(str(missing))
            return MISSING_PART
        return internal_error(err)
    except (SceneError, UsageError, OutputError, ImageError, GLLimitError, BlenderError, BudgetError) as err:
        error(str(err))
        return BAD_INPUT
    except Terminated:
        print(f"\nraymarch: terminated; {kept_summary()}", file=sys.stderr)
        return TERMINATED
    except KeyboardInterrupt:
        print(f"\nraymarch: interrupted; {kept_summary()}", file=sys.stderr)
        return INTERRUPTED
    except BrokenPipeError:  # `raymarch check SCENE | head -1`: the reader has had enough
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # no second error at exit
        return 128 + signal.SIGPIPE
    except RuntimeError as err:
        from .engines.gl import GLUnavailableError, ShaderError

        if isinstance(err, GLUnavailableError):
            error(str(err))
            return MISSING_PART
        if isinstance(err, ShaderError):
            error(f"the generated shader did not compile:\n{err}")
            return FAILED
        if isinstance(err, WorkerKilledError):  # from outside the program: said, not reported as a bug
            error(str(err))
            return FAILED
        if isinstance(err, WorkerError):
            return internal_error(err, str(err))
        return internal_error(err)
    except Exception as err:  # a bug: one message, the traceback only when asked for
        return internal_error(err)


def error(message: str) -> None:
    print(f"raymarch: error: {message}", file=sys.stderr)


def internal_error(err: BaseException, details: str = "") -> int:
    import os
    import traceback

    print(f"raymarch: internal error: {type(err).__name__}: {printable(str(err).splitlines()[0] if str(err) else '')}"
          "\n  This is a bug in raymarch, not in your input; please report it with the command line. "
          "Set RAYMARCH_DEBUG=1 to see the traceback.", file=sys.stderr)
    if os.environ.get("RAYMARCH_DEBUG"):
        print(details or "".join(traceback.format_exception(err)), file=sys.stderr)
    return FAILED


RENDER_ENGINES = ("reference", "gl", "gl-single", "gl-double", "mesh", "blender")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="raymarch",
        description="A ray-marching workbook: sphere tracing signed distance functions, lesson by lesson.",
        epilog="With no command, renders the lesson scenes into out/.",
    )
    from . import __version__

    parser.add_argument("--version", action="version", version=f"raymarch {__version__}")
    parser.set_defaults(run=run_default, out="out", workers=None, size=None)
    sub = parser.add_subparsers(title="commands", metavar="COMMAND")

    render = sub.add_parser("render", help="render a scene to PNG or EXR",
                            description="Render SCENE with the reference marcher.")
    render.add_argument("scene", help="scene file (.toml)")
    render.add_argument("-o", "--output", required=True, help="output image, .png (sRGB) or .exr (float)")
    render.add_argument("--engine", choices=RENDER_ENGINES, default="reference",
                        help="reference: the pure-Python marcher (default); gl: the GLSL fast path (with "
                             "--precision); mesh: manifold3d ray casts; blender: Cycles in the match look")
    render.add_argument("--stats", action="store_true",
                        help="also count the primitive SDF evaluations per pixel (primary, normal, shadow, "
                             "reflection) and print their mean and 95th percentile (reference or gl)")
    add_render_options(render)
    render.set_defaults(run=run_render)

    compare = sub.add_parser("compare", help="render with reference and gl and compare them",
                             description="Render SCENE with both engines at the same size, print the errors "
                                         "and timings, and write reference.png, gl.png and diff.png. Exits 1 "
                                         "when over the tolerance (see raymarch_core/checks/compare.py).")
    compare.add_argument("scene", help="scene file (.toml)")
    compare.add_argument("-o", "--out", default=None, help="folder for the images (default: out/compare/SCENE)")
    compare.add_argument("--against", choices=("gl", "mesh", "blender"), default="gl",
                         help="gl: the GLSL fast path (default); mesh: manifold3d ray casts of the meshes the "
                              "Blender add-on builds; blender: those, plus a Blender render side by side")
    compare.add_argument("--blender-engine", choices=("CYCLES", "WORKBENCH"), default="CYCLES",
                         help="with --against blender: the render engine (default CYCLES)")
    add_render_options(compare)
    compare.set_defaults(run=run_compare)

    mesh = sub.add_parser("mesh", help="write the scene's meshes to a 3MF, GLB, STL or OBJ file",
                          description="Build every top-level object as a watertight manifold3d mesh (the Blender "
                                      "build's) and write them to OUT, one mesh per object, with the materials' "
                                      "colours where the format has them (GLB, 3MF). The format follows OUT's "
                                      "suffix. Writer: trimesh.")
    mesh.add_argument("scene", help="scene file (.toml)")
    mesh.add_argument("-o", "--out", required=True, help="OUT.3mf, OUT.glb, OUT.stl or OUT.obj")
    mesh.add_argument("--tolerance", type=tolerance_value, default=DEFAULT_TOLERANCE,
                      help="the largest distance from mesh to surface, relative to the camera's distance "
                           f"from its target (default {DEFAULT_TOLERANCE:g})")
    mesh.set_defaults(run=run_mesh)

    check = sub.add_parser("check", help="validate a scene and summarise it")
    check.add_argument("scene", help="scene file (.toml)")
    check.set_defaults(run=run_check)

    blender = sub.add_parser("blender", help="build a scene in Blender (bpy) and save it, optionally render it",
                             description="Build SCENE as manifold3d meshes with the real bpy module (in "
                                         ".venv-blender, made by `make blender-env`), save OUT.blend, and "
                                         "optionally render the camera's view.")
    blender.add_argument("scene", help="scene file (.toml)")
    blender.add_argument("-o", "--output", required=True, help="the .blend file to write")
    blender.add_argument("--render", help="also render to this PNG")
    blender.add_argument("--engine", choices=("CYCLES", "WORKBENCH"), default="CYCLES")
    blender.add_argument("--booleans", choices=("MANIFOLD3D", "MANIFOLD", "EXACT"), default="MANIFOLD3D",
                         help="CSG with manifold3d (default) or Blender's Boolean modifier with this solver")
    blender.add_argument("--look", choices=("MATCH", "PRINCIPLED"), default="MATCH",
                         help="MATCH: the marcher's shading term by term, for comparison (default); PRINCIPLED: "
                              "Principled BSDF materials")
    blender.add_argument("--empty", choices=("KEEP", "SKIP"), default="KEEP",
                         help="a CSG result with nothing inside: an empty mesh object (default) or none; a "
                              "warning names it either way")
    blender.add_argument("--size", metavar="WxH", help="render size, overriding the scene's")
    blender.add_argument("--samples", type=int, default=None,
                         help="Cycles samples (default 4, or 64 with soft shadows or mirrors)")
    blender.set_defaults(run=run_blender)

    lesson = sub.add_parser("lesson", help="render a lesson's scenes with both engines, or grade its exercise",
                            description="Without --check: render lesson N's scenes with the reference and gl "
                                        "into out/lessonN/ and print their errors and times. With --check: grade "
                                        "the lesson's functions in FILE (default: the lesson's exercise.py; a "
                                        "folder means its mymarcher.py), and draw the lesson's scene with them "
                                        "beside the reference, in out/lessonN/check.png.")
    lesson.add_argument("number", type=int, choices=range(1, 7), metavar="N", help="the lesson, 1 to 6")
    lesson.add_argument("--check", nargs="?", const="", default=None, metavar="FILE",
                        help="grade this file (a folder: its mymarcher.py; default: this folder's mymarcher.py in "
                             "a course folder, else the lesson's exercise.py)")
    lesson.add_argument("--watch", action="store_true",
                        help="with --check: grade again, and redraw the picture, whenever the file is saved; "
                             "once a mymarcher.py passes, go on to the next lesson (Ctrl-C stops)")
    lesson.add_argument("--new", metavar="DIR",
                        help="start DIR/mymarcher.py, your own marcher, or add lesson N's functions to it")
    lesson.add_argument("-o", "--out", default="out", help="output folder (default out/)")
    lesson.add_argument("--size", default="160x120", metavar="WxH",
                        help="image size (default 160x120; with --check, each picture of the 320x240 panel)")
    lesson.set_defaults(run=run_lesson)

    init = sub.add_parser("init", help="start your own course folder: mymarcher.py, the exercises, the scenes",
                          description="Make DIR a course folder: DIR/mymarcher.py (your marcher, started with "
                                      "lesson 1's functions), each lesson's exercise.py under DIR/lessons/, the "
                                      "lesson scenes under DIR/scenes/ and a README with the next commands. In a "
                                      "folder that holds a course already, it adds what is missing and changes no "
                                      "file that is there.")
    init.add_argument("folder", metavar="DIR", help="the course folder (made if it does not exist)")
    init.set_defaults(run=run_init)

    progress = sub.add_parser("progress", help="every exercise of every lesson: passed, failed or not started",
                              description="Grade each lesson's functions in the course folder DIR (mymarcher.py, "
                                          "or the lesson's exercise.py there) quietly, reusing the last verdicts "
                                          "while a file is unchanged (kept in DIR/.raymarch/), and list every "
                                          "exercise in order, the first failing one marked with the command that "
                                          "checks it.")
    progress.add_argument("folder", metavar="DIR", nargs="?", default=None,
                          help="the course folder (default: here, or the course this folder is in)")
    progress.set_defaults(run=run_progress)

    workbook = sub.add_parser("workbook", help="write the lessons as HTML pages, every scene live in WebGL2",
                              description="Write the lessons as HTML pages into DIR: each scene live in the page "
                                          "(WebGL2, the gl engine's shader), beside the reference's picture; the "
                                          "diagrams; the exercise files. Renders are cached in DIR/.cache, keyed "
                                          "by the scene, the size and the code, so a rebuild renders only what "
                                          "changed. Open DIR/index.html; no server is needed.")
    workbook.add_argument("-o", "--out", required=True, help="output folder")
    workbook.add_argument("--size", default="320x240", metavar="WxH",
                          help="size of the pictures and of the live canvases (default 320x240)")
    workbook.add_argument("--serve", action="store_true",
                          help="then serve DIR on 127.0.0.1 and print the URL (the exercise panels need it: Pyodide "
                               "cannot load from file://)")
    workbook.add_argument("--port", type=int, default=8000, help="the port for --serve (default 8000; 0: any free one)")
    workbook.set_defaults(run=run_workbook)

    preview = sub.add_parser("preview", help="open the scene in a live window (moderngl-window)",
                             description="Render SCENE's shader live in a window: drag to orbit, scroll to "
                                         "zoom; 1-6 shading, S shadows, B/N bounces, X relaxation, F precision, "
                                         "R reload, P screenshot, W write the view, H help.")
    preview.add_argument("scene", help="scene file (.toml)")
    preview.add_argument("--size", default="640x480", metavar="WxH", help="window size (default 640x480)")
    preview.add_argument("-o", "--out", default="out/preview", help="folder for screenshots")
    preview.add_argument("--backend", choices=("pyglet", "glfw"), default="pyglet", help="window library")
    preview.add_argument("--benchmark", type=int, default=0, metavar="N",
                         help="draw N frames, print the mean frame time and close")
    preview.add_argument("--benchmark-drag", type=int, default=0, metavar="N",
                         help="the same with every frame a drag step, at the drag's lower resolution")
    preview.set_defaults(run=run_preview)

    stress = sub.add_parser("stress", help="run the stress suite (scenes/stress) on every engine",
                            description="Render every stress case with every engine, check each case's "
                                        "condition, and print the table of docs/STABILITY.md. Exits 1 if a "
                                        "check fails.")
    stress.add_argument("-o", "--out", default="out/stress", help="folder for the images and table.md")
    stress.add_argument("--size", default="96x72", metavar="WxH", help="image size (default 96x72)")
    stress.add_argument("--case", dest="cases", action="append", default=[], metavar="NAME",
                        help="run only this case (repeatable)")
    add_engines_option(stress)
    stress.add_argument("--workers", type=workers_count, default=None, help="reference: processes (default: all cores)")
    stress.add_argument("--markdown", help="also write the table, with a header, to this Markdown file")
    stress.set_defaults(run=run_stress)

    study = sub.add_parser("study", help="sweep the accuracy knobs: error against run time",
                           description="Vary each accuracy knob alone from the scene's settings, render each "
                                       "setting with each engine, and write study.csv (row by row), study.png "
                                       "(log-log error against time, with the Pareto front) and study.md.")
    study.add_argument("scene", help="scene file (.toml)")
    study.add_argument("-o", "--out", required=True, help="output folder")
    study.add_argument("--knob", dest="knobs", action="append", default=[], metavar="NAME=V1,V2,...",
                       help="sweep this knob over these values (repeatable; default: every knob). Knobs: "
                            "epsilon, relative_epsilon, max_steps, normal_epsilon, relaxation, resolution")
    add_engines_option(study)
    study.add_argument("--size", default="320x240", metavar="WxH",
                       help="image size (default 320x240: large enough that the per-pixel work, not gl's fixed "
                            "cost, sets the time)")
    study.add_argument("--repeats", type=int, default=3, help="timed repeats per gl setting (median; default 3)")
    study.add_argument("--workers", type=workers_count, default=None, help="reference: processes (default: all cores)")
    study.set_defaults(run=run_study)

    lessons = sub.add_parser("lessons", help="render the lesson scenes (the default job)")
    lessons.add_argument("-o", "--out", default="out", help="output folder (default: out)")
    lessons.add_argument("--workers", type=workers_count, default=None, help="processes (default: all cores)")
    lessons.add_argument("--size", metavar="WxH", help="render every scene at this size instead of its own")
    lessons.set_defaults(run=run_default)
    return parser


def add_render_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--size", metavar="WxH", help="image size, overriding render.width and render.height")
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                        help="override a render or camera key, e.g. --set render.shading=normals (repeatable)")
    parser.add_argument("--workers", type=workers_count, default=None, help="reference: processes (default: all cores)")
    parser.add_argument("--precision", choices=("single", "double"), default="single",
                        help="gl: float32 (default) or float64 through GL_ARB_gpu_shader_fp64")
    parser.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                        help="show a progress bar (default: when stderr is a terminal)")


def add_engines_option(parser: argparse.ArgumentParser) -> None:
    """--engine, repeatable, for the commands that run every engine (stress, study)."""
    parser.add_argument("--engine", dest="engines", action="append", default=[], metavar="ENGINE",
                        help="reference, gl-single or gl-double (repeatable; default all three)")


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
