"""Lesson 2, continued: moving, turning and scaling an SDF.

We never move the object; we move the point the other way.  A node placed by
p' = t + R (s q)  (scale s, then rotation R = Rz Ry Rx, then translation t) has

    SDF_world(p) = s * SDF_local(R^T (p - t) / s)

R^T undoes the rotation (R is orthonormal) and the factor s turns a local distance
back into a world one.  Rigid motions and uniform scales keep distances exact.
"""

from __future__ import annotations

from collections.abc import Callable
from math import cos, radians, sin

from .nodes import SDF, Bounds, Node, Sample
from .vec import Vec3

Matrix3 = tuple[tuple[float, float, float], tuple[float, float, float], tuple[float, float, float]]


def rotation_matrix(degrees_x: float, degrees_y: float, degrees_z: float) -> Matrix3:
    """R = Rz Ry Rx: rotate about X first, then Y, then Z (right-handed, degrees)."""
    cx, sx = cos(radians(degrees_x)), sin(radians(degrees_x))
    cy, sy = cos(radians(degrees_y)), sin(radians(degrees_y))
    cz, sz = cos(radians(degrees_z)), sin(radians(degrees_z))
    return (
        (cz * cy, cz * sy * sx - sz * cx, cz * sy * cx + sz * sx),
        (sz * cy, sz * sy * sx + cz * cx, sz * sy * cx - cz * sx),
        (-sy, cy * sx, cy * cx),
    )


def world_distance(sdf: SDF, p: Vec3, translate: Vec3, rotation: Matrix3, scale: float) -> float:
    """SDF_world(p) = s * SDF_local(R^T (p - t) / s) at one point: the formula as the
    lesson states it (``transformed`` below is the same, compiled once per node)."""
    x, y, z = p[0] - translate[0], p[1] - translate[1], p[2] - translate[2]
    (a, b, c), (d, e, f), (g, h, i) = rotation
    return scale * sdf((a * x + d * y + g * z) / scale, (b * x + e * y + h * z) / scale,
                       (c * x + f * y + i * z) / scale)


def to_local(node: Node) -> Callable[[float, float, float], tuple[float, float, float]]:
    """The map p -> R^T (p - t) / s from world to the node's own coordinates."""
    tx, ty, tz = node.translate
    (a, b, c), (d, e, f), (g, h, i) = rotation_matrix(*node.rotate)
    inv_s = 1.0 / node.scale

    def local(x: float, y: float, z: float) -> tuple[float, float, float]:
        x, y, z = x - tx, y - ty, z - tz
        return (
            (a * x + d * y + g * z) * inv_s,
            (b * x + e * y + h * z) * inv_s,
            (c * x + f * y + i * z) * inv_s,
        )

    return local


def transformed(node: Node, sdf: SDF) -> SDF:
    """SDF_world(p) = s * SDF_local(R^T (p - t) / s); the sdf itself when there is no transform."""
    if not node.has_transform:
        return sdf
    if node.scale == 1.0 and node.rotate == (0.0, 0.0, 0.0):
        tx, ty, tz = node.translate

        def translated(x: float, y: float, z: float) -> float:
            return sdf(x - tx, y - ty, z - tz)

        return translated

    tx, ty, tz = node.translate
    (a, b, c), (d, e, f), (g, h, i) = rotation_matrix(*node.rotate)
    s = node.scale
    inv_s = 1.0 / s
    if s == 1.0:  # turned and moved: the same numbers without the products by 1.0, which change none

        def turned(x: float, y: float, z: float) -> float:
            x, y, z = x - tx, y - ty, z - tz
            return sdf(a * x + d * y + g * z, b * x + e * y + h * z, c * x + f * y + i * z)

        return turned

    def moved(x: float, y: float, z: float) -> float:  # to_local, inlined: this is the march's hot path
        x, y, z = x - tx, y - ty, z - tz
        return s * sdf(
            (a * x + d * y + g * z) * inv_s,
            (b * x + e * y + h * z) * inv_s,
            (c * x + f * y + i * z) * inv_s,
        )

    return moved


# --- the same transform, for every other face ------------------------------------------
# Below: the sample (distance and material), the GLSL, the analytic spans, the mesh and
# the bounds.  Each is the formula above, written once for its mirror.

def sampled(node: Node, sample: Sample) -> Sample:
    """(s * d, material) at R^T (p - t) / s."""
    if not node.has_transform:
        return sample
    s = node.scale
    local = to_local(node)

    def moved(x: float, y: float, z: float) -> tuple[float, int]:
        d, m = sample(*local(x, y, z))
        return s * d, m

    return moved


def glsl_local(node: Node, lit) -> tuple[str, str, str]:
    """(statements making the local point q, the point's name, the factor s on the distance)."""
    if not node.has_transform:
        return "", "p", ""
    t = lit.vec(node.translate)
    if node.scale == 1.0 and node.rotate == (0.0, 0.0, 0.0):
        return f"    vec3r q = p - {t};\n", "q", ""
    prelude = f"    vec3r x = p - {t};\n    vec3r q = {glsl_turned(node, 'x', lit)};\n"
    return prelude, "q", lit.num(node.scale)


