"""How far the meshes of `raymarch mesh` stray from the true surface, against the tolerance
they promise: each object of a few scenes at two tolerances, measured point by point
(raymarch_core/checks/mesherror.py), with the time the mesh took; with --baseline DIR
(another checkout, e.g. a git worktree of an older commit), that checkout's meshes of the
same objects are measured by this checkout's check, in the same run.

    python benchmarks/mesh_error.py [--tolerance T ...] [--baseline DIR] [--markdown FILE]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from reference_speed import machine  # noqa: E402

from raymarch_core.checks.mesherror import mesh_error  # noqa: E402
from raymarch_core.engines import mesh  # noqa: E402
from raymarch_core.scene import load_scene  # noqa: E402

SCENES = ["lesson5/sphere_difference_cube", "lesson5/smooth_blend", "gallery/operators"]

BUILD = """
import sys, time, numpy as np, manifold3d
from raymarch_core.engines import mesh
from raymarch_core.scene import load_scene
scene = load_scene(sys.argv[1])
tolerance = float(sys.argv[2])
out = {}
for k, obj in enumerate(scene.objects):
    if obj.halfspace() is not None:
        continue
    ctx = mesh.context_for(scene, manifold3d, tolerance)
    start = time.perf_counter()
    try:
        solid = mesh.build(obj, ctx)
    except Exception as err:
        out[f"error{k}"] = np.array(str(err))
        continue
    m = solid.to_mesh()
    out[f"v{k}"], out[f"t{k}"] = np.asarray(m.vert_properties)[:, :3], np.asarray(m.tri_verts)
    out[f"s{k}"] = np.array(time.perf_counter() - start)
np.savez(sys.argv[3], **out)
"""


class Meshed:
    """A mesh read back from a file, in the shape mesherror.mesh_points reads."""

    def __init__(self, vertices: np.ndarray, triangles: np.ndarray) -> None:
        self.vert_properties, self.tri_verts = vertices, triangles

    def to_mesh(self):
        return self


def built(root: Path, path: Path, tolerance: float) -> dict:
    with tempfile.TemporaryDirectory() as folder:
        target = Path(folder) / "meshes.npz"
        subprocess.run([sys.executable, "-c", BUILD, str(path), repr(tolerance), str(target)], cwd=root,
                       env=dict(os.environ, PYTHONPATH=str(root)), check=True, capture_output=True)
        with np.load(target) as data:
            return {key: data[key] for key in data.files}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tolerance", type=float, nargs="+", default=[1e-3, 1e-4])
    parser.add_argument("--baseline")
    parser.add_argument("--markdown")
    args = parser.parse_args()
    roots = [("now", ROOT)] + ([("baseline", Path(args.baseline).resolve())] if args.baseline else [])
    lines = [f"Machine: {machine()}.  The distance from the mesh's points to the surface, in tolerances "
             "(T x the camera's distance from its target): the worst, and the 95th percentile.", "",
             "| object | tolerance | " + " | ".join(f"{name}: worst / p95 | {name}: triangles, time"
                                                   for name, _ in roots) + " |",
             "|---|---:|" + "---:|---:|" * len(roots)]
    for name in SCENES:
        path = ROOT / "scenes" / f"{name}.toml"
        scene = load_scene(path)
        for tolerance in args.tolerance:
            absolute = mesh.context_for(scene, None, tolerance).tolerance
            results = [built(root, path, tolerance) for _, root in roots]
            for k, obj in enumerate(scene.objects):
                if obj.halfspace() is not None:
                    continue
                cells = []
                for data in results:
                    if f"error{k}" in data:
                        cells += ["refused", str(data[f"error{k}"]).split(": ")[-1][:60]]
                        continue
                    solid = Meshed(data[f"v{k}"], data[f"t{k}"])
                    error = mesh_error(obj, solid, 0.1 * absolute)
                    cells += [f"{error.worst / absolute:.2f} / {error.p95 / absolute:.2f}",
                              f"{len(data[f't{k}']):,}, {float(data[f's{k}']):.2f} s"]
                lines.append(f"| {name} / {k}: {obj.type_name} | {tolerance:g} | " + " | ".join(cells) + " |")
                print(lines[-1], flush=True)
    if args.markdown:
        Path(args.markdown).write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    start = time.perf_counter()
    main()
