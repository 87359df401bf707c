"""Where the method fails, said out loud: closed passages and leaking (non-watertight) meshes.

- :func:`check_passage` - are two world points still joined through empty space at this voxel
  size? A gap narrower than about two voxels closes in voxel space; this warns with
  :class:`PassageClosedWarning` and suggests a resolution.
- :func:`leak_report` - how much of the empty space is joined to the outside of the grid
  (open or leaking meshes), and which named inside points leak.
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from .sampling import _grid_frame, region_of, route


class PassageClosedWarning(UserWarning):
    """Two points that should be joined are not: a passage closed in voxel space."""


def suggest_resolution(grid, gap_width: float, voxels_across: int = 3) -> int:
    """Voxels along the longest side so that a gap ``gap_width`` wide spans ``voxels_across`` voxels."""
    shape, _, vs = _grid_frame(grid)
    longest = float(np.max(np.asarray(shape) * vs))
    return int(math.ceil(longest * voxels_across / float(gap_width)))


def check_passage(result, grid, a, b, *, gap_width=None, warn=True) -> bool:
    """True if world points ``a`` and ``b`` are joined through portals (a route in the region graph).

    When they are not, warn (``PassageClosedWarning``) that the passage between them closed in
    voxel space, with a suggested resolution: three voxels across ``gap_width`` if given, else
    twice the current one.
    """
    ra, rb = region_of(result, grid, a), region_of(result, grid, b)
    if ra == rb:
        return True
    try:
        route(result, ra, rb)
        return True
    except ValueError:
        pass
    if warn:
        shape, _, vs = _grid_frame(grid)
        n = max(shape)
        if gap_width is not None:
            sugg = suggest_resolution(grid, gap_width)
            why = (f"a gap {gap_width:g} wide is {gap_width / vs.min():.1f} voxels here; at least 2 "
                   f"are needed, 3 to be safe")
        else:
            sugg, why = 2 * n, "the passage between them is probably narrower than 2 voxels"
        warnings.warn(f"points {np.round(a, 3).tolist()} and {np.round(b, 3).tolist()} are not joined "
                      f"through empty space at voxel size {vs.min():.4g} ({n} voxels along the longest "
                      f"side): {why}. Try resolution={sugg}.", PassageClosedWarning, stacklevel=2)
    return False


def leak_report(grid, points=None) -> dict:
    """How much empty space is joined to the grid's border (the outside), and which points leak.

    Parameters
    ----------
    grid : voxel grid (``.solid``, ``.origin``, ``.voxel_size``).
    points : dict name -> (3,) world point meant to be *inside* a closed space, optional.

    Returns
    -------
    dict with ``outside_share`` (share of empty voxels 6-connected to the grid border),
    ``components`` (6-connected empty components), ``leaking`` (names of ``points`` joined to
    the outside) and ``sealed`` (the others).
    """
    import cc3d

    solid = np.asarray(grid.solid)
    lab = cc3d.connected_components(~solid, connectivity=6)
    border = np.concatenate([lab[0].ravel(), lab[-1].ravel(), lab[:, 0].ravel(), lab[:, -1].ravel(),
                             lab[:, :, 0].ravel(), lab[:, :, -1].ravel()])
    outside = np.setdiff1d(np.unique(border), [0])
    empty = int((~solid).sum())
    share = float(np.isin(lab, outside).sum() / max(empty, 1))
    leaking, sealed = [], []
    shape, g0, vs = _grid_frame(grid)
    for name, p in (points or {}).items():
        ijk = np.floor((np.asarray(p, float) - g0) / vs).astype(np.int64)
        if np.any(ijk < 0) or np.any(ijk >= shape) or solid[tuple(ijk)]:
            continue
        (leaking if lab[tuple(ijk)] in outside else sealed).append(name)
    return dict(outside_share=share, components=int(lab.max()), leaking=leaking, sealed=sealed)
