"""``raymarch blender``: the scene built (and rendered) by the real bpy module, in .venv-blender."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..engines.blender import call_blender
from .common import UsageError, load, parse_size


def run_blender(args: argparse.Namespace) -> int:
    from ..files import check_output_file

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
