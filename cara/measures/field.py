"""The laser-scanner protective field as a floor polygon (shapely), metres, cell frame."""

from __future__ import annotations

from shapely.geometry import Polygon
from shapely.geometry.base import BaseGeometry

__all__ = ["protective_field_polygon"]


def protective_field_polygon(
    footprint, depth_m: float, floor=None
) -> tuple[tuple[float, float], ...]:
    """The footprint (a shapely geometry or (n, 2) floor points, m) grown by ``depth_m`` (the
    ISO 13855 field depth S, m) and clipped to the cell ``floor`` polygon ((n, 2), m) if given.
    Returns the exterior ring as ((x, y), ...) in metres, cell frame (largest part if the clip
    splits it; rounded joins, so the field always contains the exact offset)."""
    geom = footprint if isinstance(footprint, BaseGeometry) else Polygon(footprint)
    if geom.is_empty or not geom.is_valid:
        raise ValueError("footprint polygon is empty or invalid")
    if not depth_m >= 0:
        raise ValueError(f"field depth must be >= 0 m; found {depth_m}")
    # quad_segs=32: the polygonal arc lies inside the true circle by < 0.5 % of S; add that margin.
    grown = geom.buffer(depth_m * 1.005, quad_segs=32)
    if floor is not None and len(floor) >= 3:
        grown = grown.intersection(Polygon(floor))
    if grown.is_empty:
        return ()
    if grown.geom_type != "Polygon":
        grown = max(grown.geoms, key=lambda g: g.area)
    return tuple((float(x), float(y)) for x, y in grown.exterior.coords)
