"""The README's main job (``make demo``): the real add-on, headless, on a bundled sample.

    python -m tools.demo --out out/demo [--blend sample_blends/ajar_door.blend] [--resolution N]

Opens the sample .blend (default: sample_blends/ajar_door.blend if present, else the add-on's
built-in Ajar Door), runs Extract Portals at the resolution that keeps the scene's narrowest
passage open (unless a size option is given), writes portals.ply / .json / .gltf + .bin,
stats.json and overlays.png (Cycles CPU, 16 samples, no denoising) into --out. Exit code 0 on
success.
"""

import os
import sys

from tools import openportals

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def main(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)
    if "--blend" not in argv:
        default = os.path.join(ROOT, "sample_blends", "ajar_door.blend")
        if os.path.exists(default):
            argv += ["--blend", default]
    return openportals.main(["demo"] + argv)


if __name__ == "__main__":
    sys.exit(main())