def glsl_turned(node: Node, v: str, lit) -> str:
    """R^T v / s, the GLSL vector ``v`` turned and scaled into the node's frame."""
    (a, b, c), (d, e, f), (g, h, i) = rotation_matrix(*node.rotate)
    n, inv = lit.num, lit.num(1.0 / node.scale)
    return (f"vec3r(({n(a)} * {v}.x + {n(d)} * {v}.y + {n(g)} * {v}.z) * {inv}, "
            f"({n(b)} * {v}.x + {n(e)} * {v}.y + {n(h)} * {v}.z) * {inv}, "
            f"({n(c)} * {v}.x + {n(f)} * {v}.y + {n(i)} * {v}.z) * {inv})")


def local_ray(node: Node, o: Vec3, d: Vec3) -> tuple[Vec3, Vec3]:
    """The ray in the node's frame: R^T (o - t) / s and R^T d / s (t is unchanged)."""
    tx, ty, tz = node.translate
    r = rotation_matrix(*node.rotate)
    inv = 1.0 / node.scale

    def turn(v: Vec3) -> Vec3:
        return tuple(sum(r[row][col] * v[row] for row in range(3)) * inv for col in range(3))

    return turn((o[0] - tx, o[1] - ty, o[2] - tz)), turn(d)


def placed_along_span(node: Node) -> Callable:
    """Node.along_span of a world ray: the ray moved into the node's frame as local_ray moves
    it (t is unchanged), and ``grow`` with it; local_ray inlined, as this runs once per ray
    and object."""
    along = node.along_span()
    if not node.has_transform:
        return along
    tx, ty, tz = node.translate
    (a, b, c), (d, e, f), (g, h, i) = rotation_matrix(*node.rotate)
    inv = 1.0 / node.scale

    def moved(o: Vec3, v: Vec3, grow: float):
        x, y, z = o[0] - tx, o[1] - ty, o[2] - tz
        return along(((a * x + d * y + g * z) * inv, (b * x + e * y + h * z) * inv, (c * x + f * y + i * z) * inv),
                     ((a * v[0] + d * v[1] + g * v[2]) * inv, (b * v[0] + e * v[1] + h * v[2]) * inv,
                      (c * v[0] + f * v[1] + i * v[2]) * inv), grow * inv)

    return moved


def glsl_local_ray(node: Node, o: str, d: str, lit) -> tuple[str, str, str, str]:
    """(statements making the ray in the node's frame, its origin's and direction's names, the
    factor on a length: 1 / s), as local_ray."""
    if not node.has_transform:
        return "", o, d, ""
    t = lit.vec(node.translate)
    if node.scale == 1.0 and node.rotate == (0.0, 0.0, 0.0):
        return f"        vec3r local_o = {o} - {t};\n", "local_o", d, ""
    return (f"        vec3r moved_o = {o} - {t};\n        vec3r local_o = {glsl_turned(node, 'moved_o', lit)};\n"
            f"        vec3r local_d = {glsl_turned(node, d, lit)};\n", "local_o", "local_d", lit.num(1.0 / node.scale))


def world_normal(node: Node, n: Vec3 | None) -> Vec3 | None:
    """A local normal turned back into the world: R n (a uniform scale keeps directions)."""
    if n is None:
        return n
    r = rotation_matrix(*node.rotate)
    return tuple(sum(r[row][col] * n[col] for col in range(3)) for row in range(3))


def placed(node: Node, solid):
    """A manifold3d solid moved as the node is: scale, rotate (X, Y, Z), translate."""
    if node.scale != 1.0:
        solid = solid.scale((node.scale, node.scale, node.scale))
    if node.rotate != (0.0, 0.0, 0.0):
        solid = solid.rotate(node.rotate)
    if node.translate != (0.0, 0.0, 0.0):
        solid = solid.translate(node.translate)
    return solid


def placed_bounds(node: Node, box: Bounds) -> Bounds:
    """The world box around the transformed local box (its 8 corners, moved)."""
    if box is None or not node.has_transform:
        return box
    r = rotation_matrix(*node.rotate)
    s, t = node.scale, node.translate
    corners = [(x, y, z) for x in (box[0][0], box[1][0]) for y in (box[0][1], box[1][1])
               for z in (box[0][2], box[1][2])]
    moved = [tuple(t[k] + s * (r[k][0] * c[0] + r[k][1] * c[1] + r[k][2] * c[2]) for k in range(3))
             for c in corners]
    return (tuple(min(m[k] for m in moved) for k in range(3)), tuple(max(m[k] for m in moved) for k in range(3)))


def placed_halfspace(node: Node) -> tuple[Vec3, float] | None:
    """The node's half-space (``Node.halfspace``) in its parent's frame:
    s (n . R^T (p - t) / s + offset) = (R n) . p + s offset - (R n) . t."""
    own = node.halfspace()
    if own is None or not node.has_transform:
        return own
    n, offset = own
    r = rotation_matrix(*node.rotate)
    turned = tuple(r[k][0] * n[0] + r[k][1] * n[1] + r[k][2] * n[2] for k in range(3))
    t = node.translate
    return turned, node.scale * offset - (turned[0] * t[0] + turned[1] * t[1] + turned[2] * t[2])
