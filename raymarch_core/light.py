"""Lesson 3: normals, lighting and shadows.

**The normal** is the gradient of the SDF, estimated by central differences with
step h = normal_epsilon (the seed's formula):

    n = normalize( f(p + h x) - f(p - h x),
                   f(p + h y) - f(p - h y),
                   f(p + h z) - f(p - h z) )

Where the gradient vanishes (a cusp, the middle of a symmetric CSG seam), the
difference is the zero vector; we then use -direction, a normal facing the eye,
rather than divide by zero.

**The shading model**, term by term and in this order (the GLSL mirrors it):

    colour = AO * ambient * albedo            AO = 1 unless render.ambient_occlusion is set
    for each light, in the scene's order:
        l     = unit vector from p toward the light
        n.l   = max(dot(n, l), 0)   Lambert's cosine, clamped: a light behind the
                                    surface adds nothing (and casts no shadow ray)
        S     = shadow factor in [0, 1]: 1 for shadows = "none"
        h     = normalize(l + v), v = -direction (Blinn's half vector)
        spec  = specular * max(n.h, 0) ^ shininess       (0 when l + v = 0)
        colour += S * intensity * light_colour * (diffuse * albedo * n.l + spec)

Point lights do not fall off with distance; directional lights shine along their
``direction``.  There is no clamping here; the image writer clamps to [0, 1].

**Shadows** march from the surface toward the light.  To avoid shadow acne (the
surface shadowing itself because p lies a hair inside or beside it), the shadow
ray starts at p + delta n, a distance delta along l, with
delta = 4 max(epsilon_at_hit, normal_epsilon), and calls a sample occluded
when f < delta / 4.  A hard shadow is 0 or 1.  A soft shadow keeps the
narrowest escape seen, k f(x) / t, which is the cone half-angle the ray
passed (Quilez's penumbra): S = min(1, min over steps of k f / t), with k
(``soft_shadow_k``) the penumbra's sharpness.
A shadow ray that runs out of steps counts as lit.
"""

from __future__ import annotations

from collections.abc import Callable
from math import sqrt

from .nodes import SDF
from .scene import Light
from .vec import Vec3, dot, length, normalize, sub

Shadow = Callable[[Vec3, Vec3, Vec3, float, float], float]
"""shadow(p, n, l, t_max, delta) -> S in [0, 1]: hard_shadow or soft_shadow with the
scene's SDF and settings bound."""


def estimate_normal(sdf: SDF, p: Vec3, h: float, fallback: Vec3) -> Vec3:
    """Central-difference gradient of the SDF, normalised; ``fallback`` where it is zero."""
    x, y, z = p
    gx = sdf(x + h, y, z) - sdf(x - h, y, z)
    gy = sdf(x, y + h, z) - sdf(x, y - h, z)
    gz = sdf(x, y, z + h) - sdf(x, y, z - h)
    g = sqrt(gx * gx + gy * gy + gz * gz)
    if g == 0.0:
        return fallback
    return (gx / g, gy / g, gz / g)


def lambert(n: Vec3, l: Vec3) -> float:
    """Diffuse reflection: max(n . l, 0), the cosine of the angle of incidence.
    A light behind the surface (n . l < 0) adds nothing."""
    c = dot(n, l)
    return c if c > 0.0 else 0.0


def blinn_phong(n: Vec3, l: Vec3, v: Vec3, shininess: float) -> float:
    """Specular highlight: max(n . h, 0) ^ shininess with h = normalize(l + v)."""
    half = (l[0] + v[0], l[1] + v[1], l[2] + v[2])
    if length(half) == 0.0:
        return 0.0
    return max(dot(n, normalize(half)), 0.0) ** shininess


def toward_light(light: Light, p: Vec3, max_distance: float) -> tuple[Vec3, float]:
    """(unit vector from p toward the light, how far the shadow ray must go)."""
    if light.type == "directional":
        d = light.direction
        return (-d[0], -d[1], -d[2]), max_distance
    offset = sub(light.position, p)
    distance = length(offset)
    if distance == 0.0:
        return (0.0, 0.0, 0.0), 0.0
    return normalize(offset), distance


def hard_shadow(sdf: SDF, p: Vec3, n: Vec3, l: Vec3, t_max: float, delta: float, max_steps: int) -> float:
    """1 where the light is seen from p, 0 where a surface is in the way.

    March from o = p + delta n along l, from t = delta up to t_max; a sample with
    f < delta / 4 is a surface.  Running out of steps counts as lit."""
    ox, oy, oz = p[0] + delta * n[0], p[1] + delta * n[1], p[2] + delta * n[2]
    lx, ly, lz = l
    hit = 0.25 * delta
    t = delta
    for _ in range(max_steps):
        if t >= t_max:
            return 1.0
        d = sdf(ox + t * lx, oy + t * ly, oz + t * lz)
        if d < hit:
            return 0.0
        t += d
    return 1.0


