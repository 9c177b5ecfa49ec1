"""``raymarch preview SCENE``: the generated shader, live in a window (moderngl-window).

Drag with the mouse to orbit the camera around its target; scroll to zoom.  Keys:

    1-6  shading: mask, depth, steps, flat, normals, lit
    S    shadows: none, hard, soft          B / N   one mirror bounce more / fewer
    X    relaxation 1 <-> 1.5               F       precision single <-> double
    A    anti-aliasing on (the scene's samples, or 4 x 4) <-> off
    R    reload the scene (it also reloads by itself when the file changes)
    P    screenshot (shot-N.png, the scene; shot-N-window.png, as shown), and
         print the matching `raymarch render` command
    W    write the current view back as a scene file (SCENE stem + .view.toml)
    H    this help                          Esc     quit

The scene renders exactly as ``--engine gl`` does (the same shader), encoded to sRGB, and
the text overlay is blended over the window's top rows: the frame time and settings, the
help, or a load error (the last good scene stays).  A still frame without anti-aliasing has
nothing to add up or scale, so the shader draws into the window itself and encodes its
colour as it ends (``straight_source``); anti-aliasing's passes and a drag's smaller frame
are drawn into a float target, which a display pass encodes.  The two give the same bytes
(tests/test_preview_passes.py).

A frame is drawn only when something changed (a key, the mouse, the window's size, the
scene file): an idle window draws nothing and sleeps between looks at its events.
While the mouse drags, frames are drawn at a lower resolution, chosen from the last
full frame's time to hold 60 frames a second but never below half the window's size
on each side; once the mouse stops, the full frame follows.  With anti-aliasing, the
still frame adds the sub-pixel passes that fit in a 30th of a second, a frame at a time,
until all are in (a drag frame is one pass).
"""

from __future__ import annotations

import math
import sys
import time
import tomllib
from dataclasses import replace
from pathlib import Path

import moderngl
import moderngl_window as mglw

from ..camera import sub_pixels
from ..engines.gl import program, set_uniform, set_uniforms
from ..engines.glsl import generate
from ..engines.glsl.templates import OUTPUTS
from ..scene import SHADINGS, SHADOWS, Scene, load_scene
from ..schema import SceneError
from ..vec import add, length, scale, sub

HELP = __doc__.split("Keys:")[1].split("The scene renders")[0].strip("\n").splitlines()

DISPLAY_VERTEX = """#version 330 core
out vec2 uv;
void main() {
    vec2 corner = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
    uv = corner;
    gl_Position = vec4(corner * 2.0 - 1.0, 0.0, 1.0);
}
"""
SRGB = """
vec3 srgb(vec3 c) {         // image.srgb_encode
    c = clamp(c, 0.0, 1.0);
    return mix(12.92 * c, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(0.0031308, c));
}
"""
DISPLAY_FRAGMENT = """#version 330 core
in vec2 uv;
uniform sampler2D image;    // linear RGB, as the gl engine renders it, at the window's size
uniform vec2 part;          // the share of it the scene pass drew, from the lower left corner
uniform vec2 texel;         // one texel, in texture coordinates
uniform float weight;       // 1 / the passes added into the image (anti-aliasing), else 1
out vec4 colour;
""" + SRGB + """
void main() {
    colour = vec4(srgb(weight * LINEAR), 1.0);
}
"""
WHOLE = "texelFetch(image, ivec2(gl_FragCoord.xy), 0).rgb"
"""The display pass's read where the scene pass drew the whole window: one texel per pixel."""
SCALED = "texture(image, clamp(uv * part, 0.5 * texel, part - 0.5 * texel)).rgb"
"""And where a drag drew a smaller frame into the image's corner: scaled up, bilinear.  Two
programs, not a branch: llvmpipe paid for both reads, on a uniform's branch too."""
STRAIGHT_OUTPUTS = """
vec4 out_colour;  // the scene's colour, encoded by main below
vec4 out_aux;     // not shown: the compiler drops what writes it
"""
STRAIGHT_MAIN = """
layout(location = 0) out vec4 shown;  // the window's pixel
""" + SRGB + """
void main() {
    scene_main();
    shown = vec4(srgb(out_colour.rgb), 1.0);
}
"""


