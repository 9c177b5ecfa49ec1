"""Lesson 2, a solution."""

import math


def sdf_sphere(p, center, radius):
    x, y, z = p[0] - center[0], p[1] - center[1], p[2] - center[2]
    return math.sqrt(x * x + y * y + z * z) - radius


def sdf_box(p, center, half_size):
    qx = abs(p[0] - center[0]) - half_size[0]
    qy = abs(p[1] - center[1]) - half_size[1]
    qz = abs(p[2] - center[2]) - half_size[2]
    ox, oy, oz = max(qx, 0.0), max(qy, 0.0), max(qz, 0.0)
    outside = math.sqrt(ox * ox + oy * oy + oz * oz)
    inside = min(max(qx, qy, qz), 0.0)
    return outside + inside


def sdf_plane(p, normal, offset):
    return p[0] * normal[0] + p[1] * normal[1] + p[2] * normal[2] + offset


def sdf_torus(p, center, major_radius, minor_radius):
    x, y, z = (p[k] - center[k] for k in range(3))
    ring = math.sqrt(x * x + y * y) - major_radius
    return math.sqrt(ring * ring + z * z) - minor_radius


def transformed(sdf, p, translate, rotation, scale):
    x, y, z = p[0] - translate[0], p[1] - translate[1], p[2] - translate[2]
    (a, b, c), (d, e, f), (g, h, i) = rotation
    local = ((a * x + d * y + g * z) / scale,  # R^T (p - t) / s: the columns of R dotted with p - t
             (b * x + e * y + h * z) / scale,
             (c * x + f * y + i * z) / scale)
    return scale * sdf(local)
