"""Exports of a run: PLY and JSON (the core's writers, :mod:`core.io`), glTF and USD (Blender's
exporters, applied to the portal objects of the OpenPortals collection). JSON also writes the
label grid as OpenVDB (``portals.vdb``, :mod:`core.io.vdb`) where Blender's Python has it."""

import contextlib
import importlib
import importlib.util
import os
import sys

import bpy

from .. import core
from ..core.io.vdb import write_labels_vdb
from . import objects

FORMATS = ("ply", "json", "gltf", "usd")


def _portal_objects():
    coll = bpy.data.collections.get(objects.PORTALS)
    return [] if coll is None else [o for o in coll.objects if o.get("openportals") == "portal"]


def _exporter_context():
    """Blender's exporters read the screen context (glTF: ``context.active_object``), which a
    command-line command (``blender -b scene.blend -c openportals ...``) runs without: there
    ``context.window`` is None. Lend them the file's first window when there is one."""
    wm = bpy.context.window_manager
    if bpy.context.window is None and wm is not None and len(wm.windows):
        return bpy.context.temp_override(window=wm.windows[0])
    return contextlib.nullcontext()


def _with_selection(scene, obs, fn):
    """Run ``fn`` with exactly ``obs`` selected in the scene's first view layer, then restore."""
    vl = bpy.context.view_layer if bpy.context.scene == scene else scene.view_layers[0]
    before = [o for o in scene.objects if o.select_get(view_layer=vl)]
    active = vl.objects.active
    try:
        for o in before:
            o.select_set(False, view_layer=vl)
        for o in obs:
            o.select_set(True, view_layer=vl)
        with _exporter_context():
            return fn()
    finally:
        for o in obs:
            o.select_set(False, view_layer=vl)
        for o in before:
            o.select_set(True, view_layer=vl)
        vl.objects.active = active


def export_gltf(scene, path):
    """The portal objects as glTF (``.gltf`` + ``.bin``, or ``.glb``): point attributes
    ``_PORTAL_ID``, ``_REGION_A``, ``_REGION_B`` (glTF custom attributes), Y up."""
    obs = _portal_objects()
    fmt = "GLB" if path.endswith(".glb") else "GLTF_SEPARATE"
    _with_selection(scene, obs, lambda: bpy.ops.export_scene.gltf(
        filepath=path, export_format=fmt, use_selection=True, export_attributes=True,
        export_materials="NONE", export_yup=True, export_apply=False))
    return path


def export_usd(scene, path):
    """The portal objects as USD (attributes become primvars)."""
    obs = _portal_objects()
    _with_selection(scene, obs, lambda: bpy.ops.wm.usd_export(
        filepath=path, selected_objects_only=True, export_materials=False))
    return path


def openvdb_module():
    """Blender's OpenVDB Python module (``openvdb``, ``pyopenvdb`` before Blender 4.1), or None.
    The bpy module keeps it in its bundled Python's site-packages, which is then added to
    ``sys.path``."""
    for name in ("openvdb", "pyopenvdb"):
        if importlib.util.find_spec(name) is not None:
            return importlib.import_module(name)
    ver = f"python{sys.version_info.major}.{sys.version_info.minor}"
    bundled = os.path.join(bpy.utils.resource_path("LOCAL"), "python", "lib", ver, "site-packages")
    if not os.path.isdir(bundled):
        return None
    if bundled not in sys.path:
        sys.path.append(bundled)
    return importlib.import_module("openvdb") if importlib.util.find_spec("openvdb") is not None else None


def export_all(scene, extraction, out_dir, formats=("ply", "json", "gltf"), stem="portals"):
    """Write the requested formats into ``out_dir``; returns {format: path}. ``json`` also writes
    ``stem.npz`` (:func:`core.io.export`, docs/rendering.md). glTF and USD need the run's objects
    to exist (made by :func:`objects.build`)."""
    bad = set(formats) - set(FORMATS)
    if bad:
        raise ValueError(f"Unknown export format(s): {', '.join(sorted(bad))}; choose from {', '.join(FORMATS)}")
    os.makedirs(out_dir, exist_ok=True)
    out = {}
    if "ply" in formats:
        out["ply"] = core.io.write_ply(os.path.join(out_dir, stem + ".ply"), extraction)
    if "json" in formats:  # the region graph, and beside it the grid and faces a renderer reads
        out.update(core.io.export(extraction, out_dir, stem))
        vdb = openvdb_module()
        if vdb is not None:  # and the label grid as a volume, where Blender has OpenVDB
            out["vdb"] = write_labels_vdb(extraction, os.path.join(out_dir, stem + ".vdb"), vdb)
    if "gltf" in formats and extraction.portals:
        out["gltf"] = export_gltf(scene, os.path.join(out_dir, stem + ".gltf"))
    if "usd" in formats and extraction.portals:
        out["usd"] = export_usd(scene, os.path.join(out_dir, stem + ".usda"))
    return out

