"""Wavefront OBJ geometry as plain arrays: positions and faces, polygons fan-triangulated."""

from __future__ import annotations

import numpy as np


def read_obj(path) -> tuple[np.ndarray, np.ndarray, list[tuple[str, int]]]:
    """``(vertices (n, 3) float64, triangles (m, 3) int64, groups)`` of an OBJ file.

    ``groups`` lists ``(name, first triangle)`` for each ``g``/``o`` line, so a caller can
    pick a group's triangles. Texture and normal indices (``f 1/2/3``) and negative
    (relative) indices are understood; everything else is ignored.
    """
    vertices, triangles, groups = [], [], []
    with open(path, encoding="utf-8", errors="replace") as handle:
        for line in handle:
            parts = line.split()
            if not parts:
                continue
            if parts[0] == "v":
                vertices.append([float(x) for x in parts[1:4]])
            elif parts[0] == "f":
                idx = [int(p.split("/")[0]) for p in parts[1:]]
                idx = [i - 1 if i > 0 else len(vertices) + i for i in idx]
                for k in range(1, len(idx) - 1):
                    triangles.append((idx[0], idx[k], idx[k + 1]))
            elif parts[0] in ("g", "o"):
                groups.append((" ".join(parts[1:]), len(triangles)))
    return np.array(vertices, np.float64).reshape(-1, 3), np.array(triangles, np.int64).reshape(-1, 3), groups
