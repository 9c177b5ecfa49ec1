"""raymarch preview in a real window under Xvfb, driven by xdotool."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT, SCENES

pytest.importorskip("moderngl_window")

from raymarch_core.image import frame_array, read_image, srgb_encode
from raymarch_core.scene import load_scene

SIZE = (160, 120)


@pytest.fixture(scope="module")
def display():
    for tool in ("Xvfb", "xdotool"):
        if not shutil.which(tool):
            pytest.fail(f"{tool} is missing: apt-get install xvfb xdotool (.ci/run does)")
    # -displayfd: the server takes a free display number itself and writes it once it is ready.
    # Two test workers that picked the first unlocked number each could both pick the same one,
    # and share a display, where one's keys went to the other's window.
    read, write = os.pipe()
    server = subprocess.Popen(["Xvfb", "-displayfd", str(write), "-screen", "0", "640x480x24", "-nolisten", "tcp"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, pass_fds=(write,))
    os.close(write)
    with os.fdopen(read) as ready:
        number = ready.readline().strip()
    if not number:
        server.kill()
        pytest.fail(f"Xvfb did not start (exit code {server.wait(10)})")
    yield f":{number}"
    server.terminate()
    server.wait(10)


class Window:
    def __init__(self, display: str, scene: Path, out: Path) -> None:
        self.env = dict(os.environ, DISPLAY=display)
        self.out = out
        self.process = subprocess.Popen(
            [sys.executable, "-m", "raymarch_core", "preview", str(scene), "--size", f"{SIZE[0]}x{SIZE[1]}",
             "-o", str(out)], cwd=ROOT, env=self.env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        self.shots = 0
        try:
            # --onlyvisible: the window exists, and is named, before it is mapped, and an
            # unmapped window cannot take the keyboard focus. GLFW sets no _NET_WM_PID, so the
            # name finds it; each test closes its window, and a failed start kills it (below)
            found = self.xdotool("search", "--sync", "--onlyvisible", "--name", "raymarch preview",
                                 timeout=60)
            self.id = found.split()[0]
            self.focus()
        except BaseException:
            self.process.kill()  # a window left open would take the next test's keys
            self.process.communicate()
            raise

    def focus(self) -> None:
        """Give the window the keyboard; with no window manager, retry until the X server agrees."""
        deadline = time.time() + 30
        while True:
            done = subprocess.run(["xdotool", "windowfocus", "--sync", self.id], env=self.env,
                                  capture_output=True, text=True, timeout=20)
            if done.returncode == 0:
                return
            if time.time() > deadline or self.process.poll() is not None:
                raise AssertionError(f"the preview window never took the keyboard focus: {done.stderr.strip()}"
                                     f" (preview exit code {self.process.poll()})")
            time.sleep(0.2)

    def xdotool(self, *args: str, timeout: float = 20) -> str:
        return subprocess.run(["xdotool", *args], env=self.env, capture_output=True, text=True,
                              timeout=timeout, check=True).stdout

    def key(self, *keys: str) -> None:
        for k in keys:
            self.xdotool("key", k)
            time.sleep(0.3)

    def drag(self, dx: int, dy: int) -> None:
        self.xdotool("mousemove", "--window", self.id, str(SIZE[0] // 2), str(SIZE[1] // 2))
        self.xdotool("mousedown", "1")
        for _ in range(8):
            self.xdotool("mousemove_relative", "--", str(dx // 8), str(dy // 8))
            time.sleep(0.05)
        self.xdotool("mouseup", "1")
        time.sleep(0.3)

    def shot(self, window: bool = False):
        """The scene (or, with ``window``, the window as shown, text and all) after P."""
        self.shots += 1
        path = self.out / f"shot-{self.shots}.png"
        self.key("p")
        # the first frame compiles the scene's shader, which on llvmpipe beside a busy test
        # worker can take far longer than a frame; the key waits in the window's queue
        deadline = time.time() + 120
        while not path.exists() and time.time() < deadline and self.process.poll() is None:
            time.sleep(0.1)
        assert path.exists(), f"P wrote no screenshot (preview exit code {self.process.poll()})"
        if window:
            return read_image(self.out / f"shot-{self.shots}-window.png")[0].astype(int)
        return read_image(path)[0].astype(int)

    def scroll(self, button: str, times: int) -> None:
        self.xdotool("mousemove", "--window", self.id, str(SIZE[0] // 2), str(SIZE[1] // 2))
        for _ in range(times):
            self.xdotool("click", button)
            time.sleep(0.05)
        time.sleep(0.3)

    def close(self) -> tuple[str, str]:
        if self.process.poll() is None:
            self.key("Escape")
        try:
            return self.process.communicate(timeout=20)
        except subprocess.TimeoutExpired:
            self.process.kill()
            return self.process.communicate()


def headless(scene) -> object:
    from raymarch_core.engines.gl import render_gl

    frame = render_gl(scene.with_render(width=SIZE[0], height=SIZE[1]))
    return srgb_encode(frame_array(frame)[..., :3]).astype(int)


def close_to(a, b) -> float:
    """The share of pixels where some channel differs by more than one 8-bit step."""
    return float((abs(a - b) > 1).any(axis=2).mean())


def test_preview_window_keys_mouse_reload_and_saved_view(display, tmp_path):
    scene_file = tmp_path / "scene.toml"
    original = (SCENES / "lesson3" / "shadows.toml").read_text()
    scene_file.write_text(original)
    scene = load_scene(scene_file)
    window = Window(display, scene_file, tmp_path / "shots")
    try:
        default = window.shot()
        assert default.shape == (SIZE[1], SIZE[0], 3)
        assert close_to(default, headless(scene)) <= 0.001, "the window shows what --engine gl renders"

        window.key("a")  # anti-aliasing on: 4 x 4 passes, as render_gl averages them
        # the window adds one pass a frame until all 16 are in, then keeps the picture: as
        # shown (below the text strip), before P draws anything, it is the full average
        shown = window.shot(window=True)
        smooth = read_image(window.out / f"shot-{window.shots}.png")[0].astype(int)
        averaged = headless(scene.with_render(samples=4))
        assert close_to(shown[20:], averaged[20:]) <= 0.002, "the window shows every pass, averaged"
        assert close_to(smooth, averaged) <= 0.002
        assert close_to(smooth, default) > 0.005, "the edges are smoothed"
        window.key("a")  # and off again
        assert close_to(window.shot(), default) == 0.0

        window.key("3")  # shading "steps"
        steps = window.shot()
        assert close_to(steps, default) > 0.5
        assert close_to(steps, headless(scene.with_render(shading="steps"))) <= 0.001

        window.key("1")  # "mask": white or background only
        mask = window.shot()
        colours = {tuple(c) for c in mask.reshape(-1, 3)}
        assert colours <= {(255, 255, 255), tuple(srgb_encode(np.array(scene.render.background)))}

        window.drag(60, 20)
        orbited = window.shot()
        assert close_to(orbited, mask) > 0.02, "dragging orbits the camera"
        window.scroll("4", 5)  # scroll up: zoom in
        zoomed = window.shot()
        assert (zoomed == 255).all(axis=2).mean() > (orbited == 255).all(axis=2).mean(), "the sphere grew"
        window.key("w")
        time.sleep(0.5)
        view = load_scene(tmp_path / "scene.view.toml")
        assert view.camera.position != scene.camera.position and view.camera.target == scene.camera.target
        assert view.render.shading == "mask"
        from raymarch_core.render import render

        assert render(view.with_render(width=8, height=6), workers=1).width == 8  # the reference renders it

        scene_file.write_text(original.replace("background = [0.05, 0.07, 0.1]", "background = [0.9, 0.2, 0.2]"))
        time.sleep(1.5)  # the file changed: it reloads by itself
        reloaded = window.shot()
        assert tuple(reloaded[0, 0]) != tuple(orbited[0, 0])
        assert tuple(reloaded[0, 0]) == tuple(srgb_encode(np.array([0.9, 0.2, 0.2])))

        plain_window = window.shot(window=True)
        scene_file.write_text("format = 2\n")  # broken: the error shows, the last good scene stays
        time.sleep(1.5)
        kept = window.shot()
        assert window.process.poll() is None, "a load error must not crash the window"
        assert close_to(kept, reloaded) == 0.0
        shown = window.shot(window=True)
        # below the status line (its frame time changes from shot to shot), only the error's text differs
        assert (abs(shown - plain_window).sum(axis=2) > 60)[16:60].sum() > 50, "the error shows in the window"
        window.key("h")
        helped = window.shot(window=True)
        assert (abs(helped - shown).sum(axis=2) > 0)[40:].sum() > 100, "the help lists the keys"
        window.key("s", "b", "n", "x", "f")  # every other key, with a broken file: nothing crashes
        window.shot()
        assert window.process.poll() is None
    finally:
        out, err = window.close()
    assert "format: expected 1" in err
    assert "raymarch render" in out and "--engine gl" in out and "camera.position" in out


def test_every_key_in_the_help_is_handled():
    from raymarch_core.course import preview

    source = Path(preview.__file__).read_text()
    for key in ("S", "B", "N", "X", "F", "R", "P", "W", "H", "ESCAPE"):
        assert f"keys.{key}" in source
    assert any(line.strip().startswith("1-6") for line in preview.HELP)


@pytest.mark.parametrize("scene_file", sorted(SCENES.glob("lesson*/*.toml")) + sorted(SCENES.glob("gallery/*.toml")),
                         ids=lambda p: f"{p.parent.name}/{p.stem}")
def test_the_shader_depends_on_neither_camera_nor_size(scene_file):
    """The window generates a scene's shader once per scene file and setting, not per frame
    (Preview.shader_source): so an orbit, a zoom or a drag's smaller frame may not change it."""
    from dataclasses import replace

    from raymarch_core.engines.glsl import generate

    scene = load_scene(scene_file)
    moved = replace(scene.with_render(width=37, height=211),
                    camera=replace(scene.camera, position=(-3.0, 0.25, -4.5)))
    for precision in ("single", "double"):
        assert generate(moved, precision) == generate(scene, precision), (
            f"{scene_file.name}: the generated shader changed with the camera or the size; the preview "
            "would show a stale shader (make it a uniform, or key Preview.shader_source by it)")


