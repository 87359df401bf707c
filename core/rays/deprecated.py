"""``sample_rays``, the one sampler of earlier releases, kept for one release as a thin alias of
:func:`core.sample_local_rays` and :func:`core.sample_portal_rays`."""

from __future__ import annotations

import warnings

from .sampling import ROUTES, STRATEGIES, Rays, Route, Through, sample_local_rays, sample_portal_rays


def sample_rays(result, origin, n, *args, **kwargs) -> Rays:
    """Deprecated: use :func:`core.sample_local_rays` or :func:`core.sample_portal_rays`.

    Takes the earlier arguments, ``(result, origin, n, strategy="local", portal=None,
    target=None, visibility=False, seed=None, *, weight="area", normal=None,
    hemisphere="cosine", scene=None, hop=1, route_by="length", subdivide=4, beyond=2.0)``, with
    their earlier defaults (``visibility=False``: the new function's default is ``"through"``),
    and returns the same rays as the new functions called with the same values.
    """
    warnings.warn("core.sample_rays is deprecated and will be removed in the next release: call "
                  "core.sample_local_rays or core.sample_portal_rays (whose visibility defaults to 'through')",
                  DeprecationWarning, stacklevel=2)
    return _earlier_call(result, origin, n, *args, **kwargs)


def _earlier_call(result, origin, n, strategy="local", portal=None, target=None, visibility=False, seed=None, *,
                  weight="area", normal=None, hemisphere="cosine", scene=None, hop=1, route_by="length",
                  subdivide=4, beyond=2.0):
    """The earlier signature, checked as before, routed to the new functions."""
    if strategy not in STRATEGIES:
        raise ValueError(f"strategy must be one of {STRATEGIES}; got {strategy!r}")
    if route_by not in ROUTES:
        raise ValueError(f"route_by must be one of {ROUTES}; got {route_by!r}")
    through = Through(subdivide, beyond)  # checked in every mode, as before
    if strategy == "local":
        if portal is not None or target is not None or visibility:
            raise ValueError("portal=, target= and visibility= apply to strategy='portal' only")
        return sample_local_rays(result, origin, n, normal=normal, hemisphere=hemisphere, seed=seed)
    if normal is not None:
        raise ValueError("normal= applies to strategy='local' only")
    if portal is not None and target is not None:
        raise ValueError("give portal= or target=, not both")
    aim = Route(target, int(hop), route_by) if target is not None else (None if portal is None else int(portal))
    if isinstance(visibility, str) and visibility == "through":
        visibility = through
    return sample_portal_rays(result, origin, n, aim=aim, visibility=visibility, scene=scene, weight=weight,
                              seed=seed)
