"""Everything a renderer needs from a run, in two files: the JSON region graph and a NumPy archive.

``export(extraction, directory)`` writes ``portals.json`` (the region graph of
:mod:`core.io.graph`: regions, portals, the grid's frame) and ``portals.npz`` beside it:

========================  ==========================  =============================================
key                       dtype, shape                meaning
========================  ==========================  =============================================
``labels``                int32 (nx, ny, nz)          the regions at the chosen merge level, 0 on S
``origin``                float64 (3,)                world min corner of voxel (0, 0, 0)
``voxel_size``            float64 ()                  edge of a voxel, world units
``portal_faces``          int32 (n, 4)                rows (i, j, k, axis): the face between voxel
                                                      (i, j, k) and its +axis neighbour
``portal_face_portal``    int32 (n,)                  index of each face's portal in ``portals``
``portal_regions``        int32 (p, 2)                the two regions (a < b) of each portal
``merge``                 float64 ()                  the hierarchy level ``labels`` is cut at
``version``               int64 ()                    :data:`VERSION`
========================  ==========================  =============================================

A face (i, j, k, axis) is the unit square at ``origin + voxel_size * (ijk + e_axis)`` spanned by
the two other axes (world units: multiply by ``voxel_size``). docs/rendering.md describes the
format and how :mod:`core.render.mitsuba` reads it.
"""

from __future__ import annotations

import os

import numpy as np

from .graph import write_json

VERSION = 1
NPZ_KEYS = ("labels", "origin", "voxel_size", "portal_faces", "portal_face_portal", "portal_regions", "merge",
            "version")


def export_arrays(extraction) -> dict:
    """The archive's arrays (see the module's table) of an :class:`core.Extraction`."""
    portals = extraction.portals
    faces = [np.asarray(p.faces, np.int32).reshape(-1, 4) for p in portals]
    owner = [np.full(len(f), i, np.int32) for i, f in enumerate(faces)]
    return {
        "labels": np.ascontiguousarray(extraction.labels, np.int32),
        "origin": np.asarray(extraction.grid.origin, np.float64),
        "voxel_size": np.float64(extraction.grid.voxel_size),
        "portal_faces": np.concatenate(faces) if faces else np.zeros((0, 4), np.int32),
        "portal_face_portal": np.concatenate(owner) if owner else np.zeros(0, np.int32),
        "portal_regions": np.array([p.regions for p in portals], np.int32).reshape(-1, 2),
        "merge": np.float64(extraction.analysis.merge),
        "version": np.int64(VERSION),
    }


def export(extraction, directory, stem: str = "portals") -> dict:
    """Write ``stem.json`` (the region graph) and ``stem.npz`` (labels, frame, portal faces)
    into ``directory`` (made if missing); returns ``{"json": path, "npz": path}``."""
    os.makedirs(directory, exist_ok=True)
    json_path = write_json(os.path.join(directory, stem + ".json"), extraction)
    npz_path = os.path.join(directory, stem + ".npz")
    np.savez_compressed(npz_path, **export_arrays(extraction))
    return {"json": json_path, "npz": npz_path}


def read_export(directory, stem: str = "portals") -> dict:
    """The arrays of ``stem.npz`` in ``directory``, checked: a dict with the keys of the table."""
    path = os.path.join(directory, stem + ".npz")
    if not os.path.exists(path):
        raise FileNotFoundError(f"{path}: no OpenPortals export here (write one with core.io.export)")
    with np.load(path) as z:
        missing = [k for k in NPZ_KEYS if k not in z.files]
        if missing:
            raise ValueError(f"{path}: not an OpenPortals export (missing {', '.join(missing)})")
        out = {k: z[k] for k in NPZ_KEYS}
    if int(out["version"]) > VERSION:
        raise ValueError(f"{path}: export version {int(out['version'])} is newer than this reader ({VERSION})")
    if out["labels"].ndim != 3 or out["portal_faces"].shape[1:] != (4,):
        raise ValueError(f"{path}: labels must be 3-D and portal_faces (n, 4)")
    return out
