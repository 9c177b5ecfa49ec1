"""The ``raymarch`` command.

    raymarch                      render the lesson scenes into out/ (the default job)
    raymarch render SCENE -o OUT  render one scene to PNG or EXR
    raymarch check SCENE          validate a scene and summarise it
    raymarch compare SCENE        reference against gl, pixel for pixel
    raymarch stress               the stiff and extreme cases, on every engine
    raymarch study SCENE -o DIR   error against run time, sweeping the accuracy knobs
    raymarch preview SCENE        the scene live in a window: orbit, switch stages and views
    raymarch lesson N [--check]   a lesson's scenes on both engines, or grade its exercise
    raymarch workbook -o DIR      the lessons as HTML, with their pictures rendered afresh

Exit codes: 0 done, 1 failed a check (or a shader failed to compile, or a bug), 2 bad
input (nothing written), 3 a needed part is missing (no OpenGL context, no display),
130 interrupted (Ctrl-C), 143 terminated (SIGTERM).
"""

from __future__ import annotations

import argparse
import signal
import sys
import threading
import time
import tomllib
from collections import Counter
from pathlib import Path
from typing import Any

from .schema import SceneError, printable

FAILED = 1
BAD_INPUT = 2
MISSING_PART = 3
INTERRUPTED = 130
TERMINATED = 143
ENGINES = ("reference", "gl")


class UsageError(Exception):
    """Bad command-line input: reported in one line, exit code 2."""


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
    from .files import OutputError, kept_summary
    from .gl import GLLimitError
    from .image import ImageError
    from .render import WorkerError

    try:
        return args.run(args)
    except (SceneError, UsageError, OutputError, ImageError, GLLimitError) as err:
        error(str(err))
        return BAD_INPUT
    except Terminated:
        print(f"\nraymarch: terminated; {kept_summary()}", file=sys.stderr)
        return TERMINATED
    except KeyboardInterrupt:
        print(f"\nraymarch: interrupted; {kept_summary()}", file=sys.stderr)
        return INTERRUPTED
    except RuntimeError as err:
        from .gl import GLUnavailableError, ShaderError

        if isinstance(err, GLUnavailableError):
            error(str(err))
            return MISSING_PART
        if isinstance(err, ShaderError):
            error(f"the generated shader did not compile:\n{err}")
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


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="raymarch",
        description="A ray-marching workbook: sphere tracing signed distance functions, lesson by lesson.",
        epilog="With no command, renders the lesson scenes into out/.",
    )
    parser.set_defaults(run=run_default, out="out", workers=None, size=None)
    sub = parser.add_subparsers(title="commands", metavar="COMMAND")

    render = sub.add_parser("render", help="render a scene to PNG or EXR",
                            description="Render SCENE with the reference marcher.")
    render.add_argument("scene", help="scene file (.toml)")
    render.add_argument("-o", "--output", required=True, help="output image, .png (sRGB) or .exr (float)")
    render.add_argument("--engine", choices=ENGINES, default="reference",
                        help="reference: the pure-Python marcher (default); gl: the GLSL fast path")
    add_render_options(render)
    render.set_defaults(run=run_render)

    compare = sub.add_parser("compare", help="render with reference and gl and compare them",
                             description="Render SCENE with both engines at the same size, print the errors "
                                         "and timings, and write reference.png, gl.png and diff.png. Exits 1 "
                                         "when over the tolerance (see raymarch_core/compare.py).")
    compare.add_argument("scene", help="scene file (.toml)")
    compare.add_argument("-o", "--out", default=None, help="folder for the images (default: out/compare/SCENE)")
    compare.add_argument("--against", choices=("gl", "mesh", "blender"), default="gl",
                         help="gl: the GLSL fast path (default); mesh: manifold3d ray casts of the meshes the "
                              "Blender add-on builds; blender: those, plus a Blender render side by side")
    compare.add_argument("--blender-engine", choices=("CYCLES", "WORKBENCH"), default="CYCLES",
                         help="with --against blender: the render engine (default CYCLES)")
    add_render_options(compare)
    compare.set_defaults(run=run_compare)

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
                         help="Cycles samples (default 4, or 64 with soft shadows)")
    blender.set_defaults(run=run_blender)

    lesson = sub.add_parser("lesson", help="render a lesson's scenes with both engines, or grade its exercise",
                            description="Without --check: render lesson N's scenes with the reference and gl "
                                        "into out/lessonN/ and print their errors and times. With --check: grade "
                                        "FILE (default: the lesson's exercise.py) against the reference.")
    lesson.add_argument("number", type=int, choices=range(1, 6), metavar="N", help="the lesson, 1 to 5")
    lesson.add_argument("--check", nargs="?", const="", default=None, metavar="FILE",
                        help="grade this exercise file (default: lessons/0N_*/exercise.py)")
    lesson.add_argument("-o", "--out", default="out", help="output folder (default out/)")
    lesson.add_argument("--size", default="160x120", metavar="WxH", help="image size (default 160x120)")
    lesson.set_defaults(run=run_lesson)

    workbook = sub.add_parser("workbook", help="write the lessons as HTML with freshly rendered pictures")
    workbook.add_argument("-o", "--out", required=True, help="output folder")
    workbook.add_argument("--size", default="160x120", metavar="WxH", help="picture size (default 160x120)")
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
    study.add_argument("--size", default="64x48", metavar="WxH", help="image size (default 64x48)")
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


