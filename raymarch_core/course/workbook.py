"""``raymarch workbook -o DIR``: the lessons as HTML pages, each scene live in the page.

Each lesson README becomes one page (markdown-it-py), with:

* every scene of the lesson live: a WebGL2 canvas running the scene's own shader (the
  gl engine's, in GLSL ES: engines/glsl/live.py; the page's script is live.js), with
  the lesson's shadings and knobs, orbit and zoom, "reset view", and beside it the
  reference's picture at the scene's own view, the gl engine's and their difference,
  each captioned, with a legend;
* the lesson's diagrams (diagrams.py), drawn by matplotlib from the project's SDFs;
* each Python excerpt beside its GLSL counterpart, line by line, wrapping together;
* long code folded; the exercise and solution files copied, so their links work.

Renders are reused: each scene's pictures, the "what goes wrong" pairs and the diagrams
are kept in DIR/.cache under a hash of what made them (the scene file, the size, the
source of raymarch_core), so a build with nothing changed renders nothing.
"""

from __future__ import annotations

import hashlib
import html
import json
import re
import shutil
from collections.abc import Callable
from pathlib import Path

from ..paths import code_hash, package_file
from .exercises import EXERCISES
from .lessons import LESSONS

STYLE = """
section.exercise{border-top:3px solid #ccc;margin-top:2.5rem;padding-top:.5rem}
section.exercise .editor{border:1px solid #bbb;max-height:32rem;overflow:auto;font-size:13px}
section.exercise pre.verdict{white-space:pre-wrap;min-height:2rem}
section.exercise canvas{width:640px;max-width:100%;image-rendering:pixelated;background:#282828}
.exercise-status{font-style:italic}
body{font:16px/1.55 system-ui,sans-serif;max-width:64rem;margin:2rem auto;padding:0 1rem;color:#222}
pre{background:#f5f5f4;padding:.7rem;overflow:auto;font-size:13px;line-height:1.45}
code{font-family:ui-monospace,SFMono-Regular,Menlo,monospace}
table{border-collapse:collapse;margin:1rem 0}td,th{border:1px solid #ccc;padding:.3rem .5rem;vertical-align:top}
img{max-width:100%;image-rendering:pixelated}nav{margin-bottom:1rem}
figure{margin:1rem 0}figcaption{font-size:13px;color:#555}
figure.picture img{width:min(100%,40rem)}
.pair{width:100%;table-layout:fixed;font-size:13px;background:#f5f5f4}
.pair td{border:0;border-left:3px solid #e2e2e0;padding:0 .5rem;white-space:pre-wrap;word-break:break-word;
  font-family:ui-monospace,monospace;vertical-align:top;line-height:1.45}
.pair th{border:0;text-align:left;font-size:12px;color:#666}
blockquote{border-left:4px solid #9ab;margin:1rem 0;padding:.2rem 1rem;background:#f3f6f8}
figure.live{border:1px solid #ddd;padding:.8rem;border-radius:6px}
.views{display:flex;flex-wrap:wrap;gap:.8rem}.views>div{flex:1 1 320px;min-width:320px}
.views canvas,.views img{width:100%;image-rendering:pixelated;background:#111;touch-action:none}
.controls{margin:.5rem 0;display:flex;flex-wrap:wrap;gap:.4rem 1rem;align-items:center;font-size:13px}
.controls button{font:inherit;padding:.15rem .5rem}.controls button.on{background:#246;color:#fff}
.controls label{display:inline-flex;gap:.3rem;align-items:center}
.status{font-size:13px;color:#444}.log:empty{display:none}.log{color:#a00;background:#fee}
.legend{font-size:12px;color:#555;margin:.3rem 0}
.legend span.bar{display:inline-block;vertical-align:middle;width:8rem;height:.7rem;border:1px solid #999}
.stills{display:flex;flex-wrap:wrap;gap:.8rem}.stills figure{flex:1 1 200px;margin:0}
.stills img{width:100%}
figure.failed canvas{display:none}
ol.lessons{list-style:none;padding:0}ol.lessons li{display:flex;gap:1rem;margin:1rem 0;align-items:center}
ol.lessons img{width:320px}
"""

