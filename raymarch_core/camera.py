"""Lesson 1, part 1: one ray per pixel.

Pixel (i, j), i from the left and j from the top, is sampled at its centre:

    forward = normalize(target - position)
    right   = normalize(cross(forward, up))
    true_up = cross(right, forward)
    h       = tan(fov / 2),   aspect = width / height
    x = (2 (i + 0.5) / width - 1) * aspect * h
    y = (1 - 2 (j + 0.5) / height) * h
    direction = normalize(x right + y true_up + forward)

All three back-ends use exactly this rule, so they shoot the same rays.  With
``render.samples = n`` (anti-aliasing, lesson 6) each pixel also shoots n x n rays on the
grid of ``sub_pixels`` and averages their colours in linear light.
"""

from __future__ import annotations

from dataclasses import dataclass
from math import isfinite, radians, tan

from .vec import Vec3, add, cross, dot, length, normalize, scale, sub, unit

PARALLEL_TOLERANCE = 1e-9


def fallback_up(forward: Vec3) -> Vec3:
    """The up vector used when the given one is parallel to forward:
    +Y, or -Z when forward itself points along the Y axis."""
    if length(cross(forward, (0.0, 1.0, 0.0))) > PARALLEL_TOLERANCE:
        return (0.0, 1.0, 0.0)
    return (0.0, 0.0, -1.0)


def is_parallel(forward: Vec3, up: Vec3) -> bool:
    return length(cross(forward, unit(up))) <= PARALLEL_TOLERANCE


@dataclass(frozen=True)
class View:
    """The camera frame for one image size."""

    origin: Vec3
    forward: Vec3
    right: Vec3
    true_up: Vec3
    h: float
    aspect: float
    width: int
    height: int

    def ray(self, i: int, j: int) -> tuple[Vec3, Vec3]:
        """The primary ray (origin, unit direction) through the centre of pixel (i, j)."""
        return self.ray_at(i + 0.5, j + 0.5)

    def ray_at(self, u: float, v: float) -> tuple[Vec3, Vec3]:
        """The ray through the image point (u, v), in pixels from the top-left corner: pixel
        (i, j)'s centre is (i + 0.5, j + 0.5); anti-aliasing samples around it (``sub_pixels``)."""
        return self.origin, normalize(self.direction_at(u, v))

    def direction_at(self, u: float, v: float) -> Vec3:
        """x right + y true_up + forward for the image point (u, v), before it is normalised."""
        x = (2.0 * u / self.width - 1.0) * self.aspect * self.h
        y = (1.0 - 2.0 * v / self.height) * self.h
        return add(add(scale(self.right, x), scale(self.true_up, y)), self.forward)

    def image_point(self, p: Vec3) -> tuple[float, float] | None:
        """The inverse: the image point (u, v) whose ray passes through p, or None where p is
        not in front of the camera (or too far for a float)."""
        w = sub(p, self.origin)
        depth = dot(w, self.forward)
        if not depth > 1e-9 * length(w):
            return None
        x, y = dot(w, self.right) / depth, dot(w, self.true_up) / depth
        u, v = (x / (self.aspect * self.h) + 1.0) * 0.5 * self.width, (1.0 - y / self.h) * 0.5 * self.height
        return (u, v) if isfinite(u) and isfinite(v) else None


def sub_pixels(n: int) -> list[tuple[float, float]]:
    """Anti-aliasing's sub-pixel rule (``render.samples = n``): an n x n grid, each sample at
    the centre of its cell, as offsets from the pixel's centre: ((a + 0.5) / n - 0.5, ...),
    a, b = 0 .. n - 1, rows from the top.  Every back-end uses this rule."""
    steps = [(a + 0.5) / n - 0.5 for a in range(n)]
    return [(du, dv) for dv in steps for du in steps]


def make_view(position: Vec3, target: Vec3, up: Vec3, fov: float, width: int, height: int) -> View:
    forward = unit(sub(target, position))
    if is_parallel(forward, up):
        up = fallback_up(forward)
    right = unit(cross(forward, up))
    true_up = cross(right, forward)
    return View(position, forward, right, true_up, tan(radians(fov) / 2.0), width / height, width, height)
