"""``raymarch compare``: the reference against gl (or the meshes, or Blender), pixel for pixel."""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from ..engines.blender import call_blender
from ..schema import printable
from .common import FAILED, load, parse_overrides, render_timed


def run_compare_mesh(args: argparse.Namespace, scene, folder: Path) -> int:
    import manifold3d
    import numpy as np

    from ..budget import check_render
    from ..checks.compare import heatmap
    from ..checks.meshcheck import compare_mesh, mesh_depth
    from ..engines.mesh import build_scene
    from ..image import frame_array, read_image, srgb_encode, write_pixels

    check_render(scene)  # the marcher's half, before the meshes are built
    start = time.perf_counter()
    solids = build_scene(scene, manifold3d)
    built = time.perf_counter() - start
    reference, seconds = render_timed(scene, args.workers, args.progress, label=Path(args.scene).name)
    result, disagreement = compare_mesh(reference, mesh_depth(scene, solids), scene.render.max_steps)
    print(f"{printable(args.scene)}: the marcher against manifold3d meshes ({built:.2f} s to build), "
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
        from ..checks.lookcheck import compare_look

        look = compare_look(scene, reference, panels[0], blender_pixels)
        print(look.report())
    band = np.zeros(disagreement.shape, dtype=bool)
    panels.append(heatmap(disagreement, band, 4.0 * scene.render.epsilon + 0.01))
    write_pixels(np.concatenate(panels, axis=1), folder / "side_by_side.png", ("R", "G", "B"))
    print(f"images       {printable(str(folder / 'side_by_side.png'))} (marcher | "
          + ("Blender | " if args.against == "blender" else "") + "mesh against marched depth)")
    print(f"time         marcher {seconds:.2f} s")
    return 0


def run_compare(args: argparse.Namespace) -> int:
    from ..extras import need
    from ..files import check_output_dir

    need("images", "gl" if args.against == "gl" else "mesh", command=f"raymarch compare --against {args.against}")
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
    from ..checks.compare import compare_frames, write_comparison
    from ..engines.gl import renderer_name, time_gl

    gl_frame, gl_seconds = time_gl(scene, precision, repeats=3)
    reference, reference_seconds = render_timed(scene, workers, progress, label=Path(label).name)
    steps_shading = scene.render.shading == "steps"
    comparison, disagreement = compare_frames(reference, gl_frame, precision, steps_shading)
    comparison.reference_seconds, comparison.gl_seconds = reference_seconds, gl_seconds
    echo(f"{printable(label)}: reference (float64, {workers or 'all'} cores) against gl ({renderer_name()})")
    echo(comparison.report())
    written = write_comparison(reference, gl_frame, disagreement, folder, precision, steps_shading)
    echo("images       " + ", ".join(printable(str(p)) for p in written))
    return comparison.passed
