"""Every detail an exercise's docstring asks for is measured: each requirement it states has a
named case at which the answer that breaks it (a known mistake) gives another value than the
reference, or fails outright.  A requirement no case measures is a promise the grader does not
keep, so it must leave the docstring or get its case (grader issue #24)."""

from __future__ import annotations

import ast

import pytest
from conftest import ROOT

from raymarch_core.course.exercises import EXERCISES, exercise
from raymarch_core.course.grading import close, shaped
from raymarch_core.course.lessons import LESSONS
from raymarch_core.vec import normalize

# exercise: [(the words of its docstring, the mistake that breaks them, the case that shows it)]
REQUIREMENTS = {
    "camera_frame": [
        ("three unit vectors", "forward not normalised", "a camera on the +z axis looking at the origin"),
        ("forward points from the position to the target", "forward backwards",
         "a camera on the +z axis looking at the origin"),
        ("right = cross(forward, up)", "right = cross(up, forward)", "a camera on the +z axis looking at the origin"),
        ("normalised", "right not normalised", "a camera looking down at a slant (up is not perpendicular to forward)"),
        ("true_up = cross(right, forward)", "up used as it is",
         "a camera looking down at a slant (up is not perpendicular to forward)"),
    ],
    "pixel_ray": [
        ("the centre of pixel (i, j)", "no + 0.5", "the centre pixel of a 5 x 3 image looks straight along forward"),
        ("j rows from the top", "y not flipped", "the top-left pixel"),
        ("vertical field\nof view in degrees", "degrees given to tan", "the top-left pixel"),
        ("The unit direction", "not normalised", "the top-left pixel"),
    ],
    "march": [
        ("sdf < epsilon", "hit test turned round", "a ray straight at the sphere hits it"),
        ("when t reaches max_distance", "no max_distance test",
         "a ray that misses returns the t where it passed max_distance"),
        ("the max_steps evaluations run out", "range(max_steps - 1)",
         "the step budget runs out: (t, False) after exactly max_steps evaluations"),
        ("t is how far the ray got", "miss returns max_distance",
         "a ray that misses returns the t where it passed max_distance"),
    ],
    "sdf_sphere": [("|p - c| - r", "no square root", "a point on the surface is 0")],
    "sdf_box": [
        ("half-sizes b", "half of half_size", "a point inside the box"),
        ("centred at c", "centre ignored", "the centre of the box"),
        ("exact, also inside", "no inside term", "a point inside the box"),
    ],
    "sdf_plane": [
        ("p . n + d", "minus the offset", "at the origin, the distance is the offset"),
        ("unit normal n", "always the floor", "a tilted plane"),
    ],
    "sdf_torus": [
        ("The exact signed distance", "the seed's implicit torus", "the middle of the tube is -r2"),
        ("about the z axis", "the wrong axis", "a point on the axis, above the hole"),
        ("r1 = major_radius", "radii swapped", "the centre of the hole is r1 - r2"),
    ],
    "transformed": [
        ("s * sdf(", "distance not scaled back", "a scale of 2 only"),
        ("R^T", "R, not its transpose", "all three at once"),
        ("(p - t)", "p + t", "a translation only"),
        ("/ s)", "multiplied by s", "a scale of 2 only"),
    ],
    "estimate_normal": [
        ("The unit normal", "not normalised", "on the top face of a box, the normal is (0, 1, 0)"),
        ("central-difference", "forward differences", "on a sphere, the normal points away from its centre"),
        ("(0, 0, 0) where that gradient is zero", "normalised even where it is zero",
         "at the centre of a sphere the gradient is zero: (0, 0, 0), not a division by zero"),
    ],
    "lambert": [
        ("max(n . l, 0)", "abs", "the light behind the surface: 0"),
        ("toward the light", "l turned round", "the light straight above: 1"),
    ],
    "blinn_phong": [
        ("max(n . h, 0)", "no clamp", "the half vector facing away from the normal: 0"),
        ("** shininess", "no power", "a broad highlight (shininess 4)"),
        ("the unit half vector", "half vector not normalised", "the eye in the light's mirror direction: 1"),
        ("0 when l + v = 0", "normalised even when l + v = 0", "the eye exactly opposite the light (l + v = 0): 0"),
    ],
    "hard_shadow": [
        ("o = p + delta n", "no offset", "open sky: lit"),
        ("along l", "marched away from the light", "a light below the floor: the floor is in the way"),
        ("stopping at t_max", "no t_max", "a point light between p and the sphere: lit"),
        ("sdf < delta / 4 is a surface", "hit when d < 0", "the sphere between p and the light: in shadow"),
        ("Running out of max_steps counts as lit", "out of steps is a shadow",
         "the step budget runs out before the sphere: lit"),
    ],
    "soft_shadow": [
        ("min(S, k * d / t)", "the last value, not the smallest",
         "in the penumbra, beside the sphere: between 0 and 1"),
        ("k * d", "no k", "open sky: 1 (fully lit)"),
        ("/ t", "not divided by t", "open sky: 1 (fully lit)"),
        ("from S = 1", "S not started at 1", "open sky: 1 (fully lit)"),
        ("The same march", "no t_max", "a point light below the sphere: lit"),
    ],
    "reflect": [("reflected by a mirror of unit normal n", "no factor 2",
                 "straight into the mirror, the ray comes straight back")],
    "follow_mirrors": [
        ("w * local", "the last surface shows nothing", "a matte surface shows its own colour"),
        ("w (1 - rho) local", "own colour not weighted by 1 - reflectivity",
         "a half mirror that sees the sky mixes its colour with the background"),
        ("w = w * rho", "weights not multiplied", "two half mirrors: the weights multiply"),
        ("from p + delta n", "no offset", "a half mirror that sees the sky mixes its colour with the background"),
        ("max_bounces bounces", "one bounce too few", "mirrors facing each other stop after max_bounces"),
        ("sees w * background", "background not weighted",
         "a half mirror that sees the sky mixes its colour with the background"),
    ],
    "union": [("the union", "max", "outside both: the nearer surface")],
    "intersection": [("the intersection", "min", "outside both: the farther surface")],
    "difference": [("The first solid with the second carved out", "operands swapped",
                    "the carved solid fully inside: outside the result")],
    "smooth_union": [
        ("max(k - |a - b|, 0)", "h not clamped", "far apart (|a - b| > k): the plain union"),
        ("/ k", "h not divided by k", "equal distances: the deepest fillet, min - k / 4"),
        ("h^2 k / 4", "no quarter", "equal distances: the deepest fillet, min - k / 4"),
        ("min(a, b) -", "plus instead of minus", "equal distances: the deepest fillet, min - k / 4"),
    ],
    "sdf_capsule": [
        ("clamp(", "h not clamped", "past the end b: the distance to its round cap"),
        ("/ |b - a|^2", "divided by |b - a|", "beside the middle of the segment"),
        ("(p - a)", "projected p, not p - a", "beside the middle of the segment"),
        ("- radius", "radius not subtracted", "beside the middle of the segment"),
    ],
    "op_round": [("its surface pushed out by radius", "d + r", "outside the child: r nearer to the rounded surface")],
    "op_onion": [
        ("reaching thickness to either side", "half the thickness", "far outside the child"),
        ("A hollow shell", "no abs", "deep inside the child: outside the shell again"),
    ],
    "repeat_point": [
        ("its own cell of the grid of copies at k * period", "floor, not round",
         "in the cell around the origin: p itself"),
        ("period is 0 is not repeated", "moved by k, not k period", "an axis with period 0 is not repeated"),
        ("the most copies each\nside", "limit left out", "limited: past the last copy, the last copy's cell"),
    ],
    "twist_bound": [
        ("a = |k| rho", "no abs", "a twist the other way stretches as much"),
        ("(a + sqrt(a^2 + 4)) / 2", "not halved", "on the axis (rho = 0): no stretch, 1"),
    ],
    "ambient_occlusion": [
        ("i = 1 .. samples", "samples from i = 0", "on the floor at the foot of the box: darker"),
        ("sum 2^-i", "weights not halved", "three samples, each counting half the one before"),
        ("clamp(", "not clamped", "on the floor at the foot of the box: darker"),
        ("/ step", "not divided by step", "on the floor at the foot of the box: darker"),
        ("How open the surface", "1 - AO", "on the open floor, far from the box: 1"),
    ],
    "sub_pixels": [
        ("at the centre of its cell", "cell corners", "n = 1: one ray, through the pixel's centre"),
        ("offsets (du, dv) from the pixel's\ncentre", "not centred on the pixel",
         "n = 1: one ray, through the pixel's centre"),
        ("n * n offsets", "one row, not a grid", "n = 2: the centres of the pixel's four quarters"),
    ],
}


