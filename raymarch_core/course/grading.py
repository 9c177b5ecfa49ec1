"""How an exercise is graded: named cases first, then random points, then a diagnosis.

An ``Exercise`` is one function the learner writes.  It carries

* the reference (the project's own function, or a thin adapter to its signature);
* a short list of named ``Case``s, each graded on its own line ("a point inside the box");
* random points, graded after the named cases, stopping at the first wrong one;
* the known beginner's ``Mistake``s: the reference with one mistake put in, and the
  sentence that names it.

When the learner's answer is wrong, it is run against every mistake on all the points
already tried; the first mistake that gives the learner's values everywhere is the
diagnosis.  When none does, the verdict says where the answer differs and gives a hint
that points to the idea, not the formula.

Every call of the learner's function goes through ``guard`` (time limit, sys.exit,
wrong kinds of return value), so whatever it does, each line is one sentence.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

from .guard import TookTooLong, WrongReturn, describe, grader_seconds, learner_line, number, time_limit


@dataclass(frozen=True)
class Case:
    """A fixed, named test point: ``args`` are the function's arguments."""

    name: str
    args: tuple


@dataclass(frozen=True)
class Mistake:
    """A beginner's wrong answer, written as one (``function`` has the exercise's signature),
    and the one sentence that names it in the learner's terms."""

    name: str
    function: Callable
    diagnosis: str
    invisible: str = ""
    """Why this mistake cannot change the check picture ("": it does, and a test shows it);
    the lesson's README lists it as caught by the cases, invisible in the picture."""
    variants: tuple[Callable, ...] = ()
    """The same mistake written another way (it gives other values, but deserves the same
    sentence): the learner's values matching any of them are this mistake."""


@dataclass(frozen=True)
class Invariance:
    """A property the idea requires of *every* answer, right or wrong: called at
    ``move(args)``, the function gives ``expect(value, args)``, where ``value`` is what it
    gave at ``args`` itself.  The grader tries it at the first named cases; when an answer
    is wrong and no known mistake matches, a broken invariance is its diagnosis."""

    done: str
    """What is done to the arguments, in the learner's words: "moving the point and the
    sphere together"."""
    move: Callable[[tuple], tuple]
    why: str
    """What the idea says, finishing the sentence that names the broken invariance."""
    expect: Callable[[object, tuple], object] = field(default=lambda value, args: value)


@dataclass(frozen=True)
class Exercise:
    name: str
    signature: str
    """How the learner's function is called, e.g. ``sdf_sphere(p, center, radius)``."""
    topic: str
    """What it computes, for the lists in the READMEs and the panel."""
    reference: Callable
    cases: tuple[Case, ...]
    points: Callable[[], Iterable[tuple]]
    """Random arguments, from a fixed seed, graded after the named cases."""
    points_name: str
    mistakes: tuple[Mistake, ...]
    idea: str
    """The hint when no known mistake matches: it points to the idea, not to the formula."""
    tolerance: float = 1e-9
    show: Callable[[tuple], str] = field(default=lambda args: ", ".join(fmt(a) for a in args))
    """The arguments as the learner reads them."""
    observe: Callable[[Callable, tuple], tuple] | None = None
    """(function, args) -> (what it returned, what is compared); None: (f(*args), f(*args)).
    The march counts its SDF calls here."""
    say: Callable[[object, object], str] | None = None
    """(returned, compared) -> the value as the verdict shows it; None: the returned value."""
    uses: tuple[str, ...] = ()
    """The learner's other functions this one calls (follow_mirrors calls reflect)."""
    sdf_calls: Callable[[object], int] | None = None
    """compared -> how many times the function called the SDF (the march counts them), for
    the note on a function far slower than the reference."""
    invariances: tuple[Invariance, ...] = ()
    """Symmetries the function must have (tried at every named case)."""

    def run(self, function: Callable, args: tuple) -> tuple[object, object]:
        if self.observe is not None:
            return self.observe(function, args)
        value = function(*args)
        return value, value

    def tell(self, returned, compared) -> str:
        return self.say(returned, compared) if self.say is not None else fmt(returned)


