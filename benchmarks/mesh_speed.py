"""Level-set meshes against a peer's way: the project's mesh face (the batch path, and
manifold3d's level_set with one Python call a point) beside scikit-image's marching cubes
over a numpy evaluation of the same SDF, on a grid of the same box and spacing, one run.

    python benchmarks/mesh_speed.py [--tolerance T ...] [--markdown FILE]

The scenes are lesson5/smooth_blend and the operators gallery; each of their level-set
objects is timed on its own (best of --repeats), its box and spacing recorded from the
project's own mesh face.  The numpy SDFs are written here, after the nodes' formulas (the
twist's and bend's division by their stretch taken at the point, as the nodes do).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from reference_speed import machine  # noqa: E402

from raymarch_core.engines import levelset, mesh  # noqa: E402
from raymarch_core.scene import load_scene  # noqa: E402


def box(p, centre, half):
    q = np.abs(p - np.array(centre)) - np.array(half)
    return np.linalg.norm(np.maximum(q, 0.0), axis=-1) + np.minimum(q.max(axis=-1), 0.0)


def sphere(p, centre, radius):
    return np.linalg.norm(p - np.array(centre), axis=-1) - radius


def smin(a, b, k):
    h = np.clip(0.5 + 0.5 * (b - a) / k, 0.0, 1.0)
    return b + (a - b) * h - k * h * (1.0 - h)


def smooth_blend(p):
    blob = smin(smin(sphere(p, (-0.8, 0.8, 0.0), 0.6), sphere(p, (0.8, 0.8, 0.0), 0.6), 0.4),
                sphere(p, (0.0, 1.3, 0.0), 0.5), 0.4)
    return -smin(-blob, box(p, (0.0, 0.8, 0.6), (1.6, 0.15, 0.3)), 0.1)


def twist(p, rate=90.0, half=(0.35, 0.8, 0.12)):
    k = np.radians(rate)
    x, y, z = p[..., 0], p[..., 1], p[..., 2]
    c, s = np.cos(k * y), np.sin(k * y)
    q = np.stack([c * x - s * z, y, s * x + c * z], axis=-1)
    a = abs(k) * np.hypot(x, z)
    return box(q, (0.0, 0.0, 0.0), half) / (0.5 * (a + np.sqrt(a * a + 4.0)))


def bend(p, rate=50.0, half=(0.9, 0.1, 0.3)):
    k = np.radians(rate)
    x, y, z = p[..., 0], p[..., 1], p[..., 2]
    c, s = np.cos(k * x), np.sin(k * x)
    q = np.stack([c * x - s * y, s * x + c * y, z], axis=-1)
    return box(q, (0.0, 0.0, 0.0), half) / (1.0 + abs(k) * np.hypot(x, y))


def onion(p):
    shell = np.maximum(sphere(p, (0.0, 0.0, 0.0), 0.55), -box(p, (0.0, 0.6, 0.6), (0.6, 0.6, 0.6)))
    return np.abs(shell) - 0.04


def rounded(p):
    return box(p, (0.0, 0.3, 1.0), (0.3, 0.2, 0.2)) - 0.1


def elongated_octahedron(p):
    h = np.array((0.0, 0.0, 0.25))
    q = p - np.clip(p, -h, h)
    q = np.abs(q - np.array((1.3, 0.25, 1.0)))
    return (q.sum(axis=-1) - 0.22) * 0.57735027  # the octahedron's bound, as fogleman/sdf writes it


NUMPY_SDF = {("smooth_blend", 0): smooth_blend, ("operators", 0): twist, ("operators", 1): bend,
             ("operators", 2): onion, ("operators", 3): rounded, ("operators", 4): elongated_octahedron}
"""(scene, object) -> its SDF in numpy, in the node's own frame (the level set's)."""


class Recorded(mesh.MeshContext):
    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.sets: list = []

    def level_set(self, node, bounds):
        self.sets.append((bounds, self.grid_edge(bounds)))
        return super().level_set(node, bounds)


def best(repeats: int, work) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        work()
        times.append(time.perf_counter() - start)
    return min(times)


def peer(sdf, bounds, edge):
    from skimage.measure import marching_cubes

    lo, step, counts = levelset.grid_of(bounds, edge)
    axes = [lo[k] + step[k] * np.arange(counts[k]) for k in range(3)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
    values = sdf(grid)
    return marching_cubes(values, 0.0, spacing=tuple(step))


def main() -> None:
    import manifold3d

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tolerance", type=float, nargs="+", default=[mesh.DEFAULT_TOLERANCE, 2e-3])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--markdown")
    args = parser.parse_args()
    lines = [f"Machine: {machine()}; GL: Mesa llvmpipe.  Best of {args.repeats}; the tolerance is relative "
             "(x the camera's distance from its target).", "",
             "| scene / object | tolerance | grid points | batch (this project) | manifold3d level_set, "
             "Python calls | numpy + scikit-image marching cubes | batch / scikit-image |",
             "|---|---:|---:|---:|---:|---:|---:|"]
    totals: dict[float, list[float]] = {}
    for name, path in (("smooth_blend", "lesson5/smooth_blend"), ("operators", "gallery/operators")):
        scene = load_scene(ROOT / "scenes" / f"{path}.toml")
        objects = [obj for obj in scene.objects if obj.halfspace() is None]
        for tolerance in args.tolerance:
            for k, obj in enumerate(objects):
                ctx = Recorded(*_context_args(scene, manifold3d, tolerance), batch=True)
                mesh.build(obj, ctx)  # records the boxes, and warms the shader
                if not ctx.sets or (name, k) not in NUMPY_SDF:
                    continue
                bounds, edge = ctx.sets[0]
                points = int(np.prod(levelset.grid_of(bounds, edge)[2]))
                fast_ctx = mesh.context_for(scene, manifold3d, tolerance, True)
                slow_ctx = mesh.context_for(scene, manifold3d, tolerance, False)
                sdf = NUMPY_SDF[(name, k)]
                fast = best(args.repeats, lambda o=obj, c=fast_ctx: mesh.build(o, c))
                slow = best(1, lambda o=obj, c=slow_ctx: mesh.build(o, c))
                theirs = best(args.repeats, lambda f=sdf, b=bounds, e=edge: peer(f, b, e))
                totals.setdefault(tolerance, []).extend([fast, theirs])
                lines.append(f"| {name} / {obj.type_name} {k} | {tolerance:g} | {points:,} | {fast:.3f} s | "
                             f"{slow:.2f} s | {theirs:.3f} s | {fast / theirs:.2f}x |")
                print(lines[-1], flush=True)
    for tolerance, pair in totals.items():
        ours, theirs = sum(pair[0::2]), sum(pair[1::2])
        lines.append(f"| all | {tolerance:g} | | {ours:.3f} s | | {theirs:.3f} s | {ours / theirs:.2f}x |")
        print(lines[-1])
    if args.markdown:
        Path(args.markdown).write_text("\n".join(lines) + "\n")


def _context_args(scene, m3d, tolerance):
    ctx = mesh.context_for(scene, m3d, tolerance, batch=True)
    return ctx.m3d, ctx.tolerance, ctx.plane_half_size, ctx.plane_centre, ctx.reach


if __name__ == "__main__":
    main()
