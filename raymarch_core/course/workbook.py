"""``raymarch workbook -o DIR``: the lessons as HTML, with pictures rendered afresh.

Each lesson README becomes one page (a small Markdown subset: headings, paragraphs,
lists, code blocks, tables, images, links, inline code, bold and italics); its
pictures are rendered again by both engines into the same relative paths, so every
picture in the workbook is the code's, today.  An index page links the lessons.
Each page checks, once loaded, that all its images decoded, and writes the count
into ``<body data-images="loaded/total">`` (the test reads it from a headless browser).
"""

from __future__ import annotations

import html
import re
from pathlib import Path

from .lessons import LESSONS

STYLE = """body{font:16px/1.5 system-ui,sans-serif;max-width:60rem;margin:2rem auto;padding:0 1rem;color:#222}
pre{background:#f4f4f4;padding:.8rem;overflow:auto}code{font-family:ui-monospace,monospace}
table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:.3rem .5rem;vertical-align:top}
img{max-width:100%;image-rendering:pixelated}nav{margin-bottom:1rem}
.pair{display:grid;grid-template-columns:1fr 1fr;gap:1rem}.pair>div{min-width:0}.pair pre{font-size:12px}"""
CHECK = """<script>
window.addEventListener('load', function () {
  var images = Array.prototype.slice.call(document.images);
  var loaded = images.filter(function (i) { return i.complete && i.naturalWidth > 0; }).length;
  document.body.setAttribute('data-images', loaded + '/' + images.length);
});
</script>"""


def inline(text: str) -> str:
    text = html.escape(text, quote=False)
    text = re.sub(r"`([^`]+)`", r"<code>\1</code>", text)
    text = re.sub(r"!\[([^\]]*)\]\(([^)]+)\)", r'<img alt="\1" src="\2">', text)
    text = re.sub(r"\[([^\]]+)\]\(([^)]+)\)", lambda m: f'<a href="{link(m.group(2))}">{m.group(1)}</a>', text)
    text = re.sub(r"\*\*([^*]+)\*\*", r"<strong>\1</strong>", text)
    return re.sub(r"(?<![*\w])\*([^*\s][^*]*)\*(?!\w)", r"<em>\1</em>", text)


def link(target: str) -> str:
    """Links between lesson READMEs become links between pages."""
    return re.sub(r"(?:\.\./)?(0\d_\w+)/README\.md$", r"../\1/index.html", target)


def markdown(text: str) -> str:
    out: list[str] = []
    lines = re.sub(r"<!--.*?-->", "", text, flags=re.S).splitlines()
    k = 0
    while k < len(lines):
        line = lines[k]
        if line.startswith("```"):
            language = line[3:].strip()
            body = []
            k += 1
            while k < len(lines) and not lines[k].startswith("```"):
                body.append(lines[k])
                k += 1
            out.append(f'<pre><code class="{language}">' + html.escape("\n".join(body)) + "</code></pre>")
        elif line.startswith("    ") and line.strip():
            body = []
            while k < len(lines) and (lines[k].startswith("    ") or not lines[k].strip()):
                body.append(lines[k][4:])
                k += 1
            out.append("<pre><code>" + html.escape("\n".join(body).rstrip()) + "</code></pre>")
            continue
        elif m := re.match(r"(#{1,4}) (.*)", line):
            level = len(m.group(1))
            out.append(f"<h{level}>{inline(m.group(2))}</h{level}>")
        elif line.startswith("|"):
            rows = []
            while k < len(lines) and lines[k].startswith("|"):
                rows.append([c.strip() for c in lines[k].strip().strip("|").split("|")])
                k += 1
            head, body = rows[0], [r for r in rows[1:] if not set("".join(r)) <= set("-: ")]
            out.append("<table><tr>" + "".join(f"<th>{inline(c)}</th>" for c in head) + "</tr>"
                       + "".join("<tr>" + "".join(f"<td>{inline(c)}</td>" for c in r) + "</tr>" for r in body)
                       + "</table>")
            continue
        elif re.match(r"[*-] ", line):
            items = []
            while k < len(lines) and (re.match(r"[*-] ", lines[k]) or lines[k].startswith("  ")):
                if re.match(r"[*-] ", lines[k]):
                    items.append(lines[k][2:])
                else:
                    items[-1] += " " + lines[k].strip()
                k += 1
            out.append("<ul>" + "".join(f"<li>{inline(i)}</li>" for i in items) + "</ul>")
            continue
        elif line.strip():
            para = [line]
            while k + 1 < len(lines) and lines[k + 1].strip() and not re.match(r"(#|\||```|[*-] |    )",
                                                                               lines[k + 1]):
                k += 1
                para.append(lines[k])
            out.append(f"<p>{inline(' '.join(para))}</p>")
        k += 1
    return "\n".join(side_by_side(out))


def side_by_side(blocks: list[str]) -> list[str]:
    """A Python excerpt followed (after at most one paragraph) by its GLSL: two columns."""
    out: list[str] = []
    k = 0
    while k < len(blocks):
        here = blocks[k]
        if here.startswith('<pre><code class="python">'):
            ahead = blocks[k + 1:k + 3]
            if ahead and ahead[0].startswith('<pre><code class="glsl">'):
                out.append(f'<div class="pair"><div>{here}</div><div>{ahead[0]}</div></div>')
                k += 2
                continue
            if len(ahead) == 2 and ahead[0].startswith("<p>") and ahead[1].startswith('<pre><code class="glsl">'):
                out.append(f'<div class="pair"><div>{here}</div><div>{ahead[0]}{ahead[1]}</div></div>')
                k += 3
                continue
        out.append(here)
        k += 1
    return out


def page(title: str, body: str, nav: str) -> str:
    return (f"<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{html.escape(title)}</title>"
            f"<style>{STYLE}</style></head>\n<body>\n<nav>{nav}</nav>\n{body}\n{CHECK}\n</body></html>\n")


def build(out: Path, size: str = "160x120", render=None) -> list[Path]:
    """Write the workbook into ``out``; ``render(scene_path, folder)`` makes a scene's pictures."""
    from ..files import write_text
    from .lessons import what_goes_wrong

    out.mkdir(parents=True, exist_ok=True)
    what_goes_wrong(out)
    pages = []
    for lesson in LESSONS:
        folder = out / lesson.folder
        for scene in lesson.scenes:
            render(scene, folder / "images" / scene.stem)
        nav = '<a href="../index.html">Contents</a>'
        if lesson.number > 1:
            nav += f' · <a href="../{LESSONS[lesson.number - 2].folder}/index.html">previous</a>'
        if lesson.number < len(LESSONS):
            nav += f' · <a href="../{LESSONS[lesson.number].folder}/index.html">next</a>'
        text = (lesson.path / "README.md").read_text()
        target = folder / "index.html"
        write_text(target, page(f"Lesson {lesson.number}: {lesson.title}", markdown(text), nav))
        pages.append(target)
    items = "".join(f'<li><a href="{lesson.folder}/index.html">Lesson {lesson.number}: {html.escape(lesson.title)}'
                    f"</a> (<em>{html.escape(lesson.french)}</em>)</li>" for lesson in LESSONS)
    index = out / "index.html"
    write_text(index, page("The ray-marching workbook", "<h1>The ray-marching workbook</h1>\n<p>Sphere tracing "
                          "signed distance functions, lesson by lesson; every picture rendered by the code as it "
                          f"is.</p>\n<ol>{items}</ol>", ""))
    return [index, *pages]