def chosen_engines(args: argparse.Namespace) -> list[str]:
    from .stress import ENGINES

    for engine in args.engines:
        if engine not in ENGINES:
            raise UsageError(f"--engine {engine}: expected one of {', '.join(ENGINES)}")
    return args.engines or list(ENGINES)


def workers_count(text: str) -> int:
    """--workers N, the same check for every command: 1 <= N <= the stated limit."""
    from . import limits

    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number of processes, got {printable(text)!r}") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"expected at least 1 process, got {n}")
    if n > limits.WORKERS.value:
        raise argparse.ArgumentTypeError(f"expected {limits.WORKERS.advice()}, got {n}")
    return n


def parse_size(text: str, option: str = "--size") -> tuple[int, int]:
    """WIDTHxHEIGHT, within the stated limits (raymarch_core/limits.py)."""
    from . import limits

    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise UsageError(f"{option} {printable(text)}: expected WIDTHxHEIGHT, e.g. 64x48") from None
    if w < 1 or h < 1:
        raise UsageError(f"{option} {text}: expected positive width and height")
    if max(w, h) > limits.SIDE.value:
        raise UsageError(f"{option} {text}: expected {limits.SIDE.advice()}")
    if w * h > limits.PIXELS.value:
        raise UsageError(f"{option} {text}: expected an image of {limits.PIXELS.advice()}")
    return w, h


def parse_overrides(items: list[str], size: str | None) -> dict[str, Any]:
    """--set KEY=VALUE: VALUE is read as a TOML value, or as a bare string."""
    overrides: dict[str, Any] = {}
    for item in items:
        key, sep, text = item.partition("=")
        if not sep or not key:
            raise UsageError(f"--set {item}: expected KEY=VALUE, e.g. render.max_steps=64")
        try:
            value = tomllib.loads(f"v = {text}")["v"]
        except tomllib.TOMLDecodeError:
            value = text
        overrides[key.strip()] = value
    if size:
        overrides["render.width"], overrides["render.height"] = parse_size(size)
    return overrides


def load(path: str, overrides: dict[str, Any] | None = None):
    from .scene import load_scene

    scene = load_scene(path, overrides)
    for warning in scene.warnings:
        print(f"raymarch: warning: {printable(path)}: {printable(warning)}", file=sys.stderr)
    return scene


def run_render(args: argparse.Namespace) -> int:
    from .image import check_output_path, write_frame

    overrides = parse_overrides(args.overrides, args.size)
    scene = load(args.scene, overrides)
    check_output_path(args.output, inputs=(args.scene,))
    if args.engine == "gl":
        from .gl import time_gl

        frame, seconds = time_gl(scene, args.precision)
    else:
        frame, seconds = render_timed(scene, args.workers, args.progress, label=Path(args.scene).name)
    write_frame(frame, args.output)
    pixels = frame.width * frame.height
    print(f"{printable(args.output)}: {frame.width}x{frame.height} in {seconds:.2f} s ({pixels / seconds:,.0f} px/s)")
    return 0


