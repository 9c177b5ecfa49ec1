"""The marcher against the meshes: manifold3d's ray casts against the marched Z.

Both shoot the same primary rays (camera.py's pixel rule).  On every pixel the
mesh's first hit (``Manifold.ray_cast``, manifold3d >= 3.5) is compared with the
marcher's: the silhouette IoU (pixels both hit over pixels either hits), and
|t_mesh - Z| on pixels both hit.  The mesh differs from the true surface by the
tessellation tolerance; the marcher by about epsilon.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..engines.raycast import mesh_depth  # noqa: F401 - compare_mesh's input, for the command and tests
from ..image import frame_array
from ..render import Frame


@dataclass
class MeshComparison:
    iou: float
    iou_resolved: float
    """The IoU without the rays the marcher gave up on (out of steps, so counted as misses):
    those are the march's limit (see docs/STABILITY.md), not a disagreement of shape."""
    out_of_steps: int
    depth_mean: float
    depth_max: float
    marched_only: int
    mesh_only: int

    def report(self) -> str:
        return (f"silhouette IoU {self.iou:.4f}; {self.iou_resolved:.4f} without the {self.out_of_steps} rays the "
                f"marcher ran out of steps on\n"
                f"             {self.marched_only} pixels hit only by the marcher, {self.mesh_only} only by the mesh\n"
                f"depth        |t_mesh - Z| mean {self.depth_mean:.2e}, max {self.depth_max:.2e} on pixels both hit")


def iou(a: np.ndarray, b: np.ndarray) -> float:
    either = a | b
    return float((a & b).sum() / either.sum()) if either.any() else 1.0


def compare_mesh(frame: Frame, depth: np.ndarray, max_steps: int) -> tuple[MeshComparison, np.ndarray]:
    marched = frame_array(frame)
    hit, mesh_hit = marched[..., 3] > 0.5, np.isfinite(depth)
    both = hit & mesh_hit
    unresolved = ~hit & (marched[..., 5] >= max_steps)
    dz = np.abs(depth[both] - marched[..., 4][both])
    result = MeshComparison(
        iou=iou(hit, mesh_hit), iou_resolved=iou(hit & ~unresolved, mesh_hit & ~unresolved),
        out_of_steps=int(unresolved.sum()),
        depth_mean=float(dz.mean()) if dz.size else 0.0,
        depth_max=float(dz.max()) if dz.size else 0.0,
        marched_only=int((hit & ~mesh_hit).sum()), mesh_only=int((mesh_hit & ~hit).sum()))
    diff = np.where(both, np.abs(np.where(both, depth, 0.0) - np.where(both, marched[..., 4], 0.0)), 0.0)
    return result, np.where(hit != mesh_hit, np.inf, diff)
