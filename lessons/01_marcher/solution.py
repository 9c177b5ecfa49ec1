"""Lesson 1, a solution."""


def march(sdf, origin, direction, max_steps, epsilon, max_distance):
    t = 0.0
    for _ in range(max_steps):
        p = tuple(origin[k] + t * direction[k] for k in range(3))
        d = sdf(p)
        if d < epsilon:
            return t, True
        t += d
        if t >= max_distance:
            return t, False
    return t, False
