"""An import's slow part on a worker thread, so that Blender keeps reading Esc.

``build.prepare`` loads, checks and meshes a scene without touching bpy, which is not
thread-safe; the operator's modal handler polls the job on a timer, moves the progress bar,
turns Esc into ``cancel``, and places the result (bpy) on the main thread when it is done.
The build's progress hook is ``hook``: it records how far the build is and returns the stop
flag, so a stop takes effect at the next report, inside a level set as well (mesh.Ticker).
"""

from __future__ import annotations

import threading
from collections.abc import Callable


class Job:
    def __init__(self, work: Callable[[Callable[[float, str], bool]], object], path: str = "", options=None):
        self.work, self.path, self.options = work, path, options
        self.fraction, self.label = 0.0, ""
        self.result: object = None
        self.error: BaseException | None = None
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self.run, name="raymarch import", daemon=True)

    def start(self) -> Job:
        self.thread.start()
        return self

    def hook(self, fraction: float, label: str) -> bool:
        self.fraction, self.label = fraction, label
        return self.stop.is_set()

    def run(self) -> None:
        try:
            self.result = self.work(self.hook)
        except BaseException as err:  # handed to the main thread, which reports it
            self.error = err

    def cancel(self) -> None:
        self.stop.set()

    def finished(self) -> bool:
        return not self.thread.is_alive()

    def wait(self, timeout: float | None = None) -> bool:
        self.thread.join(timeout)
        return self.finished()
