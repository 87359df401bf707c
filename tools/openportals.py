"""The extension's command line under the bpy module, without installing it:

    python -m tools.openportals extract --blend scene.blend --out DIR [--resolution 128 ...]

Loads the repository root as the package ``openportals`` (what Blender makes of the installed
extension, ``bl_ext.<repo>.openportals``), registers the add-on and runs its command line, so
``make demo`` and the tests run exactly the code Blender runs. Exit codes as
``blender -c openportals``: 0 done, 1 the scene could not be used, 2 bad arguments.
"""

from __future__ import annotations

import importlib.util
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PACKAGE = "openportals"


def load():
    """The repository as the package ``openportals``, its add-on registered with bpy."""
    if PACKAGE not in sys.modules:
        spec = importlib.util.spec_from_file_location(PACKAGE, os.path.join(ROOT, "__init__.py"),
                                                      submodule_search_locations=[ROOT])
        module = importlib.util.module_from_spec(spec)
        sys.modules[PACKAGE] = module
        spec.loader.exec_module(module)
    package = sys.modules[PACKAGE]
    package.register()
    return package


def main(argv=None) -> int:
    import bpy  # noqa: F401  (before the add-on: it is Blender glue)

    package = load()
    from openportals.openportals_addon import cli  # noqa: E402

    del package
    return cli.main(sys.argv[1:] if argv is None else argv)


def finish(code: int) -> None:
    """Leave the interpreter with ``code``, the command's exit status.

    bpy 4.2 crashes in Blender's own teardown (SIGSEGV) once its glTF exporter has run, with or
    without this add-on: there, after everything is written, the add-on is unregistered as at any
    exit, the streams are flushed and the process leaves without that teardown. Elsewhere the
    interpreter exits as usual."""
    import bpy

    if bpy.app.version[:2] == (4, 2) and PACKAGE in sys.modules:
        sys.modules[PACKAGE].unregister()
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)
    sys.exit(code)


if __name__ == "__main__":
    finish(main())