@dataclass
class Line:
    passed: bool
    text: str
    output: tuple[str, ...] = ()
    """What the learner's function printed at this line's calls (the first lines of it)."""
    more_output: int = 0


@dataclass
class Verdict:
    exercise: Exercise
    passed: bool
    summary: str
    lines: list[Line] = field(default_factory=list)
    diagnosis: str = ""
    hint: str = ""
    crashed: bool = False
    """It raised, hung, exited or returned the wrong kind of value, rather than a wrong number."""
    note: str = ""
    """Said beside the verdict, whatever it is: graded with the project's reflect, or slow."""


@dataclass
class Outcome:
    """One call of the learner's function, as recorded where it ran (the grader's child
    process, or this one): what it returned and what is compared, or the sentence that
    says what went wrong instead."""

    returned: object = None
    compared: object = None
    failure: str = ""
    """It raised, exited or returned the wrong kind of value: the sentence that says so."""
    not_written: bool = False
    output: tuple[str, ...] = ()
    """The first lines it printed (sandbox.SHOWN at most)."""
    more_output: int = 0
    """How many more lines it printed (-1: more, how many unknown, since it was stopped)."""
    seconds: float = 0.0


@dataclass(frozen=True)
class Call:
    """One call the grader makes: a named case, the first case again, a named case moved by
    an invariance, or a random point."""

    where: str
    """Where, as the verdict says it: the case's name, or the points' name and the arguments."""
    args: tuple
    kind: str = "case"
    """"case", "again" (case ``of`` repeated: is the answer the same?), "moved" (an invariance
    applied to case ``of``) or "point"."""
    of: int = 0
    invariance: Invariance | None = None

    @property
    def point(self) -> bool:
        return self.kind == "point"

    @property
    def graded(self) -> bool:
        """A call with a line of its own in the verdict (the others only feed the diagnosis)."""
        return self.kind in ("case", "point")


def calls(exercise: Exercise) -> Iterator[Call]:
    """The calls the grader makes of one function, in order: the named cases, the
    invariances at each of them, then the random points (``again_calls`` come last)."""
    for case in exercise.cases:
        yield Call(case.name, case.args)
    for k, case in enumerate(exercise.cases):
        for invariance in exercise.invariances:
            yield Call(f"{case.name}, {invariance.done}", invariance.move(case.args), "moved", k, invariance)
    for args in exercise.points():
        yield Call(f"{exercise.points_name} ({exercise.show(args)})", args, "point")


def again_calls(exercise: Exercise) -> Iterator[Call]:
    """The named cases once more, after every other call: a function that keeps something
    from one call to the next gives another value by then."""
    for k, case in enumerate(exercise.cases):
        yield Call(f"{case.name}, called again after the others", case.args, "again", k)


def collect(exercise: Exercise, learner: Callable, path: Path | None = None,
            watch: Callable[[int], None] | None = None) -> Iterator[Outcome]:
    """Call the learner's function at each of the grader's calls, recording what happened.
    Stops after a call that fails; the random points stop at the first one that disagrees
    with the reference (the rest would only repeat it), and the named cases are called
    again.  ``watch(k)`` is told before call k."""
    k = 0
    for part in (calls(exercise), again_calls(exercise)):
        for call in part:
            if watch is not None:
                watch(k)
            k += 1
            outcome = attempt(exercise, learner, call.args, path)
            yield outcome
            if outcome.failure or outcome.not_written:
                return
            if call.point and not agrees(exercise, outcome, call.args):
                break  # on to the named cases again


