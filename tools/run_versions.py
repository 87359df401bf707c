"""Run pytest and leave without the interpreter's teardown: the version matrix's runner.

    .venv-bpy42/bin/python tools/run_versions.py [pytest arguments]

bpy 4.2.23 from PyPI crashes (SIGSEGV) while the interpreter shuts down once its glTF exporter
has run, after every test has passed and pytest has returned. The exit code must be pytest's,
so this flushes the output and calls ``os._exit`` with it. Python 3.11+ (the root's 3.13 too).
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
