"""Lesson 5, a solution."""


def union(a, b):
    return min(a, b)


def intersection(a, b):
    return max(a, b)


def difference(a, b):
    return max(a, -b)