def test_missing_or_broken_scene_at_start_exits_2(tmp_path, display):
    env = dict(os.environ, DISPLAY=display)
    for scene in (tmp_path / "missing.toml", SCENES / ".." / "README.md"):
        result = subprocess.run([sys.executable, "-m", "raymarch_core", "preview", str(scene)], cwd=ROOT, env=env,
                                capture_output=True, text=True, timeout=60)
        assert result.returncode == 2 and "error" in result.stderr


def _cpu_seconds(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def test_an_idle_window_draws_nothing_and_a_drag_draws_smaller_frames(display, tmp_path):
    window = Window(display, SCENES / "lesson5" / "smooth_blend.toml", tmp_path / "shots")
    try:
        window.shot()  # the window is up and has drawn
        before = _cpu_seconds(window.process.pid)
        time.sleep(2.0)  # nothing happens: no frame, and almost no CPU
        idle = _cpu_seconds(window.process.pid) - before
        window.drag(40, 0)
        after_drag = window.shot()
        assert after_drag.shape == (SIZE[1], SIZE[0], 3), "the still frame after a drag is full size"
    finally:
        out, _ = window.close()
    drawn = int(out.split("raymarch preview: ")[1].split()[0])
    assert idle < 0.2, f"the idle window used {idle:.2f} s of CPU in 2 s"
    # two screenshots draw 2 frames each, the drag a few; an endless loop would have drawn hundreds
    assert drawn < 40, drawn
