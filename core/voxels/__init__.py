"""Stage 1: world triangles to a leak-free voxel grid; rays against the triangles."""

from .grid import VoxelGrid
from .mesh import Mesh, clean_mesh
from .raytrace import RayHits, RayScene, embree_available
from .reachable import keep_reachable, leak_report
from .voxelize import voxelize

__all__ = ["Mesh", "RayHits", "RayScene", "VoxelGrid", "clean_mesh", "embree_available", "keep_reachable",
           "leak_report", "voxelize"]
