"""Hostile input and hostile conditions, with real processes (issue: hold under hostile input).

Each test is one line of docs/RELIABILITY.md: what was done, and what must happen.
"""

from __future__ import annotations

import os
import resource
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from raymarch_core import render as render_module
from raymarch_core.cli import main
from raymarch_core.scene import load_scene, loads_scene
from raymarch_core.schema import SceneError

ROOT = Path(__file__).resolve().parent.parent
SCENES = ROOT / "scenes"
MASK = str(SCENES / "lesson1" / "sphere_mask.toml")
HEAD = "format = 1\n[camera]\nposition = [0.0, 0.0, 5.0]\ntarget = [0.0, 0.0, 0.0]\n[render]\nwidth = 8\nheight = 6\n"
SPHERE = '[[objects]]\ntype = "sphere"\ncenter = [0.0, 0.0, 0.0]\nradius = 1.0\n'


def cli(*args: str, env: dict | None = None, timeout: float = 120, **kwargs) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "raymarch_core", *args], cwd=kwargs.pop("cwd", ROOT),
                          env=dict(os.environ, **(env or {})), capture_output=True, text=True, timeout=timeout,
                          **kwargs)


def one_clean_error(result: subprocess.CompletedProcess, code: int = 2) -> str:
    assert result.returncode == code, result.stderr
    assert "Traceback" not in result.stderr, result.stderr
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) <= 2, result.stderr  # argparse adds its usage line
    return result.stderr


class Running:
    """A command in its own process group, with its stderr collected as it comes."""

    def __init__(self, *args: str, cwd: Path = ROOT) -> None:
        def default_sigint() -> None:  # a background job of a non-interactive shell ignores SIGINT
            signal.signal(signal.SIGINT, signal.SIG_DFL)

        self.process = subprocess.Popen([sys.executable, "-m", "raymarch_core", *args], cwd=cwd,
                                        stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True,
                                        preexec_fn=default_sigint)
        self.err = b""
        self.out = b""
        self.threads = [threading.Thread(target=self._read, args=(self.process.stderr, "err"), daemon=True),
                        threading.Thread(target=self._read, args=(self.process.stdout, "out"), daemon=True)]
        for thread in self.threads:
            thread.start()

    def _read(self, pipe, name: str) -> None:
        while chunk := pipe.read1(4096):
            setattr(self, name, getattr(self, name) + chunk)

    def wait_for(self, predicate, timeout: float = 90.0) -> None:
        deadline = time.monotonic() + timeout
        while not predicate():
            assert self.process.poll() is None, f"ended early: {self.err.decode()}"
            assert time.monotonic() < deadline, f"waited {timeout} s: {self.err.decode()}"
            time.sleep(0.05)

    def children(self) -> list[int]:
        pid = self.process.pid
        found = []
        for entry in Path("/proc").iterdir():
            if entry.name.isdigit():
                try:
                    fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
                except OSError:
                    continue
                if int(fields[1]) == pid:
                    found.append(int(entry.name))
        return found

    def finish(self, timeout: float = 60.0) -> tuple[int, str, str]:
        code = self.process.wait(timeout=timeout)
        for thread in self.threads:
            thread.join(timeout=10)
        return code, self.out.decode(), self.err.decode()


def gone(pids: list[int], timeout: float = 15.0) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        alive = []
        for pid in pids:
            try:
                state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
            except OSError:
                continue
            if state != "Z":
                alive.append(pid)
        if not alive:
            return True
        time.sleep(0.1)
    return False


# --- the loader: every number finite and representable, the camera buildable ----------

@pytest.mark.parametrize("setting,path,words", [
    ("camera.position=[0,0,1e308]", "camera.position[2]", "magnitude at most 1e+18"),
    ("camera.target=[0,0,-1e19]", "camera.target[2]", "magnitude at most"),
    ("render.max_steps=" + "9" * 400, "render.max_steps", "at most 100,000 march steps"),
    ("render.max_steps=1000000000", "render.max_steps", "RAYMARCH_MAX_STEPS"),
    ("render.max_bounces=1000000000", "render.max_bounces", "RAYMARCH_MAX_BOUNCES"),
    ("camera.position=[0,0,1e-200]", "camera.target", "underflows"),
])
def test_far_and_huge_values_are_refused_before_any_work(tmp_path, setting, path, words):
    out = tmp_path / "a.png"
    started = time.monotonic()
    result = cli("render", MASK, "-o", str(out), "--set", setting, "--workers", "2", timeout=60)
    message = one_clean_error(result)
    assert f"{path}:" in message and words in message, message
    assert time.monotonic() - started < 30 and not out.exists()


