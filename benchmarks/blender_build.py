"""Time to build each scene in Blender, with manifold3d and with Blender's Boolean modifier.

    .venv-blender/bin/python benchmarks/blender_build.py [--markdown FILE]

Runs in the Blender environment (real bpy).  For every scene of scenes/lesson*: the
seconds from the scene file to a built Blender scene (load, validate, meshes,
materials, camera, lights), best of 3, with manifold3d booleans and, for the CSG
scenes, with the Boolean modifier's Manifold and Exact solvers; and the triangles made.
"""

from __future__ import annotations

import argparse
import platform
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import bpy  # noqa: E402

from blender_addon import build  # noqa: E402
from raymarch_core.csg import Operator  # noqa: E402
from raymarch_core.scene import load_scene  # noqa: E402


def best(path: Path, solver: str) -> tuple[float, int]:
    times = []
    for _ in range(3):
        bpy.ops.wm.read_factory_settings(use_empty=True)
        start = time.perf_counter()
        collection = build.import_scene(path, bpy.context.scene, solver)
        times.append(time.perf_counter() - start)
    triangles = sum(sum(len(p.vertices) - 2 for p in o.data.polygons) for o in collection.objects if o.type == "MESH")
    return min(times), triangles


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--markdown")
    args = parser.parse_args()
    lines = [f"Machine: {platform.processor() or platform.machine()}, Python {platform.python_version()}, "
             f"bpy {bpy.app.version_string}.", "",
             "| scene | manifold3d | triangles | Boolean modifier, Manifold | Boolean modifier, Exact |",
             "|---|---:|---:|---:|---:|"]
    for path in sorted((ROOT / "scenes").glob("lesson*/*.toml")):
        seconds, triangles = best(path, "MANIFOLD3D")
        csg = any(isinstance(n, Operator) and n.smooth == 0.0 for n in load_scene(path).nodes())
        extra = [f"{best(path, s)[0] * 1000:.0f} ms" if csg else "" for s in ("MANIFOLD", "EXACT")]
        lines.append(f"| {path.parent.name}/{path.stem} | {seconds * 1000:.0f} ms | {triangles:,} | "
                     + " | ".join(extra) + " |")
        print(lines[-1], flush=True)
    if args.markdown:
        Path(args.markdown).write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
