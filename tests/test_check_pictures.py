"""Every known mistake shows in the lesson's check picture, by the panel's own rule (a pixel
more than 1/255 off, or a hit against a miss), except the few each lesson lists as caught by
the cases, invisible in the picture, and those do not show (so the list stays true).

The picture is drawn small (SIZE) to keep the suite fast; each mistake is put into a
learner's module as its exercise's function, and assembled as ``--check`` assembles a file."""

from __future__ import annotations

import types

import pytest

from raymarch_core.course.exercises import EXERCISES
from raymarch_core.course.lessons import LESSONS, check_picture, check_scenes
from raymarch_core.course.mine import assemble
from raymarch_core.course.panel import differing

SIZE = (64, 48)
HEADING = "Caught by the cases, invisible in the picture"


def pictures(number: int):
    scenes = check_scenes(LESSONS[number - 1], SIZE)
    return scenes, check_picture(scenes, SIZE)


@pytest.mark.parametrize("number", range(1, 7))
def test_every_known_mistake_changes_the_check_picture_but_the_listed_few(number):
    scenes, reference = pictures(number)
    hidden, unlisted_but_hidden, listed_but_seen = [], [], []
    for ex in EXERCISES[number]:
        for mistake in ex.mistakes:
            module = types.ModuleType("learner")
            setattr(module, ex.name, mistake.function)
            picture = check_picture(scenes, SIZE, lambda scene, m=module: assemble(m, scene, number).parts)
            over = int(differing(reference, picture).sum())
            if over == 0 and not mistake.invisible:
                unlisted_but_hidden.append(f"{ex.name}: {mistake.name}")
            elif over and mistake.invisible:
                listed_but_seen.append(f"{ex.name}: {mistake.name} ({over} px)")
            hidden += [mistake] if mistake.invisible else []
    assert not unlisted_but_hidden, f"lesson {number}: the check picture does not show {unlisted_but_hidden}"
    assert not listed_but_seen, f"lesson {number}: listed as invisible, yet the picture shows {listed_but_seen}"
    assert len(hidden) <= 4, "the list of invisible mistakes is meant to stay short"


@pytest.mark.parametrize("number", range(1, 7))
def test_the_lesson_lists_its_invisible_mistakes(number):
    lesson = LESSONS[number - 1]
    text = (lesson.path / "README.md").read_text()
    hidden = [(ex.name, m) for ex in EXERCISES[number] for m in ex.mistakes if m.invisible]
    if not hidden:
        assert HEADING not in text
        return
    section = text[text.index(f"## {HEADING}"):]
    section = section[:section.find("\n## ", 4)] if "\n## " in section[4:] else section
    for name, mistake in hidden:
        assert f"`{name}`: {mistake.name}" in section, (lesson.folder, mistake.name)


def test_check_scenes_stay_apart_from_the_lesson_scenes():
    """The walk-through, the benchmarks and the parity tests glob scenes/lessonN/: the check
    scenes of their own live in scenes/checks/, so no lesson scene's figure changed."""
    for lesson in LESSONS:
        assert lesson.check and all(name.startswith("checks/") or name.startswith(f"lesson{lesson.number}/")
                                    for name in lesson.check)
        assert not [p for p in lesson.scenes if "checks" in p.parts]
        scenes = check_scenes(lesson, (160, 120))
        assert len(scenes) <= 4 and all(s.render.width * s.render.height <= 160 * 120 for s in scenes)
