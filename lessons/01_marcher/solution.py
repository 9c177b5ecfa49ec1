"""Lesson 1, a solution."""

import math


def normalize(v):
    n = math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    return (v[0] / n, v[1] / n, v[2] / n)


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def camera_frame(position, target, up):
    forward = normalize(tuple(target[k] - position[k] for k in range(3)))
    right = normalize(cross(forward, up))
    true_up = cross(right, forward)
    return forward, right, true_up


def pixel_ray(i, j, width, height, fov, forward, right, up):
    h = math.tan(math.radians(fov) / 2)
    x = (2 * (i + 0.5) / width - 1) * (width / height) * h
    y = (1 - 2 * (j + 0.5) / height) * h
    return normalize(tuple(x * right[k] + y * up[k] + forward[k] for k in range(3)))


def march(sdf, origin, direction, max_steps, epsilon, max_distance):
    ox, oy, oz = origin
    dx, dy, dz = direction
    t = 0.0
    for _ in range(max_steps):
        d = sdf((ox + t * dx, oy + t * dy, oz + t * dz))  # the point p = o + t d
        if d < epsilon:
            return t, True
        t += d
        if t >= max_distance:
            return t, False
    return t, False