def test_a_far_but_valid_camera_renders_with_two_workers(tmp_path):
    out = tmp_path / "far.png"
    result = cli("render", MASK, "-o", str(out), "--set", "camera.position=[0,0,1e17]", "--size", "16x12",
                 "--workers", "2", timeout=60)
    assert result.returncode == 0, result.stderr
    assert out.exists()


@pytest.mark.parametrize("text,path,words", [
    (HEAD + SPHERE.replace("radius = 1.0", "radius = " + "9" * 400), "objects[0].radius", "400 digits"),
    (HEAD + SPHERE + "scale = 5e-324\n", "objects[0].scale", "at least 1e-18"),
    (HEAD + '[[objects]]\ntype = "union"\nsmooth = 1e-30\n' + SPHERE.replace("[[objects]]", "[[objects.children]]")
     * 2, "objects[0].smooth", "at least 1e-18"),
    (HEAD + "[extra]\nv = " + "[" * 5000 + "]" * 5000 + "\n", "", "nested less deeply"),
    (HEAD + SPHERE * 1001, "objects[1000]", "at most 1,000 nodes"),
    (HEAD + '[[objects]]\ntype = "union"\n' + SPHERE.replace("[[objects]]", "[[objects.children]]") * 1200,
     "objects[0].children[999]", "at most 1,000 nodes"),
    (HEAD.replace("width = 8", "width = 100000"), "render.width", "16,384 pixels on a side"),
    (HEAD.replace("width = 8\nheight = 6", "width = 16000\nheight = 16000"), "render.width", "16,777,216 pixels"),
])
def test_values_that_crashed_the_loader_get_its_message(text, path, words):
    with pytest.raises(SceneError) as caught:
        loads_scene(text, "hostile.toml")
    message = str(caught.value)
    assert message.startswith(f"hostile.toml: {path or '(top level)'}:") and words in message, message


def test_deep_inline_and_deep_csg_are_refused_without_recursion():
    node = SPHERE.replace("[[objects]]\n", "").replace("\n", ", ").rstrip(", ")
    inline = "{ " + node + " }"
    for _ in range(70):
        inline = '{ type = "union", children = [' + inline + ", " + "{ " + node + " }] }"
    with pytest.raises(SceneError) as caught:
        loads_scene(HEAD + "objects = [" + inline + "]\n", "deep.toml")
    assert "at most 64 levels of nested nodes" in str(caught.value)
    assert "RAYMARCH_MAX_DEPTH" in str(caught.value)


def test_a_wide_union_and_many_objects_within_the_limits_render_in_both_engines():
    from raymarch_core.engines import gl

    wide = HEAD + '[[objects]]\ntype = "union"\n' + SPHERE.replace("[[objects]]", "[[objects.children]]") * 300
    many = HEAD + SPHERE * 999
    for text in (wide, many):
        scene = loads_scene(text, "wide.toml").with_render(width=4, height=3)
        assert render_module.render(scene, workers=1).data
        assert gl.render_gl(scene).data


def test_raised_limits_are_honoured(monkeypatch):
    monkeypatch.setenv("RAYMARCH_MAX_NODES", "3")
    with pytest.raises(SceneError, match="at most 3 nodes"):
        loads_scene(HEAD + SPHERE * 4, "four.toml")
    monkeypatch.setenv("RAYMARCH_MAX_NODES", "4")
    assert len(loads_scene(HEAD + SPHERE * 4, "four.toml").objects) == 4


def test_dev_zero_stops_reading_at_the_file_limit():
    started = time.monotonic()
    result = cli("check", "/dev/zero", timeout=60)
    message = one_clean_error(result)
    assert "/dev/zero" in message and "1,048,576 bytes" in message and "RAYMARCH_MAX_SCENE_BYTES" in message
    assert time.monotonic() - started < 20


# --- sizes: refused before any work ----------------------------------------------------

def test_huge_sizes_are_refused(tmp_path):
    for size, engine, words in [("100000x100000", "reference", "16,384 pixels on a side"),
                                ("16384x16384", "gl", "16,777,216 pixels"),
                                ("0x5", "reference", "positive")]:
        result = cli("render", MASK, "-o", str(tmp_path / "a.png"), "--size", size, "--engine", engine, timeout=60)
        assert words in one_clean_error(result)
    assert not list(tmp_path.iterdir())


