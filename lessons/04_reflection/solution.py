"""Lesson 4, a solution."""


def reflect(d, n):
    k = 2.0 * (d[0] * n[0] + d[1] * n[1] + d[2] * n[2])
    return (d[0] - k * n[0], d[1] - k * n[1], d[2] - k * n[2])