def attempt(exercise: Exercise, learner: Callable, args: tuple, path: Path | None) -> Outcome:
    started = time.perf_counter()
    try:
        returned, compared = exercise.run(learner, args)
        outcome = Outcome(returned, compared)
    except NotImplementedError:
        outcome = Outcome(not_written=True)
    except TookTooLong:
        raise
    except WrongReturn as err:
        outcome = Outcome(failure=str(err))
    except SystemExit as err:
        outcome = Outcome(failure=f"{exercise.name} called sys.exit({err.code!r}){learner_line(err, path)}: the "
                                  "grader stopped it; return a value instead")
    except Exception as err:  # the learner's code may raise anything
        text = message(err)
        outcome = Outcome(failure=f"{exercise.name} raised {type(err).__name__}{': ' + text if text else ''}"
                                  f"{learner_line(err, path)}")
    except KeyboardInterrupt:
        raise
    except BaseException as err:
        outcome = Outcome(failure=f"{exercise.name} raised {type(err).__name__}{learner_line(err, path)}, a "
                                  "BaseException: raise an Exception, or return a value")
    outcome.seconds = time.perf_counter() - started
    return outcome


def agrees(exercise: Exercise, outcome: Outcome, args: tuple) -> bool:
    expected = exercise.run(exercise.reference, args)[1]
    try:
        return close(shaped(outcome.compared, expected, exercise.name), expected, exercise.tolerance)
    except WrongReturn:
        return False


def grade(exercise: Exercise, learner: Callable, path: Path | None = None) -> Verdict:
    """Grade the learner's function in this process (the command grades in a child process,
    sandbox.py, with the same ``collect`` there and ``judge`` here)."""
    outcomes: list[Outcome] = []
    ended = ""
    try:
        with time_limit(grader_seconds()):
            outcomes.extend(collect(exercise, learner, path))
    except TookTooLong:
        ended = too_long(exercise.name)
    return judge(exercise, outcomes, ended)


def too_long(name: str) -> str:
    return (f"{name} did not return within {grader_seconds():g} s (an endless loop? the grader stopped it; "
            "RAYMARCH_GRADER_SECONDS sets the limit)")


