"""The real third-party scenes, found relative to the checkout only: ../shared/scenes beside it,
and the OpenArena maps that ``make setup`` fetches into .cache/scenes (tools/fetch_scenes.py).

Where they are absent (a clone on its own, a machine without apt-get), the tests that need
them skip with :func:`skip_reason`, and the others run.
"""

from __future__ import annotations

from pathlib import Path

from core.scenes.obj import read_obj  # noqa: F401  (the tests' and benchmarks' OBJ reader)

ROOT = Path(__file__).resolve().parents[2]
SCENES = ROOT.parent / "shared" / "scenes"
FETCHED = ROOT / ".cache" / "scenes"


def scenes_dir() -> Path | None:
    """``../shared/scenes`` beside the checkout, or None where it is absent."""
    return SCENES if SCENES.is_dir() else None


def scene_path(name: str) -> Path | None:
    """The OBJ of a shared or fetched scene, or None."""
    for folder in (SCENES, FETCHED):
        path = folder / name / f"{name}.obj"
        if path.is_file():
            return path
    return None


def skip_reason(name: str) -> str:
    return (f"real scene {name!r} not found: looked for {name}/{name}.obj in {SCENES} (../shared/scenes "
            f"beside the checkout) and {FETCHED} (fetched by `make setup`); the third-party scenes are "
            "not part of the repository")
