"""Lesson 1 exercise: write the sphere-tracing loop.

Check it with:  raymarch lesson 1 --check
"""


def march(sdf, origin, direction, max_steps, epsilon, max_distance):
    """March from origin along the unit direction.  sdf(p) takes a point (x, y, z).

    Return (t, True) at a hit (sdf < epsilon at origin + t * direction), or
    (t, False) when t reaches max_distance or the steps run out.
    """
    raise NotImplementedError("write the loop of the seed's slide")