def soft_shadow(sdf: SDF, p: Vec3, n: Vec3, l: Vec3, t_max: float, delta: float, max_steps: int,
                k: float) -> float:
    """Quilez's penumbra: S = min(1, min over the samples of k f / t), 0 at a surface.

    The same march as hard_shadow; k f / t is the (scaled) half-angle of the cone the
    ray passed, so a ray that grazes an edge gets a partial shadow."""
    ox, oy, oz = p[0] + delta * n[0], p[1] + delta * n[1], p[2] + delta * n[2]
    lx, ly, lz = l
    hit = 0.25 * delta
    t = delta
    s = 1.0
    for _ in range(max_steps):
        if t >= t_max:
            break
        d = sdf(ox + t * lx, oy + t * ly, oz + t * lz)
        if d < hit:
            return 0.0
        penumbra = k * d / t
        if penumbra < s:
            s = penumbra
        t += d
    return s


def relaxed_shadow(sdf: SDF, p: Vec3, n: Vec3, l: Vec3, t_max: float, delta: float, max_steps: int,
                   omega: float, k: float | None = None) -> float:
    """A shadow ray with over-relaxed steps (``render.relaxation`` = omega, as march_relaxed):
    a step of omega f while the unbounding spheres of successive samples overlap; where they
    do not, back to the last sample, and plain steps from there.  Hard (k None): 0 at a
    surface, else 1.  Soft: Quilez's penumbra over the samples kept, which are fewer, so the
    penumbra may differ slightly from soft_shadow's (docs/ACCURACY.md).

    The ray is lit once a checked sample's sphere reaches t_max, or once the overlapping
    spheres of a checked sample and the one before it cover the way to t_max."""
    ox, oy, oz = p[0] + delta * n[0], p[1] + delta * n[1], p[2] + delta * n[2]
    lx, ly, lz = l
    hit = 0.25 * delta
    t = delta
    step = f_prev = 0.0
    longer = omega > 1.0
    s = 1.0
    for _ in range(max_steps):
        f = sdf(ox + t * lx, oy + t * ly, oz + t * lz)
        if longer and f + f_prev < step:
            t += f_prev - step  # back to the last sample, plus the plain step
            step = f_prev
            longer = False
            continue
        if t >= t_max:
            break
        if f < hit:
            return 0.0
        if k is not None and k * f / t < s:
            s = k * f / t
        if t + f >= t_max:
            break
        step = omega * f if longer else f
        f_prev = f
        t += step
    return s


def ambient_occlusion(sdf: SDF, p: Vec3, n: Vec3, samples: int, step: float, strength: float) -> float:
    """How open the surface is to the sky, after Quilez: sample the SDF along the normal at
    h_i = i step (i = 1 .. samples).  Where nothing is near, f(p + h_i n) = h_i; a nearby
    surface makes it less.  Each shortfall counts half as much as the one before:

        AO = clamp(1 - strength * sum_i 2^-i (h_i - f(p + h_i n)) / step, 0, 1)

    (divided by step, so a scene and the same scene scaled, with its step, get the same AO).
    It darkens the ambient term only: the lights have their shadows."""
    total, weight = 0.0, 0.5
    for i in range(1, samples + 1):
        h = i * step
        total += weight * (h - sdf(p[0] + h * n[0], p[1] + h * n[1], p[2] + h * n[2]))
        weight *= 0.5
    ao = 1.0 - strength * total / step
    return 0.0 if ao < 0.0 else (1.0 if ao > 1.0 else ao)


def no_shadow(p: Vec3, n: Vec3, l: Vec3, t_max: float, delta: float) -> float:
    return 1.0


def surface_offset(epsilon_at_hit: float, normal_epsilon: float) -> float:
    """delta: how far secondary rays start from the surface (see the module text)."""
    return 4.0 * max(epsilon_at_hit, normal_epsilon)


def lit(
    p: Vec3,
    n: Vec3,
    v: Vec3,
    albedo: Vec3,
    ambient: float,
    diffuse: float,
    specular: float,
    shininess: float,
    lights: tuple[Light, ...],
    shadow: Shadow,
    delta: float,
    max_distance: float,
    diffuse_term: Callable[[Vec3, Vec3], float] = lambert,
    specular_term: Callable[[Vec3, Vec3, Vec3, float], float] = blinn_phong,
    occlusion: float = 1.0,
) -> Vec3:
    """The shading model of the module text, for one surface point (``diffuse_term`` and
    ``specular_term`` are lambert and blinn_phong, or a learner's; ``occlusion`` is AO)."""
    ambient = occlusion * ambient
    r, g, b = ambient * albedo[0], ambient * albedo[1], ambient * albedo[2]
    for light in lights:
        l, t_max = toward_light(light, p, max_distance)
        n_dot_l = diffuse_term(n, l)
        if n_dot_l <= 0.0:
            continue
        s = shadow(p, n, l, t_max, delta)
        spec = specular * specular_term(n, l, v, shininess) if specular > 0.0 else 0.0
        w = s * light.intensity
        c = light.color
        r += w * c[0] * (diffuse * albedo[0] * n_dot_l + spec)
        g += w * c[1] * (diffuse * albedo[1] * n_dot_l + spec)
        b += w * c[2] * (diffuse * albedo[2] * n_dot_l + spec)
    return (r, g, b)
