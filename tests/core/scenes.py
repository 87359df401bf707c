"""The shared third-party scenes: ../shared/scenes beside the checkout, found relative to it only.

Where they are absent (a clone on its own), the tests that need them skip with
:func:`skip_reason`, and the others run.
"""

from __future__ import annotations

from pathlib import Path

from core.scenes.obj import read_obj  # noqa: F401  (the tests' and benchmarks' OBJ reader)

ROOT = Path(__file__).resolve().parents[2]
SCENES = ROOT.parent / "shared" / "scenes"


def scenes_dir() -> Path | None:
    """``../shared/scenes`` beside the checkout, or None where it is absent."""
    return SCENES if SCENES.is_dir() else None


def scene_path(name: str) -> Path | None:
    path = SCENES / name / f"{name}.obj"
    return path if path.is_file() else None


def skip_reason(name: str) -> str:
    return (f"shared scene {name!r} not found: looked for {SCENES / name / (name + '.obj')} "
            "(../shared/scenes beside the checkout; the third-party scenes are not part of the repository)")