def blender_python() -> Path:
    """The Python of the Blender environment (bpy pins numpy 1.26, so it lives apart)."""
    import os

    path = Path(os.environ.get("RAYMARCH_BLENDER_PYTHON", project_root() / ".venv-blender" / "bin" / "python"))
    if not path.exists():
        from .gl import GLUnavailableError

        raise GLUnavailableError(f"the Blender environment is missing ({path}): run `make blender-env`, or set "
                                 "RAYMARCH_BLENDER_PYTHON to a Python with bpy and manifold3d")
    return path


def call_blender(arguments: list[str]) -> int:
    import os
    import subprocess

    env = dict(os.environ, PYTHONPATH=str(project_root()))
    code = subprocess.call([str(blender_python()), "-m", "blender_addon.headless", *arguments],
                           cwd=project_root(), env=env)
    if code < 0:  # killed by a signal
        return INTERRUPTED if code == -signal.SIGINT else FAILED
    return code


def run_blender(args: argparse.Namespace) -> int:
    from .files import check_output_file

    load(args.scene)  # the same validation first, with its message and exit code 2
    check_output_file(args.output, (".blend",), (args.scene,))
    if args.render:
        check_output_file(args.render, (".png",), (args.scene, args.output), option="--render")
    arguments = [str(Path(args.scene).resolve()), "-o", str(Path(args.output).resolve()), "--engine", args.engine,
                 "--booleans", args.booleans, "--look", args.look, "--empty", args.empty]
    if args.samples is not None:
        if args.samples < 1:
            raise UsageError(f"--samples {args.samples}: expected at least 1")
        arguments += ["--samples", str(args.samples)]
    if args.render:
        arguments += ["--render", str(Path(args.render).resolve())]
    if args.size:
        parse_size(args.size)
        arguments += ["--size", args.size]
    return call_blender(arguments)


def run_compare_mesh(args: argparse.Namespace, scene, folder: Path) -> int:
    import manifold3d
    import numpy as np

    from .compare import heatmap
    from .image import frame_array, read_image, srgb_encode, write_pixels
    from .mesh import build_scene
    from .meshcheck import compare_mesh, mesh_depth

    start = time.perf_counter()
    solids = build_scene(scene, manifold3d)
    built = time.perf_counter() - start
    reference, seconds = render_timed(scene, args.workers, args.progress, label=Path(args.scene).name)
    result, disagreement = compare_mesh(reference, mesh_depth(scene, solids), scene.render.max_steps)
    print(f"{args.scene}: the marcher against manifold3d meshes ({built:.2f} s to build), "
          f"{scene.render.width}x{scene.render.height}")
    print(result.report())
    folder.mkdir(parents=True, exist_ok=True)
    panels = [srgb_encode(frame_array(reference)[..., :3])]
    if args.against == "blender":
        import tempfile

        png = folder / "blender.png"
        with tempfile.TemporaryDirectory() as scratch:
            code = call_blender([str(Path(args.scene).resolve()), "-o", str(Path(scratch) / "scene.blend"),
                                 "--render", str(png.resolve()), "--engine", args.blender_engine, "--size",
                                 f"{scene.render.width}x{scene.render.height}"])
        if code:
            return code
        blender_pixels = read_image(png)[0][..., :3].astype(np.uint8)
        panels.append(blender_pixels)
        from .lookcheck import compare_look

        look = compare_look(scene, reference, panels[0], blender_pixels)
        print(look.report())
    band = np.zeros(disagreement.shape, dtype=bool)
    panels.append(heatmap(disagreement, band, 4.0 * scene.render.epsilon + 0.01))
    write_pixels(np.concatenate(panels, axis=1), folder / "side_by_side.png", ("R", "G", "B"))
    print(f"images       {folder / 'side_by_side.png'} (marcher | "
          + ("Blender | " if args.against == "blender" else "") + "mesh against marched depth)")
    print(f"time         marcher {seconds:.2f} s")
    return 0


