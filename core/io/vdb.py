"""The region grid as an OpenVDB file, for tools that read volumes (Blender, Houdini, renderers).

The core does not depend on OpenVDB: the caller passes the ``openvdb`` module it has (Blender
ships one with its Python; :func:`openportals_addon.export.openvdb_module` finds it). The file
holds one ``Int32Grid`` named ``labels``: the regions at the chosen merge level, 0 on scene
voxels and outside (its background). OpenVDB puts a value at each index point, so voxel
(i, j, k), the box ``origin + voxel_size * [i, i+1) x [j, j+1) x [k, k+1)``, has its value at
``origin + voxel_size * (i + 0.5, j + 0.5, k + 0.5)``: the grid's linear transform is that
voxel size with that half-voxel translation. ``portals.npz`` (:mod:`core.io.export`) stays the
complete export (the portals' faces are not in the VDB).
"""

from __future__ import annotations

import numpy as np


def write_labels_vdb(extraction, path, openvdb) -> str:
    """Write ``extraction.labels`` to ``path`` (.vdb) with ``openvdb`` (the module); returns the path."""
    labels = np.ascontiguousarray(extraction.labels, np.int32)
    vs = float(extraction.grid.voxel_size)
    grid = openvdb.Int32Grid(0)
    grid.copyFromArray(labels)
    transform = openvdb.createLinearTransform(voxelSize=vs)
    transform.postTranslate(tuple(float(x) + 0.5 * vs for x in extraction.grid.origin))
    grid.transform = transform
    grid.name = "labels"
    openvdb.write(str(path), grids=[grid])
    return str(path)
