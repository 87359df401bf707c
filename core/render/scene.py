"""A Mitsuba scene from the world triangles the product analyses (the scene bridge).

:func:`scene_dict` takes parts (name, vertices, triangles, base colour), emitters and a camera;
:func:`sample_dict` makes them from a :class:`core.scenes.samples.SampleScene` (grey diffuse
walls, a small square area light at the sample's lamp, the sample's camera). Needs Mitsuba set
up (:func:`core.render.mitsuba.load`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .mitsuba import load

GREY = (0.6, 0.6, 0.6)


def mesh(name, vertices, triangles, bsdf=None, emitter=None):
    """A Mitsuba mesh of world triangles (flat shaded), with a BSDF and optionally an emitter."""
    mi = load()
    v = np.asarray(vertices, np.float32).reshape(-1, 3)
    t = np.asarray(triangles, np.uint32).reshape(-1, 3)
    props = mi.Properties()
    if bsdf is not None:
        props["bsdf"] = mi.load_dict(bsdf)
    if emitter is not None:
        props["emitter"] = mi.load_dict(emitter)
    m = mi.Mesh(name, len(v), len(t), props, has_vertex_normals=False, has_vertex_texcoords=False)
    params = mi.traverse(m)
    params["vertex_positions"] = mi.Float(v.ravel())
    params["faces"] = mi.UInt32(t.ravel())
    params.update()
    return m


def diffuse(colour=GREY) -> dict:
    """A two-sided diffuse BSDF of a linear RGB base colour."""
    return {"type": "twosided", "material": {"type": "diffuse",
                                             "reflectance": {"type": "rgb", "value": [float(c) for c in colour]}}}


def square_light(centre, size, radiance, down=True):
    """Vertices and triangles of a horizontal square light facing down (or up), and its emitter."""
    c = np.asarray(centre, np.float64)
    h = size / 2
    v = c + np.array([[-h, -h, 0], [h, -h, 0], [h, h, 0], [-h, h, 0]])
    t = np.array([[0, 2, 1], [0, 3, 2]]) if down else np.array([[0, 1, 2], [0, 2, 3]])
    return v, t, {"type": "area", "radiance": {"type": "rgb", "value": [float(radiance)] * 3}}


@dataclass(frozen=True)
class Lens:
    """A pinhole camera's field of view (degrees along ``axis``, "x" or "y") and up direction."""

    fov: float = 60.0
    axis: str = "x"
    up: tuple = (0.0, 0.0, 1.0)


def scene_dict(parts, camera, target, lights=(), size=(32, 32), fov=60.0, spp=16, integrator=None) -> dict:
    """A Mitsuba scene dict.

    parts : iterable of (name, vertices, triangles, colour) world triangles, two-sided diffuse.
    camera, target : world points of the pinhole camera.
    lights : iterable of dicts: ``{"type": "point", "position": p, "intensity": w}``,
        ``{"type": "square", "centre": p, "size": s, "radiance": r}`` (facing down; ``"down":
        False`` faces it up, an uplighter), ``{"type": "quad", "corners": (4, 3), "radiance": r}``
        (one-sided, emitting on the side the corners turn anticlockwise about), or
        ``{"type": "constant", "radiance": r}`` (a uniform world); r and w one number or RGB.
    size : (width, height) in pixels; fov : horizontal degrees with z up, or a :class:`Lens`;
    spp : the sampler's count.
    integrator : a Mitsuba integrator dict (default ``{"type": "path", "max_depth": 8}``).
    """
    mi = load()
    lens = fov if isinstance(fov, Lens) else Lens(float(fov))
    d = {"type": "scene", "integrator": integrator or {"type": "path", "max_depth": 8},
         "sensor": {"type": "perspective", "fov": float(lens.fov), "fov_axis": str(lens.axis),
                    "to_world": mi.ScalarTransform4f().look_at(origin=[float(x) for x in camera],
                                                               target=[float(x) for x in target],
                                                               up=[float(x) for x in lens.up]),
                    "sampler": {"type": "independent", "sample_count": int(spp)},
                    "film": {"type": "hdrfilm", "width": int(size[0]), "height": int(size[1]),
                             "rfilter": {"type": "box"}, "pixel_format": "rgb"}}}
    for i, (name, v, t, colour) in enumerate(parts):
        d[f"part_{i}"] = mesh(str(name), v, t, diffuse(colour))
    for i, light in enumerate(lights):
        if light["type"] == "point":
            d[f"light_{i}"] = {"type": "point", "position": [float(x) for x in light["position"]],
                               "intensity": {"type": "rgb", "value": _rgb(light["intensity"])}}
        elif light["type"] in ("square", "quad"):
            if light["type"] == "square":
                v, t, em = square_light(light["centre"], light["size"], light["radiance"], light.get("down", True))
            else:
                v, t = np.asarray(light["corners"], np.float64).reshape(4, 3), np.array([[0, 1, 2], [0, 2, 3]])
                em = {"type": "area", "radiance": {"type": "rgb", "value": _rgb(light["radiance"])}}
            d[f"light_{i}"] = mesh(f"light_{i}", v, t, {"type": "diffuse", "reflectance": {"type": "rgb",
                                                                                           "value": [0.0] * 3}}, em)
        elif light["type"] == "constant":
            d[f"light_{i}"] = {"type": "constant", "radiance": {"type": "rgb", "value": _rgb(light["radiance"])}}
        else:
            raise ValueError(f"unknown light type {light['type']!r}; use 'point', 'square', 'quad' or 'constant'")
    return d


def _rgb(value) -> list:
    """Three floats of a scalar or an RGB triple."""
    v = np.broadcast_to(np.asarray(value, np.float64).reshape(-1), (3,)) if np.size(value) in (1, 3) else None
    if v is None:
        raise ValueError(f"a colour is one number or three; got {value!r}")
    return [float(x) for x in v]


def sample_dict(sample, light="square", power=40.0, **kw) -> dict:
    """:func:`scene_dict` of a :class:`core.scenes.samples.SampleScene`: its parts grey, its lamp
    a 0.4 m square area light (``light="square"``) or a point light, its camera. ``power`` is
    the radiance of the square (the intensity of a point light is ``power``)."""
    parts = [(p.name, p.vertices, p.triangles, GREY) for p in sample.parts]
    if light == "square":
        lights = [{"type": "square", "centre": sample.light, "size": 0.4, "radiance": power}]
    else:
        lights = [{"type": "point", "position": sample.light, "intensity": power}]
    return scene_dict(parts, sample.camera, sample.camera_target, lights, **kw)
