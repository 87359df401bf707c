"""The real Blender binary tier: fixtures that build (once per machine) and run Debian's Blender 4.3.

The binary lives in a Debian trixie chroot made by tools/blender_root.sh (cached at
$OPENPORTALS_BLENDER_ROOT, default /var/cache/openportals/trixie; about a minute and 1.2 GB the
first time). Building it needs root and the network to Debian's archive. If that fails the tests
fail with the script's message; they are skipped only outside CI and only when asked:
OPENPORTALS_SKIP_BINARY=1 (CI=true ignores it).
"""
from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
HERE = Path(__file__).resolve().parent
ROOT_SH = REPO / "tools" / "blender_root.sh"
IN_CI = bool(os.environ.get("CI"))
# Where the extension's source is (the repo root holds blender_manifest.toml); overridable so the
# tests can be pointed at another tree, e.g. a throwaway manifest.
EXTENSION_SOURCE = Path(os.environ.get("OPENPORTALS_EXTENSION_SOURCE", REPO)).resolve()
EXTENSION_ID = "openportals"
MODULE = f"bl_ext.user_default.{EXTENSION_ID}"


class BlenderRoot:
    """Runs commands inside the chroot; paths under /tmp, the repo and `binds` are shared."""

    def __init__(self, path: str, binds: list[Path], tmp: Path):
        self.path = path
        self.binds = binds
        self.tmp = tmp

    def env(self, user_resources: Path | None = None, **extra: str) -> dict[str, str]:
        env = {k: v for k, v in os.environ.items() if not k.startswith("BLENDER_")}
        env["OPENPORTALS_BLENDER_BINDS"] = ":".join(str(b) for b in self.binds)
        env["TMPDIR"] = str(self.tmp)  # Blender's quit.blend and temp files stay in the test's dir
        env["LIBGL_ALWAYS_SOFTWARE"] = "1"
        env["PYTHONUNBUFFERED"] = "1"
        if user_resources is not None:
            env["BLENDER_USER_RESOURCES"] = str(user_resources)
        env.update(extra)
        return env

    def run(self, *cmd: str | os.PathLike, user_resources: Path | None = None, timeout: float = 120,
            check: bool = True, cwd: Path | None = None, **extra_env: str) -> subprocess.CompletedProcess:
        """Run CMD (e.g. "blender", "-b", ...) inside the root; on failure show its output."""
        argv = ["bash", str(ROOT_SH), "exec", *map(str, cmd)]
        t0 = time.monotonic()
        try:
            proc = subprocess.run(argv, capture_output=True, text=True, timeout=timeout, cwd=cwd or REPO,
                                  env=self.env(user_resources, **extra_env), stdin=subprocess.DEVNULL)
        except subprocess.TimeoutExpired as exc:
            out = (exc.stdout or b"").decode(errors="replace") if isinstance(exc.stdout, bytes) else (exc.stdout or "")
            err = (exc.stderr or b"").decode(errors="replace") if isinstance(exc.stderr, bytes) else (exc.stderr or "")
            pytest.fail(f"timed out after {timeout} s: {' '.join(map(str, cmd))}\n--- stdout\n{out[-4000:]}\n"
                        f"--- stderr\n{err[-4000:]}")
        proc.seconds = time.monotonic() - t0
        if check and proc.returncode != 0:
            pytest.fail(f"exit {proc.returncode}: {' '.join(map(str, cmd))}\n--- stdout\n{proc.stdout[-6000:]}\n"
                        f"--- stderr\n{proc.stderr[-6000:]}")
        return proc

    def blender(self, *args: str | os.PathLike, **kw) -> subprocess.CompletedProcess:
        return self.run("blender", *args, **kw)


