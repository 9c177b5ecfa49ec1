"""``raymarch preview``: the scene live in a window."""

from __future__ import annotations

import argparse
import sys

from ..schema import printable
from .common import load, parse_size


def run_preview(args: argparse.Namespace) -> int:
    import os

    from ..budget import check_render
    from ..engines.gl import GLUnavailableError
    from ..extras import need
    from ..files import check_output_dir

    need("preview", command="raymarch preview")
    size = parse_size(args.size)
    scene = load(args.scene)  # a missing or broken scene: its message and exit code 2, before any window
    check_render(scene.with_render(width=size[0], height=size[1]), "gl-single")  # each frame's work
    check_output_dir(args.out, (args.scene,))
    no_display = (f"raymarch preview opens a window, and there is no display here ({{}}). Run it on a desktop, "
                  f"or under a virtual one: xvfb-run raymarch preview {printable(args.scene)}; or render a still: "
                  f"raymarch render {printable(args.scene)} -o scene.png --engine gl")
    if sys.platform.startswith("linux") and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise GLUnavailableError(no_display.format("DISPLAY is not set"))
    import importlib.util

    if importlib.util.find_spec(args.backend) is None:  # the window library --backend names
        raise GLUnavailableError(f"--backend {args.backend} needs the {args.backend} package, which is not installed: "
                                 f"pip install {args.backend} (or leave --backend out: pyglet comes with "
                                 "'raymarch-workbook[preview]')")
    try:
        from ..course.preview import run
    except ImportError as err:
        raise GLUnavailableError(f"the preview needs moderngl-window, pyglet and Pillow: pip install "
                                 f"'raymarch-workbook[preview]' ({err})") from None
    try:
        return run(args.scene, size, args.out, args.backend, -args.benchmark_drag or args.benchmark)
    except Exception as err:
        if "display" in type(err).__name__.lower() or "display" in str(err).lower():
            raise GLUnavailableError(no_display.format(f"{type(err).__name__}: {err}")) from None
        raise
