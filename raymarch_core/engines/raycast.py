"""The mesh engine's picture: manifold3d's ray casts along the marcher's primary rays.

Both shoot the same rays (camera.py's pixel rule); a pixel's t is the first mesh hit
(``Manifold.ray_cast``, manifold3d >= 3.5), +inf on a miss.  checks/meshcheck.py compares
it with the marched Z.
"""

from __future__ import annotations

import math

import numpy as np

from ..render import Frame, view_of
from ..scene import Scene


def mesh_depth(scene: Scene, solids: list) -> np.ndarray:
    """t of each pixel's first mesh hit (+inf on a miss), rows from the top."""
    view = view_of(scene)
    far = scene.render.max_distance
    out = np.full((view.height, view.width), math.inf)
    for j in range(view.height):
        for i in range(view.width):
            o, d = view.ray(i, j)
            end = (o[0] + far * d[0], o[1] + far * d[1], o[2] + far * d[2])
            best = math.inf
            for solid in solids:
                hits = solid.ray_cast(o, end)
                if hits:
                    best = min(best, hits[0].distance * far)
            out[j, i] = best
    return out


def mesh_frame(scene: Scene, solids: list):
    """The meshes as a Frame (the registry's mesh engine): RGB and A the hit mask, Z the ray
    cast's t, steps 0."""
    from array import array

    depth = mesh_depth(scene, solids)
    data = array("d")
    for t in depth.flatten():
        hit = 1.0 if math.isfinite(t) else 0.0
        data.extend((hit, hit, hit, hit, float(t), 0.0))
    return Frame(scene.render.width, scene.render.height, data)