def test_the_gl_drivers_own_limit_is_checked_when_gl_starts(tmp_path):
    env = {"RAYMARCH_MAX_SIDE": "100000", "RAYMARCH_MAX_PIXELS": "10000000000"}
    result = cli("render", MASK, "-o", str(tmp_path / "a.png"), "--size", "16385x1", "--engine", "gl", env=env)
    message = one_clean_error(result)
    assert "GL_MAX_TEXTURE_SIZE" in message and "--engine reference" in message
    assert not list(tmp_path.iterdir())


# --- the worker pool ---------------------------------------------------------------------

def test_a_worker_that_cannot_start_stops_the_job_at_once(monkeypatch):
    """multiprocessing restarts a worker whose initializer raises, forever; ours never raises."""
    scene = load_scene(MASK).with_render(width=32, height=64)
    parent = os.getpid()
    real = render_module.make_shader

    def fails_in_workers(*args, **kwargs):
        if os.getpid() != parent:
            raise ZeroDivisionError("float division by zero")
        return real(*args, **kwargs)

    monkeypatch.setattr(render_module, "make_shader", fails_in_workers)
    started = time.monotonic()
    with pytest.raises(render_module.WorkerError, match="could not start"):
        render_module.render(scene, workers=2)
    assert time.monotonic() - started < 30


def test_a_worker_failure_is_one_message_and_exit_1(monkeypatch, capsys, tmp_path):
    parent = os.getpid()
    real = render_module._render_rows

    def fails_in_workers(rows):
        if os.getpid() != parent:
            raise ValueError("a bug in a band")
        return real(rows)

    monkeypatch.setattr(render_module, "_render_rows", fails_in_workers)
    out = tmp_path / "a.png"
    assert main(["render", MASK, "-o", str(out), "--size", "32x64", "--workers", "2"]) == 1
    err = capsys.readouterr().err
    assert ("internal error" in err and "a bug in a band" not in err.splitlines()[0]) or "worker" in err
    assert "Traceback" not in err and not out.exists()


@pytest.mark.parametrize("command", [
    ["render", MASK, "-o", "x.png"], ["compare", MASK], ["stress"], ["study", MASK, "-o", "x"], ["lessons"]])
def test_workers_is_checked_the_same_way_by_every_command(command):
    for bad, words in (("-1", "at least 1"), ("many", "whole number"), ("100000", "RAYMARCH_MAX_WORKERS")):
        result = cli(*command, "--workers", bad, timeout=60)
        assert result.returncode == 2 and words in result.stderr and "Traceback" not in result.stderr


# --- signals ------------------------------------------------------------------------------

BIG = ["render", str(SCENES / "lesson5" / "smooth_blend.toml"), "--size", "640x480", "--workers", "2",
       "--progress"]


@pytest.mark.parametrize("attempt", range(3))
def test_group_ctrl_c_during_a_two_worker_render_is_clean(tmp_path, attempt):
    run = Running(*BIG, "-o", str(tmp_path / "big.png"))
    run.wait_for(lambda: b"%" in run.err and len(run.children()) >= 2)
    workers = run.children()
    os.killpg(run.process.pid, signal.SIGINT)  # what a real Ctrl-C does: the whole group
    code, _, err = run.finish()
    assert code == 130, err
    assert "Traceback" not in err and "KeyboardInterrupt" not in err, err
    assert "interrupted; nothing was written" in err
    assert os.listdir(tmp_path) == []
    assert gone(workers)


@pytest.mark.parametrize("group", [False, True])
def test_sigterm_stops_workers_removes_temporaries_and_exits_143(tmp_path, group):
    run = Running(*BIG, "-o", str(tmp_path / "big.png"))
    run.wait_for(lambda: b"%" in run.err and len(run.children()) >= 2)
    workers = run.children()
    if group:
        os.killpg(run.process.pid, signal.SIGTERM)
    else:
        run.process.send_signal(signal.SIGTERM)
    code, _, err = run.finish()
    assert code == 143, err
    assert "Traceback" not in err and "BrokenPipe" not in err, err
    assert os.listdir(tmp_path) == []
    assert gone(workers), "workers kept computing after the parent ended"