def judge(exercise: Exercise, outcomes: list[Outcome], ended: str = "") -> Verdict:
    """The verdict on the recorded outcomes: every named case on its own line, then the
    random points.  The comparison with the reference happens here, never where the
    learner's code ran.  ``ended`` says why the outcomes stop short (the time limit, or the
    process that died), or is "" when they are complete."""
    name = exercise.name
    lines: list[Line] = []
    tried: list[tuple[tuple, object]] = []
    first_wrong: tuple[str, object, object, object] | None = None
    points, point_wrong = 0, False
    quiet: list[Outcome] = []
    """The points that passed: their output goes under the points' line."""
    checked: list[tuple[Call, object, object]] = []
    own: dict[int, object] = {}
    """What the learner's function gave at each named case, by its index."""
    probed: list[tuple[Call, object, object]] = []
    """(an "again" or "moved" call, what it gave there, what its own value at the case implies)."""
    reference_seconds = 0.0
    most_calls: tuple[float, str, int, int] | None = None
    """(ratio, where, the learner's SDF calls, the reference's) where the ratio is largest."""
    used = 0
    for k, call in enumerate(calls(exercise)):
        used = k + 1
        if k >= len(outcomes):
            reason = ended or "the grader's process stopped before it (its output ends here)"
            lines.append(Line(False, f"{call.where}: {reason}"))
            return Verdict(exercise, False, "FAILED", lines, crashed=True)
        outcome = outcomes[k]
        if outcome.not_written:
            return Verdict(exercise, False, "not written yet (it raises NotImplementedError)")
        if not call.graded:
            if outcome.failure:
                lines.append(printed(Line(False, f"{call.where}: {outcome.failure}"), [outcome]))
                return Verdict(exercise, False, "FAILED", lines, crashed=True)
            probed.append((call, outcome.compared, own.get(call.of)))
            continue
        started = time.perf_counter()
        expected_returned, expected = exercise.run(exercise.reference, call.args)
        reference_seconds += time.perf_counter() - started
        try:
            compared = shaped(outcome.compared, expected, name) if not outcome.failure else None
        except WrongReturn as err:
            outcome.failure = str(err)
        if outcome.failure:
            lines.append(printed(Line(False, f"{call.where}: {outcome.failure}"), [*quiet, outcome]))
            return Verdict(exercise, False, "FAILED", lines, crashed=True)
        tried.append((call.args, compared))
        checked.append((call, compared, expected))
        if call.kind == "case":
            own[len(own)] = compared
        if exercise.sdf_calls is not None:
            mine, theirs = exercise.sdf_calls(compared), exercise.sdf_calls(expected)
            ratio = mine / max(theirs, 1)
            if most_calls is None or ratio > most_calls[0]:
                most_calls = (ratio, call.where, mine, theirs)
        right = close(compared, expected, exercise.tolerance)
        if right and not call.point:
            lines.append(printed(Line(True, call.where), [outcome]))
        elif not right:
            shown = exercise.points_name + ", at " + exercise.show(call.args) if call.point else call.where
            said = yours_and_reference(exercise, outcome.returned, compared, expected_returned, expected)
            lines.append(printed(Line(False, f"{shown}: {said}"), [*quiet, outcome]))
            first_wrong = first_wrong or (call.where, outcome.returned, compared, expected)
            if call.point:
                point_wrong = True
                break
        if call.point:
            points += 1
            quiet.append(outcome)
    if exercise.points_name and not point_wrong:
        lines.append(printed(Line(True, f"{points} {exercise.points_name}"), quiet))
    for call, outcome in zip(again_calls(exercise), outcomes[used:], strict=False):
        if outcome.failure:
            lines.append(printed(Line(False, f"{call.where}: {outcome.failure}"), [outcome]))
            return Verdict(exercise, False, "FAILED", lines, crashed=True)
        probed.append((call, outcome.compared, own.get(call.of)))
    graded = [o for call, o in zip(calls(exercise), outcomes, strict=False) if call.graded]
    note = slow(name, sum(o.seconds for o in graded), reference_seconds, most_calls)
    if first_wrong is None:
        return Verdict(exercise, True, "ok", lines, note=note)
    case_name, returned, compared, expected = first_wrong
    kept = kept_state(exercise, probed)
    if kept:
        return Verdict(exercise, False, "FAILED", lines, diagnosis=kept, hint=exercise.idea, note=note)
    mistake = diagnose(exercise, tried)
    if mistake is not None:
        return Verdict(exercise, False, "FAILED", lines, diagnosis=mistake.diagnosis, note=note)
    found = by_property(exercise, checked) or broken_invariance(exercise, probed)
    if found:
        return Verdict(exercise, False, "FAILED", lines, diagnosis=found, hint=exercise.idea, note=note)
    return Verdict(exercise, False, "FAILED", lines,
                   diagnosis=unknown_mistake(exercise, case_name, returned, compared, expected),
                   hint=exercise.idea, note=note)


# --- diagnosis by property ---------------------------------------------------------------
# When no known mistake gives the learner's values, the values may still show what the idea
# requires and the answer lacks: each rule below looks at every call tried, and names the
# first property that fails, in the learner's terms.


def _vectors(value) -> list[tuple[float, ...]]:
    """The 3-vectors in a value: itself, or its items that are 3-vectors."""
    def is_vector(v):
        return isinstance(v, tuple | list) and len(v) == 3 and all(isinstance(c, int | float) for c in v)

    if is_vector(value):
        return [tuple(value)]
    if isinstance(value, tuple | list):
        return [tuple(v) for v in value if is_vector(v)]
    return []


def _numbers(value) -> list[float]:
    if isinstance(value, bool):
        return []
    if isinstance(value, int | float):
        return [float(value)]
    if isinstance(value, tuple | list):
        return [x for v in value for x in _numbers(v)]
    return []


def by_property(exercise: Exercise, checked: list[tuple[Call, object, object]]) -> str:
    """The first property of the idea that the learner's values break, said in one sentence;
    "" when none of these rules applies."""
    name = exercise.name
    for rule in (_not_unit, _not_finite, _not_a_frame, _turned_round, _one_side, _scaled, _sdf_calls):
        said = rule(name, exercise, checked)
        if said:
            return said
    return ""


