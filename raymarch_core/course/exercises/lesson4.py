"""Lesson 4's exercises: the mirror direction and the bounce loop.

The bounce loop is graded in a scripted world: ``march`` and ``surface`` are stand-ins
that answer a fixed story (this ray hits a half mirror, its reflection hits a red wall,
the next one escapes), so that what is checked is the loop itself: the weights, the
background on escape, the number of bounces, the offset off the surface.
"""

from __future__ import annotations

from dataclasses import dataclass

from ... import reflect as mirrors
from ...vec import Vec3, add, dot, length, normalize, scale, sub
from ..grading import Case, Exercise, Mistake, fmt
from .invariances import negated
from .points import units

# --- reflect ----------------------------------------------------------------------------

UP = (0.0, 1.0, 0.0)

REFLECT_MISTAKES = (
    Mistake("no factor 2", lambda d, n: sub(d, scale(n, dot(d, n))),
            "d - (d . n) n only removes the part of d along the normal (it slides along the mirror); a mirror "
            "turns that part round, so take it away twice."),
    Mistake("plus instead of minus", lambda d, n: add(d, scale(n, 2.0 * dot(d, n))),
            "d + 2 (d . n) n goes on into the mirror: the part along the normal must change sign, "
            "d - 2 (d . n) n."),
    Mistake("the whole result negated", lambda d, n: scale(sub(d, scale(n, 2.0 * dot(d, n))), -1.0),
            "the whole direction is turned round, back toward where the ray came from: only the part along "
            "the normal changes sign."),
    Mistake("d and n swapped", lambda d, n: sub(n, scale(d, 2.0 * dot(d, n))),
            "d and n are swapped: it is the ray's direction d that is reflected, about the normal n."),
)

REFLECT = Exercise(
    invariances=(negated(1, "the normal n",
                 "The mirror is the same plane whichever side n points to: d - 2 (d . n) n has n in it "
                 "twice, so its sign cancels."),),
    name="reflect", signature="reflect(d, n)", topic="the mirror direction, d - 2 (d . n) n",
    reference=mirrors.reflect,
    cases=(
        Case("straight into the mirror, the ray comes straight back", ((0.0, -1.0, 0.0), UP)),
        Case("at 45 degrees onto a floor", (normalize((1.0, -1.0, 0.0)), UP)),
        Case("grazing the mirror (d . n = 0), the ray goes on unchanged", ((1.0, 0.0, 0.0), UP)),
        Case("d . n > 0: a ray leaving the surface", (normalize((1.0, 1.0, 0.0)), UP)),
        Case("a tilted mirror", (normalize((0.3, -0.8, 0.5)), normalize((0.2, 1.0, -0.4)))),
    ),
    points=lambda: zip(units(300, 4), units(300, 5), strict=True), points_name="random directions",
    mistakes=REFLECT_MISTAKES, tolerance=1e-12,
    idea="split d into its part along the normal and its part along the mirror; a mirror keeps the part along "
         "itself and turns the part along the normal round.",
    show=lambda a: f"d = {fmt(a[0])}, n = {fmt(a[1])}",
)

# --- follow_mirrors ---------------------------------------------------------------------


@dataclass(frozen=True)
class Story:
    """What the ray meets, in order: (local colour, reflectivity) of each surface; after the
    last one, the reflected ray escapes."""

    surfaces: tuple[tuple[Vec3, float], ...]
    max_bounces: int
    background: Vec3 = (0.1, 0.2, 0.3)

    def __str__(self) -> str:
        seen = ", then ".join(f"{fmt(c)} with reflectivity {rho:g}" for c, rho in self.surfaces)
        return f"surfaces {seen}; max_bounces = {self.max_bounces}"


DELTA = 1e-3


class World:
    """march and surface for one story.  Each surface is met at t = 1 with normal +y; a ray
    restarted within delta / 2 of the last surface, or heading into it, meets that surface
    again at t = 0 (as a real mirror would see itself)."""

    def __init__(self, story: Story):
        self.story = story
        self.k = 0
        self.p: Vec3 | None = None

    def march(self, origin: Vec3, direction: Vec3, path: float) -> tuple[float, bool]:
        if self.p is not None and (length(sub(origin, self.p)) < 0.5 * DELTA or dot(direction, UP) < 0.0):
            return 0.0, True
        if self.k + 1 < len(self.story.surfaces):
            self.k += 1
            return 1.0, True
        return 10.0, False

    def surface(self, p: Vec3, d: Vec3, path: float) -> tuple[Vec3, float, Vec3, float]:
        self.p = p
        colour, rho = self.story.surfaces[self.k]
        return colour, rho, UP, DELTA


