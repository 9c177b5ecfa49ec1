"""The live workbook in a real headless Chromium (WebGL2 on SwiftShader): every canvas
matches the reference under the float32 rule, dragging and "reset view" work through the
page's own handlers, a slider changes the steps image as the reference predicts, and
nothing on any page fails to load or logs an error."""

from __future__ import annotations

import json
import re
import shutil

import pytest
from conftest import ROOT

from raymarch_core.checks.browser import Browser, chromium, read_canvas
from raymarch_core.checks.compare import compare_frames
from raymarch_core.course.lessons import LESSONS
from raymarch_core.engines.glsl.live import Options, Setting, defines, page_source
from raymarch_core.render import render
from raymarch_core.scene import load_scene

SIZE = (64, 48)


@pytest.fixture(scope="module")
def browser():
    if not chromium():
        pytest.fail("chromium is missing: apt-get install chromium (tools/install-system.sh does)")
    with Browser() as b:
        yield b


def scene_of(lesson, name: str, **settings):
    scene = load_scene(ROOT / "scenes" / f"lesson{lesson.number}" / f"{name}.toml")
    return scene.with_render(width=SIZE[0], height=SIZE[1], **settings)


@pytest.mark.parametrize("lesson", LESSONS, ids=lambda lesson: lesson.folder)
def test_every_canvas_matches_the_reference_and_the_page_is_clean(lesson, workbook, browser):
    page = workbook / lesson.folder / "index.html"
    browser.console.clear()
    browser.goto(page.as_uri())
    assert browser.evaluate("raymarch.errors") == [], f"{lesson.folder}: {browser.evaluate('raymarch.errors')}"
    names = browser.evaluate("Object.keys(raymarch.scenes)")
    assert sorted(names) == sorted(p.stem for p in lesson.scenes)
    for name in names:
        scene = scene_of(lesson, name)
        comparison, _ = compare_frames(render(scene, workers=1), read_canvas(browser, name), "single",
                                       scene.render.shading == "steps")
        assert comparison.passed, f"{name}: {comparison.report()}"
        assert browser.evaluate(f"raymarch.source({json.dumps(name)})") == page_source(scene, Setting.of(scene))
    loaded, total = map(int, browser.evaluate("document.body.dataset.images").split("/"))
    assert loaded == total and total >= 3 * len(names) + 1, f"{lesson.folder}: {loaded} of {total} images decoded"
    for href in re.findall(r'href="(?!data:)([^"#]+)"', page.read_text()):
        assert (page.parent / href).resolve().exists(), f"{lesson.folder}: the link {href} leads nowhere"
    assert browser.evaluate("window.pageErrors || []") == [] and browser.console == [], browser.console


def test_the_index_shows_each_lesson_with_a_picture(workbook, browser):
    browser.goto((workbook / "index.html").as_uri())
    loaded, total = map(int, browser.evaluate("document.body.dataset.images").split("/"))
    assert loaded == total == len(LESSONS)
    text = browser.evaluate("document.body.innerText")
    for lesson in LESSONS:
        assert f"Lesson {lesson.number}: {lesson.title}" in text
    assert browser.console == []


def test_the_page_writes_the_same_defines_as_python(workbook, browser):
    browser.goto((workbook / "04_reflection" / "index.html").as_uri())
    scene = scene_of(LESSONS[3], "mirrors")
    options = Options.of(scene)
    js_options = json.dumps({"shadings": list(options.shadings), "shadows": list(options.shadows),
                             "mirrors": options.mirrors})
    for setting in (Setting("lit", "soft", True, 77, 2), Setting("steps", "hard", False, 5, 0),
                    Setting("lit", "none", False, 300, 0)):
        js = browser.evaluate(f"raymarch.defines({js_options}, {json.dumps(vars(setting))})")
        assert js == defines(options, setting)


def _canvas_png(browser, name: str) -> str:
    return browser.evaluate(f"document.querySelector('#live-{name} canvas').toDataURL()")