def straight_source(source: str) -> str:
    """The scene's generated shader, drawing into the window: its outputs made plain variables
    and its main renamed, called by a main that ends with the display pass's encode.  The
    still frame then skips a float target's write and read (about 1.5 ms a frame at 640x480
    on llvmpipe, docs/PERFORMANCE.md)."""
    if source.count(OUTPUTS) != 1 or source.count("\nvoid main() {") != 1:
        raise ValueError("the generated shader has not one set of outputs and one main")
    return (source.replace(OUTPUTS, STRAIGHT_OUTPUTS).replace("\nvoid main() {", "\nvoid scene_main() {")
            + STRAIGHT_MAIN)


OVERLAY_FRAGMENT = """#version 330 core
uniform sampler2D overlay;  // RGBA text, top row first: the strip across the top of the window
uniform int top;            // the window's height: row 0 of the strip is its top row
out vec4 colour;            // blended over the scene by its alpha
void main() {
    colour = texelFetch(overlay, ivec2(gl_FragCoord.x, top - 1 - int(gl_FragCoord.y)), 0);
}
"""


class Orbit:
    """The camera as yaw and pitch around its target, at a distance."""

    def __init__(self, position, target) -> None:
        offset = sub(position, target)
        self.target = target
        self.distance = length(offset)
        self.yaw = math.atan2(offset[0], offset[2])
        self.pitch = math.asin(max(-1.0, min(1.0, offset[1] / self.distance)))

    def drag(self, dx: float, dy: float) -> None:
        self.yaw -= 0.01 * dx
        self.pitch = max(-1.5, min(1.5, self.pitch + 0.01 * dy))

    def zoom(self, steps: float) -> None:
        self.distance *= 0.9**steps

    @property
    def position(self) -> tuple[float, float, float]:
        c = math.cos(self.pitch)
        direction = (c * math.sin(self.yaw), math.sin(self.pitch), c * math.cos(self.yaw))
        return add(self.target, scale(direction, self.distance))


