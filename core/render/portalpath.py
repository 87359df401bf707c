"""The ``portalpath`` integrator: a path tracer whose diffuse bounces also sample the portals.

Imported by :func:`core.render.mitsuba.register` once a Mitsuba variant is set.
"""

from __future__ import annotations

import drjit as dr
import mitsuba as mi
import numpy as np

from .portals import LOOKUP_BACK, LOOKUP_NORMAL, PortalData

UNROLL = 4  # regions with at most this many passage boxes evaluate the pdf without a loop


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
         emitter and has portals toward one, in [0, 1) (Default: 0.3). 0 gives Mitsuba's ``path``.
     * - route
       - |bool|
       - Sample only the portals that lead one region closer to an emitter's region in the
         region graph, and none in an emitter's region (Default: true); false samples all of
         every region's portals.
     * - target
       - |string|
       - What the guided strategy aims at: ``"passage"`` (a point drawn uniformly by volume in the
         box of each sampled portal's faces grown by ``margin`` voxels: the opening and the walls
         beside it, which the light that came through lights) or ``"faces"`` (a point drawn
         uniformly by area on the portal faces). (Default: passage)
     * - margin
       - |float|
       - The passage boxes' margin in voxels, in [0, 64]. (Default: 4)
     * - max_depth
       - |int|
       - Longest path depth (-1: infinite; 1: emitters seen directly). (Default: 8)
     * - rr_depth
       - |int|
       - Depth at which Russian roulette starts. (Default: 5)

    Emitter sampling and its MIS are those of ``path``. The continuation direction at a vertex
    comes from a one-sample mixture: with probability :math:`\alpha` toward a point of the
    region's passages (or portal faces), else the BSDF; the throughput divides by
    :math:`\alpha p_\mathrm{guide} + (1-\alpha) p_\mathrm{bsdf}`, and that mixture pdf is the one
    the emitter hit and the emitter sample weigh against. :math:`p_\mathrm{guide}(\omega)` is exact
    for any direction: for the passage boxes, :math:`(t_1^3 - t_0^3) / 3V` over the ray's chord
    through each box; for the faces, :math:`p_A\,t^2/|\cos\theta|` summed over every crossing of
    the ray with the faces (merged into rectangles, intersected analytically). So the estimator is
    unbiased (docs/rendering.md). The region of a vertex is the label one voxel off the surface,
    else two voxels back along the incoming ray, in the exported grid.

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
        self.alpha = float(props.get("alpha", 0.3))
        if not 0.0 <= self.alpha < 1.0:
            raise ValueError(f"portalpath: alpha must be in [0, 1) (the BSDF keeps a share, so the estimator stays "
                             f"unbiased); got {self.alpha}")
        self.use_route = bool(props.get("route", True))
        self.target = str(props.get("target", "passage"))
        if self.target not in ("faces", "passage"):
            raise ValueError(f"portalpath: target must be 'faces' or 'passage'; got {self.target!r}")
        self.margin = float(props.get("margin", 4.0))
        if not 0.0 <= self.margin <= 64.0:
            raise ValueError(f"portalpath: margin must be in [0, 64] voxels; got {self.margin}")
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
        t = d.tables(emitters, self.alpha, self.margin)
        lab = d.labels
        box_lo, box_hi = t["box_lo"], t["box_hi"]
        if self.target == "passage":  # the box that the region's passage boxes fill
            box_lo, box_hi = box_lo.copy(), box_hi.copy()
            for r in np.flatnonzero(t["pbox_count"]):
                sl = slice(t["pbox_offset"][r], t["pbox_offset"][r] + t["pbox_count"][r])
                box_lo[r], box_hi[r] = t["pbox_lo"][sl].min(axis=0), t["pbox_hi"][sl].max(axis=0)
        g = {"labels": mi.UInt32(lab.ravel().astype("uint32")), "alpha": mi.Float(t["alpha"]),
             "offset": mi.UInt32(t["offset"].astype("uint32")), "count": mi.UInt32(t["count"].astype("uint32")),
             "entry": mi.UInt32(t["entry_face"].astype("uint32")),
             "corner": mi.Point3f(*t["corner"].T.astype("float32")) if len(d.faces) else None,
             "e1": mi.Vector3f(*t["e1"].T.astype("float32")) if len(d.faces) else None,
             "e2": mi.Vector3f(*t["e2"].T.astype("float32")) if len(d.faces) else None,
             "box_lo": mi.Point3f(*box_lo.T.astype("float32")),
             "box_hi": mi.Point3f(*box_hi.T.astype("float32")),
             "rect_offset": mi.UInt32(t["rect_offset"].astype("uint32")),
             "rect_count": mi.UInt32(t["rect_count"].astype("uint32")),
             "rect_axis": mi.UInt32(t["rect_axis"].astype("uint32")), "rect_plane": mi.Float(t["rect_plane"]),
             "rect_lo": mi.Point2f(*t["rect_lo"].T.astype("float32")),
             "rect_hi": mi.Point2f(*t["rect_hi"].T.astype("float32")),
             "shape": [int(n) for n in lab.shape], "origin": [float(x) for x in d.origin],
             "pbox_offset": mi.UInt32(t["pbox_offset"].astype("uint32")),
             "pbox_count": mi.UInt32(t["pbox_count"].astype("uint32")),
             "pbox_lo": mi.Point3f(*t["pbox_lo"].T.astype("float32")) if len(t["pbox_lo"]) else None,
             "pbox_hi": mi.Point3f(*t["pbox_hi"].T.astype("float32")) if len(t["pbox_lo"]) else None,
             "pbox_max": int(t["pbox_count"].max()) if len(t["pbox_count"]) else 0,
             "vs": float(d.voxel_size), "area": float(t["face_area"]), "any": bool(t["alpha"].max() > 0)}
        self.prepared = (id(scene), g)
        return g

    def region_of(self, g, si, ray_d):
        """The label at the vertex (0 when none): looked up one voxel off the surface on the side the
        ray came from, then two voxels back along the incoming ray, which crossed empty space (at
        most 0.9 of the ray's length): a vertex in a corner, where the normal step lands in a scene
        voxel, still finds its region."""
        n = dr.select(dr.dot(si.n, ray_d) < 0, si.n, -si.n)
        nx, ny, nz = g["shape"]
        out = mi.UInt32(0)
        probes = [n * (step * g["vs"]) for step in LOOKUP_NORMAL]
        probes += [-ray_d * dr.minimum(step * g["vs"], 0.9 * si.t) for step in LOOKUP_BACK]
        for off in probes:
            q = (si.p + off - mi.Point3f(g["origin"])) / g["vs"]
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

    def sample_passage(self, g, p, region, u_box, u_pos, active):
        """A direction toward a point drawn uniformly by volume in one of the region's passage
        boxes (each box chosen with probability 1/count; the remainder of ``u_box`` gives the third
        coordinate)."""
        count = dr.gather(mi.UInt32, g["pbox_count"], region, active)
        scaled = u_box * mi.Float(count)
        k = dr.minimum(mi.UInt32(scaled), dr.maximum(count, 1) - 1)
        w = dr.clip(scaled - mi.Float(k), 0.0, 1.0)
        b = dr.gather(mi.UInt32, g["pbox_offset"], region, active) + k
        lo, hi = dr.gather(mi.Point3f, g["pbox_lo"], b, active), dr.gather(mi.Point3f, g["pbox_hi"], b, active)
        y = lo + (hi - lo) * mi.Vector3f(u_pos.x, u_pos.y, w)
        return dr.normalize(y - p)

    @dr.syntax
    def passage_pdf(self, g, p, d, region, active):
        """Solid-angle density of :meth:`sample_passage` at ``d``: for each box, (1/count) times the
        integral of the volume density 1/V along the ray's chord through it, ∫ t² dt / V =
        (t1³ - t0³) / (3 V), with t0 clamped at the origin (which may lie inside a box)."""
        count = dr.gather(mi.UInt32, g["pbox_count"], region, active)
        first = dr.gather(mi.UInt32, g["pbox_offset"], region, active)
        n = dr.select(active, count, 0)
        share = dr.select(count > 0, dr.rcp(mi.Float(count)), 0.0)
        inv = dr.rcp(d)
        pdf = mi.Float(0.0)
        if dr.hint(g["pbox_max"] <= UNROLL, mode="scalar"):  # straight-line code for a few boxes
            for j in range(g["pbox_max"]):
                pdf += self.chord(g, p, inv, first + j, share, active & (j < n))
        else:
            i = mi.UInt32(0)
            while i < n:
                pdf += self.chord(g, p, inv, first + i, share, True)
                i += 1
        return pdf

    def chord(self, g, p, inv, box, share, active):
        """share x (t1³ - t0³) / 3V for the ray's chord [t0, t1] through passage box ``box``."""
        lo, hi = dr.gather(mi.Point3f, g["pbox_lo"], box, active), dr.gather(mi.Point3f, g["pbox_hi"], box, active)
        ta, tb = (lo - p) * inv, (hi - p) * inv
        t_near, t_far = dr.minimum(ta, tb), dr.maximum(ta, tb)
        t0 = dr.maximum(dr.maximum(dr.maximum(t_near.x, t_near.y), t_near.z), 0.0)
        t1 = dr.minimum(dr.minimum(t_far.x, t_far.y), t_far.z)
        ext = hi - lo
        hit = active & (t1 > t0) & dr.isfinite(t1)
        return dr.select(hit, share * (t1 * t1 * t1 - t0 * t0 * t0) / (3.0 * ext.x * ext.y * ext.z), 0.0)

    def guide_sample(self, g, p, region, u_face, u_pos, active):
        if self.target == "passage":
            return self.sample_passage(g, p, region, u_face, u_pos, active)
        return self.sample_portal(g, p, region, u_face, u_pos, active)

    def guide_pdf(self, g, p, d, region, active):
        if self.target == "passage":
            return self.passage_pdf(g, p, d, region, active)
        return self.portal_pdf(g, p, d, region, active)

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
                # the guide's pdf only where the emitter sample carries light (an occluded one adds 0)
                lit = dr.any(mi.unpolarized_spectrum(em_weight) != 0.0)
                p_em = self.guide_pdf(g, si.p, ds.d, region, active_em & (alpha > 0) & lit)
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
                wo = dr.select(use_portal, self.guide_sample(g, si.p, region, u_face, u_pos, use_portal), wo)
                # the BSDF's value and pdf: evaluated for a portal direction; for its own sample,
                # taken from the sample (value = weight x pdf), which saves an evaluation
                val_p, p_b_p = bsdf.eval_pdf(ctx, si, si.to_local(wo), mixed & use_portal)
                val = dr.select(use_portal, val_p, bsdf_w * bs.pdf)
                p_b = dr.select(use_portal, p_b_p, bs.pdf)
                p_mix = alpha * self.guide_pdf(g, si.p, wo, region, mixed) + (1.0 - alpha) * p_b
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
        return (f"PortalPathIntegrator[alpha={self.alpha}, target={self.target}, margin={self.margin}, "
                f"max_depth={self.max_depth}, route={self.use_route}]")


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