def observe_bounces(function, args):
    story = args[0]
    world = World(story)
    value = function((0.0, 2.0, 0.0), normalize((0.5, -1.0, 0.0)), 1.0, world.march, world.surface,
                     story.max_bounces, story.background)
    return value, value


def follow_mirrors(origin, d, t, march, surface, max_bounces, background):
    return mirrors.follow_mirrors(origin, d, t, march, surface, max_bounces, background)


def _loop(bounces=lambda n: n + 1, keep_own=True, multiply=True, sky=True, weigh_sky=True, offset=True,
          last_local=True):
    def loop(origin, d, t, march, surface, max_bounces, background):
        colour = (0.0, 0.0, 0.0)
        w = 1.0
        path = 0.0
        for bounce in range(bounces(max_bounces)):
            p = add(origin, scale(d, t))
            path += t
            local, rho, n, delta = surface(p, d, path)
            if rho == 0.0 or bounce == max_bounces:
                return add(colour, scale(local, w)) if last_local else colour
            colour = add(colour, scale(local, w * (1.0 - rho) if keep_own else w))
            w = w * rho if multiply else rho
            origin = add(p, scale(n, delta)) if offset else p
            d = mirrors.reflect(d, n)
            t, hit = march(origin, d, path)
            if not hit:
                break
        if not sky:
            return colour
        return add(colour, scale(background, w if weigh_sky else 1.0))

    return loop


BOUNCE_MISTAKES = (
    Mistake("no background on escape", _loop(sky=False),
            "when a reflected ray leaves the scene it sees the background: add w times the background colour "
            "before returning."),
    Mistake("background not weighted", _loop(weigh_sky=False),
            "what a mirror shows of the sky is weighted like anything else it reflects: add w times the "
            "background, not the whole of it."),
    Mistake("own colour not weighted by 1 - reflectivity", _loop(keep_own=False),
            "a mirror of reflectivity rho keeps only (1 - rho) of its own colour: add w (1 - rho) local, and the "
            "rest is what it reflects."),
    Mistake("weights not multiplied", _loop(multiply=False),
            "the weights multiply along the path: after two half mirrors only 0.5 x 0.5 = 0.25 of the light "
            "remains, so w = w * rho."),
    Mistake("one bounce too few", _loop(bounces=lambda n: n),
            "your loop follows one bounce too few: the ray meets max_bounces + 1 surfaces (the first hit and one "
            "per bounce) and the last one shows its own colour."),
    Mistake("the last surface shows nothing", _loop(last_local=False),
            "when no bounce is left (or the surface is not a mirror), its own colour still counts: add w times "
            "the local colour before stopping."),
    Mistake("no offset", _loop(offset=False),
            "the reflected ray starts on the mirror and hits it again at once: start it at p + delta n, off "
            "the surface."),
)

RED, GREEN, BLUE, GREY = (0.9, 0.1, 0.1), (0.1, 0.9, 0.1), (0.1, 0.1, 0.9), (0.5, 0.5, 0.5)

FOLLOW_MIRRORS = Exercise(
    name="follow_mirrors", signature="follow_mirrors(origin, d, t, march, surface, max_bounces, background)",
    topic="the bounce loop, up to max_bounces, with the background on escape",
    reference=follow_mirrors,
    cases=(
        Case("a matte surface shows its own colour", (Story(((RED, 0.0),), 2),)),
        Case("a half mirror that sees the sky mixes its colour with the background", (Story(((RED, 0.5),), 2),)),
        Case("a perfect mirror that sees a matte wall shows the wall", (Story(((GREY, 1.0), (GREEN, 0.0)), 2),)),
        Case("two half mirrors: the weights multiply", (Story(((RED, 0.5), (GREEN, 0.5), (BLUE, 0.0)), 4),)),
        Case("mirrors facing each other stop after max_bounces", (Story(((RED, 0.8),) * 10, 3),)),
        Case("max_bounces = 0: the first surface's own colour only", (Story(((BLUE, 0.7), (GREEN, 0.0)), 0),)),
    ),
    points=lambda: (), points_name="", mistakes=BOUNCE_MISTAKES, tolerance=1e-12,
    observe=observe_bounces, uses=("reflect",),
    idea="carry a weight, the share of the light the mirrors so far pass on; each surface adds its own colour "
         "in its share and passes the rest on along the reflected ray, until a surface is not a mirror, no "
         "bounce is left, or the ray escapes to the background.",
    show=lambda a: str(a[0]),
)

EXERCISES = [REFLECT, FOLLOW_MIRRORS]
