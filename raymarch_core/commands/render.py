"""``raymarch render``: one scene to PNG or EXR, with any engine.

The scene is rendered once, and the time printed is that render's (a gl render includes
compiling its shader, the first time), so the figure is the wall time of the image written."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..schema import printable
from .common import engine_name, load, parse_overrides, render_timed, require


def run_render(args: argparse.Namespace) -> int:
    from ..image import check_output_path, write_frame

    overrides = parse_overrides(args.overrides, args.size)
    scene = load(args.scene, overrides)
    check_output_path(args.output, inputs=(args.scene,))
    engine = engine_name(args.engine, args.precision)
    require(engine)
    frame, seconds = render_timed(scene, args.workers, args.progress, Path(args.scene).name, engine)
    write_frame(frame, args.output)
    pixels = frame.width * frame.height
    print(f"{printable(args.output)}: {frame.width}x{frame.height} in {seconds:.2f} s ({pixels / seconds:,.0f} px/s)")
    return 0