@pytest.fixture(scope="session")
def blender_root(tmp_path_factory) -> BlenderRoot:
    if os.environ.get("OPENPORTALS_SKIP_BINARY") == "1" and not IN_CI:
        pytest.skip("OPENPORTALS_SKIP_BINARY=1: the real Blender binary tier was not run")
    if os.geteuid() != 0:
        msg = "the real Blender binary tier needs root (it builds and chroots into a Debian root)"
        if IN_CI:
            pytest.fail(msg)
        pytest.skip(msg)
    t0 = time.monotonic()
    try:
        proc = subprocess.run(["bash", str(ROOT_SH), "ensure"], capture_output=True, text=True, timeout=1500,
                              stdin=subprocess.DEVNULL)
    except subprocess.TimeoutExpired:
        pytest.fail("tools/blender_root.sh ensure took over 25 minutes (slow or stalled network to Debian's archive?)")
    if proc.returncode != 0:
        pytest.fail("could not set up the Blender binary (Debian trixie chroot) with tools/blender_root.sh ensure.\n"
                    "It needs root and the network to Debian's archive; if the network is down this tier cannot "
                    "run (outside CI set OPENPORTALS_SKIP_BINARY=1 to skip it).\n--- its output\n"
                    + (proc.stdout + proc.stderr)[-6000:], pytrace=False)
    if proc.stderr.strip():
        print(proc.stderr.strip(), f"(ensure took {time.monotonic() - t0:.0f} s)")
    path = subprocess.run(["bash", str(ROOT_SH), "path"], capture_output=True, text=True, check=True).stdout.strip()
    base = tmp_path_factory.getbasetemp().resolve()
    tmp = tmp_path_factory.mktemp("blender_tmp")
    return BlenderRoot(path, binds=[base, EXTENSION_SOURCE], tmp=tmp)


@pytest.fixture(scope="session")
def clean_user(tmp_path_factory) -> Path:
    """An empty user-resources dir: Blender's defaults, nothing installed."""
    return tmp_path_factory.mktemp("user_clean")


@pytest.fixture(scope="session")
def extension_zip(blender_root, tmp_path_factory, clean_user) -> Path:
    """`blender --command extension build` on the repo root (where blender_manifest.toml is)."""
    manifest = EXTENSION_SOURCE / "blender_manifest.toml"
    if not manifest.is_file():
        pytest.fail(f"no blender_manifest.toml in {EXTENSION_SOURCE}: the extension cannot be built")
    out = tmp_path_factory.mktemp("dist")
    proc = blender_root.blender("-b", "--factory-startup", "--command", "extension", "build",
                                "--source-dir", EXTENSION_SOURCE, "--output-dir", out,
                                user_resources=clean_user, timeout=180)
    zips = sorted(out.glob(f"{EXTENSION_ID}-*.zip"))
    assert len(zips) == 1, f"expected one {EXTENSION_ID}-*.zip in {out}, got {list(out.iterdir())}\n{proc.stdout}"
    return zips[0]


@pytest.fixture(scope="session")
def shipping_zip(tmp_path_factory) -> Path:
    """The zip users get for linux-x64: tools/build_extension.py, with the CPython 3.11 and 3.13
    wheels of the compiled dependencies (Debian's Blender 4.3 runs Python 3.13)."""
    out = tmp_path_factory.mktemp("dist_shipping")
    script = EXTENSION_SOURCE / "tools" / "build_extension.py"
    if not script.is_file():
        pytest.fail(f"no {script}: the shipping zip cannot be built")
    proc = subprocess.run([sys.executable, str(script), "--out", str(out), "--platforms", "linux-x64"],
                          capture_output=True, text=True, timeout=600, cwd=EXTENSION_SOURCE, stdin=subprocess.DEVNULL)
    zips = sorted(out.glob(f"{EXTENSION_ID}-*linux_x64.zip"))
    assert proc.returncode == 0 and len(zips) == 1, f"exit {proc.returncode}\n{proc.stdout}\n{proc.stderr}"
    return zips[0]


@pytest.fixture(scope="session")
def installed_user(blender_root, shipping_zip, tmp_path_factory) -> Path:
    """A user-resources dir with the shipping zip installed and enabled (install-file -e)."""
    user = tmp_path_factory.mktemp("user_installed")
    proc = blender_root.blender("-b", "--command", "extension", "install-file", "-r", "user_default", "-e",
                                shipping_zip, user_resources=user, timeout=180)
    assert f'Installed "{EXTENSION_ID}"' in proc.stdout + proc.stderr, proc.stdout + proc.stderr
    return user


@pytest.fixture(scope="session")
def two_rooms_blend(blender_root, tmp_path_factory, clean_user) -> Path:
    """Two rooms joined by a door, built from cubes by the real Blender and saved as a .blend."""
    path = tmp_path_factory.mktemp("scenes") / "two_rooms.blend"
    blender_root.blender("-b", "--factory-startup", "--python", HERE / "make_two_rooms.py", "--", path,
                         user_resources=clean_user, timeout=120)
    assert path.is_file()
    return path
