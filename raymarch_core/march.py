"""Lesson 1, part 2: sphere tracing, the seed's loop.

An SDF promises that no surface is nearer than f(p).  So from the eye we step
along the ray by exactly that much, again and again:

    t = 0
    repeat max_steps times:
        d = f(eye + t * direction)
        if d < epsilon:        hit: the surface is at t
        t = t + d
        if t >= max_distance:  miss: gone too far
    out of steps: treated as a miss

``march_relaxed`` goes further than the lesson: over-relaxed steps
(``render.relaxation`` = omega > 1), and a relative epsilon (``relative_epsilon``:
epsilon * t, since far surfaces cover less of a pixel and need less precision).
``march_enhanced`` (``render.enhanced_step``) chooses each step from the last two samples.
"""

from __future__ import annotations

from collections.abc import Callable
from math import inf

from .nodes import SDF

HIT, MISS, OUT_OF_STEPS = 0, 1, 2


def march(
    sdf: SDF,
    origin: tuple[float, float, float],
    direction: tuple[float, float, float],
    max_steps: int,
    epsilon: float,
    max_distance: float,
) -> tuple[float, int, int]:
    """March one ray.  Returns (t, steps taken, HIT | MISS | OUT_OF_STEPS)."""
    ox, oy, oz = origin
    dx, dy, dz = direction
    t = 0.0
    for step in range(1, max_steps + 1):
        d = sdf(ox + t * dx, oy + t * dy, oz + t * dz)
        if d < epsilon:
            return t, step, HIT
        t += d
        if t >= max_distance:
            return t, step, MISS
    return t, max_steps, OUT_OF_STEPS


def march_relaxed(
    sdf: SDF,
    origin: tuple[float, float, float],
    direction: tuple[float, float, float],
    max_steps: int,
    epsilon: float,
    max_distance: float,
    relative: bool = False,
    t_before: float = 0.0,
    omega: float = 1.6,
    t_far: float = inf,
) -> tuple[float, int, int]:
    """Over-relaxed sphere tracing (Keinert et al. 2014, "Enhanced Sphere Tracing"), with an
    optional relative epsilon; with omega = 1 and ``relative`` False it is ``march``.

    ``t_before`` is the path length before this ray's origin (for a mirror bounce), so that a
    relative epsilon, epsilon * (t_before + t), keeps growing along the whole path.

    Step omega * d instead of d (1 <= omega < 2): longer steps along a flat-ish
    surface.  That is safe only while the unbounding spheres of two successive
    points overlap: d_prev + d >= step.  When they do not, the step may have jumped
    over a surface; go back to the previous point, take the plain step d_prev from
    there, and march plainly (omega = 1) from then on.  Every evaluation counts as
    a step; a point is tested for a hit only once its sphere passed the overlap test.
    """
    return _march_overlapping(sdf, origin, direction, max_steps, epsilon, max_distance, relative, t_before,
                              omega > 1.0, lambda d, d_prev, step: omega * d, t_far)


ENHANCED_SAFETY = 0.9
"""The share of the planar model's step that march_enhanced takes."""


def march_enhanced(
    sdf: SDF,
    origin: tuple[float, float, float],
    direction: tuple[float, float, float],
    max_steps: int,
    epsilon: float,
    max_distance: float,
    relative: bool = False,
    t_before: float = 0.0,
    t_far: float = inf,
) -> tuple[float, int, int]:
    """Sphere tracing with an enhanced step, after Bálint & Valasek 2018 ("Accelerating
    Sphere Tracing"): model the surface ahead as the plane the last two samples suggest,
    where the distance falls by ``slope`` per unit of t (slope = (d_prev - d) / step,
    clamped to [0, 1]), and take the longest step whose next unbounding sphere would still
    overlap this one: d + (d - slope * s) >= s, so s = 2 d / (1 + slope), times
    ENHANCED_SAFETY, and never less than d.  Head-on (slope 1) that is the plain step d;
    along a parallel surface (slope 0), 1.8 d.  As in march_relaxed, a step whose spheres
    do not overlap is taken back, and the rest of the march is plain; every evaluation
    counts as a step."""

    def planar(d: float, d_prev: float, step: float) -> float:
        if step == 0.0:  # the first step: no slope yet
            return d
        slope = (d_prev - d) / step
        slope = 0.0 if slope < 0.0 else (1.0 if slope > 1.0 else slope)
        longer = ENHANCED_SAFETY * 2.0 * d / (1.0 + slope)
        return longer if longer > d else d

    return _march_overlapping(sdf, origin, direction, max_steps, epsilon, max_distance, relative, t_before,
                              True, planar, t_far)


def _march_overlapping(sdf: SDF, origin, direction, max_steps: int, epsilon: float, max_distance: float,
                       relative: bool, t_before: float, longer_steps: bool,
                       longer: Callable[[float, float, float], float], t_far: float = inf) -> tuple[float, int, int]:
    """The loop of march_relaxed and march_enhanced: step ``longer(d, d_prev, step)`` while
    successive unbounding spheres overlap (d_prev + d >= step); when they do not, go back to
    the previous point, take the plain step from there, and march plainly from then on.

    Past ``t_far`` the ray can only miss (escape.py): once a checked sample's sphere reaches
    it, the ray is a miss (with t_far >= max_distance this changes nothing: the step that
    follows reaches max_distance too)."""
    ox, oy, oz = origin
    dx, dy, dz = direction
    threshold = epsilon * t_before if relative else epsilon
    grow = epsilon if relative else 0.0
    t = 0.0
    step = 0.0
    d_prev = 0.0
    for evaluation in range(1, max_steps + 1):
        d = sdf(ox + t * dx, oy + t * dy, oz + t * dz)
        if longer_steps and d + d_prev < step:
            t += d_prev - step  # back to the previous point, plus the plain step
            step = d_prev
            longer_steps = False
            continue
        if d < threshold + grow * t:
            return t, evaluation, HIT
        if t + d >= t_far:
            return t + d, evaluation, MISS
        step = longer(d, d_prev, step) if longer_steps else d
        d_prev = d
        t += step
        if t >= max_distance:
            return t, evaluation, MISS
    return t, max_steps, OUT_OF_STEPS
