"""Run pytest and leave without the interpreter's teardown: the version matrix's runner.

    .venv-bpy42/bin/python tools/run_versions.py [pytest arguments]

bpy 4.2.23 from PyPI crashes (SIGSEGV) while the interpreter shuts down once Blender's glTF
exporter has run (no OpenPortals code needed), after every test has passed and pytest has
returned. The exit code must be pytest's, so this flushes the output and calls ``os._exit`` with
it. Python 3.11+ (the root's 3.13 too). The exit statuses of the product itself are checked in
fresh processes by tests/addon/test_exit_codes.py, which this does not hide.
"""

import os
import sys


def main(argv=None) -> int:
    import pytest

    code = int(pytest.main(list(sys.argv[1:] if argv is None else argv)))
    sys.stdout.flush()
    sys.stderr.flush()
    return code


if __name__ == "__main__":
    os._exit(main())
