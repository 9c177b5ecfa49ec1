"""Build the Blender extension: blender_addon/ plus its wheels plus the shared loader, zipped.

    python tools/build_extension.py [-o dist/]

1. Downloads the manifold3d wheels named in blender_manifest.toml for Blender's
   Python (CPython 3.11, Blender 4.2 to 5.0) into blender_addon/wheels/ (pip
   download; skipped when they are there already).
2. Copies the standard-library-only modules of raymarch_core (the scene loader, the
   node registry and what they use) into the extension as the subpackage
   ``raymarch_core``: the add-on reads scenes through the same code, copied by this
   script, never by hand.
3. Writes dist/<id>-<version>.zip with blender_manifest.toml at its root, as Blender's
   "Install from Disk" expects.
"""

from __future__ import annotations

import argparse
import re
import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
ADDON = ROOT / "blender_addon"
CORE = ROOT / "raymarch_core"
VENDORED = ["__init__", "vec", "limits", "schema", "nodes", "sdf", "transform", "csg", "camera", "scene", "compile",
            "mesh"]
"""The modules the add-on needs; all standard library only (tests/test_imports.py checks)."""


def manifest() -> dict:
    return tomllib.loads((ADDON / "blender_manifest.toml").read_text())


def download_wheels(wheels: list[str]) -> None:
    folder = ADDON / "wheels"
    folder.mkdir(exist_ok=True)
    for wheel in wheels:
        path = ADDON / wheel
        if path.exists():
            continue
        name, version = re.match(r"([A-Za-z0-9_.]+?)-([0-9][^-]*)-", Path(wheel).name).groups()
        platforms = re.findall(r"(manylinux_\d+_\d+_x86_64|manylinux\d+_x86_64|win_amd64|macosx_[\w.]+)",
                               Path(wheel).name)
        command = [sys.executable, "-m", "pip", "download", "--quiet", "--no-deps", "--only-binary=:all:",
                   "--python-version", "3.11", "--implementation", "cp", "-d", str(folder),
                   f"{name}=={version}"]
        for platform in platforms:
            command += ["--platform", platform]
        subprocess.run(command, check=True)
        if not path.exists():
            raise SystemExit(f"pip did not produce {path}")


def build(out: Path) -> Path:
    info = manifest()
    download_wheels(info.get("wheels", []))
    out.mkdir(parents=True, exist_ok=True)
    target = out / f"{info['id']}-{info['version']}.zip"
    temporary = target.with_suffix(".partial")
    with zipfile.ZipFile(temporary, "w", zipfile.ZIP_DEFLATED) as z:
        for path in sorted(ADDON.rglob("*")):
            rel = path.relative_to(ADDON)
            skip = "__pycache__" in rel.parts or path.suffix in (".zip", ".pyc") or rel.name == "README.md"
            if path.is_dir() or skip:
                continue
            z.write(path, rel.as_posix())
        for name in VENDORED:
            z.write(CORE / f"{name}.py", f"raymarch_core/{name}.py")
    temporary.replace(target)
    return target


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-o", "--out", default=str(ROOT / "dist"), help="output folder (default dist/)")
    args = parser.parse_args()
    print(build(Path(args.out)))


if __name__ == "__main__":
    main()
