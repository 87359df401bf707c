"""A sun in an environment image: a small, very bright region of an equirectangular map.

Cycles' light portals make a sunlit interior noisier: it splits the world's light samples between
the portals and the world's importance map, so the sun, which the map finds, gets fewer (measured
under a generated and a photographed HDRI with a sun: 0.70-0.82 of the no-portal quality at equal
time). The fix artists use is
a Sun lamp aimed at the sun and the sun taken out of the world; the portals then guide the sky.
:func:`find_sun` finds the sun, :func:`without_sun` paints it out.

The map is laid out as Blender's Environment Texture reads it with its default mapping
(equirectangular, rows from the bottom, the middle column looking along +X, the azimuth growing
towards -Y): pixel (i, j) of an (h, w) map looks along ``directions(h, w)[0][i, j]``.
"""

from __future__ import annotations

from dataclasses import dataclass

import cc3d
import numpy as np

LUMA = np.array([0.2126, 0.7152, 0.0722])
MAX_RADIUS = np.radians(5.0)   # a bright region wider than this is sky, not a sun
MIN_SHARE = 0.2                # ... and it must bring this share of the world's light
CONTRAST = 20.0                # its pixels this many times the map's median (and half its peak)


@dataclass(frozen=True)
class Sun:
    """A sun found in a map.

    Attributes
    ----------
    direction : (3,) unit vector towards the sun, world axes.
    radius : float, angular radius of a disc of the region's solid angle (radians).
    irradiance : (3,) RGB, the sun's light on a surface facing it (radiance times solid angle):
        a Sun lamp's strength and colour.
    share : float, the sun's share of the map's light (radiance times solid angle, luminance).
    mask : (h, w) bool, the sun's pixels.
    """

    direction: np.ndarray
    radius: float
    irradiance: np.ndarray
    share: float
    mask: np.ndarray

    @property
    def strength(self) -> float:
        """The Sun lamp's strength: the irradiance's luminance."""
        return float(self.irradiance @ LUMA)


def directions(h, w):
    """(h, w, 3) unit view directions of an equirectangular map's pixel centres, and (h, w) their solid angles."""
    el = ((np.arange(h) + 0.5) / h - 0.5) * np.pi
    az = ((np.arange(w) + 0.5) / w - 0.5) * 2 * np.pi
    el, az = np.meshgrid(el, az, indexing="ij")
    d = np.stack([np.cos(el) * np.cos(az), -np.cos(el) * np.sin(az), np.sin(el)], -1)
    return d, np.cos(el) * (np.pi / h) * (2 * np.pi / w)


def find_sun(pixels, *, max_radius=MAX_RADIUS, min_share=MIN_SHARE) -> Sun | None:
    """The sun of an environment map, or None.

    Parameters
    ----------
    pixels : (h, w, 3 or 4) float, linear radiance, rows from the bottom (as ``Image.pixels``).
    max_radius : the widest disc (radians) that counts as a sun.
    min_share : the least share of the map's light it must bring.

    Returns
    -------
    Sun or None: None where the brightest region is wide (an overcast sky, a bright horizon), dim
    next to the rest, or brings little of the light.
    """
    px = np.asarray(pixels, float)
    if px.ndim != 3 or px.shape[2] < 3 or min(px.shape[:2]) < 2:
        raise ValueError(f"an environment map must be (height, width, 3 or 4) pixels; got {px.shape}")
    rgb = np.nan_to_num(np.maximum(px[..., :3], 0.0), posinf=0.0)
    y = rgb @ LUMA
    peak = float(y.max())
    if peak <= 0:
        return None
    d, omega = directions(*y.shape)
    bright = y >= max(CONTRAST * float(np.median(y)), 0.5 * peak)
    lab = cc3d.connected_components(bright.astype(np.uint8), connectivity=8)
    mask = lab == lab.flat[int(np.argmax(y))]
    solid = float(omega[mask].sum())
    power = y * omega
    share = float(power[mask].sum() / power.sum())
    radius = float(np.sqrt(solid / np.pi))
    if radius > max_radius or share < min_share:
        return None
    towards = (d[mask] * power[mask][:, None]).sum(0)
    irradiance = (rgb[mask] * omega[mask][:, None]).sum(0)
    return Sun(towards / np.linalg.norm(towards), radius, irradiance, share, mask)


def without_sun(pixels, sun: Sun, ring=3):
    """``pixels`` with the sun's pixels set to the mean of those ``ring`` pixels around them."""
    px = np.array(pixels, dtype=np.float32, copy=True)
    grown = sun.mask.copy()
    for _ in range(ring):
        g = grown.copy()
        g[1:] |= grown[:-1]
        g[:-1] |= grown[1:]
        g[:, 1:] |= grown[:, :-1]
        g[:, :-1] |= grown[:, 1:]
        grown = g
    around = grown & ~sun.mask
    px[sun.mask, :3] = px[around, :3].mean(0)
    return px
