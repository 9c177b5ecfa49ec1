"""Lesson 1's exercises: the camera frame, the ray through a pixel, the march loop.

The references are camera.py's and march.py's own code.  The march is graded on what it
returns *and* on how many times it called the SDF: that is how the grader tells a hit,
a miss and a ray that ran out of steps apart, and finds a loop one step short.
"""

from __future__ import annotations

import math

from ... import march as marching
from ...camera import View, make_view
from ...compile import compile_distance
from ...sdf import Sphere
from ...vec import add, cross, dot, length, normalize, scale, sub
from ..grading import Case, Exercise, Mistake, fmt, point_sdf
from ..guard import WrongReturn, describe, number
from .invariances import a_longer_up, mirrored_pixel, the_camera_moved
from .points import points, units

# --- camera_frame -----------------------------------------------------------------------


def camera_frame(position, target, up):
    view = make_view(position, target, up, 60.0, 1, 1)
    return view.forward, view.right, view.true_up


def _frame(forward, right_of, true_up_of):
    def frame(position, target, up):
        f = forward(position, target)
        r = right_of(f, up)
        return f, r, true_up_of(r, f, up)

    return frame


def _forward(position, target):
    return normalize(sub(target, position))


def _right(f, up):
    return normalize(cross(f, up))


def _true_up(r, f, up):
    return cross(r, f)


CAMERA_MISTAKES = (
    Mistake("forward not normalised", _frame(lambda p, t: sub(t, p), lambda f, up: normalize(cross(f, up)),
                                             lambda r, f, up: cross(r, f)),
            "forward is target - position, but not divided by its length: the frame's vectors must be unit "
            "vectors, or the field of view changes with the distance to the target."),
    Mistake("right = cross(up, forward)", _frame(_forward, lambda f, up: normalize(cross(up, f)), _true_up),
            "right points to the left: cross(up, forward) is cross(forward, up) turned round, and the order of "
            "a cross product matters (the picture comes out mirrored)."),
    Mistake("up used as it is", _frame(_forward, _right, lambda r, f, up: up),
            "true_up is the given up vector unchanged; when the camera looks up or down, up is not perpendicular "
            "to forward: take cross(right, forward) instead."),
    Mistake("right not normalised", _frame(_forward, lambda f, up: cross(f, up), _true_up),
            "right is not a unit vector: cross(forward, up) has length sin(angle) * |up|, so normalise it."),
    Mistake("forward backwards", _frame(lambda p, t: normalize(sub(p, t)), _right, _true_up),
            "forward points from the target back to the eye: it is target - position, not position - target."),
)


def _cameras():
    eyes, targets = points(100, 4.0, 11), points(100, 1.0, 12)
    for eye, target, up in zip(eyes, targets, units(100, 13), strict=True):
        f = normalize(sub(target, eye))
        if length(cross(f, up)) > 0.2:
            yield (eye, target, up)


CAMERA_FRAME = Exercise(
    invariances=(the_camera_moved(), a_longer_up()),
    name="camera_frame", signature="camera_frame(position, target, up)",
    topic="the camera's frame: forward, right and true up",
    reference=camera_frame,
    cases=(
        Case("a camera on the +z axis looking at the origin", ((0.0, 0.0, 5.0), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0))),
        Case("a camera looking down at a slant (up is not perpendicular to forward)",
             ((3.0, 4.0, 2.0), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0))),
        Case("a target far away (target - position is long)", ((0.0, 1.0, 0.0), (40.0, 1.0, -30.0), (0.0, 1.0, 0.0))),
        Case("an up vector that is not a unit vector", ((1.0, 2.0, 6.0), (0.0, 0.5, 0.0), (0.0, 3.0, 0.0))),
    ),
    points=_cameras, points_name="random cameras", mistakes=CAMERA_MISTAKES, tolerance=1e-9,
    idea="forward is the unit vector toward the target; right is perpendicular to forward and up; true_up is "
         "perpendicular to both, so the three form a right-handed frame of unit vectors.",
    show=lambda a: f"position {fmt(a[0])}, target {fmt(a[1])}, up {fmt(a[2])}",
)

# --- pixel_ray --------------------------------------------------------------------------


def pixel_ray(i, j, width, height, fov, forward, right, up):
    view = View((0.0, 0.0, 0.0), forward, right, up, math.tan(math.radians(fov) / 2.0), width / height, width,
                height)
    return view.ray(i, j)[1]


def _ray(centre=0.5, flip=True, aspect=True, half=True, radians=True, unit_length=True):
    def ray(i, j, width, height, fov, forward, right, up):
        angle = math.radians(fov) if radians else fov
        h = math.tan(angle / 2.0 if half else angle)
        x = (2.0 * (i + centre) / width - 1.0) * (width / height if aspect else 1.0) * h
        y = (1.0 - 2.0 * (j + centre) / height) * h if flip else (2.0 * (j + centre) / height - 1.0) * h
        d = add(add(scale(right, x), scale(up, y)), forward)
        return normalize(d) if unit_length else d

    return ray


