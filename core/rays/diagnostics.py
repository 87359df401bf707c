"""Where the method fails, said out loud: passages that closed in voxel space.

:func:`check_passage` asks whether two world points are still joined through empty space at
this voxel size. A gap narrower than about two voxels closes in voxel space; this warns with
:class:`PassageClosedWarning` and suggests a resolution (:func:`core.suggest_resolution`).
Leaking, non-watertight meshes are :func:`core.leak_report`'s.
"""

from __future__ import annotations

import warnings

import numpy as np

from ..budget import suggest_resolution
from .routes import route


class PassageClosedWarning(UserWarning):
    """Two points that should be joined are not: a passage closed in voxel space."""


def check_passage(result, a, b, *, gap_width=None, warn=True) -> bool:
    """True if world points ``a`` and ``b`` are joined through portals (a route in the region graph).

    When they are not, warn (``PassageClosedWarning``) that the passage between them closed in
    voxel space, with a suggested resolution: three voxels across ``gap_width`` if given, else
    twice the current one.
    """
    ra, rb = result.region_at(a), result.region_at(b)
    if ra == rb:
        return True
    try:
        route(result, ra, rb)
        return True
    except ValueError:
        pass
    if warn:
        grid = result.grid
        n = max(grid.shape)
        vs = grid.voxel_size
        if gap_width is not None:
            extent = np.asarray(grid.shape) * vs
            sugg = suggest_resolution(extent, gap_width, voxels_across=3, padding=0)
            why = (f"a gap {gap_width:g} wide is {gap_width / vs:.1f} voxels here; at least 2 "
                   f"are needed, 3 to be safe")
        else:
            sugg, why = 2 * n, "the passage between them is probably narrower than 2 voxels"
        warnings.warn(f"points {np.round(a, 3).tolist()} and {np.round(b, 3).tolist()} are not joined "
                      f"through empty space at voxel size {vs:.4g} ({n} voxels along the longest "
                      f"side): {why}. Try resolution={sugg}.", PassageClosedWarning, stacklevel=2)
    return False
