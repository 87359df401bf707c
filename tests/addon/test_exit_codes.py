"""Exit statuses under the bpy module, each check in a fresh process: what a batch script sees.

Part of the version matrix (``make test-versions`` runs this file on bpy 4.2, 4.5 and 5.2;
``make test`` runs it on 5.0.1 with the rest of tests/addon). The status asserted is the child
process's, so ``tools/run_versions.py`` (which leaves pytest's own process with ``os._exit``)
cannot hide a crash here. Exit codes of the command line: 0 done, 1 the scene could not be used,
2 bad arguments; a crash at exit shows as a negative status (-11: SIGSEGV). A normal exit prints
no traceback and no "Not freed memory blocks" (Blender's report of leaked memory at exit).
"""

import os
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CLI = os.path.join(ROOT, "tools", "openportals.py")
AJAR = os.path.join(ROOT, "sample_blends", "ajar_door.blend")
DAYLIT = os.path.join(ROOT, "sample_blends", "daylit.blend")
RES = ("--resolution", "32")  # small grids: these checks are about the exit, not the analysis
EXPORTS = ("portals.ply", "portals.json", "portals.gltf", "portals.bin", "stats.json")


def bpy_line():
    """The bpy line of the interpreter the checks run on, e.g. ``(4, 2)`` (without importing bpy
    here: the version is the installed package's)."""
    from importlib.metadata import version
    return tuple(int(x) for x in version("bpy").split(".")[:2])


def run(tmp_path, *args, user=None, timeout=300):
    """``python ARGS`` in a fresh process, with its own Blender user folder unless ``user``."""
    env = dict(os.environ, BLENDER_USER_RESOURCES=str(user or tmp_path / "user"), PYTHONUNBUFFERED="1")
    return subprocess.run([sys.executable, *map(str, args)], cwd=str(tmp_path), env=env, capture_output=True,
                          text=True, timeout=timeout, stdin=subprocess.DEVNULL)


def explain(r):
    return f"exit {r.returncode}\n--- stdout\n{r.stdout[-3000:]}\n--- stderr\n{r.stderr[-3000:]}"


def assert_clean(r):
    """A normal exit: no traceback, no leaked memory reported by Blender."""
    assert "Traceback" not in r.stderr, explain(r)
    assert "Not freed memory blocks" not in r.stderr + r.stdout, explain(r)


INSTALL = """
import sys, bpy
res = bpy.ops.extensions.package_install_files(filepath=sys.argv[1], repo="user_default", enable_on_install=True)
assert res == {"FINISHED"}, res
assert hasattr(bpy.ops.openportals, "extract") and hasattr(bpy.types.Scene, "openportals")
print("ENABLED")
"""
DISABLE = """
import bpy
assert bpy.ops.preferences.addon_enable(module="bl_ext.user_default.openportals") == {"FINISHED"}
assert hasattr(bpy.ops.openportals, "extract")
bpy.ops.preferences.addon_disable(module="bl_ext.user_default.openportals")
assert not hasattr(bpy.types.Scene, "openportals")
print("DISABLED")
"""


@pytest.fixture(scope="module")
def installed(built_zips, tmp_path_factory):
    """A script that installs and enables the extension, then exits: (its result, the user folder)."""
    tmp = tmp_path_factory.mktemp("installed")
    return run(tmp, "-c", INSTALL, built_zips["linux-x64"]), tmp / "user"


def test_enable_the_extension_then_exit_is_0(installed):
    r, _ = installed
    assert r.returncode == 0, explain(r)
    assert "ENABLED" in r.stdout, explain(r)
    assert_clean(r)


def test_enable_then_disable_the_extension_then_exit_is_0(installed, tmp_path):
    r = run(tmp_path, "-c", DISABLE, user=installed[1])
    assert r.returncode == 0, explain(r)
    assert "DISABLED" in r.stdout, explain(r)
    assert_clean(r)


def test_help_is_0(tmp_path):
    r = run(tmp_path, CLI, "extract", "--help")
    assert r.returncode == 0, explain(r)
    assert "--resolution" in r.stdout
    assert_clean(r)


def test_an_argument_out_of_range_is_2(tmp_path):
    out = tmp_path / "out"
    r = run(tmp_path, CLI, "extract", "--blend", AJAR, "--out", out, "--resolution", "0")
    assert r.returncode == 2, explain(r)
    assert "1 to 32767" in r.stderr and not out.exists()
    assert_clean(r)


def test_an_unreadable_blend_is_1(tmp_path):
    blend, out = tmp_path / "corrupt.blend", tmp_path / "out"
    blend.write_bytes(b"BLENDER-v403" + bytes(range(256)) * 8)  # a header, then garbage
    r = run(tmp_path, CLI, "extract", "--blend", blend, "--out", out, *RES)
    assert r.returncode == 1, explain(r)
    assert "corrupt.blend" in r.stderr and not any(out.iterdir())
    assert_clean(r)


WITH_WORKERS = """
import importlib.util, os, sys
spec = importlib.util.spec_from_file_location("openportals_tool", sys.argv[1])
tool = importlib.util.module_from_spec(spec)
spec.loader.exec_module(tool)
workers = tool.load().core._runtime.workers
workers.MIN_VOXELS = 0  # worker processes even for this small grid
code = tool.main(sys.argv[2:])
print("WORKERS", *workers.pool(2).pids(), flush=True)
tool.finish(code)
"""

def test_a_good_extract_is_0_writes_its_files_and_ends_its_workers(tmp_path):
    """The analysis runs in worker processes; the same exit path ends them (and their shared memory).
    Every export, glTF included: under bpy 4.2, whose teardown crashes once Blender's glTF exporter has
    run, the command line leaves without that teardown (tools/openportals.py ``finish``)."""
    formats = "ply,json,gltf"
    out = tmp_path / "out"
    r = run(tmp_path, "-c", WITH_WORKERS, CLI, "extract", "--blend", AJAR, "--out", out, "--formats", formats,
            "--threads", "2", *RES)
    assert r.returncode == 0, explain(r)
    for name in EXPORTS:
        assert (out / name).stat().st_size > 0, name
    pids = [int(p) for p in next(ln for ln in r.stdout.splitlines() if ln.startswith("WORKERS")).split()[1:]]
    assert pids, "no worker process was started: the check did not test them"
    for pid in pids:
        with pytest.raises(ProcessLookupError):
            os.kill(pid, 0)
    assert "leaked shared_memory" not in r.stderr, explain(r)
    assert_clean(r)


def test_a_good_light_portals_is_0_and_writes_the_blend(tmp_path):
    out = tmp_path / "lit.blend"
    r = run(tmp_path, CLI, "light-portals", "--blend", DAYLIT, "--out", out, *RES)
    assert r.returncode == 0, explain(r)
    assert "light portal(s)" in r.stdout and out.stat().st_size > 0
    assert_clean(r)
