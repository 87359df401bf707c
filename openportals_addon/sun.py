"""The world's sun, for Make Light Portals: found, reported, and on request made a Sun lamp.

Light portals make a sunlit interior noisier in Cycles (measured under a generated and a photographed
HDRI with a sun: 0.70-0.82 of the no-portal quality at equal time): the world's light samples are
split between the portals and the importance map that finds the sun. The fix artists use is a Sun
lamp aimed at the sun and the sun taken out of the world: with portals 1.22-1.45x under the generated
map, but only 0.83-1.01x under the photographed one (docs/light_portals.md).
A sun is a Sky Texture's sun disc (the sky types that draw one) or a small, very bright region of
an Environment Texture's image (:func:`core.lights.sun.find_sun`).
"""

from dataclasses import dataclass

import bpy
import numpy as np
from mathutils import Vector

from ..core.lights import sun as core_sun
from .scene import TAG

LAMP = "OpenPortals Sun"
DISC_SKIES = {"SINGLE_SCATTERING", "MULTIPLE_SCATTERING", "NISHITA"}


@dataclass
class WorldSun:
    """A sun in the scene's world: ``kind`` "sky" (a Sky Texture's disc) or "image"."""

    kind: str
    node: object
    found: object = None      # core Sun of the image (kind "image")
    strength: float = 1.0     # the Background's strength over the image


def _background_of(nt, node):
    """The Background node that ``node``'s Color output feeds directly, or None."""
    for link in node.outputs["Color"].links:
        if link.to_node.type == "BACKGROUND":
            return link.to_node
    return None


def image_pixels(image):
    """(h, w, 4) float32 pixels of ``image``, rows from the bottom."""
    w, h = image.size
    px = np.empty(w * h * 4, np.float32)
    image.pixels.foreach_get(px)
    return px.reshape(h, w, 4)


def world_sun(scene):
    """The sun of ``scene``'s world, a :class:`WorldSun`, or None."""
    world = scene.world
    if world is None or world.node_tree is None:
        return None
    nt = world.node_tree
    for node in nt.nodes:
        if node.type == "TEX_SKY" and node.sun_disc and node.sky_type in DISC_SKIES:
            return WorldSun("sky", node)
    for node in nt.nodes:
        if node.type != "TEX_ENVIRONMENT" or node.image is None or node.inputs["Vector"].is_linked:
            continue  # an image turned by a mapping is not read here
        bg = _background_of(nt, node)
        if bg is None or bg.inputs["Strength"].is_linked:
            continue
        found = core_sun.find_sun(image_pixels(node.image))
        if found is not None:
            return WorldSun("image", node, found, float(bg.inputs["Strength"].default_value))
    return None


def describe(sun) -> str:
    """The sun in words, for the report."""
    if sun.kind == "sky":
        return f"the Sky Texture '{sun.node.name}' draws a sun disc"
    f = sun.found
    return (f"the image '{sun.node.image.name}' has a sun ({np.degrees(2 * f.radius):.1f} degrees wide, "
            f"{100 * f.share:.0f} % of the world's light)")


def sun_note(sun) -> str:
    """'' or the warning of the report: a sun, which portals make noisier, and the fix offered."""
    if sun is None:
        return ""
    fix = ("redo with Sun as a Lamp (a Sun lamp aimed at it, the sun taken out of the world; measured 0.83-1.45x "
           "with portals), or remove the portals" if sun.kind == "image"
           else "a Sun lamp aimed at it with the disc turned off is the usual fix (not made for a Sky Texture)")
    return (f"; {describe(sun)}: light portals make a sunlit image noisier in Cycles (0.70-0.82 of the quality "
            f"without them at equal time, measured under two HDRIs with a sun); {fix}")


def sun_refusal(scene, sun) -> str:
    """Why no light portal is made under a sun in the world's image, and what to do."""
    return (f"The world of scene '{scene.name}': {describe(sun)}. Light portals make a sunlit image noisier in "
            "Cycles (0.70-0.82 of the quality without them at equal time, measured under a generated and a "
            "photographed HDRI): none made. Redo with Sun as a Lamp (on the command line --sun-lamp), which takes "
            "the sun into a Sun lamp aimed at it first (then 1.01-1.45x with the portals), or leave the portals out")


def sun_as_lamp(scene, sun):
    """Take the image's sun out of the world into a Sun lamp aimed at it; returns the report's words.

    The world's image is replaced by a packed copy with the sun painted out
    (:func:`core.lights.sun.without_sun`); the lamp ``LAMP`` gets the sun's irradiance (times the
    Background's strength) as strength and colour and its width as angle. The user's image stays.
    """
    if sun is None or sun.kind != "image":
        raise ValueError("Sun as a Lamp needs a sun found in the world's Environment Texture image")
    f, image = sun.found, sun.node.image
    h, w = f.mask.shape
    copy = bpy.data.images.new(f"{image.name} without sun", w, h, float_buffer=True, alpha=True)
    copy.pixels.foreach_set(core_sun.without_sun(image_pixels(image), f).ravel())
    copy.pack()
    copy[TAG] = "world_without_sun"
    light = bpy.data.lights.new(LAMP, "SUN")
    light[TAG] = "sun"
    top = float(f.irradiance.max())
    light.energy = top * sun.strength
    light.color = tuple(float(c) for c in f.irradiance / top)
    light.angle = float(2 * f.radius)
    ob = bpy.data.objects.new(LAMP, light)
    ob[TAG] = "sun"
    ob.rotation_euler = Vector(f.direction.tolist()).to_track_quat("Z", "Y").to_euler()  # +Z at the sun
    scene.collection.objects.link(ob)
    sun.node.image = copy
    return (f"; the world's sun is now the Sun lamp '{ob.name}' (strength {light.energy:.3g}, angle "
            f"{np.degrees(light.angle):.1f} degrees) and the world uses '{copy.name}'")