class Preview(mglw.WindowConfig):
    gl_version = (3, 3)
    title = "raymarch preview"
    resizable = True
    vsync = False
    aspect_ratio = None  # fill the window (moderngl-window letterboxes to 16:9 by default)
    scene_path: Path = Path()
    out_dir: Path = Path("out/preview")
    clear_color = None  # each frame covers the whole window: nothing to clear
    benchmark_frames: int = 0
    """When > 0: draw this many frames, print the mean frame time, and close."""
    benchmark_drag: bool = False
    """With benchmark_frames: every frame is a drag step (the lower resolution)."""

    FRAME_BUDGET = 1.0 / 60.0
    """The frame time a drag aims for."""
    STILL_BUDGET = 1.0 / 30.0
    """The frame time an anti-aliased still frame aims for: as many passes as fit, at least one."""
    SETTLE = 0.15
    """Seconds without a drag event after which the full frame is drawn."""

    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        self.precision = "single"
        self.help = False
        self.error = ""
        self.shots = 0
        self.frame_ms = 0.0
        self.base: Scene | None = None
        self.settings: dict = {}
        self.mtime = 0.0
        self.reload()
        if self.base is None:
            raise SystemExit(2)
        self.displays = {}  # the display pass, for the whole window (True) and a drag's corner
        for whole, read in ((True, WHOLE), (False, SCALED)):
            program_ = self.ctx.program(vertex_shader=DISPLAY_VERTEX,
                                        fragment_shader=DISPLAY_FRAGMENT.replace("LINEAR", read))
            self.displays[whole] = (program_, self.ctx.vertex_array(program_, []))
        self.text = self.ctx.program(vertex_shader=DISPLAY_VERTEX, fragment_shader=OVERLAY_FRAGMENT)
        self.text_quad = self.ctx.vertex_array(self.text, [])
        self.source_key: tuple | None = None  # what the scene's shader below was generated for
        self.sources: dict[bool, str] = {}  # by straight_source or not
        self.scene_program = self.scene_quad = None  # the last scene pass drawn, and its quad
        self.colour_target = None  # the scene pass's float colour target, at the window's size
        self.overlay = self.ctx.texture((1, 1), 4)
        self.overlay_text = None
        self.overlay_at = 0.0
        self.clean = False  # True while drawing a screenshot: the scene without the text
        self.frames: list[float] = []
        self.changed = True  # something to draw
        self.dragged_at = -1.0  # when the mouse last dragged (perf_counter seconds)
        self.reduced = False  # the last frame was drawn at the drag's lower resolution
        self.pixel_seconds = 0.0  # the last frame's time per pixel
        self.drawn = 0
        self.looked_at_file = 0.0
        self.passes = 0  # the anti-aliasing passes added into the target for `picture`
        self.all_passes = 0  # and how many that picture takes (0: it is not anti-aliased)
        self.picture: tuple | None = None  # what those passes drew: (scene, precision)
        self.aa_started = 0.0  # when the first of them was drawn (perf_counter seconds)
        self.aa_times: list[float] = []  # benchmark: seconds from the first pass to the last
        self.drawn_passes = 0  # the passes this frame added
        self.pass_seconds = 0.0  # the last still frame's time per pass

    # --- the scene -----------------------------------------------------------------
    def reload(self) -> None:
        try:
            self.mtime = self.scene_path.stat().st_mtime
            scene = load_scene(self.scene_path)
        except (SceneError, OSError) as err:
            self.error = str(err)
            print(f"raymarch preview: {err}", file=sys.stderr, flush=True)
            return
        self.error = ""
        if self.base is None or scene.camera != self.base.camera:
            self.orbit = Orbit(scene.camera.position, scene.camera.target)
        self.base = scene

    def scene(self, width: int, height: int) -> Scene:
        s = self.base.with_render(width=width, height=height, **self.settings)
        return replace(s, camera=replace(s.camera, position=self.orbit.position))

    # --- when to draw ----------------------------------------------------------------
    def dragging(self) -> bool:
        return self.benchmark_drag or time.perf_counter() - self.dragged_at < self.SETTLE

    def wants_frame(self) -> bool:
        """Whether the window needs a frame: a change, a benchmark, or the full frame after a drag."""
        now = time.perf_counter()
        if now - self.looked_at_file > 0.25:
            self.looked_at_file = now
            try:
                if self.scene_path.stat().st_mtime != self.mtime:
                    self.reload()
                    self.changed = True
            except OSError:
                pass
        return (self.changed or bool(self.benchmark_frames) or (self.reduced and not self.dragging())
                or self.passes < self.all_passes)

    def drag_size(self, width: int, height: int) -> tuple[int, int]:
        """The drag's resolution: the share of pixels the budget allows at the last frame's time per
        pixel, never below half the window's size on each side."""
        full = self.pixel_seconds * width * height
        if full <= self.FRAME_BUDGET:
            return width, height
        side = max(0.5, min(1.0, math.sqrt(self.FRAME_BUDGET / full)))
        return max((width + 1) // 2, round(width * side)), max((height + 1) // 2, round(height * side))

    # --- drawing ---------------------------------------------------------------------
    def on_render(self, time_: float, frame_time: float) -> None:
        start = time.perf_counter()
        if self.benchmark_drag:
            self.orbit.drag(2, 0)
        self.changed = False
        width, height = self.wnd.buffer_size
        reduced = self.dragging() and not self.clean
        if reduced:
            width, height = self.drag_size(width, height)
        self.reduced = reduced and (width, height) != tuple(self.wnd.buffer_size)
        self.drawn += 1
        scene = self.scene(width, height)
        window = tuple(self.wnd.buffer_size)
        passes = 1 if reduced else scene.render.samples  # a drag frame is one pass
        straight = passes == 1 and (width, height) == window  # nothing to add up or scale
        prog = self.scene_pass(scene, straight)
        set_uniforms(prog, scene, width, height)
        if straight:
            self.wnd.use()
            self.ctx.viewport = (0, 0, *window)
            self.draw_scene(prog, 1, None)
        else:
            self.draw_through_target(prog, scene, passes, (width, height), window)
        if not self.clean:
            self.draw_overlay(*self.wnd.buffer_size)
        self.ctx.finish()
        seconds = time.perf_counter() - start
        self.pixel_seconds = seconds / (width * height * max(1, self.drawn_passes))  # a drag frame is one pass
        if self.drawn_passes and not self.clean:
            self.pass_seconds = seconds / self.drawn_passes
        self.frame_ms = 0.9 * self.frame_ms + 0.1 * 1000.0 * seconds
        if self.benchmark_frames and not self.clean:
            self.frames.append(seconds)
            if len(self.frames) == self.benchmark_frames + 3:
                best = sorted(self.frames[3:])
                print(f"{'drag ' if self.benchmark_drag else ''}frame time {1000 * sum(best) / len(best):.2f} ms "
                      f"mean, {1000 * best[len(best) // 2]:.2f} ms median over {len(best)} frames at "
                      f"{width}x{height}", flush=True)
                if self.aa_times:
                    whole = sorted(self.aa_times)
                    print(f"anti-aliased picture ({self.all_passes} passes) complete in "
                          f"{1000 * whole[len(whole) // 2]:.2f} ms median over {len(whole)}", flush=True)
                self.wnd.close()

    def shader_source(self, scene: Scene, straight: bool = False) -> str:
        """The scene's generated shader (``straight``: drawing into the window).  The camera and
        the size are uniforms, so the source depends only on the scene file and the settings:
        it is generated again when one of them changes, not every frame (tests/test_preview.py
        checks that independence)."""
        key = (self.base, tuple(sorted(self.settings.items())), self.precision)
        if key != self.source_key:
            source = generate(scene, self.precision)
            self.sources = {False: source, True: straight_source(source)}
        self.source_key = key  # the newest scene object: the next frame's test is by identity
        return self.sources[straight]

    def scene_pass(self, scene: Scene, straight: bool):
        """The scene pass's program, with its quad ready; where the driver refuses it (no fp64, or
        a shader it cannot compile), the single-precision one, the error shown."""
        try:
            prog = program(self.shader_source(scene, straight), self.ctx)
        except RuntimeError as err:
            self.error = str(err).splitlines()[0]
            self.precision = "single"
            prog = program(self.shader_source(scene, straight), self.ctx)
        if prog is not self.scene_program:
            self.scene_program, self.scene_quad = prog, self.ctx.vertex_array(prog, [])
        return prog

    def draw_through_target(self, prog, scene: Scene, passes: int, size: tuple[int, int],
                            window: tuple[int, int]) -> None:
        """The scene pass into the float target (a drag's smaller frame into its corner; the
        anti-aliasing passes added up there), then the display pass, which scales and encodes it."""
        if self.colour_target is None or self.colour_target.size != window:
            if self.colour_target is not None:
                self.colour_target.release()
            # the colour alone: the shader's second output (Z and steps, for render_gl) is not
            # shown, and a second float target cost about half a millisecond a frame
            self.colour_target = self.ctx.texture(window, 4, dtype="f4")
            self.fbo = self.ctx.framebuffer(color_attachments=[self.colour_target])
        self.fbo.use()
        self.ctx.viewport = (0, 0, *size)
        weight = self.draw_scene(prog, passes, (scene, self.precision))
        self.wnd.use()
        self.ctx.viewport = (0, 0, *window)
        self.colour_target.use(0)
        whole = size == window
        display, quad = self.displays[whole]
        display["image"], display["weight"] = 0, weight
        if not whole:
            display["part"] = (size[0] / window[0], size[1] / window[1])
            display["texel"] = (1.0 / window[0], 1.0 / window[1])
        quad.render(vertices=3)

    def draw_overlay(self, width: int, height: int) -> None:
        """The text strip, blended over the top rows of the window (only there: a pass over
        the whole window for a strip cost about a millisecond a frame on llvmpipe)."""
        self.update_overlay(width, height)
        self.overlay.use(1)
        self.text["overlay"], self.text["top"] = 1, height
        strip = self.overlay.size[1]
        self.ctx.viewport = (0, height - strip, width, strip)
        self.ctx.enable(moderngl.BLEND)
        self.ctx.blend_func = moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA
        try:
            self.text_quad.render(vertices=3)
        finally:
            self.ctx.disable(moderngl.BLEND)
            self.ctx.viewport = (0, 0, width, height)

    def draw_scene(self, prog, samples: int, picture: tuple | None) -> float:
        """The scene pass; with anti-aliasing, passes at the sub-pixel offsets (camera.sub_pixels)
        added into the float target, which the display pass scales by the returned weight.

        A still frame adds the passes that fit in STILL_BUDGET at the last frame's time per
        pass (at least one) and asks for the next frame until every offset is in, so the
        window answers at the speed of a pass and the picture sharpens into the full
        average; a screenshot draws them all at once.  What the target holds is kept for
        ``picture`` (the scene and the precision): a frame of the same picture with every pass
        in (the help, the overlay) draws no pass."""
        self.drawn_passes = 0
        if samples == 1:
            self.passes, self.all_passes, self.picture = 0, 0, None
            self.scene_quad.render(vertices=3)
            return 1.0
        offsets = sub_pixels(samples)
        self.all_passes = len(offsets)
        same = picture == self.picture
        if same and self.passes == len(offsets) and not self.clean and not self.benchmark_frames:
            return 1.0 / self.passes
        if not same or self.passes == len(offsets) or self.clean:
            self.fbo.clear(0.0, 0.0, 0.0, 0.0)
            self.passes, self.picture, self.aa_started = 0, picture, time.perf_counter()
        fit = max(1, int(self.STILL_BUDGET / self.pass_seconds)) if self.pass_seconds else 1
        todo = offsets[self.passes:] if self.clean else offsets[self.passes:self.passes + fit]
        self.ctx.enable(moderngl.BLEND)
        self.ctx.blend_func = moderngl.ONE, moderngl.ONE
        try:
            for offset in todo:
                set_uniform(prog, "u_jitter", offset)
                self.scene_quad.render(vertices=3)
        finally:
            self.ctx.disable(moderngl.BLEND)
            set_uniform(prog, "u_jitter", (0.0, 0.0))
        self.passes += len(todo)
        self.drawn_passes = len(todo)
        if self.passes == len(offsets) and self.benchmark_frames and not self.clean:
            self.ctx.finish()
            self.aa_times.append(time.perf_counter() - self.aa_started)
        return 1.0 / self.passes

    def status(self) -> str:
        r = self.scene(1, 1).render
        return (f"{self.frame_ms:5.1f} ms  {r.shading}  shadows {r.shadows}  bounces {r.max_bounces}  "
                f"relaxation {r.relaxation:g}  {self.precision}"
                + (f"  AA {r.samples}x{r.samples}" if r.samples > 1 else "") + "  (H: help)")

    def update_overlay(self, width: int, height: int) -> None:
        """The text strip: redrawn when its lines change, the frame time at most 4 times a second."""
        lines = [self.status()]
        if self.error:
            lines += ["", *wrap(self.error, max(20, width // 7))]
        if self.help:
            lines += ["", *HELP]
        key = (tuple(lines), width, height)
        if key == self.overlay_text:
            return
        if (self.overlay_text and key[1:] == self.overlay_text[1:] and key[0][1:] == self.overlay_text[0][1:]
                and time.perf_counter() - self.overlay_at < 0.25 and not self.clean):
            return  # only the frame time changed, and it was shown a moment ago
        self.overlay_text = key
        self.overlay_at = time.perf_counter()
        from PIL import Image, ImageDraw

        strip = min(height, 12 * len(lines) + 4)
        image = Image.new("RGBA", (width, strip), (0, 0, 0, 0))
        draw = ImageDraw.Draw(image)
        draw.rectangle((0, 0, width, strip), fill=(0, 0, 0, 150))
        for k, line in enumerate(lines):
            colour = (255, 120, 110, 255) if self.error and 0 < k <= 1 + len(wrap(self.error, 1000)) else (
                240, 240, 240, 255)
            draw.text((4, 2 + 12 * k), line, fill=colour)
        self.overlay.release()
        self.overlay = self.ctx.texture((width, strip), 4, image.tobytes())
        self.overlay.filter = (moderngl.NEAREST, moderngl.NEAREST)

    # --- input -------------------------------------------------------------------------
    def on_mouse_drag_event(self, x: int, y: int, dx: int, dy: int) -> None:
        self.orbit.drag(dx, dy)
        self.dragged_at = time.perf_counter()
        self.changed = True

    def on_mouse_scroll_event(self, x_offset: float, y_offset: float) -> None:
        self.orbit.zoom(y_offset)
        self.changed = True

    def on_resize(self, width: int, height: int) -> None:
        self.changed = True

    def on_key_event(self, key, action, modifiers) -> None:
        keys = self.wnd.keys
        if action != keys.ACTION_PRESS:
            return
        self.changed = True
        numbers = [keys.NUMBER_1, keys.NUMBER_2, keys.NUMBER_3, keys.NUMBER_4, keys.NUMBER_5, keys.NUMBER_6]
        r = self.scene(1, 1).render
        if key in numbers:
            self.settings["shading"] = SHADINGS[numbers.index(key)]
        elif key == keys.S:
            self.settings["shadows"] = SHADOWS[(SHADOWS.index(r.shadows) + 1) % len(SHADOWS)]
        elif key == keys.B:
            self.settings["max_bounces"] = r.max_bounces + 1
        elif key == keys.N:
            self.settings["max_bounces"] = max(0, r.max_bounces - 1)
        elif key == keys.X:
            self.settings["relaxation"] = 1.0 if r.relaxation != 1.0 else 1.5
        elif key == keys.F:
            self.precision = "double" if self.precision == "single" else "single"
        elif key == keys.A:
            self.settings["samples"] = 1 if r.samples > 1 else (self.base.render.samples if
                                                                self.base.render.samples > 1 else 4)
        elif key == keys.R:
            self.reload()
        elif key == keys.H:
            self.help = not self.help
        elif key == keys.P:
            self.screenshot()
        elif key == keys.W:
            self.write_view()
        elif key == keys.ESCAPE:
            self.wnd.close()

    def screenshot(self) -> None:
        import numpy as np

        from ..image import write_pixels

        width, height = self.wnd.buffer_size

        def grab() -> np.ndarray:
            self.on_render(0.0, 0.0)
            raw = self.wnd.fbo.read(components=3)
            return np.ascontiguousarray(np.frombuffer(raw, dtype=np.uint8).reshape(height, width, 3)[::-1])

        shown = grab()  # the window as it looks, text and all
        self.clean = True  # and the scene alone, to compare with renders
        try:
            pixels = grab()
        finally:
            self.clean = False
        self.out_dir.mkdir(parents=True, exist_ok=True)
        self.shots += 1
        write_pixels(shown, self.out_dir / f"shot-{self.shots}-window.png", ("R", "G", "B"))
        path = write_pixels(pixels, self.out_dir / f"shot-{self.shots}.png", ("R", "G", "B"))
        s = self.scene(width, height)
        sets = " ".join(f"--set render.{k}={v!r}".replace("'", '"') for k, v in self.settings.items())
        print(f"screenshot {path}\n  raymarch render {self.scene_path} -o {path.stem}.png --engine gl "
              f"--size {width}x{height} --set camera.position=[{', '.join(f'{v:.6g}' for v in s.camera.position)}]"
              + (f" {sets}" if sets else ""), flush=True)

    def write_view(self) -> None:
        data = tomllib.loads(self.scene_path.read_text())
        data["camera"]["position"] = [float(f"{v:.9g}") for v in self.orbit.position]
        for key, value in self.settings.items():
            data.setdefault("render", {})[key] = value
        target = self.scene_path.with_name(self.scene_path.stem + ".view.toml")
        target.write_text(dump_toml(data))
        load_scene(target)  # the view is a valid scene: the same loader reads it
        print(f"view written to {target}", flush=True)


def wrap(text: str, width: int) -> list[str]:
    lines, line = [], ""
    for word in text.split():
        if len(line) + len(word) + 1 > width and line:
            lines.append(line)
            line = word
        else:
            line = f"{line} {word}".strip()
    return [*lines, line] if line else lines


def dump_toml(data: dict) -> str:
    """Write a scene dict back as TOML: scalars and arrays, tables, arrays of tables."""

    def value(v) -> str:
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, str):
            return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
        if isinstance(v, list):
            return "[" + ", ".join(value(x) for x in v) + "]"
        return repr(v)

    out: list[str] = []

    def table(d: dict, name: str, array: bool = False) -> None:
        if name:
            out.append(f"\n[[{name}]]" if array else f"\n[{name}]")
        out.extend(f"{k} = {value(v)}" for k, v in d.items() if not isinstance(v, dict) and not _tables(v))
        for k, v in d.items():
            if isinstance(v, dict):
                table(v, f"{name}.{k}" if name else k)
            elif _tables(v):
                for item in v:
                    table(item, f"{name}.{k}" if name else k, array=True)

    table(data, "")
    return "\n".join(out).lstrip("\n") + "\n"


def _tables(v) -> bool:
    return isinstance(v, list) and bool(v) and all(isinstance(x, dict) for x in v)


def run(scene_path: str, size: tuple[int, int], out_dir: str, backend: str = "pyglet", benchmark: int = 0) -> int:
    try:
        load_scene(scene_path)
    except SceneError as err:
        print(f"raymarch: error: {err}", file=sys.stderr)
        return 2
    Preview.scene_path = Path(scene_path)
    Preview.out_dir = Path(out_dir)
    Preview.window_size = size
    Preview.benchmark_frames = abs(benchmark)
    Preview.benchmark_drag = benchmark < 0
    config = mglw.create_window_config_instance(Preview, args=["--window", backend, "--size", f"{size[0]}x{size[1]}"])
    loop(config)
    return 0


IDLE_SLEEP = 1.0 / 120.0
"""Seconds an idle window sleeps between looks at its events."""


def loop(config: Preview) -> None:
    """moderngl-window's main loop, drawing (and swapping) only when the preview wants a frame;
    otherwise it takes the window's events and sleeps."""
    window = config.wnd
    started = time.perf_counter()
    config.timer.start()
    while not window.is_closing:
        if config.wants_frame():
            now, delta = config.timer.next_frame()
            window.use()
            window.render(now, delta)
            if not window.is_closing:
                window.swap_buffers()
        else:
            events(window)
            time.sleep(IDLE_SLEEP)
    config.timer.stop()
    window.destroy()
    seconds = time.perf_counter() - started
    print(f"raymarch preview: {config.drawn} frames drawn in {seconds:.1f} s", flush=True)


def events(window) -> None:
    """Take the window's pending events without drawing (what swap_buffers does after its swap)."""
    native = getattr(window, "_window", None)
    if hasattr(native, "dispatch_events"):  # pyglet
        native.dispatch_events()
    else:  # glfw
        import glfw

        glfw.poll_events()
