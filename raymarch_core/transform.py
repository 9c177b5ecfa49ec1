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
from typing import TypeVar

from .nodes import SDF, Node

Matrix3 = tuple[tuple[float, float, float], tuple[float, float, float], tuple[float, float, float]]
T = TypeVar("T")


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

    def moved(x: float, y: float, z: float) -> float:
        x, y, z = x - tx, y - ty, z - tz
        return s * sdf(
            (a * x + d * y + g * z) * inv_s,
            (b * x + e * y + h * z) * inv_s,
            (c * x + f * y + i * z) * inv_s,
        )

    return moved


def at_local(node: Node, fn: Callable[[float, float, float], T]) -> Callable[[float, float, float], T]:
    """Evaluate any per-point function (a material lookup, say) in the node's coordinates."""
    if not node.has_transform:
        return fn
    local = to_local(node)
    return lambda x, y, z: fn(*local(x, y, z))
