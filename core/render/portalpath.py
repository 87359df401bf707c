"""The ``portalpath`` integrator: a path tracer whose diffuse bounces also sample the portals.

Imported by :func:`core.render.mitsuba.register` once a Mitsuba variant is set.
"""

from __future__ import annotations

import drjit as dr
import mitsuba as mi

from .portals import LOOKUP_STEPS, PortalData


def pick(v, axis):
    """Component ``axis`` (0, 1, 2 per lane) of a 3-vector."""
    return dr.select(axis == 0, v.x, dr.select(axis == 1, v.y, v.z))


def mis_weight(pdf_a, pdf_b):
    """Balance heuristic, as Mitsuba's own integrators weigh two strategies."""
    return dr.detach(dr.select(pdf_a > 0, pdf_a / (pdf_a + pdf_b), 0.0))


class PortalPathIntegrator(mi.SamplingIntegrator):
    r"""
    Portal-guided path tracer (:monosp:`portalpath`)
    ------------------------------------------------

    .. pluginparameters::

     * - portals
       - |string|
       - Folder written by ``core.io.export`` (``portals.json`` + ``portals.npz``): the region
         grid with its frame and the portals' faces.
     * - alpha
       - |float|
       - Probability of sampling the portals at a diffuse vertex of a region that holds no
         emitter and has portals toward one, in [0, 1) (Default: 0.5). 0 gives Mitsuba's ``path``.
     * - route
       - |bool|
       - Sample only the portals that lead one region closer to an emitter's region in the
         region graph, and none in an emitter's region (Default: true); false samples all of
         every region's portals.
     * - max_depth
       - |int|
       - Longest path depth (-1: infinite; 1: emitters seen directly). (Default: 8)
     * - rr_depth
       - |int|
       - Depth at which Russian roulette starts. (Default: 5)

    Emitter sampling and its MIS are those of ``path``. The continuation direction at a vertex
    comes from a one-sample mixture: with probability :math:`\alpha` a point drawn uniformly by
    area on the region's portal faces, else the BSDF; the throughput divides by
    :math:`\alpha p_\mathrm{portal} + (1-\alpha) p_\mathrm{bsdf}`, and that mixture pdf is the one
    the emitter hit and the emitter sample weigh against. :math:`p_\mathrm{portal}(\omega)` sums
    :math:`p_A\,t^2/|\cos\theta|` over every crossing of the ray with the region's portal faces
    (merged into rectangles, intersected analytically), so it is exact for any direction and the
    estimator is unbiased (docs/rendering.md). The region of a vertex is the label half a voxel
    off the surface (then 1.5, 2.5 voxels) in the exported grid.

    .. tabs::

        .. code-tab:: python

            'type': 'portalpath',
            'portals': 'out/portals',
            'max_depth': 8
    """

    def __init__(self, props, data: PortalData | None = None):
        super().__init__(props)
        self.max_depth = int(props.get("max_depth", 8))
        self.max_depth = 0xFFFFFFFF if self.max_depth < 0 else self.max_depth
        self.rr_depth = int(props.get("rr_depth", 5))
        self.alpha = float(props.get("alpha", 0.5))
        if not 0.0 <= self.alpha < 1.0:
            raise ValueError(f"portalpath: alpha must be in [0, 1) (the BSDF keeps a share, so the estimator stays "
                             f"unbiased); got {self.alpha}")
        self.use_route = bool(props.get("route", True))
        if data is None:
            data = PortalData.from_directory(str(props.get("portals", "")))
        self.data = data
        self.prepared = None

    def prepare(self, scene):
        """Gather tables for ``scene``'s emitter regions (built once per scene, when the kernel
        is traced)."""
        if self.prepared is not None and self.prepared[0] == id(scene):
            return self.prepared[1]
        d = self.data
        emitters = d.emitter_regions(emitter_points(scene)) if self.use_route else ()
        t = d.tables(emitters, self.alpha)
        lab = d.labels
        g = {"labels": mi.UInt32(lab.ravel().astype("uint32")), "alpha": mi.Float(t["alpha"]),
             "offset": mi.UInt32(t["offset"].astype("uint32")), "count": mi.UInt32(t["count"].astype("uint32")),
             "entry": mi.UInt32(t["entry_face"].astype("uint32")),
             "corner": mi.Point3f(*t["corner"].T.astype("float32")) if len(d.faces) else None,
             "e1": mi.Vector3f(*t["e1"].T.astype("float32")) if len(d.faces) else None,
             "e2": mi.Vector3f(*t["e2"].T.astype("float32")) if len(d.faces) else None,
             "box_lo": mi.Point3f(*t["box_lo"].T.astype("float32")),
             "box_hi": mi.Point3f(*t["box_hi"].T.astype("float32")),
             "rect_offset": mi.UInt32(t["rect_offset"].astype("uint32")),
             "rect_count": mi.UInt32(t["rect_count"].astype("uint32")),
             "rect_axis": mi.UInt32(t["rect_axis"].astype("uint32")), "rect_plane": mi.Float(t["rect_plane"]),
             "rect_lo": mi.Point2f(*t["rect_lo"].T.astype("float32")),
             "rect_hi": mi.Point2f(*t["rect_hi"].T.astype("float32")),
             "shape": [int(n) for n in lab.shape], "origin": [float(x) for x in d.origin],
             "vs": float(d.voxel_size), "area": float(t["face_area"]), "any": bool(t["alpha"].max() > 0)}
        self.prepared = (id(scene), g)
        return g

    def region_of(self, g, si, ray_d):
        """The label at the vertex (0 when none), looked up off the side the ray came from."""
        n = dr.select(dr.dot(si.n, ray_d) < 0, si.n, -si.n)
        nx, ny, nz = g["shape"]
        out = mi.UInt32(0)
        for step in LOOKUP_STEPS:
            q = (si.p + n * (step * g["vs"]) - mi.Point3f(g["origin"])) / g["vs"]
            i, j, k = mi.Int32(dr.floor(q.x)), mi.Int32(dr.floor(q.y)), mi.Int32(dr.floor(q.z))
            inside = (i >= 0) & (j >= 0) & (k >= 0) & (i < nx) & (j < ny) & (k < nz)
            idx = mi.UInt32((i * ny + j) * nz + k)
            lab = dr.gather(mi.UInt32, g["labels"], idx, inside & (out == 0))
            out = dr.select((out == 0) & inside, lab, out)
        return out

    def portals_in_front(self, g, si, ray_d, region):
        """Whether any corner of the box of the region's portal faces lies in front of the surface
        (the side the ray came from): behind it, every portal sample would be wasted."""
        n = dr.select(dr.dot(si.n, ray_d) < 0, si.n, -si.n)
        lo, hi = dr.gather(mi.Point3f, g["box_lo"], region), dr.gather(mi.Point3f, g["box_hi"], region)
        far = mi.Point3f(dr.select(n.x > 0, hi.x, lo.x), dr.select(n.y > 0, hi.y, lo.y), dr.select(n.z > 0, hi.z, lo.z))
        return dr.dot(far - si.p, n) > 0

    def sample_portal(self, g, p, region, u_face, u_pos, active):
        """A direction toward a point drawn uniformly by area on the region's portal faces."""
        count = dr.gather(mi.UInt32, g["count"], region, active)
        k = dr.minimum(mi.UInt32(u_face * mi.Float(count)), dr.maximum(count, 1) - 1)
        face = dr.gather(mi.UInt32, g["entry"], dr.gather(mi.UInt32, g["offset"], region, active) + k, active)
        y = (dr.gather(mi.Point3f, g["corner"], face, active) + dr.gather(mi.Vector3f, g["e1"], face, active) * u_pos.x
             + dr.gather(mi.Vector3f, g["e2"], face, active) * u_pos.y)
        return dr.normalize(y - p)

    @dr.syntax
    def portal_pdf(self, g, p, d, region, active):
        """Solid-angle density of :meth:`sample_portal` at ``d``: p_A t² / |cos| summed over every
        crossing of the ray (p, d) with the region's portal rectangles (which cover its faces
        exactly once), found analytically in a loop over the region's rectangles."""
        count = dr.gather(mi.UInt32, g["count"], region, active)
        p_area = dr.select(count > 0, dr.rcp(mi.Float(count) * g["area"]), 0.0)
        first = dr.gather(mi.UInt32, g["rect_offset"], region, active)
        n = dr.gather(mi.UInt32, g["rect_count"], region, active)
        n = dr.select(active & (count > 0), n, 0)
        pdf = mi.Float(0.0)
        i = mi.UInt32(0)
        while i < n:
            r = first + i
            axis = dr.gather(mi.UInt32, g["rect_axis"], r)
            lo, hi = dr.gather(mi.Point2f, g["rect_lo"], r), dr.gather(mi.Point2f, g["rect_hi"], r)
            o_a, d_a = pick(p, axis), pick(d, axis)
            t = (dr.gather(mi.Float, g["rect_plane"], r) - o_a) / d_a
            u = pick(p, (axis + 1) % 3) + t * pick(d, (axis + 1) % 3)
            v = pick(p, (axis + 2) % 3) + t * pick(d, (axis + 2) % 3)
            hit = (t > 0) & (u >= lo.x) & (u < hi.x) & (v >= lo.y) & (v < hi.y) & (d_a != 0)
            pdf += dr.select(hit, p_area * t * t / dr.abs(d_a), 0.0)
            i += 1
        return pdf

    @dr.syntax
    def sample(self, scene, sampler, ray, medium=None, active=True):
        g = self.prepare(scene)
        guided = g["any"]
        ctx = mi.BSDFContext()
        ray = mi.Ray3f(ray)
        depth = mi.UInt32(0)
        L = mi.Spectrum(0.0)
        beta = mi.Spectrum(1.0)
        active = mi.Bool(active)
        prev_si = dr.zeros(mi.SurfaceInteraction3f)
        prev_pdf = mi.Float(1.0)
        prev_delta = mi.Bool(True)
        while dr.hint(active, max_iterations=self.max_depth, label="portalpath"):
            si = scene.ray_intersect(ray, mi.RayFlags.All, False, active)
            bsdf = si.bsdf(ray)
            # emitter hit, weighed against the emitter sample with the previous vertex's pdf
            ds = mi.DirectionSample3f(scene, si=si, ref=prev_si)
            em_pdf = scene.pdf_emitter_direction(prev_si, ds, ~prev_delta)
            L += beta * mis_weight(prev_pdf, em_pdf) * ds.emitter.eval(si, active)
            active_next = (depth + 1 < self.max_depth) & si.is_valid() & active
            smooth = mi.has_flag(bsdf.flags(), mi.BSDFFlags.Smooth)
            alpha = mi.Float(0.0)
            region = mi.UInt32(0)
            if dr.hint(guided, mode="scalar"):
                region = self.region_of(g, si, ray.d)
                alpha = dr.gather(mi.Float, g["alpha"], region, active_next)
                alpha = dr.select(smooth & ~mi.has_flag(bsdf.flags(), mi.BSDFFlags.Delta)
                                  & self.portals_in_front(g, si, ray.d, region), alpha, 0.0)
            # emitter sampling, weighed against the mixture
            active_em = active_next & smooth
            ds, em_weight = scene.sample_emitter_direction(si, sampler.next_2d(), True, active_em)
            active_em &= ds.pdf != 0.0
            val_em, bsdf_pdf_em = bsdf.eval_pdf(ctx, si, si.to_local(ds.d), active_em)
            mix_em = bsdf_pdf_em
            if dr.hint(guided, mode="scalar"):
                p_em = self.portal_pdf(g, si.p, ds.d, region, active_em & (alpha > 0))
                mix_em = alpha * p_em + (1.0 - alpha) * bsdf_pdf_em
            mis_em = dr.select(ds.delta, 1.0, mis_weight(ds.pdf, mix_em))
            L += dr.select(active_em, beta * mis_em * val_em * em_weight, 0.0)
            # continuation: the one-sample mixture
            u_mix, u_lobe, u_dir = sampler.next_1d(), sampler.next_1d(), sampler.next_2d()
            u_face, u_pos = sampler.next_1d(), sampler.next_2d()
            use_portal = active_next & (u_mix < alpha)
            bs, bsdf_w = bsdf.sample(ctx, si, u_lobe, u_dir, active_next & ~use_portal)
            wo = si.to_world(bs.wo)
            weight = mi.Spectrum(bsdf_w)
            pdf_next = mi.Float(bs.pdf)
            delta_next = mi.has_flag(bs.sampled_type, mi.BSDFFlags.Delta)
            if dr.hint(guided, mode="scalar"):
                mixed = active_next & (alpha > 0)
                wo = dr.select(use_portal, self.sample_portal(g, si.p, region, u_face, u_pos, use_portal), wo)
                val, p_b = bsdf.eval_pdf(ctx, si, si.to_local(wo), mixed)
                p_mix = alpha * self.portal_pdf(g, si.p, wo, region, mixed) + (1.0 - alpha) * p_b
                weight = dr.select(mixed, dr.select(p_mix > 0, val / p_mix, 0.0), weight)
                pdf_next = dr.select(mixed, p_mix, pdf_next)
                delta_next = dr.select(mixed, False, delta_next)
            beta *= weight
            ray = si.spawn_ray(wo)
            prev_si = dr.detach(si, True)
            prev_pdf = pdf_next
            prev_delta = delta_next
            # Russian roulette, as in path
            beta_max = dr.max(mi.unpolarized_spectrum(beta))
            active_next &= beta_max != 0
            rr_prob = dr.minimum(beta_max, 0.95)
            rr_active = depth >= self.rr_depth
            beta[rr_active] *= dr.rcp(rr_prob)
            active_next &= ~rr_active | (sampler.next_1d() < rr_prob)
            depth[si.is_valid()] += 1
            active = active_next
        return L, depth != 0, []

    def aov_names(self):
        return []

    def to_string(self):
        return f"PortalPathIntegrator[alpha={self.alpha}, max_depth={self.max_depth}, route={self.use_route}]"


def emitter_points(scene) -> list:
    """A world position per emitter of ``scene`` (its shape's box centre, else its own box's);
    infinite emitters have none."""
    out = []
    for e in scene.emitters():
        if mi.has_flag(e.flags(), mi.EmitterFlags.Infinite):
            continue
        shape = e.get_shape()
        box = shape.bbox() if shape is not None else e.bbox()
        out.append([float(x) for x in box.center()])
    return out