def test_an_interrupted_write_leaves_no_partial_file(tmp_path, monkeypatch):
    """SIGTERM or Ctrl-C during the write itself (here: just before the rename, when the
    temporary file is complete): it is removed, and the target never appears."""
    from raymarch_core import files

    seen = []

    def interrupted_rename(source, target):
        seen.append(Path(source).exists())
        raise KeyboardInterrupt

    monkeypatch.setattr(files.os, "replace", interrupted_rename)
    out = tmp_path / "a.png"
    assert main(["render", MASK, "-o", str(out), "--size", "8x6", "--workers", "1"]) == 130
    assert seen == [True] and os.listdir(tmp_path) == []


def test_a_full_disk_is_one_message_and_no_file(tmp_path):
    """RLIMIT_FSIZE makes the write fail with EFBIG, as a full disk fails with ENOSPC."""
    def small_files() -> None:
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (2000, 2000))

    out = tmp_path / "a.exr"
    result = subprocess.run([sys.executable, "-m", "raymarch_core", "render", MASK, "-o", str(out), "--size",
                             "64x48", "--workers", "1"], cwd=ROOT, capture_output=True, text=True,
                            preexec_fn=small_files, timeout=120)
    message = one_clean_error(result)
    assert "a.exr" in message and "nothing was written" in message
    assert os.listdir(tmp_path) == []


def interrupted(tmp_path: Path, args: list[str], ready) -> tuple[int, str]:
    run = Running(*args)
    run.wait_for(ready, timeout=180)
    os.killpg(run.process.pid, signal.SIGINT)
    code, _, err = run.finish(timeout=120)
    assert code == 130 and "Traceback" not in err and "KeyboardInterrupt" not in err, err
    return code, err


def test_interrupted_study_keeps_its_csv_and_says_so(tmp_path):
    out = tmp_path / "study"
    csv = out / "study.csv"
    _, err = interrupted(tmp_path, ["study", MASK, "-o", str(out), "--engine", "reference", "--size", "96x72",
                                    "--knob", "epsilon=1e-1,1e-2,1e-3,1e-4,1e-5,1e-6,1e-7,1e-8"],
                         lambda: csv.exists() and csv.read_text().count("\n") >= 2)
    assert f"kept what was finished before it: {csv} (the settings measured so far)" in err
    assert sorted(p.name for p in out.iterdir()) == ["study.csv"]


@pytest.mark.parametrize("command", ["stress", "workbook"])
def test_interrupted_stress_and_workbook_say_exactly_what_they_kept(tmp_path, command):
    out = tmp_path / command
    args = (["stress", "-o", str(out), "--size", "240x180", "--engine", "reference"] if command == "stress"
            else ["workbook", "-o", str(out), "--size", "320x240"])
    _, err = interrupted(tmp_path, args, lambda: len(list(out.rglob("*.png"))) >= 2)
    kept = [p for p in out.rglob("*") if p.is_file()]
    assert not [p for p in kept if ".partial-" in p.name]
    if len(kept) <= 4:
        assert "kept what was finished before it" in err and all(str(p) in err for p in kept), err
    else:
        assert f"kept the {len(kept)} files finished before it" in err, (err, kept)


# --- outputs checked first ------------------------------------------------------------

def test_bad_output_paths_are_refused_before_the_render(tmp_path):
    folder = tmp_path / "existing.png"
    folder.mkdir()
    cases = [
        (["render", MASK, "-o", str(folder)], "this is a folder"),
        (["render", MASK, "-o", str(tmp_path / "missing" / "a.png")], "does not exist"),
        (["render", MASK, "-o", str(tmp_path / ("x" * 250 + ".png"))], "too long"),
        (["stress", "-o", str(tmp_path / "out"), "--markdown", str(folder)], "this is a folder"),
        (["compare", MASK, "-o", str(tmp_path / "file.txt")], None),
        (["study", MASK, "-o", MASK], "this is a file"),
        (["workbook", "-o", MASK], "this is a file"),
        (["lesson", "1", "-o", MASK], "this is a file"),
        (["lessons", "-o", MASK], "this is a file"),
        (["blender", MASK, "-o", str(folder)], "expected a file ending in .blend"),
    ]
    (tmp_path / "file.txt").write_text("a file")
    cases[4] = (cases[4][0], "this is a file")
    for args, words in cases:
        started = time.monotonic()
        result = cli(*args, timeout=60)
        assert words in one_clean_error(result), (args, result.stderr)
        assert time.monotonic() - started < 20, args
    assert sorted(p.name for p in tmp_path.iterdir()) == ["existing.png", "file.txt"]


