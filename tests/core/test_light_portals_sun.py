"""A sun in an environment map (core/lights/sun.py): found where it is, with its light; none in a sky without one."""

import numpy as np
import pytest

from core.lights import sun as sn

SUN = np.array([0.3, -0.6, 0.74]) / np.linalg.norm([0.3, -0.6, 0.74])


def daylight(h=256, w=512, sun=SUN, radius_deg=2.0, irradiance=10.0):
    """A sky from a bright horizon to a blue zenith, a dim ground and, with ``sun``, a disc of
    ``irradiance`` (the benchmark's HDRI, smaller)."""
    d, _ = sn.directions(h, w)
    t = np.clip(d[..., 2], 0, 1)[..., None]
    img = (1 - t) * np.array([1.4, 1.4, 1.5]) + t * np.array([0.35, 0.55, 1.0])
    img = np.where(d[..., 2:] < 0, np.array([0.3, 0.27, 0.24]), img)
    if sun is not None:
        r = np.radians(radius_deg)
        img = np.where((d @ sun > np.cos(r))[..., None], irradiance / (np.pi * r * r), img)
    return np.concatenate([img, np.ones(img.shape[:2] + (1,))], -1)


def test_the_sun_of_a_daylight_map_is_found_with_its_light():
    found = sn.find_sun(daylight())
    assert found is not None
    assert np.degrees(np.arccos(found.direction @ SUN)) < 0.5
    assert found.strength == pytest.approx(10.0, rel=0.1)          # the disc's irradiance
    assert np.degrees(found.radius) == pytest.approx(2.0, rel=0.15)
    assert found.share > 0.5


@pytest.mark.parametrize("pixels", [daylight(sun=None), np.ones((64, 128, 3)), np.zeros((8, 16, 4))])
def test_no_sun_in_a_sky_without_one(pixels):
    assert sn.find_sun(pixels) is None


def test_a_wide_bright_patch_is_not_a_sun():
    assert sn.find_sun(daylight(radius_deg=12.0)) is None


def test_painting_out_the_sun_leaves_the_sky():
    px = daylight()
    found = sn.find_sun(px)
    out = sn.without_sun(px, found)
    assert sn.find_sun(out) is None
    assert out[..., :3].max() < 2.0 and np.array_equal(out[~found.mask], px[~found.mask].astype(np.float32))


def test_bad_maps_are_refused():
    with pytest.raises(ValueError, match="environment map"):
        sn.find_sun(np.ones((4, 4)))
