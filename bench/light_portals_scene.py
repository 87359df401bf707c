"""Blender scenes for the light-portal benchmark and tests: a sample scene in bpy, a world, Cycles.

Needs the ``bpy`` module (``import bpy`` before this). Kept apart from ``bench/light_portals.py``
so the add-on tests can build the same scenes.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
import time
from types import SimpleNamespace

import bpy
import numpy as np

from tools import openportals

openportals.load()  # the extension as Blender loads it: its sample builder, its operators
from openportals.openportals_addon import sample_scene  # noqa: E402

SUN = np.array([0.3, -0.6, 0.74]) / np.linalg.norm([0.3, -0.6, 0.74])  # the Sky Texture's sun, over the south windows


def hdri_pixels(width=1024, height=512, sun=SUN, sun_radius_deg=2.0):
    """An HDRI-like daylight environment, equirectangular as Blender maps it, RGBA rows from the bottom:
    a sky from a bright horizon to a blue zenith, a dim ground, and a sun disc 2 degrees in radius of
    irradiance 10 (the sky gives the ground about 2.5), as a photographed daylight sky with its sun."""
    el = ((np.arange(height) + 0.5) / height - 0.5) * np.pi
    az = ((np.arange(width) + 0.5) / width - 0.5) * 2 * np.pi
    el, az = np.meshgrid(el, az, indexing="ij")
    d = np.stack([np.cos(el) * np.cos(az), -np.cos(el) * np.sin(az), np.sin(el)], -1)  # Cycles' mapping
    t = np.clip(np.sin(el), 0, 1)[..., None]
    img = (1 - t) * np.array([1.4, 1.4, 1.5]) + t * np.array([0.35, 0.55, 1.0])
    img = np.where(el[..., None] < 0, np.array([0.3, 0.27, 0.24]), img)
    r = np.radians(sun_radius_deg)
    img = np.where((d @ sun > np.cos(r))[..., None], 10.0 / (np.pi * r * r), img)
    return np.concatenate([img, np.ones(img.shape[:2] + (1,))], -1).astype(np.float32)


def studio_light(name: str) -> str:
    """The path of one of the photographed HDRIs Blender ships as world studio lights (1K, CC0,
    Poly Haven): ``city``, ``courtyard``, ``forest``, ``interior``, ``night``, ``studio``,
    ``sunrise``, ``sunset``."""
    path = os.path.join(bpy.utils.system_resource("DATAFILES", path="studiolights/world"), f"{name}.exr")
    if not os.path.isfile(path):
        raise FileNotFoundError(f"no studio light {name!r} in this Blender: looked for {path}")
    return path


def set_hdri_world(scene, path=None):
    """Give ``scene`` a world lit through an Environment Texture by the image file ``path`` (a
    photographed HDRI, as an artist loads one) or, without one, by :func:`hdri_pixels` (a float
    image made in memory)."""
    if path is not None:
        image = bpy.data.images.load(path)
    else:
        pixels = hdri_pixels()
        h, w = pixels.shape[:2]
        image = bpy.data.images.new("OpenPortals daylight HDRI", w, h, float_buffer=True)
        image.pixels.foreach_set(pixels.ravel())
        image.pack()
    world = bpy.data.worlds.new("World hdri")
    scene.world = world
    if world.node_tree is None:  # Blender < 5 makes worlds without nodes
        world.use_nodes = True
    nt = world.node_tree
    bg = next(n for n in nt.nodes if n.type == "BACKGROUND")
    env = nt.nodes.new("ShaderNodeTexEnvironment")
    env.image = image
    nt.links.new(env.outputs["Color"], bg.inputs["Color"])
    return world


def render_arguments(ap, *, reference=256, seeds=2, size=(48, 36)):
    """The equal-time benchmarks' shared arguments on ``ap``: samples per render, the reference's
    samples, seeds, and the frame size in pixels."""
    ap.add_argument("--samples", type=int, default=32)
    ap.add_argument("--reference", type=int, default=reference)
    ap.add_argument("--seeds", type=int, default=seeds)
    ap.add_argument("--size", type=int, nargs=2, default=size, help="pixels (default %(default)s)")
    return ap


def interior_sample(interior, camera, target):
    """A generated interior (``core.scenes.interiors``) as :func:`build` takes a sample: its parts
    but the glass, and a camera at ``camera`` looking at ``target``."""
    from core.scenes.parts import Part
    parts = tuple(Part(n, *interior.mesh([n])) for n in interior.parts if n != "glass")
    return SimpleNamespace(name=interior.name, parts=parts, camera=camera, camera_target=target, light=camera,
                           world="sky", params={}, narrowest_passage=0.0)


def build(sample, *, world="uniform", lamp=False, hdri=None):
    """An empty file holding ``sample``'s parts (a core SampleScene), its camera and a world
    (``"uniform"``, ``"sky"``, ``"black"`` as the add-on's sample builder makes them, or ``"hdri"``,
    :func:`set_hdri_world`, from the image file ``hdri`` if given): the add-on's sample builder,
    with the benchmark's wide lens and a 300 W lamp."""
    bpy.ops.wm.read_homefile(use_empty=True)  # keeps the add-on enabled (factory settings would not)
    scene = bpy.context.scene
    sample_scene.build(scene, sample, lamp=lamp, world="uniform" if world == "hdri" else world)
    if world == "hdri":
        set_hdri_world(scene, hdri)
    scene.camera.data.lens = 18
    for light in bpy.data.lights:
        light.energy = 300.0
    return scene


