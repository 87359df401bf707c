"""``python -m openportals_addon extract --blend scene.blend --out DIR`` with the bpy module."""

import sys

from .cli import main

sys.exit(main())
