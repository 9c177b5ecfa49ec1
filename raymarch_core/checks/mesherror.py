"""How far a mesh strays from the surface it stands for: the promise of ``--tolerance``.

Points are taken on the mesh (its vertices, and on each triangle its centroid and the
midpoints of its edges), and each one's distance to the true surface is measured:

* **by |f|** where the SDF is exact (``Node.exact``): |f| is the distance (kind "exact");
* **by projection** where it is only a bound: Newton steps along the gradient carry the
  point onto the zero set, which a bound shares with the exact distance; the point reached
  is a surface point, so the way to it is at least the distance: the check is strict
  (kind "projected").  A caster along the point's normal would be too, but at a sharp edge
  (the rim of a hole in a face) its line passes beside the nearest surface point;
* **by |f| as a bound** where the steps find no surface point: |f| is then at most the
  distance, a weaker check than the promise (kind "bound").
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..compile import compile_distance
from ..nodes import Node
from ..vec import Vec3


@dataclass(frozen=True)
class MeshError:
    worst: float
    """The largest distance measured from a mesh point to the surface."""
    p95: float
    """Its 95th percentile over the points."""
    p99: float
    """Its 99th percentile."""
    points: int
    kind: str
    """"caster", "exact" or "bound": how the distance was measured (the module text)."""
    at: Vec3
    """The point of the worst."""


def mesh_points(solid) -> list[tuple[Vec3, Vec3]]:
    """(point, unit normal of its triangle) for every vertex (with one of its triangles'
    normals) and every triangle's centroid and edge midpoints."""
    mesh = solid.to_mesh()
    vertices = [tuple(v[:3]) for v in mesh.vert_properties.tolist()]
    found: list[tuple[Vec3, Vec3]] = []
    seen: set[int] = set()
    for tri in mesh.tri_verts.tolist():
        a, b, c = (vertices[k] for k in tri)
        u = (b[0] - a[0], b[1] - a[1], b[2] - a[2])
        v = (c[0] - a[0], c[1] - a[1], c[2] - a[2])
        n = (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])
        size = math.sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2])
        if size == 0.0:
            continue
        n = (n[0] / size, n[1] / size, n[2] / size)
        for k in tri:
            if k not in seen:
                seen.add(k)
                found.append((vertices[k], n))
        found.append((tuple((a[i] + b[i] + c[i]) / 3.0 for i in range(3)), n))
        for p, q in ((a, b), (b, c), (c, a)):
            found.append((tuple(0.5 * (p[i] + q[i]) for i in range(3)), n))
    return found


PROJECTED_POINTS = 3000
"""At most this many points are projected (every how-many-th one)."""


def projected_distance(f, p: Vec3, h: float, steps: int = 30) -> float:
    """|p - q| for q, a point of the zero set reached from p by Newton steps along the
    gradient, q <- q - f(q) g / |g|^2 (central differences of step h): a surface point that
    near, so at least the distance to the surface; inf where the steps find none."""
    q = p
    for _ in range(steps):
        value = f(*q)
        if abs(value) <= 1e-9 * h:
            return math.dist(p, q)
        g = [(f(*q[:k], q[k] + h, *q[k + 1:]) - f(*q[:k], q[k] - h, *q[k + 1:])) / (2.0 * h) for k in range(3)]
        g2 = g[0] * g[0] + g[1] * g[1] + g[2] * g[2]
        if g2 == 0.0:
            return math.inf
        q = (q[0] - value * g[0] / g2, q[1] - value * g[1] / g2, q[2] - value * g[2] / g2)
    return math.dist(p, q) if abs(f(*q)) <= 1e-6 * h else math.inf


def exact_of(node: Node) -> bool:
    return node.exact([exact_of(child) for child in node.children])


def mesh_error(node: Node, solid, h: float, clip: tuple[Vec3, float] | None = None) -> MeshError:
    """The mesh ``solid``'s distance from the node's surface (the module text), in the frame
    both are in (the node's parent's, as mesh.build makes it); ``h``: the gradient's step
    (a tenth of the tolerance will do).  ``clip`` (centre, R):
    a plane's mesh is its disk within R of the camera (sdf.Plane.mesh), whose rim and
    underside are no surface: points that far away are left out."""
    points = mesh_points(solid)
    if clip is not None:
        (cx, cy, cz), reach = clip
        edge = (reach * (1.0 - 1e-6)) ** 2
        points = [(p, n) for p, n in points if (p[0] - cx) ** 2 + (p[1] - cy) ** 2 + (p[2] - cz) ** 2 < edge]
    f = compile_distance(node)
    exact = exact_of(node)
    kind = "exact" if exact else "projected"
    if not exact and len(points) > PROJECTED_POINTS:
        points = points[::-(-len(points) // PROJECTED_POINTS)]
    distances = []
    for p, _ in points:
        d = abs(f(*p)) if exact else projected_distance(f, p, h)
        if not math.isfinite(d):  # no surface point found from here: |f|, at most the distance
            kind, d = "bound", abs(f(*p))
        distances.append(d)
    order = sorted(range(len(points)), key=distances.__getitem__)
    worst = order[-1]
    def share(q: float) -> float:
        return distances[order[int(q * (len(order) - 1))]]

    return MeshError(distances[worst], share(0.95), share(0.99), len(points), kind, points[worst][0])