def _normalised_anyway(sdf, p, h):
    """estimate_normal without the zero rule: the gradient divided by its length, even 0."""
    g = tuple(sdf(tuple(p[i] + (h if i == k else 0.0) for i in range(3)))
              - sdf(tuple(p[i] - (h if i == k else 0.0) for i in range(3))) for k in range(3))
    return normalize(g)


def _half_vector_anyway(n, l, v, shininess):
    """blinn_phong without the l + v = 0 rule."""
    h = normalize(tuple(l[k] + v[k] for k in range(3)))
    return max(sum(n[k] * h[k] for k in range(3)), 0.0) ** shininess


MUTANTS = {("estimate_normal", "normalised even where it is zero"): _normalised_anyway,
           ("blinn_phong", "normalised even when l + v = 0"): _half_vector_anyway}
"""Answers that break a requirement no known mistake covers."""


def docstrings() -> dict[str, str]:
    out = {}
    for lesson in LESSONS:
        tree = ast.parse((lesson.path / "exercise.py").read_text())
        out.update({n.name: ast.get_docstring(n) or "" for n in tree.body if isinstance(n, ast.FunctionDef)})
    return out


def test_every_exercise_lists_its_requirements():
    assert set(REQUIREMENTS) == {ex.name for exercises in EXERCISES.values() for ex in exercises}


@pytest.mark.parametrize("name", REQUIREMENTS)
def test_each_requirement_of_the_docstring_has_a_case_that_measures_it(name):
    ex, text = exercise(name), docstrings()[name]
    cases = {case.name: case for case in ex.cases}
    mistakes = {m.name: m.function for m in ex.mistakes}
    for words, broken, where in REQUIREMENTS[name]:
        assert words in text, f"{name}'s docstring no longer says {words!r}: update REQUIREMENTS"
        assert where in cases, f"{name} has no case {where!r}"
        wrong = MUTANTS.get((name, broken)) or mistakes.get(broken)
        assert wrong is not None, f"{name} has no mistake {broken!r}"
        args = cases[where].args
        want = ex.run(ex.reference, args)[1]
        try:
            got = shaped(ex.run(wrong, args)[1], want, name)
        except (ArithmeticError, ValueError, TypeError):
            continue  # it fails outright at that case: measured
        assert not close(got, want, ex.tolerance), (
            f"{name}: {words!r} is not measured: {broken!r} gives the reference's value at {where!r}")


def test_the_exercise_files_are_the_ones_read():
    assert all((lesson.path / "exercise.py").is_file() for lesson in LESSONS) and ROOT.is_dir()
