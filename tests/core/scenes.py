"""The shared third-party scenes (../shared/scenes beside the repo, or /work/shared/scenes)
and a tiny Wavefront OBJ reader: positions and faces only, polygons fan-triangulated."""

from __future__ import annotations

from pathlib import Path


from core.scenes.obj import read_obj  # noqa: F401  (the tests' and benchmarks' OBJ reader)

ROOT = Path(__file__).resolve().parents[2]
CANDIDATES = (ROOT.parent / "shared" / "scenes", Path("/work/shared/scenes"))


def scenes_dir() -> Path | None:
    """The first folder of shared scenes that exists, or None."""
    for path in CANDIDATES:
        if path.is_dir():
            return path
    return None


def scene_path(name: str) -> Path | None:
    base = scenes_dir()
    if base is None:
        return None
    path = base / name / f"{name}.obj"
    return path if path.is_file() else None