def run_compare(args: argparse.Namespace) -> int:
    from .files import check_output_dir

    scene = load(args.scene, parse_overrides(args.overrides, args.size))
    folder = check_output_dir(Path(args.out) if args.out else Path("out") / "compare" / Path(args.scene).stem,
                              (args.scene,))
    if args.against != "gl":
        return run_compare_mesh(args, scene, folder)
    passed = compare_with_gl(scene, args.scene, folder, args.precision, args.workers, args.progress)
    return 0 if passed else FAILED


def compare_with_gl(scene, label: str, folder: Path, precision: str = "single", workers: int | None = None,
                    progress: bool | None = None, echo=print) -> bool:
    """Render ``scene`` with both engines, report the errors and timings through ``echo``, write
    reference.png, gl.png and diff.png into ``folder``; True when within the tolerance."""
    from .compare import compare_frames, write_comparison
    from .gl import renderer_name, time_gl

    gl_frame, gl_seconds = time_gl(scene, precision, repeats=3)
    reference, reference_seconds = render_timed(scene, workers, progress, label=Path(label).name)
    steps_shading = scene.render.shading == "steps"
    comparison, disagreement = compare_frames(reference, gl_frame, precision, steps_shading)
    comparison.reference_seconds, comparison.gl_seconds = reference_seconds, gl_seconds
    echo(f"{printable(label)}: reference (float64, {workers or 'all'} cores) against gl ({renderer_name()})")
    echo(comparison.report())
    written = write_comparison(reference, gl_frame, disagreement, folder, precision, steps_shading)
    echo("images       " + ", ".join(str(p) for p in written))
    return comparison.passed


def run_lesson(args: argparse.Namespace) -> int:
    from .files import check_output_dir
    from .lessons import LESSONS

    lesson = LESSONS[args.number - 1]
    size = parse_size(args.size)
    out = check_output_dir(args.out) / f"lesson{lesson.number}"
    if args.check is not None:
        return grade(lesson, Path(args.check) if args.check else lesson.path / "exercise.py", out)
    from .gl import context

    context()  # no EGL: one message, before any scene
    print(f"Lesson {lesson.number}: {lesson.title} ({lesson.french}); read lessons/{lesson.folder}/README.md")
    failed = False
    for path in lesson.scenes:
        print()
        scene = load(str(path), parse_overrides([], args.size))
        failed |= not compare_with_gl(scene, str(path), out / path.stem)
    print(f"\nimages in {out}/: reference.png, gl.png and diff.png for each scene")
    del size
    return FAILED if failed else 0


def run_workbook(args: argparse.Namespace) -> int:
    from .files import check_output_dir
    from .gl import context
    from .workbook import build

    parse_size(args.size)
    out = check_output_dir(args.out)
    context()  # no EGL: one message, before any page
    failed = []

    def pictures(path: Path, folder: Path) -> None:
        scene = load(str(path), parse_overrides([], args.size))
        passed = compare_with_gl(scene, str(path), folder, echo=lambda text: None)
        print(f"  {path.parent.name}/{path.stem}: {'pictures made' if passed else 'OVER THE TOLERANCE'}")
        if not passed:
            failed.append(path)

    pages = build(out, args.size, pictures)
    print(f"workbook: {pages[0]} and {len(pages) - 1} lesson pages")
    return FAILED if failed else 0


