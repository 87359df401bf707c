"""Render the open .blend in Mitsuba 3 with ``portalpath`` (or ``path``): the command
``blender -b file.blend -c openportals render-mitsuba --out image.exr``.

The scene bridge takes what the analysis takes (:func:`scene.gather`: the visible meshes in
world space, see-through materials left out when Glass Is Open is on), each object two-sided
diffuse in its first material's base colour, the scene camera, its point and square or
rectangular area lights, and a plain world colour. Mitsuba is optional: it is not in the
extension's zip, and this module imports it only when asked to render.
"""

from __future__ import annotations

import math
import os
import time
from dataclasses import dataclass

import bpy
import numpy as np

from .. import core
from . import scene as scene_mod
from . import session

SKIPPED_LIGHTS = ("SUN", "SPOT")


def camera_view(scene) -> dict:
    """The scene camera as the bridge takes it: origin, target, up, fov and its axis."""
    cam = scene.camera
    if cam is None or cam.type != "CAMERA":
        raise ValueError(f"Scene '{scene.name}' has no camera to render from")
    data = cam.data
    if data.type != "PERSP":
        raise ValueError(f"Camera '{cam.name}' is {data.type.lower()}: render-mitsuba renders perspective cameras only")
    m = np.array(cam.matrix_world, np.float64)
    origin, forward, up = m[:3, 3], -m[:3, 2], m[:3, 1]
    w, h = render_size(scene)
    fit = data.sensor_fit
    axis = "x" if fit == "HORIZONTAL" or (fit == "AUTO" and w >= h) else "y"
    fov = data.angle_y if fit == "VERTICAL" else data.angle_x
    return {"camera": origin, "target": origin + forward, "up": up, "fov": math.degrees(fov), "fov_axis": axis}


def render_size(scene) -> tuple:
    r = scene.render
    pct = r.resolution_percentage / 100.0
    return max(1, int(r.resolution_x * pct)), max(1, int(r.resolution_y * pct))


def lights_of(scene, view_layer) -> tuple:
    """(the bridge's light dicts, the names of lights it leaves out)."""
    out, skipped = [], []
    for ob in scene.objects:
        if ob.type != "LIGHT" or not ob.visible_get(view_layer=view_layer) or ob.hide_render:
            continue
        data = ob.data
        m = np.array(ob.matrix_world, np.float64)
        colour = np.array(data.color[:3], np.float64)
        if data.type == "POINT":  # Blender's point lamp of power P: intensity P / (4 pi) per steradian
            out.append({"type": "point", "position": m[:3, 3], "intensity": colour * data.energy / (4 * math.pi)})
        elif data.type == "AREA" and data.shape in ("SQUARE", "RECTANGLE"):
            sx = data.size
            sy = data.size if data.shape == "SQUARE" else data.size_y
            local = np.array([[-sx / 2, -sy / 2, 0, 1], [sx / 2, -sy / 2, 0, 1], [sx / 2, sy / 2, 0, 1],
                              [-sx / 2, sy / 2, 0, 1]])
            corners = (local @ m.T)[:, :3]
            area = float(np.linalg.norm(np.cross(corners[1] - corners[0], corners[3] - corners[0])))
            if area <= 0:
                skipped.append(ob.name)
                continue
            # it emits along its local -Z: the corners turn clockwise seen from there, so reverse them
            out.append({"type": "quad", "corners": corners[::-1],
                        "radiance": colour * data.energy / (math.pi * area)})  # power P: radiance P / (pi A)
        else:
            skipped.append(ob.name)
    return out, skipped


def world_colour(scene):
    """The world's plain background radiance (colour x strength), or None when it is black or
    not a plain colour (an image or a sky is not bridged)."""
    w = scene.world
    if w is None:
        return None
    tree = w.node_tree if getattr(w, "node_tree", None) is not None else None
    bg = next((n for n in tree.nodes if n.type == "BACKGROUND"), None) if tree is not None else None
    if bg is None:
        return np.array(w.color[:3], np.float64)
    if bg.inputs["Color"].is_linked or bg.inputs["Strength"].is_linked:
        return None
    return np.array(bg.inputs["Color"].default_value[:3], np.float64) * float(bg.inputs["Strength"].default_value)


