"""cara.access: the human-accessible volume of a cell and the ISO/TS 15066 body regions in it.

``accessible_volume(layout, spec) -> AccessVolume``; ``accessible_floor(scene, stature)`` (the
floor people can walk onto); ``fixed_objects_grid(layout, spec)``
voxelises the fixed objects conservatively. The model and its figures are described in
``docs/access-and-hazards.md`` and recorded in ``AccessVolume.assumptions``.
"""

from cara.access.anthropometry import (
    Anthropometry,
    Person,
    Population,
    load_anthropometry,
    population_from_statures,
)
from cara.access.floor import FloorAccess, accessible_floor
from cara.access.occupancy import fixed_objects_grid, voxelize_obstacle
from cara.access.scene import Obstacle, Scene, StandingArea, box_obstacle, scene_from_layout
from cara.access.volume import AccessVolume, accessible_volume

__all__ = [
    "AccessVolume",
    "accessible_volume",
    "fixed_objects_grid",
    "accessible_floor",
    "FloorAccess",
    "voxelize_obstacle",
    "Anthropometry",
    "Person",
    "Population",
    "load_anthropometry",
    "population_from_statures",
    "Obstacle",
    "Scene",
    "StandingArea",
    "box_obstacle",
    "scene_from_layout",
]
