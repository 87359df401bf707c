"""The portalpath integrator: unbiased against path, an exact portal pdf, energy, the export."""

import numpy as np
import pytest
from render_scenes import ajar, ajar_dict, two_rooms

import core
from core.render import mitsuba as opm
from core.render import scene as osc
from core.render.portals import PortalData

SEEDS = 24


@pytest.fixture(scope="module")
def mi():
    """Mitsuba set up (llvm_ad_rgb, 2 threads, portalpath registered); `make setup` installs it and
    LLVM 19. No conftest.py here: tests/addon imports its own ``conftest`` by name."""
    reason = opm.available()
    if reason:
        pytest.skip(f"Mitsuba render tests skipped: {reason}")
    return opm.register(threads=2)


def _renders(mi, scene, integrator, spp, seeds):
    return np.stack([np.array(mi.render(scene, integrator=integrator, spp=spp, seed=s)) for s in seeds])


@pytest.mark.parametrize("target", ["passage", "faces"])
def test_portalpath_is_unbiased_against_path(mi, target):
    """Mean over seeds per pixel and in total, within the seeds' statistical error."""
    _, ex = ajar()
    scene = mi.load_dict(ajar_dict(size=(16, 12)))
    path = mi.load_dict({"type": "path", "max_depth": 6})
    guided = opm.integrator(ex, alpha=0.6, max_depth=6, target=target)
    a = _renders(mi, scene, path, 32, range(SEEDS)).mean(axis=-1)
    b = _renders(mi, scene, guided, 32, range(1000, 1000 + SEEDS)).mean(axis=-1)
    se = np.sqrt(a.var(axis=0, ddof=1) / SEEDS + b.var(axis=0, ddof=1) / SEEDS)
    z = (a.mean(axis=0) - b.mean(axis=0)) / np.maximum(se, 1e-12)
    assert a.mean() > 0
    assert (np.abs(z) > 3.5).mean() < 0.03, np.round(z, 1)
    ta, tb = a.mean(axis=(1, 2)), b.mean(axis=(1, 2))
    z_total = (ta.mean() - tb.mean()) / np.sqrt(ta.var(ddof=1) / SEEDS + tb.var(ddof=1) / SEEDS)
    assert abs(z_total) < 3.5, (ta.mean(), tb.mean(), z_total)


@pytest.fixture(scope="module", params=["faces", "passage"])
def pdf_setup(mi, request):
    """The guided integrator's tables for the ajar door, and a point 1 m before the door's gap."""
    s, ex = ajar()
    scene = mi.load_dict(ajar_dict())
    integ = opm.integrator(ex, alpha=0.5, target=request.param)
    g = integ.prepare(scene)
    d = PortalData.from_extraction(ex)
    main = int(d.region_at([s.camera])[0])
    faces = g_faces(g, main)
    centre = d.face_quads()[0][faces].mean(axis=0)
    x = centre + np.array([0.3, -1.0, -0.2])
    assert d.region_at([x])[0] == main
    return integ, g, main, x


def g_faces(g, region):
    off = np.array(g["offset"])[region]
    return np.array(g["entry"])[off:off + np.array(g["count"])[region]]


def _pdf(mi, integ, g, region, x, dirs):
    n = len(dirs)
    return np.array(integ.guide_pdf(g, mi.Point3f(*np.tile(x, (n, 1)).T.astype(np.float32)),
                                     mi.Vector3f(*dirs.T.astype(np.float32)), mi.UInt32(np.full(n, region)),
                                     mi.Bool(np.ones(n, bool))))


def _uniform_sphere(n, rng):
    v = rng.normal(size=(n, 3))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def test_the_portal_pdf_integrates_to_one_and_matches_its_samples(mi, pdf_setup):
    integ, g, region, x = pdf_setup
    rng = np.random.default_rng(3)
    n = 1_500_000
    dirs = _uniform_sphere(n, rng)
    pdf = _pdf(mi, integ, g, region, x, dirs)
    total = 4 * np.pi * pdf.mean()
    err = 4 * np.pi * pdf.std() / np.sqrt(n)
    assert abs(total - 1) < max(5 * err, 0.01), (total, err)
    # a histogram of sampled directions against the pdf's integral over the same bins
    m = 200_000
    u = rng.random((m, 3)).astype(np.float32)
    d = np.array(integ.guide_sample(g, mi.Point3f(*np.tile(x, (m, 1)).T.astype(np.float32)),
                                     mi.UInt32(np.full(m, region)), mi.Float(u[:, 0]), mi.Point2f(u[:, 1], u[:, 2]),
                                     mi.Bool(np.ones(m, bool)))).T
    bins = lambda v: (np.digitize(v[:, 2], np.linspace(-1, 1, 21)) * 100
                      + np.digitize(np.arctan2(v[:, 1], v[:, 0]), np.linspace(-np.pi, np.pi, 41)))
    nbins = 22 * 100
    sampled = np.bincount(bins(d), minlength=nbins) / m
    expected = np.bincount(bins(dirs), weights=pdf, minlength=nbins) * 4 * np.pi / n
    tv = 0.5 * np.abs(sampled - expected).sum()
    assert tv < 0.03
    # p_portal is exact for any direction: the sampled ones carry the density of their bin
    assert (_pdf(mi, integ, g, region, x, d[:2000]) > 0).all()