def _not_unit(name, exercise, checked) -> str:
    for call, got, want in checked:
        wanted, gave = _vectors(want), _vectors(got)
        if len(wanted) != len(gave):
            continue
        for k, (w, g) in enumerate(zip(wanted, gave, strict=True)):
            if abs(math.hypot(*w) - 1.0) < 1e-9 and abs(math.hypot(*g) - 1.0) > 1e-6:
                which = f"the {('first', 'second', 'third')[k]} vector it returns" if len(wanted) > 1 and k < 3 \
                    else "the vector it returns"
                return (f"at \"{call.where}\" {which} has length {math.hypot(*g):.6g}, where a unit vector is due "
                        f"(length 1): divide it by its length.")
    return ""


def _not_finite(name, exercise, checked) -> str:
    for call, got, want in checked:
        gave, wanted = _numbers(got), _numbers(want)
        if len(gave) == len(wanted):
            for g, w in zip(gave, wanted, strict=True):
                if math.isfinite(w) and abs(w) < 1e300 and (not math.isfinite(g) or abs(g) > 1e300):
                    return (f"at \"{call.where}\" {name} gave {fmt(g)} where a finite value is due: a division "
                            "by something that is 0 there, or a loop that never stopped growing?")
    return ""


def _not_a_frame(name, exercise, checked) -> str:
    """Three unit vectors the reference returns as a right-handed orthonormal frame."""
    axes = ("first", "second", "third")
    for call, got, want in checked:
        wanted, gave = _vectors(want), _vectors(got)
        if len(wanted) != 3 or len(gave) != 3 or not _orthonormal(wanted):
            continue
        for a, b in ((0, 1), (0, 2), (1, 2)):
            cosine = dot3(gave[a], gave[b]) / max(math.hypot(*gave[a]) * math.hypot(*gave[b]), 1e-300)
            if abs(cosine) > 1e-6:
                return (f"at \"{call.where}\" the {axes[a]} and {axes[b]} vectors {name} returns are not "
                        f"perpendicular: they are {math.degrees(math.acos(max(-1.0, min(1.0, cosine)))):.4g} "
                        "degrees apart, where a camera's frame has right angles (build each vector from a "
                        "cross product of two others).")
        if _handedness(gave) * _handedness(wanted) < 0:
            return (f"at \"{call.where}\" the frame {name} returns is mirrored: its three vectors are "
                    "perpendicular, but one of them points the wrong way (a cross product with its two "
                    "factors swapped?), so the picture comes out left to right or upside down.")
    return ""


def dot3(a, b) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _orthonormal(vectors) -> bool:
    return (all(abs(math.hypot(*v) - 1.0) < 1e-9 for v in vectors)
            and all(abs(dot3(vectors[a], vectors[b])) < 1e-9 for a, b in ((0, 1), (0, 2), (1, 2))))


def _handedness(v) -> float:
    """The sign of the triple product v0 . (v1 x v2)."""
    (a, b, c), (d, e, f), (g, h, i) = v
    return math.copysign(1.0, a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g))