CHECK = """<script>
window.addEventListener('load', function () {
  var images = Array.prototype.slice.call(document.images);
  var loaded = images.filter(function (i) { return i.complete && i.naturalWidth > 0; }).length;
  document.body.setAttribute('data-images', loaded + '/' + images.length);
});
window.addEventListener('error', function (e) {
  (window.pageErrors = window.pageErrors || []).push(String(e.message || e));
});
</script>"""

LEGENDS = {
    "depth": ("depth: focus / (focus + t)", "linear-gradient(90deg,#000,#fff)", "far", "the eye"),
    "steps": ("steps: steps / max_steps", "linear-gradient(90deg,#000,#fff)", "few", "max_steps"),
    "normals": ("normals: (n + 1) / 2 as RGB", "linear-gradient(90deg,#f88,#8f8,#88f)", "x", "z"),
}
DIFF_LEGEND = ('<p class="legend">difference: <span class="bar" style="background:linear-gradient(90deg,#000 0 20%,'
               '#f00 20%,#ff0)"></span> black: within 1/255 (float32 rule, docs/PARITY.md); red to yellow: over it, '
               'up to 2/255 and more; <span style="color:#c0c">magenta</span>: one hits where the other misses; '
               '<span style="color:#004">dark blue</span>: the 1-pixel edge band</p>')

FOLD = 30
"""Code blocks longer than this many lines are folded (a <details> the reader opens)."""


# --- Markdown --------------------------------------------------------------------------

def _markdown():
    from markdown_it import MarkdownIt

    return MarkdownIt("commonmark", {"html": True}).enable("table")


def markdown(text: str) -> str:
    """A README as HTML: markdown-it-py, then pictures as figures, pairs aligned, long code folded."""
    body = _markdown().render(re.sub(r"<!--.*?-->\n?", "", mark_pairs(text), flags=re.S))
    body = re.sub(r'href="(?:\.\./)?(0\d_\w+)/README\.md"', r'href="../\1/index.html"', body)
    body = re.sub(r'<p><img src="([^"]+)" alt="([^"]*)" /></p>',
                  lambda m: f'<figure class="picture"><img src="{m.group(1)}" alt="{m.group(2)}">'
                            f"<figcaption>{m.group(2)}</figcaption></figure>", body)
    return fold(side_by_side(body))


CODE = re.compile(r'<pre><code class="language-(\w+)">(.*?)</code></pre>', re.S)


PAIR = re.compile(r"<!-- pair: (\S+) ([\w.]+) -->\n(?=<!-- excerpt: \S+ [\w.]+ -->\n```glsl\n)")
"""A README marks a GLSL excerpt as the counterpart of a Python one, named by its file and
name, on the line before it: ``<!-- pair: raymarch_core/march.py march -->``."""


class PairError(ValueError):
    """A README's pair mark names no Python excerpt of that README."""


def mark_pairs(text: str) -> str:
    """The README with each marked pair's two excerpts tagged (``<div data-pair>``, start and
    end, numbered), for ``side_by_side``; only marked pairs become tables."""
    edits = []  # (start, end, what goes there)
    for n, m in enumerate(PAIR.finditer(text), 1):
        at = text.rfind(f"<!-- excerpt: {m.group(1)} {m.group(2)} -->\n```python\n", 0, m.start())
        if at < 0:
            raise PairError(f"the pair mark {m.group(0).strip()} names no Python excerpt above it")
        edits += [(at, at, f'<div class="pair-start" data-pair="{n}"></div>\n\n'),
                  (m.start(), m.end(), f'<div class="pair-end" data-pair="{n}"></div>\n\n')]
    for start, end, what in sorted(edits, reverse=True):
        text = text[:start] + what + text[end:]
    return text


