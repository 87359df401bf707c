"""After the analysis (Section 4): routes through the region graph, ray sampling, outcomes."""

from .diagnostics import PassageClosedWarning, check_passage
from .routes import portal_centroid, route
from .sampling import Rays, ShadowWarning, sample_rays
from .tracing import OUTCOMES, RayOutcomes, reaches_box, trace_outcomes

__all__ = ["OUTCOMES", "PassageClosedWarning", "RayOutcomes", "Rays", "ShadowWarning", "check_passage",
           "portal_centroid", "reaches_box", "route", "sample_rays", "trace_outcomes"]