FRAME = ((0.0, 0.0, -1.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0))  # forward, right, up: looking down -z

RAY_MISTAKES = (
    Mistake("no + 0.5", _ray(centre=0.0),
            "the ray goes through the corner of the pixel, not its centre: pixel i covers i to i + 1, so aim at "
            "i + 0.5 (and j + 0.5)."),
    Mistake("y not flipped", _ray(flip=False),
            "the picture comes out upside down: j counts rows from the top, while y points up, so y goes "
            "from +1 at the top to -1 at the bottom."),
    Mistake("no aspect ratio", _ray(aspect=False),
            "the picture is squeezed sideways: x must be stretched by the aspect ratio width / height, so that "
            "a pixel is as wide as it is tall."),
    Mistake("fov not halved", _ray(half=False),
            "the field of view is twice too wide: fov is the whole angle from edge to edge, and half of it is "
            "on each side of forward, so use tan(fov / 2)."),
    Mistake("degrees given to tan", _ray(radians=False),
            "math.tan takes radians and fov is in degrees: convert it first with math.radians(fov)."),
    Mistake("not normalised", _ray(unit_length=False),
            "the direction is not a unit vector: normalise it, or the t of the march is no longer a distance "
            "along the ray."),
)


def _pixels():
    for k, (w, h) in enumerate(((64, 48), (33, 17), (10, 40), (200, 100))):
        for i, j in ((0, 0), (w - 1, h - 1), (w // 3, h // 5), (w // 2, h - 1)):
            yield (i, j, w, h, 30.0 + 20.0 * k, *FRAME)


PIXEL_RAY = Exercise(
    invariances=(mirrored_pixel(),),
    name="pixel_ray", signature="pixel_ray(i, j, width, height, fov, forward, right, up)",
    topic="the ray through the centre of pixel (i, j)",
    reference=pixel_ray,
    cases=(
        Case("the centre pixel of a 5 x 3 image looks straight along forward", (2, 1, 5, 3, 60.0, *FRAME)),
        Case("the top-left pixel", (0, 0, 4, 4, 90.0, *FRAME)),
        Case("the bottom-right pixel", (3, 3, 4, 4, 90.0, *FRAME)),
        Case("a wide image (width = 2 height)", (0, 1, 8, 4, 60.0, *FRAME)),
        Case("a narrow field of view (20 degrees)", (1, 0, 4, 2, 20.0, *FRAME)),
    ),
    points=_pixels, points_name="more pixels", mistakes=RAY_MISTAKES, tolerance=1e-9,
    idea="map the pixel's centre to [-1, 1] across the image, scale by the half-angle of the view, and go from "
         "forward by that much along right and up; the result must be a unit vector.",
    show=lambda a: f"pixel ({a[0]}, {a[1]}) of {a[2]} x {a[3]}, fov {a[4]:g}",
)

# --- march ------------------------------------------------------------------------------

SPHERE = Sphere(center=(0.2, -0.1, 0.3), radius=0.9)
_sphere = point_sdf(compile_distance(SPHERE))
_sphere.__grader_name__ = "the sphere's sdf"


def march(sdf, origin, direction, max_steps, epsilon, max_distance):
    """marching.march as (t, hit): the project's own loop."""
    t, _, status = marching.march(lambda x, y, z: sdf((x, y, z)), origin, direction, max_steps, epsilon,
                                  max_distance)
    return t, status == marching.HIT


def observe_march(function, args):
    sdf, rest = args[0], args[1:]
    calls = 0

    def counted(*p):
        nonlocal calls
        calls += 1
        return sdf(*p)

    counted.__grader_name__ = getattr(sdf, "__grader_name__", "sdf")
    value = function(point_sdf(counted), *rest)
    if not isinstance(value, tuple | list) or len(value) != 2:
        raise WrongReturn(f"march returned {describe(value)}; expected two values: (t, hit)")
    t, hit = value
    if not isinstance(hit, bool | int):
        raise WrongReturn(f"march's hit is {describe(hit)}; expected True or False")
    return value, (number(t, "march's t"), bool(hit), calls)


def say_march(returned, compared) -> str:
    t, hit, calls = compared
    calls = int(calls)
    return f"({fmt(t)}, {hit}) after {calls} SDF call{'s' if calls != 1 else ''}"


def _loop(steps=lambda n: n, step=1.0, hit=lambda d, eps: d < eps, miss_t=lambda t, far: t, far_test=True,
          out_of_steps_hit=False, calls_per_step=1, out_of_steps_t=lambda t, far: t):
    def loop(sdf, origin, direction, max_steps, epsilon, max_distance):
        t = 0.0
        for _ in range(steps(max_steps)):
            p = add(origin, scale(direction, t))
            d = sdf(p)
            if hit(d, epsilon):
                return t, True
            for _ in range(calls_per_step - 1):
                d = sdf(p)
            t += step * d
            if far_test and t >= max_distance:
                return miss_t(t, max_distance), False
        return out_of_steps_t(t, max_distance), out_of_steps_hit

    return loop


MISS = "a miss is drawn in the background colour, with Z = +inf, whatever t the march returns"
"""Why the t of a miss cannot show in a picture."""

MARCH_MISTAKES = (
    Mistake("range(max_steps - 1)", _loop(steps=lambda n: n - 1),
            "your loop stops one step early: range(max_steps - 1) calls the SDF max_steps - 1 times; "
            "range(max_steps) gives the ray its whole budget."),
    Mistake("miss returns max_distance", _loop(miss_t=lambda t, far: far),
            "on a miss your march returns max_distance; return the t the ray actually reached (the seed's "
            "`return end` throws away how far it went, which the depth and steps images need).",
            invisible=MISS),
    Mistake("the seed's return end", _loop(miss_t=lambda t, far: far, out_of_steps_t=lambda t, far: far),
            "your march returns max_distance both on a miss and when the steps run out, as the seed's slide "
            "does (`return end`): return the t the ray reached, which the depth and steps images need, and "
            "which tells how far a ray that ran out of steps got.", invisible=MISS),
    Mistake("miss returns 0", _loop(miss_t=lambda t, far: 0.0),
            "on a miss your march returns t = 0; return the t the ray reached when it passed max_distance.",
            invisible=MISS),
    Mistake("no max_distance test", _loop(far_test=False),
            "your ray never gives up at max_distance: after t = t + d, stop with a miss once t >= max_distance, "
            "instead of marching on until the steps run out."),
    Mistake("out of steps is a hit", _loop(out_of_steps_hit=True),
            "when the steps run out you report a hit, but the ray never got within epsilon of a surface: "
            "running out of steps is (t, False)."),
    Mistake("hit test turned round", _loop(hit=lambda d, eps: d > eps),
            "the hit test is turned round: the ray has hit when the distance is small, d < epsilon."),
    Mistake("abs(d) < epsilon", _loop(hit=lambda d, eps: abs(d) < eps),
            "a ray that starts inside the surface (d < 0) must count as a hit: test d < epsilon, not "
            "abs(d) < epsilon, or it steps backwards.",
            invisible="only a ray that starts inside a surface has d < 0, and no camera of the check does"),
    Mistake("overstepping", _loop(step=2.0),
            "your ray steps further than d: only the sphere of radius d around the point is known to be empty, "
            "so a longer step can jump through a surface."),
    Mistake("two SDF calls a step", _loop(calls_per_step=2),
            "your loop calls the SDF twice at each step: call it once, keep the value in d, and use d for both "
            "the test and the step (the steps image counts every call)."),
)


def _rays():  # from the eye toward the sphere, some hitting, some missing
    for d in units(300):
        direction = normalize(tuple(0.3 * d[k] + (0.0, 0.0, -1.0)[k] for k in range(3)))
        yield (_sphere, (0.0, 0.0, 5.0), direction, 256, 1e-4, 100.0)


EYE = (0.0, 0.0, 5.0)
AT_SPHERE = normalize(sub(SPHERE.center, EYE))
GRAZING = normalize(add(AT_SPHERE, (0.178, 0.0, 0.0)))
assert dot(GRAZING, AT_SPHERE) > 0.9

MARCH = Exercise(
    name="march", signature="march(sdf, origin, direction, max_steps, epsilon, max_distance)",
    topic="the sphere-tracing loop",
    reference=march,
    cases=(
        Case("a ray straight at the sphere hits it", (_sphere, EYE, AT_SPHERE, 64, 1e-4, 100.0)),
        Case("a ray that misses returns the t where it passed max_distance",
             (_sphere, EYE, (0.0, 1.0, 0.0), 64, 1e-4, 20.0)),
        Case("the step budget runs out: (t, False) after exactly max_steps evaluations",
             (_sphere, EYE, GRAZING, 6, 1e-4, 100.0)),
        Case("the ray starts inside the sphere: a hit at t = 0", (_sphere, SPHERE.center, (1.0, 0.0, 0.0), 64,
                                                                   1e-4, 100.0)),
        Case("the sphere lies beyond max_distance: a miss", (_sphere, EYE, AT_SPHERE, 64, 1e-4, 3.0)),
    ),
    points=_rays, points_name="random rays from the eye", mistakes=MARCH_MISTAKES, tolerance=1e-7,
    observe=observe_march, say=say_march, sdf_calls=lambda compared: int(compared[2]),
    idea="at each step, evaluate the distance once where the ray is; a small distance is a hit; otherwise step "
         "by exactly that distance; a ray that has gone far enough, or used up its steps, is a miss.",
    show=lambda a: f"the ray from {fmt(a[1])} along {fmt(a[2])}",
)

EXERCISES = [CAMERA_FRAME, PIXEL_RAY, MARCH]