def side_by_side(body: str) -> str:
    """A Python excerpt and the GLSL excerpt the README marks as its pair (between them at most
    one quoted note of how the learner's function differs, and one paragraph): one table, a
    row a line, so that both wrap together and line k of one faces line k of the other."""
    pair = re.compile(r'<div class="pair-start" data-pair="(\d+)"></div>\s*'
                      r'<pre><code class="language-python">((?:(?!</code>).)*)</code></pre>\s*'
                      r'((?:<blockquote>(?:(?!</blockquote>).)*</blockquote>\s*)?(?:<p>(?:(?!</p>).)*</p>\s*)?)'
                      r'<div class="pair-end" data-pair="\1"></div>\s*'
                      r'<pre><code class="language-glsl">((?:(?!</code>).)*)</code></pre>', re.S)

    def table(m: re.Match) -> str:
        python, note, glsl = m.group(2).rstrip("\n").split("\n"), m.group(3) or "", m.group(4).rstrip("\n").split("\n")
        rows = "".join(f"<tr><td>{a}</td><td>{b}</td></tr>"
                       for a, b in zip(python + [""] * (len(glsl) - len(python)),
                                       glsl + [""] * (len(python) - len(glsl)), strict=True))
        return (f'{note}<table class="pair"><tr><th>Python (the reference)</th><th>GLSL (the fast path)</th></tr>'
                f"{rows}</table>")

    body = pair.sub(table, body)
    left = re.search(r'<div class="pair-(?:start|end)" data-pair="(\d+)"></div>', body)
    if left:
        raise PairError(f"pair {left.group(1)}: its Python and GLSL excerpts are not one after the other (at most a "
                        "quoted note and one paragraph between them)")
    return body


def fold(body: str) -> str:
    def maybe(m: re.Match) -> str:
        lines = m.group(2).count("\n")
        if lines <= FOLD:
            return m.group(0)
        return f"<details><summary>{m.group(1)}: {lines} lines (open)</summary>{m.group(0)}</details>"

    return CODE.sub(maybe, body)


# --- the cache -----------------------------------------------------------------------

class Cache:
    """Folders of rendered files under DIR/.cache/<key>, made once per key."""

    def __init__(self, root: Path, code: str) -> None:
        self.root = root
        self.code = code
        self.made = self.reused = 0

    def folder(self, what: str, make: Callable[[Path], None], *inputs: bytes | str) -> Path:
        digest = hashlib.sha256(self.code.encode())
        for value in (what, *inputs):
            digest.update(value if isinstance(value, bytes) else value.encode())
        folder = self.root / digest.hexdigest()[:20]
        if (folder / ".done").exists():
            self.reused += 1
            return folder
        if folder.exists():
            shutil.rmtree(folder)
        building = folder.with_name(folder.name + ".part")
        shutil.rmtree(building, ignore_errors=True)
        building.mkdir(parents=True)
        make(building)
        (building / ".done").write_text(what)
        building.rename(folder)
        self.made += 1
        return folder


# --- what the build writes, and what it must not overwrite ------------------------------

MANIFEST = "written.json"
"""In DIR/.cache/: each file the build wrote through ``Written``, with its SHA-256."""


class Written:
    """The door for the files a learner may edit (the lessons' .py files, the pages): each is
    written atomically, and its hash kept in the manifest.  On a rebuild, a file that was
    changed since the build wrote it (or a .py file the build never wrote) is left in place,
    and the new one is written beside it as NAME.new.SUFFIX, with a line saying so."""

    def __init__(self, out: Path, echo: Callable[[str], None]) -> None:
        self.out, self.echo = out, echo
        self.path = out / ".cache" / MANIFEST
        try:
            self.before = json.loads(self.path.read_text())
        except (OSError, ValueError):
            self.before = {}
        if not isinstance(self.before, dict):
            self.before = {}
        self.now: dict[str, str] = {}
        self.kept: list[str] = []

    def put(self, path: Path, data: bytes) -> None:
        from ..files import atomic_path

        name = path.relative_to(self.out).as_posix()
        digest = hashlib.sha256(data).hexdigest()
        if path.is_file() and not path.is_symlink():
            current = hashlib.sha256(path.read_bytes()).hexdigest()
            known = self.before.get(name)
            if current != digest and (current != known if known else path.suffix == ".py"):
                beside = path.with_name(f"{path.stem}.new{path.suffix}")
                self.echo(f"  kept {name}: it was changed since the workbook wrote it; the new one is "
                          f"{beside.relative_to(self.out).as_posix()}")
                self.kept.append(name)
                self.now[name] = known or current
                path = beside
                name = beside.relative_to(self.out).as_posix()
        if path.is_symlink():  # replaced, never written through (scan_links refused those leading out)
            path.unlink()
        with atomic_path(path) as temporary:
            temporary.write_bytes(data)
        self.now[name] = digest

    def copy(self, source: Path, path: Path) -> None:
        self.put(path, source.read_bytes())

    def save(self) -> None:
        from ..files import write_text

        self.path.parent.mkdir(parents=True, exist_ok=True)
        write_text(self.path, json.dumps({**self.before, **self.now}, indent=1, sort_keys=True))