def test_a_read_only_folder_is_refused(tmp_path):
    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(0o555)
    if os.geteuid() == 0:  # root writes through permission bits: use a folder nobody may write in
        folder = Path("/sys")
    result = cli("render", MASK, "-o", str(folder / "a.png"), timeout=60)
    assert "not writable" in one_clean_error(result)


def test_an_input_is_never_overwritten(tmp_path):
    scene = tmp_path / "scene.png"  # a scene file with an image's name: a real mistake
    scene.write_text((SCENES / "lesson1" / "sphere_mask.toml").read_text())
    before = scene.read_bytes()
    result = cli("render", str(scene), "-o", str(scene), timeout=60)
    assert "input of the command" in one_clean_error(result)
    assert scene.read_bytes() == before


def test_a_symlink_output_is_written_through(tmp_path):
    target = tmp_path / "real.png"
    target.write_bytes(b"old")
    link = tmp_path / "link.png"
    link.symlink_to(target)
    assert main(["render", MASK, "-o", str(link), "--size", "8x6", "--workers", "1"]) == 0
    assert link.is_symlink() and target.read_bytes()[:4] == b"\x89PNG"


def test_exr_bytes_are_the_same_whatever_the_workers(tmp_path):
    scene = str(SCENES / "lesson4" / "mirrors.toml")
    one, two = tmp_path / "one.exr", tmp_path / "two.exr"
    assert main(["render", scene, "-o", str(one), "--size", "48x36", "--workers", "1"]) == 0
    time.sleep(1.1)  # a clock in the header would now differ
    assert main(["render", scene, "-o", str(two), "--size", "48x36", "--workers", "2"]) == 0
    assert one.read_bytes() == two.read_bytes()


# --- the rest -------------------------------------------------------------------------

def test_names_with_control_characters_are_escaped(tmp_path):
    scene = tmp_path / "esc.toml"
    scene.write_text(HEAD + '[materials."\\u001b[2Jred"]\ncolor = [1.0, 0.0, 0.0]\n' + SPHERE)
    result = cli("check", str(scene))
    assert result.returncode == 0 and "\x1b" not in result.stdout and "\\x1b[2Jred" in result.stdout
    scene.write_text(HEAD + SPHERE + '"\\u001b[2J\\nfake line" = 1\n')
    result = cli("check", str(scene))
    assert "\x1b" not in one_clean_error(result) and "\\x1b[2J\\nfake line" in result.stderr


def test_preview_without_a_display_is_one_message():
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    result = subprocess.run([sys.executable, "-m", "raymarch_core", "preview", MASK], cwd=ROOT, env=env,
                            capture_output=True, text=True, timeout=60)
    assert "no display" in one_clean_error(result, 3) and "xvfb-run" in result.stderr


@pytest.mark.parametrize("command", [["workbook", "-o", "OUT"], ["lesson", "1", "-o", "OUT"],
                                     ["stress", "-o", "OUT", "--size", "8x6"]])
def test_a_missing_egl_is_reported_once(tmp_path, command):
    env = {"__EGL_VENDOR_LIBRARY_FILENAMES": str(tmp_path / "none.json"),
           "__EGL_VENDOR_LIBRARY_DIRS": str(tmp_path)}
    args = [str(tmp_path / "out") if a == "OUT" else a for a in command]
    result = cli(*args, env=env, timeout=120)
    message = one_clean_error(result, 3)
    assert message.count("libegl1") == 1 and "OVER THE TOLERANCE" not in result.stdout


def test_stress_markdown_onto_one_of_its_scenes_is_refused_and_the_scene_kept(tmp_path):
    scene = SCENES / "stress" / "thin_wall.toml"
    before = scene.read_bytes()
    result = cli("stress", "--case", "thin_wall", "--engine", "reference", "--markdown", str(scene),
                 "-o", str(tmp_path / "out"), timeout=60)
    assert "--markdown" in one_clean_error(result) and "input of the command" in result.stderr
    assert scene.read_bytes() == before and not (tmp_path / "out").exists()


def test_workbook_into_the_lessons_folder_is_refused_before_any_work():
    for folder in (ROOT / "lessons", ROOT / "lessons" / "01_marcher", SCENES):
        started = time.monotonic()
        result = cli("workbook", "-o", str(folder), timeout=60)
        assert "input of the command" in one_clean_error(result)
        assert time.monotonic() - started < 20