def _one_side(name, exercise, checked) -> str:
    """Right at some numbers, and exactly the reference's negated at the others: a sign
    that is wrong on one side only (an abs() missing, or one too many).  The side is named:
    the values due to be negative (or positive), or one coordinate of the point."""
    right, flipped, numbers = [], [], []
    for call, got, want in checked:
        gave, wanted = _numbers(got), _numbers(want)
        if len(gave) != len(wanted):
            return ""
        here = False
        for g, w in zip(gave, wanted, strict=True):
            same = abs(g - w) <= 1e-9 * max(1.0, abs(w))
            negated = abs(g + w) <= 1e-9 * max(1.0, abs(w)) and abs(w) > 1e-6
            if not (same or negated):
                return ""
            numbers.append((w, negated and not same))
            here = here or (negated and not same)
        (flipped if here else right).append(call)
    if not right or not flipped:
        return ""
    wrong = [w for w, bad in numbers if bad]
    if all(w < 0 for w in wrong) and len(wrong) == sum(1 for w, _ in numbers if w < -1e-6):
        return (f"every value {name} gives that should be negative comes out positive, and every other one is "
                "right: an abs() too many, or a square root of a square, takes the sign away where it matters "
                "(a distance is negative inside, a normal's component where it points the negative way).")
    if all(w > 0 for w in wrong) and len(wrong) == sum(1 for w, _ in numbers if w > 1e-6):
        return (f"every value {name} gives that should be positive comes out negative, and every other one is "
                "right: a sign turned round on one side only (a min where a max is due, or an abs() missing?).")
    where = _side(right, flipped) or f"at \"{flipped[0].where}\" and {len(flipped) - 1} more of the calls"
    return (f"{name} gives the reference's value with its sign turned round {where}, and the right value "
            "elsewhere: a sign that is wrong on one side only (an abs() missing, or one too many?).")


def _side(right: list[Call], flipped: list[Call]) -> str:
    """ "where x < 0" when the point's x coordinate (the first 3-vector argument, or the
    first number) is negative at every flipped call and not at the right ones, or the
    other way round."""
    def first(call):
        for value in call.args:
            if isinstance(value, int | float) and not isinstance(value, bool):
                return (float(value),), ("the first argument",)
            if isinstance(value, tuple | list) and len(value) == 3 and all(isinstance(c, int | float) for c in value):
                return tuple(float(c) for c in value), ("x", "y", "z")
        return None, ()

    values, names = first(flipped[0])
    if values is None:
        return ""
    for k, axis in enumerate(names):
        try:
            bad = [first(c)[0][k] for c in flipped]
            good = [first(c)[0][k] for c in right]
        except (TypeError, IndexError):
            return ""
        if all(v < 0 for v in bad) and all(v >= 0 for v in good):
            return f"where {axis} < 0"
        if all(v > 0 for v in bad) and all(v <= 0 for v in good):
            return f"where {axis} > 0"
    return ""


def kept_state(exercise: Exercise, probed) -> str:
    """A case, called a second time, gave another value: the function keeps something
    between calls."""
    for call, got, first in probed:
        if call.kind != "again" or first is None:
            continue
        try:
            again = shaped(got, first, exercise.name)
        except WrongReturn:
            again = got
        if not close(again, first, max(exercise.tolerance, 1e-12)):
            return (f"called twice with the same arguments (\"{exercise.cases[call.of].name}\"), {exercise.name} "
                    f"gave {fmt(first)} and then {fmt(again)}: it keeps something from one call to the next (a "
                    "global variable, or a list given as a default argument), where each call must start afresh.")
    return ""


def broken_invariance(exercise: Exercise, probed) -> str:
    """The first invariance the learner's values break, said in one sentence."""
    for call, got, own in probed:
        if call.kind != "moved" or own is None or call.invariance is None:
            continue
        case = exercise.cases[call.of]
        due = call.invariance.expect(own, case.args)
        try:
            there = shaped(got, due, exercise.name)
        except WrongReturn:
            continue
        if not close(there, due, max(exercise.tolerance, 1e-9)):
            return (f"at \"{case.name}\" {exercise.name} gave {fmt(own)}; {call.invariance.done}, it gives "
                    f"{fmt(there)}, where {fmt(due)} follows from the first. {call.invariance.why}")
    return ""


def _pairs(checked):
    out = []
    for _, got, want in checked:
        gave, wanted = _numbers(got), _numbers(want)
        if len(gave) == len(wanted):
            out += list(zip(gave, wanted, strict=True))
    return out


