"""The symmetries an exercise's idea requires, as ``Invariance``s an exercise declares.

Each is true of the reference, and of every right answer: tests/test_diagnosis.py checks
it of each reference at every named case.  A wrong answer that breaks one, where no known
mistake matches, is told which.
"""

from __future__ import annotations

from ...vec import add, cross, dot, normalize, scale, sub
from ..grading import Invariance

SHIFT = (0.7, -1.3, 2.1)
"""How far "moved together" moves the point and the shape."""


def _with(args: tuple, **items) -> tuple:
    out = list(args)
    for k, value in items.items():
        out[int(k[1:])] = value
    return tuple(out)


def moved_together(what: str, *indices: int) -> Invariance:
    """Moving the point (argument 0) and the shape's points (``indices``) by the same vector
    leaves the distance as it was: a distance depends on where p is *from* the shape."""
    def move(args):
        return _with(args, **{f"a{k}": add(args[k], SHIFT) for k in (0, *indices)})

    return Invariance(f"with the point and the {what} moved together by {SHIFT}", move,
                      f"The distance depends only on where p is from the {what}: work with p minus the {what}'s "
                      "points, never with p alone.")


def swapped(i: int, j: int, names: str, why: str, expect=None) -> Invariance:
    def move(args):
        return _with(args, **{f"a{i}": args[j], f"a{j}": args[i]})

    return Invariance(f"with {names} swapped", move, why,
                      expect if expect is not None else (lambda value, args: value))


def negated(k: int, name: str, why: str, expect=None) -> Invariance:
    def move(args):
        value = args[k]
        return _with(args, **{f"a{k}": -value if isinstance(value, int | float) else scale(value, -1.0)})

    return Invariance(f"with {name} negated", move, why, expect if expect is not None else (lambda value, args: value))


def mirrored_about(center: int, axis: int, what: str) -> Invariance:
    """The point mirrored through the shape's centre along one axis: the distance is the same."""
    def move(args):
        p, c = list(args[0]), args[center]
        p[axis] = 2.0 * c[axis] - p[axis]
        return _with(args, a0=tuple(p))

    return Invariance(f"with the point mirrored through the {what}'s centre along {'xyz'[axis]}", move,
                      f"The {what} is the same on both sides of its centre: use abs(p - c) per axis.")


def turned_about_z(center: int, what: str) -> Invariance:
    """The point turned a quarter turn about the shape's z axis, through its centre."""
    def move(args):
        q = sub(args[0], args[center])
        return _with(args, a0=add(args[center], (-q[1], q[0], q[2])))

    return Invariance(f"with the point turned a quarter turn about the {what}'s axis (z)", move,
                      f"The {what} is round about its axis, z: its distance depends on the point's distance "
                      "from that axis, hypot(x, y), and on z.")


def slid_along(plane_normal: int) -> Invariance:
    """The point moved parallel to the plane: the distance to it is the same."""
    def move(args):
        n = args[plane_normal]
        across = normalize(cross(n, (1.0, 0.0, 0.0) if abs(n[0]) < 0.9 else (0.0, 1.0, 0.0)))
        return _with(args, a0=add(args[0], scale(across, 1.7)))

    return Invariance("with the point slid parallel to the plane", move,
                      "The distance to a plane depends only on how far the point is along its normal, p . n.")


def the_camera_moved() -> Invariance:
    def move(args):
        return _with(args, a0=add(args[0], SHIFT), a1=add(args[1], SHIFT))

    return Invariance(f"with the camera and its target moved together by {SHIFT}", move,
                      "The frame depends on the direction from the camera to its target, target - position, "
                      "not on where either of them is.")


def a_longer_up() -> Invariance:
    return Invariance("with the up vector made 3 times as long", lambda a: _with(a, a2=scale(a[2], 3.0)),
                      "Only up's direction matters: the frame is made of unit vectors whatever up's length.")


def mirrored_pixel() -> Invariance:
    """Pixel (width - 1 - i, j) sees the ray of pixel (i, j) mirrored in the plane of forward
    and up: its right component turned round."""
    def move(args):
        return _with(args, a0=args[2] - 1 - args[0])

    def expect(value, args):
        right = args[6]
        return sub(value, scale(right, 2.0 * dot(value, right)))

    return Invariance("for the pixel as far from the right edge as this one is from the left", move,
                      "The image is symmetric about its middle column: pixel (width - 1 - i, j) sees the same "
                      "ray with its right component turned round (i + 0.5 is the centre of pixel i).", expect)
