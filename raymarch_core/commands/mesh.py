"""``raymarch mesh``: the scene's manifold3d meshes, written to one 3MF, GLB, STL or OBJ file."""

from __future__ import annotations

import argparse
import math

from ..schema import printable
from .common import UsageError, load


def tolerance_value(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    from ..engines.mesh import FINEST_TOLERANCE

    if not (math.isfinite(value) and value > 0.0):
        raise argparse.ArgumentTypeError(f"expected a positive number (relative to the camera's distance from its "
                                         f"target, as in the Blender build), got {text!r}")
    if value < FINEST_TOLERANCE:
        raise argparse.ArgumentTypeError(f"expected at least {FINEST_TOLERANCE:g}, got {text!r}: the Blender build's "
                                         "finest too (finer, manifold3d's refinement takes ever longer for no "
                                         "visible change)")
    return value


def run_mesh(args: argparse.Namespace) -> int:
    from ..extras import need

    need("mesh", command="raymarch mesh")
    from ..engines.export import FORMATS
    from ..files import atomic_path, check_output_file

    path = check_output_file(args.out, FORMATS, inputs=[args.scene])
    scene = load(args.scene)
    from ..engines.export import write_meshes
    from ..engines.mesh import MeshError

    try:
        with atomic_path(path) as temporary:
            written = write_meshes(scene, temporary, FORMATS[path.suffix.lower()], args.tolerance)
    except MeshError as err:  # a node manifold3d could not build, or a repeat past its copies
        raise UsageError(f"{err}; nothing was written") from None
    for part in written:
        print(f"  {printable(part.name)}: {part.triangles:,} triangles, volume {part.volume:.6g}")
    print(f"{printable(str(args.out))}: {len(written)} object{'s' if len(written) != 1 else ''}, "
          f"{sum(p.triangles for p in written):,} triangles (tolerance {args.tolerance:g})")
    return 0