@pytest.mark.parametrize("kind", ["file", "folder"])
def test_workbook_never_writes_through_a_link_out_of_its_folder(tmp_path, kind):
    outside = tmp_path / "outside"
    outside.mkdir()
    (outside / "exercise.py").write_text("mine\n")
    site = tmp_path / "site"
    (site / "01_marcher").mkdir(parents=True)
    link = site / "01_marcher" / "exercise.py" if kind == "file" else site / "02_sdf"
    link.symlink_to(outside / "exercise.py" if kind == "file" else outside)
    result = cli("workbook", "-o", str(site), "--size", "32x24", timeout=60)
    assert "symbolic link" in one_clean_error(result) and "out of the folder" in result.stderr
    assert sorted(p.name for p in outside.iterdir()) == ["exercise.py"]
    assert (outside / "exercise.py").read_text() == "mine\n"
    assert sorted(p.relative_to(site).as_posix() for p in site.rglob("*")) == \
        sorted(["01_marcher", link.relative_to(site).as_posix()]), "nothing was written"


def test_a_deeply_nested_or_huge_set_key_is_one_short_line(tmp_path):
    for key in (".".join(["a"] * 5000), "render." + "k" * 100_000):
        result = cli("render", MASK, "-o", str(tmp_path / "x.png"), "--set", f"{key}=1", timeout=60)
        line = one_clean_error(result)
        assert "expected a key of at most 16 parts and 200 characters" in line and len(line) < 800
    assert not list(tmp_path.iterdir())


def test_study_resolution_is_held_to_the_size_limits(tmp_path):
    started = time.monotonic()
    result = cli("study", MASK, "--knob", "resolution=32x24,100000x100000", "-o", str(tmp_path / "study"),
                 timeout=60)
    assert "--knob resolution: '100000x100000' is out of range (expected at most" in one_clean_error(result)
    assert "RAYMARCH_MAX_SIDE" in result.stderr
    assert time.monotonic() - started < 30 and not (tmp_path / "study").exists()


ONION = ('format = 1\n[camera]\nposition = [0.0, 0.8, 3.5]\ntarget = [0.0, 0.0, 0.0]\n[[objects]]\ntype = "onion"\n'
         'thickness = {t}\nchildren = [{{type = "sphere", center = [0.0, 0.0, 0.0], radius = 0.7}}]\n')


@pytest.mark.parametrize("tolerance", ["5e-324", "1e-300", "1e-7"])
def test_mesh_tolerances_down_to_the_smallest_float_are_refused_in_one_line(tmp_path, tolerance):
    started = time.monotonic()
    result = cli("mesh", MASK, "-o", str(tmp_path / "m.stl"), "--tolerance", tolerance, timeout=60)
    assert "--tolerance: expected at least 1e-06" in one_clean_error(result)
    assert time.monotonic() - started < 30 and not list(tmp_path.iterdir())


@pytest.mark.parametrize("thickness", ["1e-3", "1e-18"])
def test_a_thin_onion_is_refused_by_mesh_with_its_key_path_and_no_file(tmp_path, thickness):
    scene = tmp_path / "onion.toml"
    scene.write_text(ONION.format(t=thickness))
    result = cli("mesh", str(scene), "-o", str(tmp_path / "m.glb"), timeout=120)
    line = one_clean_error(result)
    assert "objects[0]: its thickness makes a wall" in line and "level-set grid" in line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["onion.toml"]
    assert cli("render", str(scene), "-o", str(tmp_path / "o.png"), "--size", "16x12").returncode == 0, \
        "a scene that cannot be meshed still renders"


def test_a_sphere_at_the_loaders_largest_radius_meshes(tmp_path):
    scene = tmp_path / "huge.toml"
    scene.write_text(ONION.split("[[objects]]")[0] + '[[objects]]\ntype = "sphere"\ncenter = [0.0, 0.0, 0.0]\n'
                     "radius = 1e18\n")
    result = cli("mesh", str(scene), "-o", str(tmp_path / "m.stl"), timeout=120)
    assert result.returncode == 0 and "1 object" in result.stdout, result.stderr


@pytest.mark.parametrize("suffix", [".3mf", ".glb", ".stl", ".obj"])
def test_a_mesh_write_to_a_full_disk_is_one_message_and_no_file(tmp_path, suffix):
    """lib3mf's own file writer aborted the process (exit 134) on a full disk; every format
    now gives the same line."""
    def small_files() -> None:
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (20000, 20000))

    out = tmp_path / f"a{suffix}"
    result = subprocess.run([sys.executable, "-m", "raymarch_core", "mesh", str(SCENES / "lesson5" /
                             "sphere_difference_cube.toml"), "-o", str(out)], cwd=ROOT, capture_output=True,
                            text=True, preexec_fn=small_files, timeout=120)
    message = one_clean_error(result)
    assert f"a{suffix}: could not write it" in message and "nothing was written" in message
    assert os.listdir(tmp_path) == []