def parts_of(v, t, info) -> list:
    """(name, vertices, triangles, colour) per base colour: the gathered triangles split by the
    object they came from (``info["parts"]``), objects of one colour in one mesh."""
    by_colour, start = {}, 0
    for name, count, colour in info["parts"]:
        key = tuple(round(float(c), 6) for c in colour)
        by_colour.setdefault(key, ([], []))
        by_colour[key][0].append(name)
        by_colour[key][1].append(t[start:start + count])
        start += count
    out = []
    for colour, (names, tris) in by_colour.items():
        tri = np.concatenate(tris)
        used, inverse = np.unique(tri, return_inverse=True)
        out.append((names[0] if len(names) == 1 else f"{names[0]} and {len(names) - 1} more", v[used],
                    inverse.reshape(-1, 3), colour))
    return out


@dataclass(frozen=True)
class RenderOptions:
    """What :func:`render_mitsuba` renders: the integrator (``"portalpath"`` or ``"path"``), samples
    per pixel, the image size (None: the scene's), portalpath's alpha, the longest path, the seed,
    Dr.Jit's threads (None: every core), and a folder of exported portals to read (None: extract)."""

    integrator: str = "portalpath"
    spp: int = 64
    size: tuple | None = None
    alpha: float = 0.3
    max_depth: int = 8
    seed: int = 0
    threads: int | None = None
    portals: str | None = None


def render_mitsuba(context, scene, out, options=RenderOptions(), **overrides) -> dict:
    """Render ``scene`` to the image ``out`` (.exr linear, or .png); returns a report dict.

    ``overrides`` are the extraction's :class:`core.Settings` keywords. Raises ValueError with the
    reason when Mitsuba cannot run here or the scene cannot be bridged. The scene is not modified."""
    context = context or bpy.context
    o = options
    integrator, spp, size, alpha, max_depth, seed, threads, portals = (
        o.integrator, o.spp, o.size, o.alpha, o.max_depth, o.seed, o.threads, o.portals)
    from ..core.render import mitsuba as opm
    reason = opm.available()
    if reason:
        raise ValueError(f"render-mitsuba needs Mitsuba 3 in this Python: {reason}")
    from ..core.render import scene as osc
    from ..core.render.portals import PortalData
    settings, v, t, info = session.prepare(context, scene, **overrides)
    view = camera_view(scene)
    lights, skipped = lights_of(scene, scene_mod.view_layer_of(context, scene))
    background = world_colour(scene)
    if background is not None and background.max() > 0:
        lights.append({"type": "constant", "radiance": background})
    else:
        background = None
    if not lights:
        raise ValueError("Nothing lights the scene for Mitsuba: no point or square/rectangle area light, and the "
                         "world is not a plain colour")
    size = tuple(size) if size else render_size(scene)
    t0 = time.perf_counter()
    if integrator == "portalpath":
        data = PortalData.from_directory(portals) if portals else PortalData.from_extraction(
            core.extract(v, t, settings))
    t_extract = time.perf_counter() - t0
    mi = opm.register(threads=threads if threads else os.cpu_count())
    lens = osc.Lens(view["fov"], view["fov_axis"], tuple(float(x) for x in view["up"]))
    d = osc.scene_dict(parts_of(v, t, info), view["camera"], view["target"], lights, size=size, fov=lens, spp=spp)
    mscene = mi.load_dict(d)
    integ = (opm.integrator(data, alpha=alpha, max_depth=max_depth) if integrator == "portalpath"
             else mi.load_dict({"type": "path", "max_depth": int(max_depth)}))
    t1 = time.perf_counter()
    img = mi.render(mscene, integrator=integ, spp=int(spp), seed=int(seed))
    mi.util.write_bitmap(os.path.abspath(out), img, write_async=False)
    seconds = time.perf_counter() - t1
    report = {"image": out, "integrator": integrator, "spp": int(spp), "size": size, "render_s": seconds,
              "extract_s": t_extract, "lights": len(lights), "skipped_lights": skipped,
              "world": background is not None}
    if integrator == "portalpath":
        report["regions"], report["portals"] = int(data.region_count), int(len(data.portal_regions))
    return report