def test_the_passage_pdf_integrates_to_one_from_inside_its_box(mi):
    """A vertex inside a passage box (the chord then starts at the vertex): still a density."""
    s, ex = ajar()
    integ = opm.integrator(ex, alpha=0.5, target="passage", margin=4.0)
    g = integ.prepare(mi.load_dict(ajar_dict()))
    d = PortalData.from_extraction(ex)
    main = int(d.region_at([s.camera])[0])
    off = int(np.array(g["pbox_offset"])[main])
    lo, hi = np.array(g["pbox_lo"])[:, off], np.array(g["pbox_hi"])[:, off]
    x = lo + 0.3 * (hi - lo)
    n = 1_000_000
    pdf = _pdf(mi, integ, g, main, x, _uniform_sphere(n, np.random.default_rng(4)))
    total, err = 4 * np.pi * pdf.mean(), 4 * np.pi * pdf.std() / np.sqrt(n)
    assert abs(total - 1) < max(5 * err, 0.01), (total, err)


def test_bad_target_and_margin_are_refused(mi):
    _, ex = ajar()
    with pytest.raises(ValueError, match="target"):
        opm.integrator(ex, target="volume")
    with pytest.raises(ValueError, match="margin"):
        opm.integrator(ex, target="passage", margin=-1)


def test_a_closed_emitting_box_holds_le_over_one_minus_albedo(mi):
    """Every wall emits 1 and reflects 0.5: the radiance is 2 everywhere, guided or not."""
    v, t = two_rooms()
    ex = core.extract(v, t, core.Settings(resolution=48))
    d = PortalData.from_extraction(ex)
    assert len(d.faces) > 0
    scene = mi.load_dict({
        "type": "scene", "walls": osc.mesh("walls", v, t, osc.diffuse((0.5, 0.5, 0.5)),
                                           {"type": "area", "radiance": {"type": "rgb", "value": [1.0] * 3}}),
        "sensor": {"type": "perspective", "fov": 80,
                   "to_world": mi.ScalarTransform4f().look_at(origin=[0.6, 1.0, 1.0], target=[2.1, 1.0, 1.0],
                                                              up=[0, 0, 1]),
                   "film": {"type": "hdrfilm", "width": 8, "height": 8, "rfilter": {"type": "box"}}}})
    guided = opm.integrator(ex, alpha=0.5, max_depth=-1, route=False)
    assert guided.prepare(scene)["alpha"].numpy().max() == 0.5
    img = np.array(mi.render(scene, integrator=guided, spp=256, seed=5))
    assert abs(img.mean() - 2.0) < 0.03, img.mean()
    assert np.abs(img.mean(axis=-1) - 2.0).max() < 0.25


def test_the_exported_files_render_the_same_image(mi, tmp_path):
    _, ex = ajar()
    core.io.export(ex, tmp_path)
    mem = np.array(mi.render(mi.load_dict(ajar_dict()), integrator=opm.integrator(ex), spp=8, seed=9))
    scene = mi.load_dict(ajar_dict(integrator={"type": "portalpath", "portals": str(tmp_path), "max_depth": 8}))
    assert "portalpath" in str(scene.integrator()).lower()
    files = np.array(mi.render(scene, spp=8, seed=9))
    assert mem.mean() > 0 and np.array_equal(mem, files)


def test_the_scene_bridge_lights_the_sample_with_a_point_or_a_square(mi):
    s, _ = ajar()
    imgs = {k: np.array(mi.render(mi.load_dict(osc.sample_dict(s, light=k, power=400.0, size=(8, 6))), spp=16))
            for k in ("point", "square")}
    assert all(v.shape == (6, 8, 3) and v.mean() > 0 for v in imgs.values())
    with pytest.raises(ValueError, match=r"alpha must be in \[0, 1\)"):
        opm.integrator(ajar()[1], alpha=1.0)
    with pytest.raises(ValueError, match="unknown light type"):
        osc.scene_dict([], s.camera, s.camera_target, [{"type": "spot"}])
