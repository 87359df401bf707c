"""After the analysis (Section 4): rays against the scene's triangles (:class:`RayScene`, Embree
through embreex or NumPy), routes through the region graph, ray sampling (:func:`sample_local_rays`,
:func:`sample_portal_rays`), outcomes, and the add-on's ray bundle (:func:`ray_bundle`)."""

from .bundle import RayBundle, ray_bundle
from .deprecated import sample_rays
from .diagnostics import PassageClosedWarning, check_passage
from .outcomes import OUTCOMES, RayOutcomes, reaches_box, trace_outcomes
from .routes import portal_centroid, route
from .sampling import Rays, Route, ShadowWarning, Through, sample_local_rays, sample_portal_rays
from .triangles import RayHits, RayScene, embree_available

__all__ = ["OUTCOMES", "PassageClosedWarning", "RayBundle", "RayHits", "RayOutcomes", "RayScene", "Rays", "Route",
           "ShadowWarning", "Through", "check_passage", "embree_available", "portal_centroid", "ray_bundle",
           "reaches_box", "route", "sample_local_rays", "sample_portal_rays", "sample_rays", "trace_outcomes"]