def scan_links(out: Path) -> None:
    """Refuse, before any work, a DIR holding a symbolic link that leads out of it: the build
    would write through it to a file outside DIR."""
    import os

    from ..files import OutputError, printable

    root = out.resolve()
    for folder, dirs, files in os.walk(out):
        for name in [*dirs, *files]:
            path = Path(folder) / name
            if path.is_symlink() and not Path(os.path.realpath(path)).is_relative_to(root):
                raise OutputError(f"-o {printable(str(out))}: {printable(str(path))} is a symbolic link to "
                                  f"{printable(os.path.realpath(path))}, out of the folder; the workbook writes "
                                  "only inside it (remove the link, or choose another folder)")


def copy_tree(source: Path, target: Path) -> None:
    for path in source.rglob("*"):
        if path.is_file() and path.name not in (".done", PARITY):
            destination = target / path.relative_to(source)
            destination.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(path, destination)


# --- the live figure -------------------------------------------------------------------

SHADING_BUTTONS = ("mask", "depth", "steps", "normals", "flat", "lit")


def live_data(scene_path: Path, width: int, height: int) -> dict:
    """What live.js needs for one scene: its live shader, options, setting and uniforms."""
    from ..camera import sub_pixels
    from ..engines.gl import uniform_values
    from ..engines.glsl.live import SETTINGS_MARK, VERTEX_SHADER_ES, Options, Setting, live_source
    from ..scene import load_scene

    scene = load_scene(scene_path).with_render(width=width, height=height)
    options, r = Options.of(scene), scene.render
    uniforms = {k: list(v) if isinstance(v, tuple) else v for k, v in uniform_values(scene, width, height).items()}
    return {
        "name": scene_path.stem, "width": width, "height": height, "shader": live_source(scene),
        "vertex": VERTEX_SHADER_ES, "mark": SETTINGS_MARK,
        "options": {"shadings": list(options.shadings), "shadows": list(options.shadows), "mirrors": options.mirrors},
        "setting": vars(Setting.of(scene)) | {"shadows": r.shadows if len(options.shadows) > 1 else "none"},
        "knobs": {"epsilon": r.epsilon, "normal_epsilon": r.normal_epsilon, "soft_shadow_k": r.soft_shadow_k,
                  "relaxation": r.relaxation if r.relaxation != 1.0 else 1.5},
        "uniforms": uniforms, "samples": r.samples, "offsets": sub_pixels(r.samples) if r.samples > 1 else [],
        "camera": {"position": list(scene.camera.position), "target": list(scene.camera.target),
                   "up": list(scene.camera.up)},
    }


def _slider(knob: str, label: str, lo: float, hi: float, step: float, value: float, log: bool = False) -> str:
    import math

    shown = f"{value:.0e}" if log else f"{value:g}"
    position = math.log10(value) if log else value
    return (f'<label>{label} <input type="range" data-knob="{knob}"{" data-log=1" if log else ""} min="{lo}" '
            f'max="{hi}" step="{step}" value="{position:g}"><output>{shown}</output></label>')