def _turned_round(name, exercise, checked) -> str:
    pairs = [(g, w) for g, w in _pairs(checked) if abs(w) > 1e-6]
    if len(pairs) >= 3 and all(abs(g + w) <= 1e-6 * max(1.0, abs(w)) for g, w in pairs):
        return (f"every value {name} gives has the sign turned round: it is the reference's, negated "
                "(inside and outside, or a direction, the wrong way round).")
    return ""


def _scaled(name, exercise, checked) -> str:
    pairs = [(g, w) for g, w in _pairs(checked) if abs(w) > 1e-6]
    if len(pairs) < 3:
        return ""
    ratio = pairs[0][0] / pairs[0][1]
    if abs(ratio - 1.0) > 1e-6 and abs(ratio) > 1e-9 and all(abs(g - ratio * w) <= 1e-6 * max(1.0, abs(w))
                                                              for g, w in pairs):
        return (f"every value {name} gives is {ratio:.6g} times the reference's: a factor too many or too few "
                "(a square, a half, a division by the wrong length?).")
    return ""


def _sdf_calls(name, exercise, checked) -> str:
    if exercise.sdf_calls is None:
        return ""
    gaps = set()
    for _, got, want in checked:
        mine, theirs = exercise.sdf_calls(got), exercise.sdf_calls(want)
        gaps.add((mine - theirs, mine / max(theirs, 1)))
    differences = {d for d, _ in gaps}
    ratios = {round(r, 6) for _, r in gaps}
    if differences == {1}:
        return (f"{name} calls the SDF once more than the reference at every case: one evaluation too many "
                "(before the loop, or after it).")
    if differences == {-1}:
        return (f"{name} calls the SDF once less than the reference at every case: the first point (t = 0) is "
                "never tested, or the loop is one step short.")
    ratio = next(iter(ratios))
    if len(ratios) == 1 and ratio not in (0.0, 1.0) and ratio == int(ratio):
        return (f"{name} calls the SDF {int(ratio)} times for every call of the reference's: call it once a step "
                "and keep the value.")
    if gaps and all(r >= SLOW_CALLS for _, r in gaps):
        return (f"{name} calls the SDF far more often than the reference: a step shorter than the distance (a "
                "fixed step?) wastes calls and changes where it stops.")
    return ""


SLOW_CALLS = 10.0
"""A function that calls the SDF this many times as often as the reference, at some case, is slow."""
SLOW_SECONDS = 1.0
"""... or whose calls take this long in all, where the reference's take a tenth of it."""


def slow(name: str, seconds: float, reference_seconds: float, most_calls) -> str:
    """A note (never a failure by itself) on a function far slower than the reference."""
    if most_calls is not None and most_calls[0] >= SLOW_CALLS:
        _, where, mine, theirs = most_calls
        return (f"your {name} is slow: at \"{where}\" it called the SDF {mine} times, where the reference "
                f"calls it {theirs} times (a fixed small step, or the SDF called again for the same point?).")
    if seconds > SLOW_SECONDS and seconds > 10.0 * reference_seconds:
        return (f"your {name} is slow: its calls took {seconds:.1f} s in all, the reference's "
                f"{reference_seconds:.2f} s.")
    return ""


def unknown_mistake(exercise: Exercise, case_name: str, returned, compared, expected) -> str:
    wanted = exercise.tell(None, expected) if exercise.say else fmt(expected)
    gave = exercise.tell(returned, compared)
    gap = largest_difference(compared, expected) if wanted == gave else 0.0
    return (f"This is not a mistake the grader knows: at \"{case_name}\" it expected {wanted}, and "
            f"{exercise.name} gave {gave}" + (f", {gap:.3g} away" if gap else "") + ".")


def yours_and_reference(exercise: Exercise, returned, compared, expected_returned, expected) -> str:
    """"yours gave X, the reference Y"; where X and Y read the same at the digits shown, how
    far apart they are, since the grader's tolerance is finer than those digits."""
    yours, reference = exercise.tell(returned, compared), exercise.tell(expected_returned, expected)
    text = f"yours gave {yours}, the reference {reference}"
    if yours == reference:
        gap = largest_difference(compared, expected)
        text += f" (they differ by {gap:.3g}, below the digits shown)" if gap else " (they differ in kind)"
    return text


