"""The session's memory: the last extraction of each scene, for the ray bundle, the export and
the light portals, so they reuse it while the geometry and the settings are unchanged.

Never saved with the file, and forgotten when another file is loaded: after reopening a .blend
the next use extracts afresh.
"""

import bpy

from .. import core
from . import scene as scene_mod

_CACHE = {}


def prepare(context, scene=None, **overrides):
    """Main-thread part before a computation: ``(settings, vertices, triangles, info)``.

    ``overrides`` are keyword arguments of :class:`core.Settings` (the command line's); the
    settings are checked once, here, where they are made."""
    scene = scene or context.scene
    props = scene.openportals
    view_layer = scene_mod.view_layer_of(context, scene)
    v, t, info = scene_mod.gather(context, scene, view_layer, settings=props)
    settings = props.to_settings(bounds=scene_mod.bounds_of(props),
                                 seeds=scene_mod.seeds_of(scene, props, view_layer), **overrides)
    return settings, v, t, info


def key(settings, v, t) -> str:
    """What an extraction depends on, but the Merge level: a new level is a re-cut of the
    remembered extraction (:meth:`core.Extraction.with_merge`), not a new extraction."""
    return scene_mod.fingerprint(v, t, settings.replace(merge=0))


def remember(scene, key_, extraction):
    _CACHE[scene.name] = (key_, extraction)


def current(context, scene=None, prepared=None, **overrides):
    """The scene's extraction: the remembered one if the geometry and settings did not change,
    else a fresh one computed without touching the scene. Returns ``(extraction, v, t)``.
    ``prepared``: what :func:`prepare` gave for these overrides, not gathered again."""
    scene = scene or context.scene
    settings, v, t, _ = prepared or prepare(context, scene, **overrides)
    k = key(settings, v, t)
    cached = _CACHE.get(scene.name)
    if cached is not None and cached[0] == k:
        ex = cached[1]
        if ex.settings.merge != settings.merge:
            ex = ex.with_merge(settings.merge)
            remember(scene, k, ex)
        return ex, v, t
    ex = core.extract(v, t, settings)
    remember(scene, k, ex)
    return ex, v, t


def recut(scene, merge):
    """The scene's remembered extraction cut at level ``merge`` (and remembered so), or None
    when there is none: what the Merge slider shows."""
    cached = _CACHE.get(scene.name)
    if cached is None:
        return None
    ex = cached[1] if cached[1].settings.merge == merge else cached[1].with_merge(merge)
    remember(scene, cached[0], ex)
    return ex


def forget(*_args):
    """Drop every remembered extraction (also when another file is loaded)."""
    _CACHE.clear()


def ray_backend():
    """Embree where embreex imports, else Blender's BVH tree (a :class:`core.RayScene` backend)."""
    return "embree" if core.rays.embree_available() else scene_mod.BVHEngine


def ray_scene(vertices, triangles):
    """The scene's triangles ready for rays: Embree where embreex imports, else Blender's BVH."""
    return core.RayScene(vertices, triangles, backend=ray_backend())


def register():
    bpy.app.handlers.load_pre.append(forget)


def unregister():
    if forget in bpy.app.handlers.load_pre:
        bpy.app.handlers.load_pre.remove(forget)
    forget()