def grade(lesson, path: Path, out: Path) -> int:
    import numpy as np

    from .image import frame_array, srgb_encode, write_pixels
    from .lessons import ExerciseError, check_scene, checks, learner_parts, load_exercise
    from .render import render

    try:
        exercise = load_exercise(path)
        outcomes = checks(lesson.number, exercise)
    except ExerciseError as err:
        raise UsageError(str(err)) from None
    print(f"lesson {lesson.number}: grading {path}")
    for o in outcomes:
        print(f"  {o.name:<16} {'ok' if o.passed else 'FAILED'}: {o.detail.removeprefix('ok ')}")
        if o.hint and not o.passed:
            print(f"  {'':<16} hint: {o.hint}")
    scene = check_scene(lesson, (96, 72))
    reference = srgb_encode(frame_array(render(scene, workers=1))[..., :3])
    try:
        yours = srgb_encode(frame_array(render(scene, parts=learner_parts(lesson.number, exercise, scene)))[..., :3])
    except NotImplementedError:
        yours = None
        print("  picture: none until the function is written")
    except Exception as err:  # the learner's code, inside the renderer
        yours = None
        print(f"  picture: rendering with your function raised {type(err).__name__}: {err}")
    if yours is not None:
        out.mkdir(parents=True, exist_ok=True)
        picture = write_pixels(np.concatenate([reference, yours], axis=1), out / "check.png", ("R", "G", "B"))
        same = int((np.abs(reference.astype(int) - yours.astype(int)) > 1).any(axis=2).sum())
        print(f"  picture: {picture} (the reference | yours): {same} of {96 * 72} pixels differ")
    passed = sum(o.passed for o in outcomes)
    print(f"{passed} of {len(outcomes)} checks passed")
    return 0 if passed == len(outcomes) else FAILED


def run_preview(args: argparse.Namespace) -> int:
    import os

    from .files import check_output_dir
    from .gl import GLUnavailableError

    size = parse_size(args.size)
    load(args.scene)  # a missing or broken scene: its message and exit code 2, before any window
    check_output_dir(args.out, (args.scene,))
    no_display = (f"raymarch preview opens a window, and there is no display here ({{}}). Run it on a desktop, "
                  f"or under a virtual one: xvfb-run raymarch preview {printable(args.scene)}; or render a still: "
                  f"raymarch render {printable(args.scene)} -o scene.png --engine gl")
    if sys.platform.startswith("linux") and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise GLUnavailableError(no_display.format("DISPLAY is not set"))
    try:
        from .preview import run
    except ImportError as err:
        raise GLUnavailableError(f"the preview needs moderngl-window, pyglet and Pillow: pip install "
                                 f"'raymarch-workbook[preview]' ({err})") from None
    try:
        return run(args.scene, size, args.out, args.backend, args.benchmark)
    except Exception as err:
        if "display" in type(err).__name__.lower() or "display" in str(err).lower():
            raise GLUnavailableError(no_display.format(f"{type(err).__name__}: {err}")) from None
        raise


def run_stress(args: argparse.Namespace) -> int:
    from .stress import CASE_NAMES, CASES

    unknown = [c for c in args.cases if c not in CASE_NAMES]
    if unknown:
        raise UsageError(f"--case {unknown[0]}: expected one of {', '.join(CASE_NAMES)}")
    engines = chosen_engines(args)
    size = parse_size(args.size)
    from .files import check_output_dir, check_output_file, write_text
    from .image import write_frame
    from .stress import run_case, table

    out = check_output_dir(args.out)
    if args.markdown:
        check_output_file(args.markdown, option="--markdown")
    if "gl-single" in engines or "gl-double" in engines:
        from .gl import context

        context()  # no EGL: one message now, not one per case
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    print(f"{'case':<20} {'engine':<10} {'NaN/inf':>7} {'hits off':>9} {'max |dZ|':>9} {'no steps':>8} "
          f"{'time':>7}  check")
    for case in CASES:
        if args.cases and case.name not in args.cases:
            continue
        for engine in engines:
            row, run = run_case(case, engine, size, args.workers)
            rows.append(row)
            write_frame(run.frame, out / f"{case.name}-{engine}.png")
            hits = "n/a" if row.hit_disagreement is None else f"{100 * row.hit_disagreement:.2f}%"
            depth = "n/a" if row.max_depth_error is None else f"{row.max_depth_error:.1e}"
            print(f"{row.case:<20} {row.engine:<10} {row.bad:>7} {hits:>9} {depth:>9} "
                  f"{100 * row.out_of_steps:>7.1f}% {row.seconds:>6.2f}s  {'pass' if row.passed else 'FAIL'}: "
                  f"{row.detail}")
    text = table(rows)
    write_text(out / "table.md", text + "\n")
    if args.markdown:
        from .gl import renderer_name

        write_text(args.markdown, STABILITY_HEADER.format(size=args.size, gl=renderer_name()) + text + "\n")
    failed = [r for r in rows if not r.passed]
    print(f"{len(rows) - len(failed)} of {len(rows)} checks passed; images and table.md in {out}/")
    return FAILED if failed else 0


