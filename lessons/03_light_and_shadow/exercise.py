"""Lesson 3 exercise: the normal, the diffuse and specular terms, and the shadows.

Grade them with:  raymarch lesson 3 --check
Points and vectors are tuples (x, y, z); sdf(p) takes a point.
"""

import math  # noqa: F401 - you will want math.sqrt


def estimate_normal(sdf, p, h):
    """The unit normal at p: the normalised central-difference gradient of sdf, step h;
    (0, 0, 0) where that gradient is zero (at the centre of a sphere, say)."""
    raise NotImplementedError


def lambert(n, l):
    """Lambert's diffuse term for the unit normal n and the unit vector l toward the light:
    max(n . l, 0)."""
    raise NotImplementedError


def blinn_phong(n, l, v, shininess):
    """Blinn-Phong's highlight: max(n . h, 0) ** shininess, h the unit half vector of l and v
    (v: the unit vector toward the eye); 0 when l + v = 0."""
    raise NotImplementedError


def hard_shadow(sdf, p, n, l, t_max, delta, max_steps):
    """1.0 if the light is seen from the surface point p (normal n), 0.0 if a surface is in the way.

    March from o = p + delta n along l, starting at t = delta and stopping at t_max (the light);
    a sample with sdf < delta / 4 is a surface.  Running out of max_steps counts as lit.
    """
    raise NotImplementedError


def soft_shadow(sdf, p, n, l, t_max, delta, max_steps, k):
    """The same march, keeping S = min(S, k * d / t) from S = 1; 0.0 at a surface."""
    raise NotImplementedError
