"""Rendering with the regions and portals: the portal-guided path tracer for Mitsuba 3.

:mod:`core.render.portals` (NumPy only) turns an export or an :class:`core.Extraction` into the
tables a renderer samples; :mod:`core.render.mitsuba` registers the ``portalpath`` integrator and
:mod:`core.render.scene` builds a Mitsuba scene from world triangles. Mitsuba is optional
(requirements-render.txt): nothing here is imported by ``import core``, and only
:mod:`core.render.mitsuba`, :mod:`core.render.portalpath` and :mod:`core.render.scene` import it.
See docs/rendering.md.
"""