def live_figure(data: dict, stills: str, lesson: int) -> str:
    name, options, setting, knobs = data["name"], data["options"], data["setting"], data["knobs"]
    shading = "".join(f'<button data-shading="{s}">{s}</button>' for s in SHADING_BUTTONS)
    shadows = "".join(f'<button data-shadows="{s}">{s}</button>' for s in options["shadows"]) \
        if len(options["shadows"]) > 1 else ""
    sliders = [_slider("max_steps", "max_steps", 1, 512, 1, setting["max_steps"]),
               _slider("epsilon", "epsilon", -7, -1, 0.5, knobs["epsilon"], log=True)]
    if lesson >= 3:
        sliders.append(_slider("normal_epsilon", "normal_epsilon", -7, -1, 0.5, knobs["normal_epsilon"], log=True))
    if len(options["shadows"]) > 1:
        sliders.append(_slider("soft_shadow_k", "soft shadow k", 1, 64, 1, knobs["soft_shadow_k"]))
    if options["mirrors"]:
        sliders.append(_slider("max_bounces", "max_bounces", 0, 8, 1, setting["max_bounces"]))
    sliders.append(_slider("relaxation", "relaxation", 1.0, 1.9, 0.1, 1.0 if not setting["relaxed"]
                           else knobs["relaxation"]))
    n = data["samples"]
    antialias = f'<button class="antialias">{n} x {n} rays a pixel</button>' if n > 1 else ""
    legend = LEGENDS.get(setting["shading"])
    legend_html = (f'<p class="legend">{legend[0]}: {legend[2]} <span class="bar" style="background:{legend[1]}">'
                   f"</span> {legend[3]}</p>") if legend else ""
    payload = json.dumps(data).replace("</", "<\\/")
    return f"""<figure class="live" data-scene="{name}" id="live-{name}">
<div class="views">
<div><canvas width="{data['width']}" height="{data['height']}"
 aria-label="{name}, live: drag to orbit, wheel to zoom"></canvas>
<figcaption><strong>{name}</strong>, live in this page (WebGL2, the gl engine's own shader for this setting):
drag to orbit, wheel to zoom</figcaption></div>
<div><img src="images/{name}/reference.png" alt="{name}: the reference render at the scene's own view">
<figcaption>the reference (float64 Python) at the scene's own view</figcaption></div>
</div>
<div class="controls">{shading}{shadows}{antialias}<button class="reset">reset view</button></div>
<div class="controls">{''.join(sliders)}</div>
<p class="status">the live canvas needs JavaScript and WebGL2; without them the still pictures below remain</p>
<pre class="log"></pre>
{legend_html}
{stills}
<script type="application/json" id="scene-{name}">{payload}</script>
</figure>"""


def stills_html(name: str, kind: str) -> str:
    return (f'<div class="stills">'
            f'<figure><img src="images/{name}/gl.png" alt="{name}: rendered by the gl engine ({kind})">'
            f"<figcaption>the gl engine (float32 GLSL through moderngl)</figcaption></figure>"
            f'<figure><img src="images/{name}/diff.png" alt="{name}: where the reference and gl differ">'
            f"<figcaption>their difference</figcaption></figure></div>{DIFF_LEGEND}")


PICTURES = re.compile(r"(## The pictures\n)(.*?)(?=\n## )", re.S)


def with_live_figures(text: str) -> str:
    """The README's table of pictures, replaced by a marker for the live figures."""
    def swap(m: re.Match) -> str:
        kept = "\n".join(line for line in m.group(2).splitlines() if not line.startswith("|"))
        return m.group(1) + kept + "\n\nLIVE-FIGURES-HERE\n"

    return PICTURES.sub(swap, text, count=1)


# --- the pages -------------------------------------------------------------------------

SERVE_LINE = ("The exercises need the pages served: raymarch workbook -o DIR --serve (opened from a file, the page "
              "keeps its text, pictures and live scenes).")
LOADER = ("<script>if (location.protocol !== 'file:') {{ const s = document.createElement('script'); "
          "s.type = 'module'; s.src = '{src}'; document.body.append(s); }}</script>\n")
"""The panel's module, loaded only where it can be: a module script from file:// is refused
with a console error, and the page's one line says what to do instead."""
EARLY_WORKER = ("<script>if (location.protocol !== 'file:') {{ const w = new Worker('{src}', {{ type: 'module' }}); "
                "w.started = Math.round(performance.now()); w.early = []; w.onmessage = (e) => w.early.push(e.data); "
                "w.onerror = (e) => {{ e.preventDefault(); w.early.push(JSON.stringify({{ failed: e.message || "
                "'the worker did not start' }})); }}; window.raymarchWorker = w; }}</script>")
"""The grader's worker, started in the page's head: Pyodide's start is the long wait, and it
need not wait for the live scenes and the editor; exercise.js adopts it and reads what it
said meanwhile."""