def run_study(args: argparse.Namespace) -> int:
    from .study import DEFAULT_KNOBS, StudyError, parse_knob

    try:
        knobs = dict(parse_knob(k) for k in args.knobs) if args.knobs else dict(DEFAULT_KNOBS)
    except StudyError as err:
        raise UsageError(str(err)) from None
    engines = chosen_engines(args)
    if args.repeats < 1:
        raise UsageError(f"--repeats {args.repeats}: expected at least 1")
    size = parse_size(args.size)
    scene = load(args.scene)
    from .files import check_output_dir, write_text

    out = check_output_dir(args.out, (args.scene,))
    if any(engine.startswith("gl") for engine in engines):
        from .gl import context

        context()  # no EGL: one message now, not one per setting
    from .study import markdown, plot, relaxation_summary, sweep, write_csv

    out.mkdir(parents=True, exist_ok=True)
    csv_path = out / "study.csv"

    def show(row: dict) -> None:
        depth = row.get("depth_p95")
        print(f"{row['knob']:<17} {row['value']!s:<8} {row['engine']:<10} {row['seconds'] * 1000:8.1f} ms  "
              f"steps {row['mean_steps']:6.1f}  depth p95 {'' if depth is None else f'{depth:.1e}':>8}  "
              f"image {row['image_mean']:.1e}", flush=True)

    rows = write_csv(sweep(scene, knobs, engines, args.repeats, args.workers, size), csv_path, show)
    name = Path(args.scene).stem
    plot(rows, out / "study.png", f"{name}: error against run time")
    text = markdown(rows, name)
    summary = relaxation_summary(rows)
    if summary:
        text += "\n\n| engine | relaxation | mean steps vs plain | change in % over 1/255 vs converged |\n"
        text += "|---|---:|---:|---:|\n" + "\n".join(
            f"| {e} | {w:g} | {100 * (ratio - 1):+.1f}% | {dp:+.2f} |" for e, w, ratio, dp in summary)
    write_text(out / "study.md", text + "\n")
    print(f"{len(rows)} settings measured: {csv_path}, {out / 'study.png'}, {out / 'study.md'}")
    return 0


STABILITY_HEADER = """# Stability: stiff and extreme cases

Made by `raymarch stress --markdown docs/STABILITY.md` (images {size}, gl on {gl}).
Each case is a scene in `scenes/stress/` whose header says what it stresses and what
its check asserts; the checks are in `raymarch_core/stress.py`, and the test suite
runs them all at 32x24. Columns: pixels with a NaN or an infinity (other than Z on a
miss), the share of pixels whose hit or miss differs from the analytic ray caster,
the largest |Z - t_true| on pixels both hit, the share of primary rays out of steps,
the render time, and the case's check. Every case has zero NaN/inf pixels on every
engine (a case with any fails its check).

Reading it: a large hit disagreement is the point of some cases. Floors that reach
the horizon (grazing_plane, scale_*, soft_k_*) have rays that run out of steps before
they converge (the "out of steps" column); the grazing_plane check predicts which:
marching toward a plane at grazing angle a from height h0 needs
ln(epsilon / h0) / ln(1 - sin a) steps. With max_steps = 1 nothing can hit, and with
epsilon = 0 a hit needs d < 0, which only rounding gives. The checks say what must
hold all the same.

"""


def render_timed(scene, workers: int | None, progress: bool | None, label: str):
    from .progress import ProgressBar
    from .render import render

    show = sys.stderr.isatty() if progress is None else progress
    bar = ProgressBar(label) if show else None
    start = time.perf_counter()
    try:
        frame = render(scene, workers, bar)
    finally:
        if bar:
            bar.close()
    return frame, time.perf_counter() - start


