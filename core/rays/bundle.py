"""A ray bundle: the rays the add-on shows from one point, sampled and traced in one call.

The recipe the panel's "Launch Ray Bundle" follows, so that the library, the command line and
Blender give the same rays and the same counts for the same inputs.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .outcomes import RayOutcomes, trace_outcomes
from .sampling import Rays, sample_local_rays, sample_portal_rays

BUNDLES = ("portal", "local", "hemisphere")


@dataclass(frozen=True)
class RayBundle:
    """Rays from one origin and where each goes first.

    Attributes
    ----------
    rays : :class:`core.Rays`, world units.
    outcomes : :class:`core.RayOutcomes` of the rays against the scene's triangles.
    stats : dict, :meth:`core.RayOutcomes.summary` (with the strategy and the ray engine's
        backend), and ``"shadow": True`` when no portal ray can pass the portals it is aimed at.
    """

    rays: Rays = field(repr=False)
    outcomes: RayOutcomes = field(repr=False)
    stats: dict


def ray_bundle(result, scene, origin, n, *, strategy="portal", normal=None, seed=0) -> RayBundle:
    """Sample ``n`` rays from ``origin`` and trace them against ``scene``.

    Parameters
    ----------
    result : :class:`core.AnalysisResult`.
    scene : :class:`core.RayScene`, the triangles the grid was made from.
    origin : (3,) world point in the empty space of the grid.
    n : int, number of rays.
    strategy : {"portal", "local", "hemisphere"}
        ``"portal"``: through the parts of the origin region's portals that the origin sees
        through, tested against ``scene`` (:func:`core.sample_portal_rays`, its default
        ``visibility="through"``); ``"local"``: uniform on the sphere; ``"hemisphere"``:
        uniform on the hemisphere around ``normal`` (:func:`core.sample_local_rays`).
    normal : (3,) or None, the hemisphere's axis (needed for ``"hemisphere"`` only).
    seed : int, numpy Generator or None.

    Returns
    -------
    RayBundle
    """
    if strategy not in BUNDLES:
        raise ValueError(f"strategy must be one of {BUNDLES}; got {strategy!r}")
    if strategy == "hemisphere" and normal is None:
        raise ValueError("strategy='hemisphere' needs the hemisphere's normal")
    o = np.asarray(origin, np.float64).reshape(-1)
    try:
        result.region_at(o)
    except ValueError as exc:
        raise ValueError(f"The ray origin is not in the empty space of the grid ({exc}): move it into an "
                         "empty region") from exc
    if strategy == "portal":
        rays = sample_portal_rays(result, o, n, scene=scene, seed=seed)
    elif strategy == "hemisphere":
        rays = sample_local_rays(result, o, n, normal=normal, hemisphere="uniform", seed=seed)
    else:
        rays = sample_local_rays(result, o, n, seed=seed)
    out = trace_outcomes(result, scene, rays)
    stats = out.summary(strategy, scene.backend)
    if len(rays) and not rays.visible.any():
        stats["shadow"] = True  # no ray can pass the portals it is aimed at
    return RayBundle(rays, out, stats)