def exercise_panel(lesson) -> str:
    """The lesson's exercise panel: the editor, Check, the verdict and the check picture
    (assets/exercise.js fills it; from file:// it says the one line and stays closed)."""
    from .guard import grader_seconds

    names = ", ".join(f"<code>{html.escape(ex.signature)}</code>" for ex in EXERCISES[lesson.number])
    return (f'\n<section class="exercise" data-lesson="{lesson.number}" data-seconds="{grader_seconds():g}">'
            f"<h2>Your turn: lesson {lesson.number}'s exercise in this page</h2>"
            f"<p>Write {names} below; Check grades them with the project's own grader, running in this page "
            f"(Pyodide), as <code>raymarch lesson {lesson.number} --check exercise.py</code> does. Your text is saved "
            "in this browser as you type.</p>"
            f'<p class="exercise-status">{SERVE_LINE}</p>'
            '<div class="exercise-body" hidden><div class="editor"></div>'
            '<p class="buttons"><button data-do="check">Check</button> <button data-do="reset">Reset to the stub'
            '</button> <button data-do="undo" disabled>Undo the reset</button> <button data-do="download">Download'
            '</button> <button data-do="all">Download all (mymarcher.py)</button> '
            '<label>Open a file <input type="file" accept=".py"></label> '
            '<button data-do="corrupted" hidden>Download the damaged save</button></p>'
            '<pre class="verdict"></pre>'
            '<canvas class="check-picture" width="640" height="480"></canvas>'
            "<p>Above: the reference | yours; below: the difference | your march's steps.</p></div></section>\n")


def page(title: str, body: str, nav: str, live: bool = False, panel: bool = False) -> str:
    script = '<script src="../live.js"></script>\n' if live else ""
    if panel:
        script += LOADER.format(src="../assets/exercise.js")

    return (f'<!doctype html>\n<html lang="en"><head><meta charset="utf-8">'
            f'<meta name="viewport" content="width=device-width, initial-scale=1">'
            f'<link rel="icon" href="data:,"><title>{html.escape(title)}</title>'
            f"{EARLY_WORKER.format(src='../assets/worker.js') if panel else ''}"
            f"<style>{STYLE}</style></head>\n<body>\n<nav>{nav}</nav>\n{body}\n{CHECK}\n{script}</body></html>\n")


LEARN = {
    1: "shoot a ray through each pixel and march it by the distance the SDF promises is empty",
    2: "write the sphere, box, plane and torus as distances, and move, turn and scale them",
    3: "estimate the normal, light the surface (Lambert, Blinn-Phong) and march shadow rays",
    4: "follow a ray into mirrors, bounce after bounce",
    5: "combine solids with min, max and smooth min: union, intersection, difference",
    6: "go beyond the seed: a capsule, round, onion, repetition, a twist and its bound, ambient occlusion "
       "and anti-aliasing",
}


PARITY = ".parity"
"""In a scene's cached folder: "passed", or "failed" where gl was over the tolerance."""


