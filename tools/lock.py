"""The lock files in constraints/: what an environment holds, written down or compared.

    python tools/lock.py write VENV constraints/main.txt     the versions VENV holds, as the lock
    python tools/lock.py diff VENV constraints/main.txt      what VENV holds that the lock does not

The Makefile installs through the locks (``pip install -c``); tools/check-latest.sh makes
scratch environments with the newest releases and uses ``diff`` to say what moved, and
``write`` (with --update) once the suite has passed there.  Standard library only.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

LEFT_OUT = {"setuptools", "wheel"}
"""They only build the editable install, inside pip's isolated build, which -c does not reach."""

WHAT = {"main.txt": "`make test` (the main suite)", "blender.txt": "`make test`'s Blender suite (tests/blender)"}


def frozen(venv: Path) -> dict[str, str]:
    """{name: version} of every distribution installed in ``venv`` but the project itself."""
    out = subprocess.run([str(venv / "bin" / "python"), "-m", "pip", "freeze", "--all", "--exclude-editable"],
                         capture_output=True, text=True, check=True).stdout
    pins = {}
    for line in out.splitlines():
        name, _, version = line.partition("==")
        if version and name.lower() not in LEFT_OUT:
            pins[name] = version
    return pins


def read(lock: Path) -> dict[str, str]:
    pins = {}
    for line in lock.read_text().splitlines():
        line = line.split("#", 1)[0].strip()
        if line:
            name, _, version = line.partition("==")
            pins[name.strip()] = version.strip()
    return pins


def write(venv: Path, lock: Path) -> None:
    what = WHAT.get(lock.name, "the suite")
    head = (f"# {lock.as_posix()}: the exact versions {what} last passed with\n"
            f"# (CPython 3.11, Linux x86-64).  The Makefile installs through it (pip install -c);\n"
            "# pyproject.toml states the compatible ranges.  Written by tools/check-latest.sh --update,\n"
            "# which installs the newest releases, runs the suite, and writes this only when it passes.\n"
            "# setuptools is left out: it only builds the editable install, in pip's isolated build.\n")
    body = "".join(f"{name}=={version}\n" for name, version in sorted(frozen(venv).items(), key=lambda p: p[0].lower()))
    temporary = lock.with_suffix(".tmp")
    temporary.write_text(head + body)
    temporary.replace(lock)


def diff(venv: Path, lock: Path) -> list[str]:
    """One line per distribution whose version differs, is new, or is gone."""
    now, pinned = frozen(venv), read(lock)
    lower = {k.lower(): v for k, v in pinned.items()}
    lines = []
    for name, version in sorted(now.items(), key=lambda p: p[0].lower()):
        old = lower.pop(name.lower(), None)
        if old is None:
            lines.append(f"{name}: new, {version}")
        elif old != version:
            lines.append(f"{name}: {old} -> {version}")
    lines += [f"{name}: {version} -> not installed" for name, version in sorted(lower.items())]
    return lines


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("action", choices=["write", "diff"])
    parser.add_argument("venv", type=Path)
    parser.add_argument("lock", type=Path)
    args = parser.parse_args(argv)
    if args.action == "write":
        write(args.venv, args.lock)
        print(f"wrote {args.lock}")
        return 0
    lines = diff(args.venv, args.lock)
    print(f"{args.lock}: " + ("the newest releases are the locked ones" if not lines else
                              f"{len(lines)} distributions differ from the lock"))
    for line in lines:
        print(f"  {line}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
