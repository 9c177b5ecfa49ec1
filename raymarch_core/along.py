"""Half-spaces stepped along the ray: long, exact steps for a ray that grazes a floor.

Sphere tracing steps by f(p), the distance to the nearest surface in *any* direction.  A
ray that runs low over a floor toward the horizon stays close to the floor's plane, so f
stays small and every short step evaluates every object, though the floor is far away
*along the ray*.  For a half-space that distance is known exactly: its value along the ray
is the straight line a + b t (a its distance at the sample, b = n . d), which reaches zero
after a / -b when b < 0, and never when b >= 0.  So in a sharp union of other objects
(distance f_rest) and half-spaces, the step may be

    s = min( f_rest(p),  min over the half-spaces with b < 0 of a / -b )

since no other surface is nearer than f_rest, and the ray does not meet a plane before
its along-ray distance.  The hit test stays the true SDF, min(f_rest, a) < epsilon, so no
surface is passed; a ray that meets a plane lands on it (a = 0) instead of creeping up to
it.  The shadow rays take the same step; a soft shadow's penumbra, k f / t, is still
taken at each sample from the true f, at fewer samples than soft_shadow's.

This is a separate path from the lessons' ``march.march`` and ``light.hard_shadow`` /
``soft_shadow``, which stay the seed's loops (the exercises are graded against them, and
``lesson --check`` draws with them).  Both engines take it for the top-level half-spaces
(``Node.halfspace``) with the plain march, and not for the "steps" shading, whose
picture is the lesson's count; checks/cost.py counts each half-space as one evaluation.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass

from .csg import Union
from .march import HIT, MISS, OUT_OF_STEPS
from .nodes import SDF, Node
from .scene import Scene
from .transform import placed_halfspace
from .vec import Vec3


@dataclass(frozen=True)
class Split:
    """A scene's top-level objects, parted: ``rest`` (the union of those that are not
    half-spaces, None where all are) and ``planes``, each (its node, its unit normal)."""

    rest: Node | None
    planes: tuple[tuple[Node, Vec3], ...]


def applies(render) -> bool:
    """Whether a scene's march takes the step (with the split): the plain march, and any
    shading but "steps"."""
    return not (render.shading == "steps" or render.relaxation != 1.0 or render.enhanced_step
                or render.relative_epsilon)


def split(scene: Scene) -> Split | None:
    """The scene's split, or None where no top-level object is a half-space."""
    planes = []
    rest = []
    for obj in scene.objects:
        halfspace = placed_halfspace(obj)
        if halfspace is None:
            rest.append(obj)
        else:
            planes.append((obj, halfspace[0]))
    if not planes:
        return None
    union = rest[0] if len(rest) == 1 else (Union(children=tuple(rest)) if rest else None)
    return Split(union, tuple(planes))


Stepper = Callable[[float, float, float], tuple[float, float]]
"""(x, y, z) -> (the scene's distance f, the step s) for one ray direction."""


def stepper(rest: SDF, planes: list[tuple[SDF, Vec3]], d: Vec3) -> Stepper:
    """f and s of the module text at a point of a ray along ``d``: ``rest`` is f_rest,
    ``planes`` each half-space's distance and its unit normal."""
    approaching = [(f, -(n[0] * d[0] + n[1] * d[1] + n[2] * d[2])) for f, n in planes]
    if len(approaching) == 1:
        return _one_plane(rest, *approaching[0])

    def f_and_s(x: float, y: float, z: float) -> tuple[float, float]:
        f = s = rest(x, y, z)
        for plane, rate in approaching:  # rate = -b: how fast the ray nears the plane
            a = plane(x, y, z)
            if a < f:
                f = a
            if rate > 0.0 and a / rate < s:
                s = a / rate
        return f, s

    return f_and_s


def _one_plane(rest: SDF, plane: SDF, rate: float) -> Stepper:
    """stepper's f and s with a single half-space (most scenes' floor), without the loop."""
    if rate <= 0.0:  # the ray never nears the plane: the step is f_rest's

        def receding(x: float, y: float, z: float) -> tuple[float, float]:
            s = rest(x, y, z)
            a = plane(x, y, z)
            return (a if a < s else s), s

        return receding

    def nearing(x: float, y: float, z: float) -> tuple[float, float]:
        f = s = rest(x, y, z)
        a = plane(x, y, z)
        if a < f:
            f = a
        along = a / rate
        if along < s:
            s = along
        return f, s

    return nearing


def march_along(step: Stepper, origin: Vec3, direction: Vec3, max_steps: int, epsilon: float,
                max_distance: float) -> tuple[float, int, int]:
    """march.march with the step s: (t, steps taken, HIT | MISS | OUT_OF_STEPS)."""
    ox, oy, oz = origin
    dx, dy, dz = direction
    t = 0.0
    for count in range(1, max_steps + 1):
        f, s = step(ox + t * dx, oy + t * dy, oz + t * dz)
        if f < epsilon:
            return t, count, HIT
        t += s
        if t >= max_distance:
            return t, count, MISS
    return t, max_steps, OUT_OF_STEPS


def shadow_along(step: Stepper, p: Vec3, n: Vec3, l: Vec3, t_max: float, delta: float, max_steps: int,
                 k: float | None) -> float:
    """light.hard_shadow (k None) or light.soft_shadow (k) with the step s."""
    ox, oy, oz = p[0] + delta * n[0], p[1] + delta * n[1], p[2] + delta * n[2]
    lx, ly, lz = l
    hit = 0.25 * delta
    t = delta
    shade = 1.0
    for _ in range(max_steps):
        if t >= t_max:
            break
        f, s = step(ox + t * lx, oy + t * ly, oz + t * lz)
        if f < hit:
            return 0.0
        if k is not None and k * f / t < shade:
            shade = k * f / t
        t += s
    return shade


GLSL = """
real along_sdf(vec3r p, vec3r d, out real s) {  // along.stepper
    real f = REST(p);
    s = f;
PLANES    return f;
}
"""

GLSL_PLANE = """    {{
        real a = {plane}(p);
        real rate = -dot({n}, d);
        f = min(f, a);
        if (rate > 0.0) s = min(s, a / rate);
    }}
"""


def glsl(rest: str | None, planes: list[tuple[str, Vec3]], lit) -> str:
    """``along_sdf`` for the shader: ``rest`` (None: nothing but planes) and each plane are
    names of node functions."""
    text = "".join(GLSL_PLANE.format(plane=name, n=lit.vec(n)) for name, n in planes)
    return GLSL.replace("REST(p)", "real(1e30)" if rest is None else f"{rest}(p)").replace("PLANES", text)


def glsl_loop(template: str, ray: str) -> str:
    """A march or shadow template of engines/glsl with the step s: its sample of scene_sdf
    along ``ray`` (d or l) becomes along_sdf's, and its step the s it returns."""
    name = "dist" if ray == "d" else "d"
    sample = f"real {name} = scene_sdf(o + t * {ray});"
    if sample not in template or f"t += {name};" not in template:
        raise ValueError(f"not a plain loop over scene_sdf along {ray}")
    text = template.replace(sample, f"real s_along;\n        real {name} = along_sdf(o + t * {ray}, {ray}, s_along);")
    text = text.replace(f"t += {name};", "t += s_along;")
    return re.sub(r"// (march\.march|light\.\w+_shadow)", r"// along (\1)", text)