def configure(scene, samples, *, size=(96, 72), seed=0, threads=1, bounces=None):
    """Cycles on the CPU, fixed seed, no denoising, no adaptive sampling, a fixed thread count;
    6 bounces (Cycles' own diffuse limit, 4, kept), or ``bounces`` of every kind when given."""
    scene.render.engine = "CYCLES"
    c = scene.cycles
    c.device = "CPU"
    c.samples = samples
    c.seed = seed
    c.use_denoising = False
    c.use_adaptive_sampling = False
    c.max_bounces = 6 if bounces is None else bounces
    if bounces is not None:
        c.diffuse_bounces = bounces
    scene.render.resolution_x, scene.render.resolution_y = size
    scene.render.resolution_percentage = 100
    scene.render.threads_mode = "FIXED"
    scene.render.threads = threads
    scene.render.image_settings.file_format = "OPEN_EXR"
    scene.render.image_settings.color_depth = "32"
    scene.view_settings.view_transform = "Standard"


@contextlib.contextmanager
def one_core(threads):
    """With ``threads`` 1, every thread of this process pinned to one core while inside (Linux):
    an idle worker that spins beside a one-thread render would otherwise double the process's
    CPU time (it read 2.0x the wall time). Restored on leaving."""
    if threads != 1 or not hasattr(os, "sched_setaffinity") or not os.path.isdir("/proc/self/task"):
        yield
        return
    before = os.sched_getaffinity(0)
    tids = [int(t) for t in os.listdir("/proc/self/task")]

    def pin(mask):
        for tid in tids:
            with contextlib.suppress(OSError):  # a thread that ended meanwhile
                os.sched_setaffinity(tid, mask)
    pin({min(before)})
    try:
        yield
    finally:
        pin(before)


def render(scene, samples, **kw):
    """Render; returns (linear RGB float array (h, w, 3), wall seconds, CPU seconds of the call).

    The CPU seconds are those of this process (all its render threads): steadier than the wall
    clock on a machine shared with other jobs. A one-thread render runs with the process pinned
    to one core (:func:`one_core`).
    """
    configure(scene, samples, **kw)
    fd, path = tempfile.mkstemp(suffix=".exr")
    os.close(fd)
    scene.render.filepath = path
    with one_core(scene.render.threads):
        t, c = time.perf_counter(), time.process_time()
        bpy.ops.render.render(write_still=True)
        seconds, cpu = time.perf_counter() - t, time.process_time() - c
    img = bpy.data.images.load(path)
    w, h = img.size
    px = np.array(img.pixels[:], np.float32).reshape(h, w, 4)[::-1, :, :3]
    bpy.data.images.remove(img)
    os.remove(path)
    return px, seconds, cpu


def rmse(a, b):
    return float(np.sqrt(np.mean((np.asarray(a, float) - np.asarray(b, float)) ** 2)))


def scored(scene, samples: int, seeds: int, ref, size):
    """``(mean RMSE against ref, its spread, mean CPU seconds)`` of ``seeds`` renders of ``samples``
    samples each (seeds 0, 1, ...) at ``size``."""
    errs, cpus = [], []
    for seed in range(seeds):
        img, _, cpu = render(scene, samples, seed=seed, size=size)
        errs.append(rmse(img, ref))
        cpus.append(cpu)
    return float(np.mean(errs)), float(np.ptp(errs)), float(np.mean(cpus))


def print_ratios(world: str, rows: dict) -> None:
    """Table rows of ``rows`` ({variant: (portals, RMSE, spread, CPU s)}) with the ratios against
    ``"none"``: at equal samples, and at equal time, sqrt(MSE_none * CPU_none / (MSE_x * CPU_x))."""
    _, e0, _, c0 = rows["none"]
    for name, (n, e, spread, cpu) in rows.items():
        print(f"| {world} | {name} | {n} | {e:.4f} ({spread:.4f}) | {cpu:.2f} | {e0 / e:.2f} | "
              f"{np.sqrt(e0 ** 2 * c0 / (e ** 2 * cpu)):.2f} |", flush=True)


def print_relative(samples: int, seeds: int, rows: dict) -> None:
    """The table of ``rows`` ({variant: (RMSE, spread, CPU s, reference mean)}), errors relative to
    each variant's reference mean, with the ratios against ``"none"`` at equal samples and time."""
    e0, _, c0, m0 = rows["none"]
    print(f"| variant ({samples} samples, {seeds} seeds) | reference mean | RMSE (spread) | RMSE / mean | CPU s | "
          "equal samples vs none (relative) | equal time vs none (relative) |")
    print("|---|---|---|---|---|---|---|")
    for name, (e, spread, cpu, mean) in rows.items():
        r, r0 = e / mean, e0 / m0
        print(f"| {name} | {mean:.4f} | {e:.4f} ({spread:.4f}) | {r:.3f} | {cpu:.2f} | {r0 / r:.2f} | "
              f"{np.sqrt(r0 ** 2 * c0 / (r ** 2 * cpu)):.2f} |")