def build(out: Path, size: str = "320x240", pictures: Callable[[Path, Path], bool] | None = None,
          echo: Callable[[str], None] = lambda text: None, failed: list[Path] | None = None) -> list[Path]:
    """Write the workbook into ``out``; ``pictures(scene_path, folder)`` makes a scene's
    reference.png, gl.png and diff.png in folder and says whether gl is within the
    tolerance (cached: see Cache).  ``failed`` gets every scene over it, the cached ones
    included, so an unchanged rebuild gives the first build's verdict."""

    def pictures_and_verdict(scene_path: Path, where: Path) -> None:
        passed = pictures(scene_path, where)
        (where / PARITY).write_text("failed" if passed is False else "passed")

    from ..paths import lesson_scenes
    from .diagrams import DIAGRAMS
    from .mistakes import what_goes_wrong

    width, height = (int(v) for v in size.lower().split("x"))
    if out.exists():
        scan_links(out)
    out.mkdir(parents=True, exist_ok=True)
    written = Written(out, echo)
    cache = Cache(out / ".cache", code_hash())
    copy_tree(cache.folder("what goes wrong", what_goes_wrong), out)
    for folder, items in DIAGRAMS.items():
        for name, make in items:
            copy_tree(cache.folder(f"diagram {name}", lambda where, make=make, f=folder, n=name:
                                   make(where / f / "images" / n)), out)
    written.copy(package_file("course", "live.js"), out / "live.js")
    from .assets import install

    exercises = install(out, out / ".cache", echo)
    scene_files = {p.stem: p for p in lesson_scenes()}
    pages = []
    for lesson in LESSONS:
        folder = out / lesson.folder
        folder.mkdir(parents=True, exist_ok=True)
        for name in ("exercise.py", "solution.py"):
            written.copy(lesson.path / name, folder / name)
        figures = []
        for scene_path in lesson.scenes:
            reused = cache.reused
            made = cache.folder(f"pictures {scene_path.stem}",
                                lambda where, p=scene_path: pictures_and_verdict(p, where), scene_path.read_bytes(),
                                size)
            if (made / PARITY).is_file() and (made / PARITY).read_text() == "failed":
                if cache.reused > reused:  # said when it was made; said again, from the cache
                    echo(f"  {scene_path.parent.name}/{scene_path.stem}: OVER THE TOLERANCE (as when it was "
                         f"rendered; the cached verdict)")
                if failed is not None:
                    failed.append(scene_path)
            copy_tree(made, folder / "images" / scene_path.stem)
            data = live_data(scene_files[scene_path.stem], width, height)
            figures.append(live_figure(data, stills_html(scene_path.stem, size), lesson.number))
            echo(f"  {lesson.folder}/{scene_path.stem}")
        nav = '<a href="../index.html">Contents</a>'
        if lesson.number > 1:
            nav += f' · <a href="../{LESSONS[lesson.number - 2].folder}/index.html">previous</a>'
        if lesson.number < len(LESSONS):
            nav += f' · <a href="../{LESSONS[lesson.number].folder}/index.html">next</a>'
        text = with_live_figures((lesson.path / "README.md").read_text())
        body = markdown(text).replace("<p>LIVE-FIGURES-HERE</p>", "\n".join(figures))
        if exercises:
            body += exercise_panel(lesson)
        target = folder / "index.html"
        written.put(target, page(f"Lesson {lesson.number}: {lesson.title}", body, nav, live=True,
                                 panel=exercises).encode())
        pages.append(target)
    written.put(out / "index.html", index_page(exercises).encode())
    written.save()
    echo(f"  renders: {cache.made} made, {cache.reused} reused from {out / '.cache'}")
    return [out / "index.html", *pages]


PROGRESS = """<script>
(function () {  // each exercise's state from the last check in this browser (assets/exercise.js saves it)
  let all = {};
  try { all = JSON.parse(localStorage.getItem("raymarch:progress") || "{}") || {}; } catch (err) { all = {}; }
  document.querySelectorAll("ul.progress").forEach((list) => {
    const got = all[list.dataset.lesson] || {};
    list.querySelectorAll("li").forEach((item) => {
      const value = got[item.dataset.name];
      item.dataset.state = value === true ? "passed" : value === false ? "failed" : "not tried";
      item.querySelector(".state").textContent = item.dataset.state;
    });
  });
})();
</script>
"""


def progress_list(lesson) -> str:
    items = "".join(f'<li data-name="{ex.name}"><code>{ex.name}</code>: <span class="state">not tried</span></li>'
                    for ex in EXERCISES[lesson.number])
    return f'<ul class="progress" data-lesson="{lesson.number}">{items}</ul>'


def index_page(exercises: bool = False) -> str:
    items = []
    for lesson in LESSONS:
        first = lesson.cover or lesson.scenes[0].stem
        items.append(f'<li><a href="{lesson.folder}/index.html">'
                     f'<img src="{lesson.folder}/images/{first}/reference.png" alt="lesson {lesson.number}: {first}">'
                     f'</a><div><a href="{lesson.folder}/index.html">'
                     f"<strong>Lesson {lesson.number}: {html.escape(lesson.title)}</strong></a> "
                     + (f"(<em>{html.escape(lesson.french)}</em>)" if lesson.french else "")
                     + f"<br>You will {LEARN[lesson.number]}."
                     + (progress_list(lesson) if exercises else "") + "</div></li>")
    body = ("<h1>The ray-marching workbook</h1>\n<p>Sphere tracing signed distance functions, lesson by lesson. "
            "Every scene runs live in its page, in WebGL2, with the very shader the gl engine compiles, beside the "
            "pure-Python reference's picture; every picture and diagram is drawn by the code as it is.</p>\n"
            f'<ol class="lessons">{"".join(items)}</ol>')
    return page("The ray-marching workbook", body + (PROGRESS if exercises else ""), "")
