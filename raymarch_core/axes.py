"""The frame of a shape about an axis: (across, across, along), in one place.

A torus, cylinder or cone about ``axis`` is solved as a 2D problem in the coordinates across
the axis and the one along it.  Every face takes that frame from here:

    axis x:  (a, b, h) = (y, z, x)      axis y:  (z, x, y)      axis z:  (x, y, z)

Each is a cyclic turn of (x, y, z), a rotation (determinant +1), so it keeps distances and
handedness: a mesh built about z and turned by ``matrix(axis)`` has the same cross-section
in the same orientation as the distance sees.
"""

from __future__ import annotations

from collections.abc import Callable

from .schema import choice

NAMES = ("x", "y", "z")
AXIS = choice(*NAMES)
"""The loader's check of an ``axis`` key."""

ORDER = {"x": (1, 2, 0), "y": (2, 0, 1), "z": (0, 1, 2)}
"""The indices of (across, across, along) in (x, y, z)."""

Triple = tuple[float, float, float]


def split(axis: str) -> Callable[[float, float, float], Triple]:
    """(x, y, z) -> (across, across, along)."""
    if axis == "x":
        return lambda x, y, z: (y, z, x)
    if axis == "y":
        return lambda x, y, z: (z, x, y)
    return lambda x, y, z: (x, y, z)


def assemble(axis: str) -> Callable[[float, float, float], Triple]:
    """(across, across, along) -> (x, y, z): the inverse of ``split``."""
    if axis == "x":
        return lambda a, b, h: (h, a, b)
    if axis == "y":
        return lambda a, b, h: (b, h, a)
    return lambda a, b, h: (a, b, h)


def swizzle(axis: str) -> str:
    """GLSL: ``q.SWIZZLE`` gives (across, across, along)."""
    return "".join(NAMES[k] for k in ORDER[axis])


def inverse_swizzle(axis: str) -> str:
    """GLSL: ``w.INVERSE`` turns (across, across, along) back into (x, y, z)."""
    return "".join("xyz"[ORDER[axis].index(k)] for k in range(3))


def unit(axis: str) -> Triple:
    """The unit vector along the axis."""
    return tuple(1.0 if name == axis else 0.0 for name in NAMES)


def matrix(axis: str) -> list[list[float]]:
    """manifold3d's 3x4 transform (rows) that turns a solid built in the (a, b, h) frame,
    about z, into (x, y, z): row i gives world coordinate i of a frame point."""
    columns = [assemble(axis)(*unit(name)) for name in NAMES]  # where each frame unit vector goes
    return [[columns[k][i] for k in range(3)] + [0.0] for i in range(3)]
