"""The build's one step beyond pyproject.toml: the course goes into the package.

lessons/ and scenes/ stay at the top of the checkout (the README's links and the lessons'
paths point there); a wheel carries a copy of them as raymarch_core/_course/, which
raymarch_core/paths.py finds through importlib.resources in an install.
"""

import shutil
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

COURSE = ("lessons", "scenes")
LEFT_OUT = shutil.ignore_patterns("__pycache__", "*.pyc", ".*")


class BuildWithCourse(build_py):
    def run(self):
        super().run()
        if getattr(self, "editable_mode", False):  # an editable install reads the checkout itself
            return
        root = Path(__file__).resolve().parent
        target = Path(self.build_lib) / "raymarch_core" / "_course"
        for name in COURSE:
            shutil.copytree(root / name, target / name, dirs_exist_ok=True, ignore=LEFT_OUT)


setup(cmdclass={"build_py": BuildWithCourse})
