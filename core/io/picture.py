"""Pictures of a labeling without any imaging library: region colours and a PNG writer."""

from __future__ import annotations

import struct
import zlib

import numpy as np


def region_colours(n: int, seed: int = 7) -> np.ndarray:
    """(n + 1, 3) uint8 colours; row 0 (scene) is dark grey, the rest distinct and bright."""
    rng = np.random.default_rng(seed)
    hue = (np.arange(n) * 0.618033988749895 + rng.random()) % 1.0
    sat = 0.55 + 0.35 * rng.random(n)
    val = 0.80 + 0.20 * rng.random(n)
    i = np.floor(hue * 6).astype(int) % 6
    f = hue * 6 - np.floor(hue * 6)
    p, q, t = val * (1 - sat), val * (1 - f * sat), val * (1 - (1 - f) * sat)
    rgb = np.select([(i == k)[:, None] for k in range(6)],
                    [np.stack(c, 1) for c in ((val, t, p), (q, val, p), (p, val, t),
                                              (p, q, val), (t, p, val), (val, p, q))])
    out = np.zeros((n + 1, 3), np.uint8)
    out[0] = 40
    out[1:] = np.round(rgb * 255).astype(np.uint8)
    return out


def label_slice(labels: np.ndarray, axis: int, index: int, portals=(), scale: int = 4) -> np.ndarray:
    """An RGB picture (h, w, 3) of one slice of a labeling, portal faces drawn in white."""
    lab = np.take(labels, index, axis=axis)
    img = region_colours(int(labels.max()))[lab]
    img = np.repeat(np.repeat(img, scale, 0), scale, 1)
    keep = [a for a in range(3) if a != axis]
    for p in portals:
        f = p.faces
        on = f[:, axis] == index
        on &= f[:, 3] != axis  # faces across the slice plane are seen edge-on
        for row in f[on]:
            u, v, ax = int(row[keep[0]]), int(row[keep[1]]), int(row[3])
            if ax == keep[0]:  # the face between (u, v) and (u + 1, v): a vertical line
                img[(u + 1) * scale - 1:(u + 1) * scale + 1, v * scale:(v + 1) * scale] = 255
            else:
                img[u * scale:(u + 1) * scale, (v + 1) * scale - 1:(v + 1) * scale + 1] = 255
    return img


def write_png(path, rgb: np.ndarray) -> None:
    """Write an (h, w, 3) uint8 array as an 8-bit RGB PNG."""
    rgb = np.ascontiguousarray(rgb, dtype=np.uint8)
    h, w, _ = rgb.shape
    raw = b"".join(b"\x00" + rgb[y].tobytes() for y in range(h))

    def chunk(tag, data):
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)

    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b"")
    with open(path, "wb") as fh:
        fh.write(png)


def read_png(path) -> np.ndarray:
    """Read back an 8-bit RGB PNG written by :func:`write_png` (for tests)."""
    with open(path, "rb") as fh:
        data = fh.read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError(f"{path} is not a PNG file")
    return _decode(data)


def _decode(data):
    pos, idat, w, h = 8, b"", 0, 0
    while pos < len(data):
        (n,) = struct.unpack(">I", data[pos:pos + 4])
        tag, body = data[pos + 4:pos + 8], data[pos + 8:pos + 8 + n]
        if tag == b"IHDR":
            w, h = struct.unpack(">II", body[:8])
        elif tag == b"IDAT":
            idat += body
        pos += 12 + n
    raw = np.frombuffer(zlib.decompress(idat), np.uint8).reshape(h, 1 + 3 * w)
    return raw[:, 1:].reshape(h, w, 3)


def region_colours_linear(n: int, seed: int = 7) -> np.ndarray:
    """(n + 1, 4) float32 RGBA of :func:`region_colours` in linear light (what Blender's
    colour attributes and materials take); row 0 (scene / no region) mid grey."""
    rgb = region_colours(n, seed=seed).astype(np.float64) / 255.0
    rgb = np.where(rgb <= 0.04045, rgb / 12.92, ((rgb + 0.055) / 1.055) ** 2.4)  # sRGB -> linear
    out = np.concatenate([rgb, np.ones((n + 1, 1))], 1)
    out[0] = (0.5, 0.5, 0.5, 1.0)
    return out.astype(np.float32)