def test_dragging_orbits_the_camera_and_reset_restores_the_view_exactly(workbook, browser):
    browser.goto((workbook / "05_csg" / "index.html").as_uri())
    name = "sphere_union_cube"
    before = _canvas_png(browser, name)
    browser.evaluate(f"""(() => {{
        const c = document.querySelector('#live-{name} canvas');
        const r = c.getBoundingClientRect();
        const at = (x, y) => ({{clientX: r.left + x, clientY: r.top + y, pointerId: 1, bubbles: true}});
        c.dispatchEvent(new PointerEvent('pointerdown', at(20, 20)));
        c.dispatchEvent(new PointerEvent('pointermove', at(60, 35)));
        c.dispatchEvent(new PointerEvent('pointerup', at(60, 35)));
    }})()""")
    dragged = _canvas_png(browser, name)
    assert dragged != before
    browser.evaluate(f"document.querySelector('#live-{name} button.reset').click()")
    assert _canvas_png(browser, name) == before
    browser.evaluate(f"document.querySelector('#live-{name} canvas').dispatchEvent("
                     "new WheelEvent('wheel', {deltaY: -300, bubbles: true, cancelable: true}))")
    assert _canvas_png(browser, name) not in (before, dragged)


def test_a_slider_changes_the_steps_image_as_the_reference_predicts(workbook, browser):
    lesson = LESSONS[0]
    browser.goto((workbook / lesson.folder / "index.html").as_uri())
    name = "sphere_steps"
    original = read_canvas(browser, name)
    browser.evaluate(f"""(() => {{
        const input = document.querySelector('#live-{name} input[data-knob=max_steps]');
        input.value = '6';
        input.dispatchEvent(new Event('input', {{bubbles: true}}));
    }})()""")
    shown = read_canvas(browser, name, as_shown=True)
    expected = render(scene_of(lesson, name, max_steps=6), workers=1)
    comparison, _ = compare_frames(expected, shown, "single", True)
    assert comparison.passed, comparison.report()
    assert list(shown.data) != list(original.data)
    assert "max_steps 6" in browser.evaluate(f"document.querySelector('#live-{name} .status').textContent")


def test_anti_aliasing_draws_its_sub_pixel_passes_and_its_button_turns_them_off(workbook, browser):
    lesson = LESSONS[5]
    browser.goto((workbook / lesson.folder / "index.html").as_uri())
    name = "antialias"
    smooth = read_canvas(browser, name)  # 3 x 3 passes: the reference with render.samples = 3
    comparison, _ = compare_frames(render(scene_of(lesson, name), workers=1), smooth, "single")
    assert comparison.passed, comparison.report()
    assert "3 x 3 rays a pixel" in browser.evaluate(f"document.querySelector('#live-{name} .status').textContent")
    browser.evaluate(f"document.querySelector('#live-{name} button.antialias').click()")
    plain = read_canvas(browser, name, as_shown=True)
    comparison, _ = compare_frames(render(scene_of(lesson, name, samples=1), workers=1), plain, "single")
    assert comparison.passed, comparison.report()
    assert list(plain.data) != list(smooth.data)
    assert "rays a pixel" not in browser.evaluate(f"document.querySelector('#live-{name} .status').textContent")


def test_without_webgl2_the_page_says_so_and_keeps_its_stills(workbook):
    with Browser(flags=("--disable-webgl2",)) as plain:
        plain.goto((workbook / "01_marcher" / "index.html").as_uri())
        status = plain.evaluate("document.querySelector('figure.live .status').textContent")
        assert "no WebGL2" in status
        loaded, total = map(int, plain.evaluate("document.body.dataset.images").split("/"))
        assert loaded == total > 0


def test_a_shader_that_does_not_compile_shows_the_drivers_log(workbook, browser, tmp_path):
    folder = tmp_path / "broken"
    shutil.copytree(workbook / "02_sdf", folder)
    shutil.copyfile(workbook / "live.js", tmp_path / "live.js")
    page = folder / "index.html"
    text = page.read_text()
    page.write_text(text.replace("real sd_sphere(", "real sd_sphere(not glsl ", 1))
    browser.goto(page.as_uri())
    errors = browser.evaluate("raymarch.errors")
    assert any(e.startswith("primitives: the scene's shader does not compile") for e in errors), errors
    log = browser.evaluate("document.querySelector('#live-primitives .log').textContent")
    assert "ERROR" in log
    assert "implicit_torus" not in " ".join(errors)
