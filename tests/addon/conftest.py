"""The add-on tests run against the real bpy module (5.0.1 from PyPI), with the built extension
zip installed the way Blender installs it, into an isolated user-resources directory."""

import os
import sys
import tempfile

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
# Before bpy is first imported: Blender reads these once, at start-up.
_USER = tempfile.mkdtemp(prefix="openportals-blender-user-")
os.environ["BLENDER_USER_RESOURCES"] = _USER
os.environ.pop("BLENDER_USER_CONFIG", None)
os.environ.pop("BLENDER_USER_SCRIPTS", None)

sys.path.insert(0, ROOT) if ROOT not in sys.path else None
from tests.core.scenes import scenes_dir  # noqa: E402  (../shared/scenes beside the checkout, or None)

SHARED_SCENES = None if scenes_dir() is None else str(scenes_dir())
#: Why the tests on the shared scenes skip where they do.
NO_SHARED_SCENES = "no ../shared/scenes beside the checkout (the third-party scenes are not part of the repository)"


@pytest.fixture(scope="session")
def built_zips(tmp_path_factory):
    sys.path.insert(0, ROOT) if ROOT not in sys.path else None
    from tools import build_extension
    out = tmp_path_factory.mktemp("dist")
    return build_extension.build(str(out), log=lambda *a: None)


@pytest.fixture(scope="session")
def addon(built_zips):
    """The installed, enabled extension module (``bl_ext.user_default.openportals``)."""
    import bpy
    path = built_zips["linux-x64"]
    assert bpy.utils.user_resource("EXTENSIONS").startswith(_USER)
    res = bpy.ops.extensions.package_install_files(filepath=path, repo="user_default", enable_on_install=True)
    assert res == {"FINISHED"}
    import importlib
    mod = importlib.import_module("bl_ext.user_default.openportals")
    for sub in ("sample_scene", "cli", "session", "render"):
        importlib.import_module(f"{mod.__name__}.openportals_addon.{sub}")
    assert hasattr(bpy.ops.openportals, "extract")
    return mod


@pytest.fixture
def bpy_empty(addon):
    """An empty file with the extension enabled."""
    import bpy
    bpy.ops.wm.read_homefile(use_empty=True)
    assert hasattr(bpy.types.Scene, "openportals")
    return bpy


AJAR = None


@pytest.fixture
def ajar(bpy_empty, addon):
    """The built-in Ajar Door sample (core.scenes.samples.ajar_door) at a low resolution."""
    global AJAR
    AJAR = addon.core.scenes.sample_scene("ajar_door")
    addon.openportals_addon.sample_scene.build(bpy_empty.context.scene, AJAR)
    bpy_empty.context.scene.openportals.resolution = 48
    return bpy_empty


def snapshot(bpy):
    """Names of everything a run could touch."""
    return {k: sorted(x.name for x in getattr(bpy.data, k))
            for k in ("objects", "meshes", "materials", "collections", "hair_curves")} | {
        "stats": bpy.context.scene.openportals.stats_json}
