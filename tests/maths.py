"""Checks derived from the maths a node declares (Node.exact, lipschitz, volume), each with its
stated tolerance, against the node's own distance and an independent sample of its zero set
(its mesh, which test_registry.py keeps on the zero set, filled densely over every face).

Each check raises AssertionError with what is wrong; tests/test_maths.py runs them over the
registry, and over planted wrong nodes, on which they must fail."""

from __future__ import annotations

import math
import random

import manifold3d
import numpy as np

from raymarch_core.compile import compile_distance
from raymarch_core.cull import placed_box
from raymarch_core.engines.mesh import GRID_PER_TOLERANCE, MeshContext, build
from raymarch_core.nodes import Node

TOLERANCE = 2e-3
"""The mesh's tolerance (absolute) for the zero-set sample."""
LEVEL_SET_TOLERANCE = 5e-3
"""The tolerance whose grid the level sets are sampled on (CoarseLevelSets)."""
SPACING = 0.02
"""The largest gap between the sample's points on a face."""
CLEAR = 0.15
"""The test points' least distance outside the solid: the sample's gap costs at most
SPACING^2 / (4 CLEAR) of distance there."""
SAME = 1e-3
"""An exact distance's allowed difference from the sample's, beyond the sample's own error
off the surface: the gap between its points (at most SPACING^2 / (4 CLEAR) there)."""


class CoarseLevelSets(MeshContext):
    """Level sets on the grid of LEVEL_SET_TOLERANCE (0.02 apart), whatever the tolerance: their
    zero set is as true (a level set's vertices are on it), in far fewer triangles to check."""

    def grid_edge(self, bounds):
        return GRID_PER_TOLERANCE * max(self.tolerance, LEVEL_SET_TOLERANCE)


def meshed(node: Node, tolerance: float):
    """The node's mesh at ``tolerance`` (absolute), its level sets coarser (CoarseLevelSets)."""
    return build(node, CoarseLevelSets(manifold3d, tolerance, 10.0, (0.0, 0.0, 0.0), 1.0))


def declared_exact(node: Node) -> bool:
    return node.exact([declared_exact(c) for c in node.children])


def declared_lipschitz(node: Node) -> float:
    return node.lipschitz([declared_lipschitz(c) for c in node.children])


def zero_set(node: Node) -> tuple[np.ndarray, float]:
    """Points on the node's zero set (the mesh's vertices, and a grid over each face at most
    SPACING apart), and how far they may lie from it: the worst |SDF| over them (twice that
    for a bound, whose value may understate the distance)."""
    solid = meshed(node, TOLERANCE)
    mesh = solid.to_mesh()
    verts = np.asarray(mesh.vert_properties[:, :3], dtype=float)
    parts = [verts]
    for a, b, c in verts[np.asarray(mesh.tri_verts)]:
        k = math.ceil(max(np.linalg.norm(b - a), np.linalg.norm(c - a), np.linalg.norm(c - b)) / SPACING)
        if k > 1:
            i, j = (m.ravel() for m in np.meshgrid(np.arange(k + 1), np.arange(k + 1)))
            keep = i + j <= k
            u, v = i[keep] / k, j[keep] / k
            parts.append(a + u[:, None] * (b - a) + v[:, None] * (c - a))
    points = np.concatenate(parts)
    f = compile_distance(node)
    off = max(abs(f(*p)) for p in points) * (1.0 if declared_exact(node) else 2.0)
    return points, off + 1e-6


def outside_points(node: Node, n: int, seed: int) -> list[tuple[float, float, float]]:
    f = compile_distance(node)
    lo, hi = placed_box(node)[0]
    rng = random.Random(seed)
    found = []
    for _ in range(200 * n):
        p = tuple(rng.uniform(lo[k] - 0.8, hi[k] + 0.8) for k in range(3))
        if f(*p) > CLEAR:
            found.append(p)
            if len(found) == n:
                break
    return found


def check_distance(node: Node, n: int = 24) -> None:
    """A bound never exceeds the distance to the zero set; an exact node equals it, and its
    gradient has length 1 (outside the solid, away from the medial axis: most points)."""
    f = compile_distance(node)
    sample, off = zero_set(node)
    exact = declared_exact(node)
    unit = 0
    points = outside_points(node, n, 2)
    assert points, f"{node.type_name}: no point found outside the solid"
    for p in points:
        nearest = float(np.sqrt(((sample - np.asarray(p)) ** 2).sum(axis=1)).min())
        value = f(*p)
        assert value <= nearest + off + 1e-9, (
            f"{node.type_name}: at {p} the SDF says {value:.5f}, but the surface is only {nearest:.5f} away: "
            "not even a bound (a march would step through it)")
        if exact:
            assert value >= nearest - off - SAME, (
                f"{node.type_name} is declared exact, but at {p} it says {value:.5f} where the surface is "
                f"{nearest:.5f} away")
            h = 1e-6
            g = [(f(*[p[j] + (h if j == k else 0.0) for j in range(3)]) -
                  f(*[p[j] - (h if j == k else 0.0) for j in range(3)])) / (2 * h) for k in range(3)]
            unit += abs(math.sqrt(sum(v * v for v in g)) - 1.0) < 1e-4
    if exact:
        assert unit >= 0.9 * len(points), f"{node.type_name} is declared exact, but |grad f| = 1 at only " \
                                          f"{unit} of {len(points)} points outside it"


def check_lipschitz(node: Node, n: int = 400) -> None:
    """|f(p) - f(q)| <= L |p - q| between random pairs, near and far."""
    L = declared_lipschitz(node)
    if math.isinf(L):
        return
    f = compile_distance(node)
    box = placed_box(node)[0] or ((-1.5,) * 3, (1.5,) * 3)
    rng = random.Random(3)
    for k in range(n):
        p = tuple(rng.uniform(box[0][j] - 0.5, box[1][j] + 0.5) for j in range(3))
        reach = 1e-3 if k % 2 else 1.0
        q = tuple(v + rng.uniform(-reach, reach) for v in p)
        gap = math.dist(p, q)
        assert abs(f(*p) - f(*q)) <= L * gap * (1.0 + 1e-6) + 1e-12, (
            f"{node.type_name} declares Lipschitz {L:g}, but between {p} and {q} it changes by "
            f"{abs(f(*p) - f(*q)) / gap:.4g} per unit: a march stepping by it could pass the surface")


def check_volume(node: Node) -> None:
    """The mesh's volume equals the declared closed form (times the scale cubed)."""
    v = node.volume()
    if v is None:
        return
    solid = meshed(node, 2e-4)
    expected = v * node.scale ** 3
    assert abs(solid.volume() - expected) <= 3e-3 * expected, (
        f"{node.type_name}: the mesh holds {solid.volume():.5f}, the closed form says {expected:.5f}")