def test_a_worker_killed_by_sigkill_is_said_as_such_not_as_a_bug(tmp_path):
    out = tmp_path / "x.png"
    process = subprocess.Popen([sys.executable, "-m", "raymarch_core", "render", str(SCENES / "lesson6" /
                                "workshop.toml"), "-o", str(out), "--size", "400x300", "--workers", "2",
                                "--no-progress"], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    workers: list[str] = []
    while len(workers) < 2 and time.monotonic() < deadline:  # both workers started: the OOM killer's moment
        time.sleep(0.2)
        workers = subprocess.run(["pgrep", "-P", str(process.pid)], capture_output=True, text=True).stdout.split()
    time.sleep(1.0)
    os.kill(int(workers[0]), signal.SIGKILL)
    _, err = process.communicate(timeout=120)
    assert process.returncode == 1, err
    assert err.strip().splitlines() == ["raymarch: error: a worker process was killed by SIGKILL (perhaps out of "
                                        "memory: the kernel's OOM killer sends SIGKILL); nothing was written"]
    assert not out.exists() and os.listdir(tmp_path) == []


def test_preview_with_a_backend_that_is_not_installed_is_one_line(tmp_path):
    import importlib.util

    if importlib.util.find_spec("glfw") is not None:
        pytest.skip("glfw is installed here")
    result = cli("preview", MASK, "--backend", "glfw", "-o", str(tmp_path / "shots"),
                 env=dict(os.environ, DISPLAY=":9"), timeout=60)
    assert "--backend glfw needs the glfw package" in one_clean_error(result, code=3)


def test_lesson_new_over_a_marcher_that_is_not_utf8_leaves_it_and_says_so(tmp_path):
    mine = tmp_path / "mymarcher.py"
    mine.write_bytes(b"\xff\xfe not text\n")
    result = cli("lesson", "3", "--new", str(tmp_path), timeout=60)
    assert "this is not UTF-8 text (byte 0xff at position 0)" in one_clean_error(result)
    assert mine.read_bytes() == b"\xff\xfe not text\n" and os.listdir(tmp_path) == ["mymarcher.py"]


ESCAPING = ('format = 1\n[camera]\nposition = [0.0, 0.8, 3.5]\ntarget = [0.0, 0.0, 0.0]\n'
            '[materials."a\\nFAKE LINE\\u001b[2J"]\ncolor = [1.0, 0.0, 0.0]\n[[objects]]\ntype = "sphere"\n'
            'center = [0.0, 0.0, 0.0]\nradius = 0.5\nmaterial = "a\\nFAKE LINE\\u001b[2J"\n')


@pytest.mark.parametrize("command", ["check", "render", "mesh", "compare"])
def test_a_newline_and_an_escape_in_names_and_paths_are_printed_escaped(tmp_path, command):
    folder = tmp_path / "in\nFAKE LINE\x1b[2J"
    folder.mkdir()
    scene = folder / "scene.toml"
    scene.write_text(ESCAPING)
    out = {"check": [], "render": ["-o", str(folder / "x\n.png"), "--size", "16x12"],
           "mesh": ["-o", str(folder / "x\n.stl"), "--tolerance", "1e-2"],
           "compare": ["-o", str(folder / "cmp\n"), "--size", "16x12"]}[command]
    result = cli(command, str(scene), *out, timeout=120)
    assert result.returncode == 0, result.stderr
    for line in (result.stdout + result.stderr).splitlines():
        assert "\x1b" not in line and not line.startswith("FAKE LINE"), line


def lit_scene(lights: int) -> str:
    return ('format = 1\n[camera]\nposition = [0.0, 0.8, 3.5]\ntarget = [0.0, 0.0, 0.0]\n[render]\n'
            'shadows = "soft"\nmax_bounces = 2\n'
            + "".join(f'[[lights]]\ntype = "point"\nposition = [{0.1 * k}, 3.0, 4.0]\nintensity = 0.1\n'
                      for k in range(lights))
            + '[[objects]]\ntype = "sphere"\ncenter = [0.0, 0.0, 0.0]\nradius = 0.5\n'
              '[[objects]]\ntype = "plane"\nnormal = [0.0, 1.0, 0.0]\noffset = 0.5\n')


def test_lights_at_the_cap_render_in_gl_and_one_more_is_refused(tmp_path):
    from raymarch_core import limits

    at_cap, over = tmp_path / "at_cap.toml", tmp_path / "over.toml"
    at_cap.write_text(lit_scene(limits.LIGHTS.value))
    over.write_text(lit_scene(limits.LIGHTS.value + 1))
    started = time.monotonic()
    result = cli("render", str(at_cap), "-o", str(tmp_path / "x.png"), "--engine", "gl", "--size", "32x24")
    assert result.returncode == 0, result.stderr
    assert time.monotonic() - started < 60, "the shader of a scene at the cap compiles in seconds"
    result = cli("render", str(over), "-o", str(tmp_path / "y.png"), "--engine", "gl", "--size", "32x24")
    assert f"lights[{limits.LIGHTS.value}]: {limits.LIGHTS.value + 1} lights; expected a scene of at most" \
        in one_clean_error(result) and "RAYMARCH_MAX_LIGHTS" in result.stderr
    assert not (tmp_path / "y.png").exists()


NESTED = ('format = 1\n[camera]\nposition = [0.0, 8.0, 30.0]\ntarget = [0.0, 0.0, 0.0]\n[[objects]]\ntype = "repeat"\n'
          'period = [40.0, 0.0, 40.0]\nlimit = [{outer}, 0, {outer}]\n[[objects.children]]\ntype = "repeat"\n'
          'period = [1.0, 0.0, 1.0]\nlimit = [{inner}, 0, {inner}]\n[[objects.children.children]]\ntype = "sphere"\n'
          'center = [0.0, 0.0, 0.0]\nradius = 0.3\n')


@pytest.mark.parametrize(("outer", "inner", "copies"), [(5, 20, "203,401"), (0, 10_000, "400,040,001")])
def test_nested_repeats_and_a_repeat_far_over_the_copy_limit_are_refused_before_manifold3d(tmp_path, outer, inner,
                                                                                           copies):
    """Each repeat within the copy limit, their product over it (manifold3d aborted the
    process, exit 134); or one repeat far over it."""
    scene = tmp_path / "nested.toml"
    scene.write_text(NESTED.format(outer=outer, inner=inner))
    started = time.monotonic()
    result = cli("mesh", str(scene), "-o", str(tmp_path / "m.glb"), "--tolerance", "1e-2", timeout=120)
    line = one_clean_error(result)
    assert "objects[0]" in line and f"would need {copies} copies" in line and "RAYMARCH_MAX_MESH_COPIES" in line
    assert time.monotonic() - started < 30
    assert sorted(p.name for p in tmp_path.iterdir()) == ["nested.toml"]


def _inline(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int | float):
        return repr(value)
    if isinstance(value, str):
        return '"' + value + '"'
    if isinstance(value, list):
        return "[" + ", ".join(_inline(v) for v in value) + "]"
    return "{" + ", ".join(f"{k} = {_inline(v)}" for k, v in value.items()) + "}"


def test_check_of_every_operator_nested_to_the_depth_limit_stays_quick(tmp_path):
    """A chain of twists recomputed its child's box twice a level: 2^depth (0.3 s at 12
    levels, no end at the limit's 62).  Now each level's box is computed once.  Through
    `raymarch check` in a process of its own, so a regression fails here, not hangs."""
    from raymarch_core import limits
    from raymarch_core.nodes import NODE_TYPES

    for name, cls in NODE_TYPES.items():
        if cls.ARITY[0] < 1:
            continue
        example = cls.EXAMPLES[0]
        node = {"type": "sphere", "center": [0.0, 0.0, 0.0], "radius": 0.5}
        for _ in range(limits.DEPTH.value - 2):
            node = {**{k: v for k, v in example.items() if k != "children"}, "type": name,
                    "children": [node, *example["children"][1:]]}
        text = ("format = 1\nobjects = [" + _inline(node) + "]\n[camera]\nposition = [0.0, 0.8, 3.5]\n"
                "target = [0.0, 0.0, 0.0]\n")
        scene = tmp_path / f"{name}.toml"
        scene.write_text(text)
        started = time.monotonic()
        try:
            result = cli("check", str(scene), timeout=30)
        except subprocess.TimeoutExpired:
            pytest.fail(f"raymarch check of {name} nested {limits.DEPTH.value - 2} deep ran past 30 s")
        assert result.returncode == 0, result.stderr
        assert time.monotonic() - started < 10.0, f"{name}: with Python's start, a second or so is due"
