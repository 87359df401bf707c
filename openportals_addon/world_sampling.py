"""The world-sampling settings that the light-portal measurements found best, set only on request.

*Make Light Portals* with **Tune World Sampling** sets them in its one undo step and reports each
change (``docs/light_portals.md``, "Where the cost goes, and what lowers it", has the figures):

- a plain-colour world: World > Settings > Sampling **None** (the portals alone sample it;
  1.45x at equal time in long renders, against 0.99 on Automatic);
- a Sky Texture: Sampling **Manual, map 256** (1.54x, against 1.44 on Automatic), and its sun-disc
  flag off where its type draws no disc (Preetham, Hosek-Wilkie): since Blender 5.0 Cycles
  aims most sky samples at that sun all the same (15-20 % less noise with the flag off);
- an image (an HDRI): nothing; no world setting measured made the portals help there.

Path guiding is turned off where it is on: on top of portals it made the renders worse
(0.77-0.89x at equal time). The world is the user's data, shared by every scene that uses it,
so nothing here runs unless asked.
"""

import bpy  # noqa: F401  (an add-on module: Blender's data through its arguments)

from .sun import DISC_SKIES

MAP = 256  # the Manual importance-map resolution measured for a Sky Texture


def _background_input(world):
    """The Color input of the Background node that feeds the world output, or None."""
    nt = world.node_tree
    if nt is None:
        return None
    for node in nt.nodes:
        if node.type == "BACKGROUND" and any(link.to_node.type == "OUTPUT_WORLD" for out in node.outputs
                                             for link in out.links):
            return node.inputs["Color"]
    return None


def world_kind(world) -> str:
    """"colour" (a constant Background), "sky" (a Sky Texture feeds it), "image", or "other"."""
    color = _background_input(world)
    if color is None or not color.is_linked:
        return "colour"
    node = color.links[0].from_node
    return {"TEX_SKY": "sky", "TEX_ENVIRONMENT": "image"}.get(node.type, "other")


def _set(changes, owner, name, value, label):
    if getattr(owner, name) != value:
        changes.append(f"{label} {getattr(owner, name)} -> {value}")
        setattr(owner, name, value)


def tune_world_sampling(scene) -> list:
    """Set the measured-best world sampling for light portals on ``scene``'s world (above); returns
    the changes made, as phrases for the report ([] when nothing needed changing)."""
    changes = []
    world = scene.world
    if world is not None:
        kind = world_kind(world)
        wc = world.cycles
        if kind == "colour":
            _set(changes, wc, "sampling_method", "NONE", "world sampling")
        elif kind == "sky":
            _set(changes, wc, "sampling_method", "MANUAL", "world sampling")
            _set(changes, wc, "sample_map_resolution", MAP, "map resolution")
            for node in world.node_tree.nodes:
                if node.type == "TEX_SKY" and node.sky_type not in DISC_SKIES:
                    _set(changes, node, "sun_disc", False, f"sun disc of '{node.name}' (no disc drawn)")
    if scene.cycles.use_guiding:
        _set(changes, scene.cycles, "use_guiding", False, "path guiding")
    return changes


def tuned_note(scene, changes) -> str:
    """'' or what :func:`tune_world_sampling` did, for the report."""
    world = scene.world
    if world is not None and not changes and world_kind(world) in ("image", "other"):
        return (f"; world '{world.name}' sampling left as it is (an image or other texture: no setting measured "
                "made the portals help there)")
    if not changes:
        return "; world sampling already as measured best for portals"
    where = f"world '{world.name}'" if world is not None else "scene"
    return f"; {where} tuned for portals: {', '.join(changes)}"

