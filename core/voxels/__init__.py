"""Stage 1: world triangles to a leak-free voxel grid."""

from .grid import VoxelGrid
from .mesh import Mesh, clean_mesh
from .reachable import keep_reachable, leak_report
from .voxelize import voxelize

__all__ = ["Mesh", "VoxelGrid", "clean_mesh", "keep_reachable", "leak_report", "voxelize"]
