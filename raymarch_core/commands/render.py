"""``raymarch render``: one scene to PNG or EXR, with any engine.

The scene is rendered once, and the time printed is that render's (a gl render includes
compiling its shader, the first time), so the figure is the wall time of the image written."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..schema import printable
from .common import UsageError, engine_name, load, parse_overrides, render_timed, require


def run_render(args: argparse.Namespace) -> int:
    from ..extras import need

    need("images", command="raymarch render")
    from ..image import check_output_path, write_frame

    overrides = parse_overrides(args.overrides, args.size)
    scene = load(args.scene, overrides)
    check_output_path(args.output, inputs=(args.scene,))
    engine = engine_name(args.engine, args.precision)
    require(engine)
    if args.stats and engine not in ("reference", "gl-single"):
        raise UsageError("--stats counts with --engine reference or --engine gl (single precision)")
    frame, seconds = render_timed(scene, args.workers, args.progress, Path(args.scene).name, engine)
    write_frame(frame, args.output)
    pixels = frame.width * frame.height
    print(f"{printable(args.output)}: {frame.width}x{frame.height} in {seconds:.2f} s ({pixels / seconds:,.0f} px/s)")
    if args.stats:
        print_costs(scene, engine)
    return 0


def print_costs(scene, engine: str) -> None:
    """The evaluations per pixel, counted by the engine (checks/cost.py)."""
    from ..checks.cost import gl_costs, reference_costs, summary

    costs = reference_costs(scene) if engine == "reference" else gl_costs(scene)
    print(f"primitive SDF evaluations per pixel ({'reference' if engine == 'reference' else 'gl'}):")
    for name, mean, p95 in summary(costs):
        print(f"  {name:<11} mean {mean:9.1f}   p95 {p95:9.1f}")