def largest_difference(a, b) -> float:
    """The largest |a - b| over the numbers of two values of the same shape (0 if none differ)."""
    if isinstance(a, tuple | list) and isinstance(b, tuple | list):
        return max((largest_difference(x, y) for x, y in zip(a, b, strict=False)), default=0.0)
    try:
        gap = abs(float(a) - float(b))
    except (TypeError, ValueError, OverflowError):
        return 0.0
    return gap if gap == gap else 0.0


def printed(line: Line, outcomes: list[Outcome], shown: int = 20) -> Line:
    """The line, with what the learner's function printed at those calls: the first
    ``shown`` lines in all, and how many more."""
    output = [text for o in outcomes for text in o.output]
    line.output = tuple(output[:shown])
    line.more_output = len(output) - len(line.output) + sum(o.more_output for o in outcomes)
    if any(o.more_output < 0 for o in outcomes):
        line.more_output = -1  # it was stopped while printing: how much more is not known
    return line


def message(err: BaseException) -> str:
    """An exception's text, even when turning it into text fails."""
    try:
        return str(err)
    except Exception:  # a learner's exception class can break __str__
        return "(its message could not be turned into text)"


def diagnose(exercise: Exercise, tried: list[tuple[tuple, object]]) -> Mistake | None:
    """The first known mistake that gives the learner's values at every point tried."""
    for mistake in exercise.mistakes:
        for function in (mistake.function, *mistake.variants):
            try:
                if all(close(shaped(exercise.run(function, args)[1], value, mistake.name), value,
                             exercise.tolerance) for args, value in tried):
                    return mistake
            except (ArithmeticError, ValueError, WrongReturn):
                continue
    return None


def shaped(actual, expected, name: str):
    """The learner's value, checked to be of the reference's kind (WrongReturn if not)."""
    if isinstance(expected, bool):
        if not isinstance(actual, bool | int):
            raise WrongReturn(f"{name} returned {describe(actual)}; expected True or False")
        return bool(actual)
    if isinstance(expected, tuple):
        if not isinstance(actual, tuple | list) or len(actual) != len(expected):
            raise WrongReturn(f"{name} returned {describe(actual)}; expected {len(expected)} values, like "
                              f"{fmt(expected)}")
        return tuple(shaped(a, e, f"{name}'s item {k + 1}") for k, (a, e) in enumerate(zip(actual, expected,
                                                                                             strict=True)))
    return number(actual, name)


def close(a, b, tolerance: float) -> bool:
    if isinstance(a, tuple | list):
        return len(a) == len(b) and all(close(x, y, tolerance) for x, y in zip(a, b, strict=True))
    if isinstance(a, bool) or isinstance(b, bool):
        return a == b
    if math.isinf(b) or math.isinf(a):
        return a == b
    return abs(a - b) <= tolerance * max(1.0, abs(b))


def fmt(value) -> str:
    if isinstance(value, tuple | list):
        inner = ", ".join(fmt(v) for v in value)
        return f"({inner})" if isinstance(value, tuple) else f"[{inner}]"
    if isinstance(value, bool):
        return repr(value)
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, int):
        return describe(value) if abs(value) > 1e300 else repr(value)
    if callable(value):
        return getattr(value, "__grader_name__", "sdf")
    return describe(value)


def point_sdf(f: Callable) -> Callable:
    """An SDF for the learner's code that takes a point, sdf((x, y, z)), or its coordinates,
    sdf(x, y, z): both styles are in the lessons' texts."""

    def sdf(*args):
        p = args[0] if len(args) == 1 else args
        if len(p) != 3:
            raise TypeError(f"the sdf takes a point (x, y, z) or three numbers x, y, z, not {describe(p)}")
        return f(*p)

    sdf.__grader_name__ = getattr(f, "__grader_name__", "sdf")
    return sdf