def run_check(args: argparse.Namespace) -> int:
    scene = load(args.scene)
    print(printable_lines(summary(scene)))
    return 0


def printable_lines(text: str) -> str:
    """Each line with its control characters escaped (names come from the file)."""
    return "\n".join(printable(line) for line in text.splitlines())


def summary(scene) -> str:
    cam, r = scene.camera, scene.render
    eps = f"{r.epsilon:g} ({'relative: epsilon * t' if r.relative_epsilon else 'absolute'})"
    lines = [
        f"{scene.source}: valid, format 1",
        f"camera     {_v(cam.position)} -> {_v(cam.target)}, up {_v(cam.up)}, fov {cam.fov:g}",
        f"image      {r.width}x{r.height}, background {_v(r.background)}",
        f"shading    {r.shading}, shadows {r.shadows}"
        + (f" (k = {r.soft_shadow_k:g})" if r.shadows == "soft" else "")
        + f", max_bounces {r.max_bounces}",
        f"march      max_steps {r.max_steps}, epsilon {eps}, max_distance {r.max_distance:g}, "
        f"normal_epsilon {r.normal_epsilon:g}",
    ]
    for k, light in enumerate(scene.lights):
        where = f"direction {_v(light.direction)}" if light.type == "directional" else f"at {_v(light.position)}"
        lines.append(f"light {k}    {light.type} {where}, colour {_v(light.color)}, intensity {light.intensity:g}")
    if not scene.lights:
        lines.append("lights     none (lit surfaces show only their ambient term)")
    lines.append("materials  " + ", ".join(m.name for m in scene.materials))
    counts = Counter(node.type_name for node in scene.nodes())
    lines.append(f"objects    {len(scene.objects)} top-level, {sum(counts.values())} nodes: "
                 + ", ".join(f"{n} x{c}" for n, c in counts.items()))
    return "\n".join(lines)


def _v(v) -> str:
    return "(" + ", ".join(f"{x:g}" for x in v) + ")"


def project_root() -> Path:
    return Path(__file__).resolve().parent.parent


def lesson_scenes() -> list[Path]:
    """The lesson scenes, in lesson order: scenes/lesson1/*.toml, then lesson2, ..."""
    base = project_root() / "scenes"
    return sorted(base.glob("lesson*/*.toml"))


def run_default(args: argparse.Namespace) -> int:
    """The walk through the lessons, in order: each lesson's scenes rendered into out/."""
    from .files import check_output_dir
    from .image import write_frame
    from .lessons import LESSONS

    out = check_output_dir(args.out)
    if not lesson_scenes():
        raise UsageError(f"no lesson scenes found under {project_root() / 'scenes'}")
    print(f"The ray-marching workbook: {len(LESSONS)} lessons, rendered by the reference marcher into {out}/")
    total = 0.0
    overrides = parse_overrides([], args.size)
    for lesson in LESSONS:
        print(f"\nLesson {lesson.number}: {lesson.title} ({lesson.french})")
        print(f"  read lessons/{lesson.folder}/README.md; try: raymarch lesson {lesson.number} --check")
        print(f"  {'scene':<34} {'size':>9} {'time':>8} {'px/s':>9}")
        for path in lesson.scenes:
            scene = load(str(path), overrides)
            frame, seconds = render_timed(scene, args.workers, None, label=path.stem)
            target = out / path.parent.name / (path.stem + ".png")
            target.parent.mkdir(parents=True, exist_ok=True)
            write_frame(frame, target)
            total += seconds
            name = f"{path.parent.name}/{path.stem}"
            rate = frame.width * frame.height / seconds
            print(f"  {name:<34} {frame.width:>4}x{frame.height:<4} {seconds:>7.2f}s {rate:>9,.0f}")
    print(f"\n{len(lesson_scenes())} scenes in {total:.2f} s. Next: raymarch preview SCENE, raymarch lesson N, "
          "raymarch workbook -o out/workbook")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
