"""What the workbook's exercise panel needs beside the pages, fetched at build time:

* Pyodide, the npm package ``pyodide`` at exactly ``PYODIDE_VERSION``, its tarball checked
  against the registry's ``dist.integrity`` (``PYODIDE_INTEGRITY``) before a byte is used;
* the editor, CodeMirror 6, bundled once by esbuild from the exact versions that
  web/editor/package-lock.json pins (``npm ci`` checks each against its integrity);
* ``raymarch.zip``: this package's pure-Python files and the scenes the grader draws,
  which the page's worker unpacks into Pyodide (so it works from a pip install too).

Each is kept in DIR/.cache/assets/ under its version (or its lock's hash), so an unchanged
rebuild copies files and fetches nothing.  With no network, no npm, or RAYMARCH_OFFLINE=1,
``install`` says so in one line and returns False: the pages are written without the panel.
"""

from __future__ import annotations

import base64
import hashlib
import io
import json
import os
import shutil
import subprocess
import tarfile
import urllib.request
import zipfile
from pathlib import Path

from ..paths import package_file

PYODIDE_VERSION = "0.29.5"
PYODIDE_INTEGRITY = "sha512-TkYrUv9m8QmfImADKRmpwZulL48E0uUaBSO+dvRQKyAJc0qh9gu7jn8btyHPh3NZm1r2IH2YrJhIr7Q2B9urAw=="
PYODIDE_FILES = ("pyodide.mjs", "pyodide.asm.js", "pyodide.asm.wasm", "python_stdlib.zip", "pyodide-lock.json")
REGISTRY = "https://registry.npmjs.org"
WEB = package_file("course", "web")


class AssetError(RuntimeError):
    """An asset could not be had: the one line the build prints."""


def install(out: Path, cache: Path, echo=lambda text: None) -> bool:
    """Write out/assets/ (Pyodide, the editor, the worker, raymarch.zip); False, having said
    why in one line, when they cannot be had."""
    if os.environ.get("RAYMARCH_OFFLINE") == "1":
        echo("  exercise panel: left out (RAYMARCH_OFFLINE=1): the pages keep their text, pictures and live scenes")
        return False
    target = out / "assets"
    try:
        pyodide = unpacked_pyodide(cache / "assets")
        editor = bundled_editor(cache / "assets")
    except AssetError as err:
        echo(f"  exercise panel: left out: {err}")
        return False
    shutil.rmtree(target, ignore_errors=True)
    (target / "pyodide").mkdir(parents=True)
    manifest = {}
    for name in PYODIDE_FILES:
        shutil.copyfile(pyodide / name, target / "pyodide" / name)
        manifest[name] = hashlib.sha256((target / "pyodide" / name).read_bytes()).hexdigest()
    (target / "pyodide" / "manifest.json").write_text(json.dumps(manifest, indent=1))
    shutil.copyfile(editor, target / "editor.js")
    for name in ("worker.js", "exercise.js"):
        shutil.copyfile(WEB / name, target / name)
    package_zip(target / "raymarch.zip")
    return True


def tarball(name: str, version: str, integrity: str, cache: Path) -> bytes:
    """The npm package's tarball, from the cache or the registry, checked against ``integrity``."""
    path = cache / f"{name}-{version}.tgz"
    data = path.read_bytes() if path.exists() else None
    if data is None:
        url = f"{REGISTRY}/{name}/-/{name}-{version}.tgz"
        try:
            with urllib.request.urlopen(url, timeout=60) as response:
                data = response.read()
        except OSError as err:
            raise AssetError(f"{url} could not be fetched ({err}); build again with the network, or set "
                             "RAYMARCH_OFFLINE=1 to leave the panel out quietly") from None
    algorithm, _, digest = integrity.partition("-")
    if base64.b64encode(hashlib.new(algorithm, data).digest()).decode() != digest:
        path.unlink(missing_ok=True)
        raise AssetError(f"{name} {version}: the tarball does not match the registry's integrity {integrity[:20]}...")
    cache.mkdir(parents=True, exist_ok=True)
    if not path.exists():
        path.write_bytes(data)
    return data


def unpacked_pyodide(cache: Path) -> Path:
    folder = cache / f"pyodide-{PYODIDE_VERSION}"
    if all((folder / name).exists() for name in PYODIDE_FILES):
        return folder
    data = tarball("pyodide", PYODIDE_VERSION, PYODIDE_INTEGRITY, cache)
    building = folder.with_name(folder.name + ".part")
    shutil.rmtree(building, ignore_errors=True)
    building.mkdir(parents=True)
    with tarfile.open(fileobj=io.BytesIO(data), mode="r:gz") as archive:
        for name in PYODIDE_FILES:
            member = archive.extractfile(f"package/{name}")
            if member is None:
                raise AssetError(f"pyodide {PYODIDE_VERSION}: its tarball has no {name}")
            (building / name).write_bytes(member.read())
    shutil.rmtree(folder, ignore_errors=True)
    building.rename(folder)
    return folder


def bundled_editor(cache: Path) -> Path:
    """editor.js, CodeMirror 6 and its Python mode as one ES module, bundled by esbuild."""
    lock = (WEB / "editor" / "package-lock.json").read_bytes()
    key = hashlib.sha256(lock + (WEB / "editor" / "entry.js").read_bytes()).hexdigest()[:16]
    folder = cache / f"editor-{key}"
    if (folder / "editor.js").exists():
        return folder / "editor.js"
    npm = shutil.which("npm")
    if npm is None:
        raise AssetError("npm is missing (tools/install-system.sh installs node and npm), so the editor cannot be "
                         "bundled")
    building = folder.with_name(folder.name + ".part")
    shutil.rmtree(building, ignore_errors=True)
    building.mkdir(parents=True)
    for name in ("package.json", "package-lock.json", "entry.js"):
        shutil.copyfile(WEB / "editor" / name, building / name)
    for command in ([npm, "ci", "--no-audit", "--no-fund", "--loglevel=error"],
                    [str(building / "node_modules" / ".bin" / "esbuild"), "entry.js", "--bundle", "--format=esm",
                     "--minify", "--log-level=error", "--outfile=editor.js"]):
        result = subprocess.run(command, cwd=building, capture_output=True, text=True)
        if result.returncode != 0:
            last = (result.stderr or result.stdout).strip().splitlines()[-1:] or ["no message"]
            raise AssetError(f"the editor could not be bundled: {Path(command[0]).name} {command[1]}: {last[0]}")
    folder.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(building / "editor.js", folder / "editor.js")
    shutil.rmtree(building, ignore_errors=True)
    return folder / "editor.js"


def package_zip(path: Path) -> None:
    """raymarch_core's Python files, the lessons' exercise files and the scenes, as the
    checkout lays them out (the worker unpacks them into one folder, where paths.py finds
    scenes/ and lessons/ beside raymarch_core/), from a checkout or an install alike."""
    from ..paths import COURSE, PACKAGE

    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as archive:
        for source in sorted(PACKAGE.rglob("*.py")):
            inside = source.relative_to(PACKAGE)
            if "_course" not in inside.parts and "__pycache__" not in inside.parts:
                archive.write(source, f"raymarch_core/{inside.as_posix()}")
        for pattern in ("scenes/**/*.toml", "lessons/*/exercise.py", "lessons/*/solution.py"):
            for source in sorted(COURSE.glob(pattern)):
                archive.write(source, source.relative_to(COURSE).as_posix())
