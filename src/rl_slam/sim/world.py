"""World files: a rectangular room with walls, boxes and cylinders, loaded from YAML and validated.

Schema (every length in metres, angles in radians; the room's frame has its origin at the room's centre):

    name: Env-1                   # optional, defaults to the file's stem
    description: "..."            # optional, free text
    size: [5.5, 4.0]              # interior extent along x and y; the room spans [-x/2, x/2] x [-y/2, y/2]
    wall_thickness: 0.1           # optional (default 0.1), outer walls, built outside the interior
    height: 0.5                   # optional (default 0.5), height of every wall and obstacle
    walls:                        # optional interior walls, straight segments
      - {start: [x, y], end: [x, y], thickness: 0.1}   # thickness optional (default wall_thickness)
    boxes:                        # optional
      - {center: [x, y], size: [sx, sy], yaw: 0.0}     # yaw optional (default 0)
    cylinders:                    # optional
      - {center: [x, y], radius: 0.2}

Unknown fields are errors, so that a typo never silently drops an obstacle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import yaml

from rl_slam.package_paths import shipped_dir

WORLDS_DIR = shipped_dir("worlds")


class WorldError(ValueError):
    """A world file that cannot be loaded; the message names the file and the bad field."""


@dataclass(frozen=True)
class Box:
    center: Tuple[float, float]
    size: Tuple[float, float]
    yaw: float = 0.0


@dataclass(frozen=True)
class Cylinder:
    center: Tuple[float, float]
    radius: float


@dataclass(frozen=True)
class World:
    name: str
    size: Tuple[float, float]
    wall_thickness: float = 0.1
    height: float = 0.5
    boxes: Tuple[Box, ...] = ()
    cylinders: Tuple[Cylinder, ...] = ()
    description: str = ""
    source: Optional[Path] = field(default=None, compare=False)

    @property
    def half_extent(self) -> Tuple[float, float]:
        return self.size[0] / 2.0, self.size[1] / 2.0

    def outer_walls(self) -> Tuple[Box, ...]:
        """The four outer walls as boxes lying just outside the interior."""
        hx, hy = self.half_extent
        t = self.wall_thickness
        return (
            Box((0.0, hy + t / 2), (self.size[0] + 2 * t, t)),
            Box((0.0, -hy - t / 2), (self.size[0] + 2 * t, t)),
            Box((hx + t / 2, 0.0), (t, self.size[1])),
            Box((-hx - t / 2, 0.0), (t, self.size[1])),
        )

    def all_boxes(self) -> Tuple[Box, ...]:
        """Interior walls (stored as boxes), boxes and the outer walls."""
        return self.boxes + self.outer_walls()

    def contains(self, xy: Sequence[float]) -> bool:
        """True if the point lies inside the room's interior."""
        hx, hy = self.half_extent
        return abs(xy[0]) < hx and abs(xy[1]) < hy

    def point_problem(self, what: str, xy: Sequence[float]) -> Optional[str]:
        """Why xy is no place in this room (not finite, outside the room, inside an obstacle), or None; `what` names
        the point in the message."""
        if not all(math.isfinite(v) for v in xy):
            return f"{what} must be finite, got ({xy[0]}, {xy[1]})"
        if not self.contains(xy):
            hx, hy = self.half_extent
            return (f"{what} ({xy[0]:.3f}, {xy[1]:.3f}) lies outside the room [{-hx:g}, {hx:g}] x [{-hy:g}, {hy:g}] "
                    f"of '{self.name}'")
        if float(self.signed_distance(xy)[0]) < 0.0:
            return f"{what} ({xy[0]:.3f}, {xy[1]:.3f}) lies inside an obstacle of '{self.name}'"
        return None

    def signed_distance(self, points: np.ndarray) -> np.ndarray:
        """Distance (m) from each point of an (N, 2) array to the nearest obstacle or wall; negative inside one."""
        points = np.atleast_2d(np.asarray(points, dtype=float))
        distance = np.full(len(points), np.inf)
        for box in self.all_boxes():
            c, s = math.cos(box.yaw), math.sin(box.yaw)
            rel = points - np.asarray(box.center)
            local = np.abs(np.stack([c * rel[:, 0] + s * rel[:, 1], -s * rel[:, 0] + c * rel[:, 1]], axis=1))
            q = local - np.asarray(box.size) / 2.0
            outside = np.linalg.norm(np.maximum(q, 0.0), axis=1)
            inside = np.minimum(np.max(q, axis=1), 0.0)
            distance = np.minimum(distance, outside + inside)
        for cylinder in self.cylinders:
            d = np.linalg.norm(points - np.asarray(cylinder.center), axis=1) - cylinder.radius
            distance = np.minimum(distance, d)
        return distance

    def grid_centers(self, resolution: float) -> Tuple[np.ndarray, np.ndarray]:
        """Cell centres (x along columns, y along rows) of a grid covering the interior."""
        hx, hy = self.half_extent
        cols = int(round(self.size[0] / resolution))
        rows = int(round(self.size[1] / resolution))
        xs = -hx + (np.arange(cols) + 0.5) * resolution
        ys = -hy + (np.arange(rows) + 0.5) * resolution
        return xs, ys

    def occupancy_grid(self, resolution: float, inflation: float = 0.0) -> np.ndarray:
        """Boolean (rows, cols) grid, row 0 at y = -size_y/2: True where a cell centre lies within `inflation` of an
        obstacle (or inside one)."""
        xs, ys = self.grid_centers(resolution)
        gx, gy = np.meshgrid(xs, ys)
        sdf = self.signed_distance(np.stack([gx.ravel(), gy.ravel()], axis=1))
        return (sdf <= inflation).reshape(gx.shape)


WorldSource = Union[str, Path]


def resolve_world_path(world: WorldSource) -> Path:
    """A shipped world's name (``Env-1``) or a path to a YAML file."""
    path = Path(world).expanduser()
    if path.suffix in (".yaml", ".yml"):
        if not path.is_file():
            raise WorldError(f"world file '{path}' does not exist")
        return path
    shipped = WORLDS_DIR / f"{world}.yaml"
    if shipped.is_file():
        return shipped
    known = ", ".join(sorted(p.stem for p in WORLDS_DIR.glob("*.yaml")))
    raise WorldError(f"unknown world '{world}': give a .yaml path or one of: {known}")


def load_world(world: WorldSource) -> World:
    """Loads and validates a world file; raises WorldError naming the file and field on any problem."""
    path = resolve_world_path(world)
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise WorldError(f"{path.name}: not valid YAML: {exc}") from None
    return parse_world(data, path.stem, source=path)


def parse_world(data: Any, default_name: str, source: Optional[Path] = None) -> World:
    where = source.name if source is not None else default_name
    parser = _Parser(where)
    root = parser.mapping(data, "", {"name", "description", "size", "wall_thickness", "height", "walls", "boxes",
                                     "cylinders"}, required={"size"})
    size = parser.vector(root["size"], "size", positive=True)
    wall_thickness = parser.number(root.get("wall_thickness", 0.1), "wall_thickness", positive=True)
    world_bounds = (size[0] / 2.0, size[1] / 2.0)
    boxes: List[Box] = []
    for i, item in enumerate(parser.sequence(root.get("walls", []), "walls")):
        key = f"walls[{i}]"
        wall = parser.mapping(item, key, {"start", "end", "thickness"}, required={"start", "end"})
        start = parser.vector(wall["start"], key + ".start")
        end = parser.vector(wall["end"], key + ".end")
        thickness = parser.number(wall.get("thickness", wall_thickness), key + ".thickness", positive=True)
        length = math.hypot(end[0] - start[0], end[1] - start[1])
        if length <= 0.0:
            raise WorldError(f"{where}: {key}: start and end are the same point")
        parser.inside(start, key + ".start", world_bounds)
        parser.inside(end, key + ".end", world_bounds)
        center = ((start[0] + end[0]) / 2.0, (start[1] + end[1]) / 2.0)
        yaw = math.atan2(end[1] - start[1], end[0] - start[0])
        boxes.append(Box(center, (length, thickness), yaw))
    for i, item in enumerate(parser.sequence(root.get("boxes", []), "boxes")):
        key = f"boxes[{i}]"
        box = parser.mapping(item, key, {"center", "size", "yaw"}, required={"center", "size"})
        center = parser.vector(box["center"], key + ".center")
        parser.inside(center, key + ".center", world_bounds)
        boxes.append(Box(center, parser.vector(box["size"], key + ".size", positive=True),
                         parser.number(box.get("yaw", 0.0), key + ".yaw")))
    cylinders: List[Cylinder] = []
    for i, item in enumerate(parser.sequence(root.get("cylinders", []), "cylinders")):
        key = f"cylinders[{i}]"
        cylinder = parser.mapping(item, key, {"center", "radius"}, required={"center", "radius"})
        center = parser.vector(cylinder["center"], key + ".center")
        parser.inside(center, key + ".center", world_bounds)
        cylinders.append(Cylinder(center, parser.number(cylinder["radius"], key + ".radius", positive=True)))
    name = root.get("name", default_name)
    if not isinstance(name, str) or not name:
        raise WorldError(f"{where}: name: expected a non-empty string, got {name!r}")
    description = root.get("description", "")
    if not isinstance(description, str):
        raise WorldError(f"{where}: description: expected a string, got {description!r}")
    return World(name=name, size=size, wall_thickness=wall_thickness,
                 height=parser.number(root.get("height", 0.5), "height", positive=True),
                 boxes=tuple(boxes), cylinders=tuple(cylinders), description=description, source=source)


class _Parser:
    """Type checks that raise WorldError with the file and field path."""

    def __init__(self, where: str) -> None:
        self.where = where

    def fail(self, key: str, message: str) -> WorldError:
        return WorldError(f"{self.where}: {key + ': ' if key else ''}{message}")

    def mapping(self, value: Any, key: str, allowed: set, required: set) -> Dict[str, Any]:
        if not isinstance(value, dict):
            raise self.fail(key, f"expected a mapping, got {type(value).__name__}")
        unknown = sorted(set(value) - allowed)
        if unknown:
            raise self.fail(key, f"unknown field '{unknown[0]}' (allowed: {', '.join(sorted(allowed))})")
        missing = sorted(required - set(value))
        if missing:
            raise self.fail(key, f"missing required field '{missing[0]}'")
        return value

    def sequence(self, value: Any, key: str) -> List[Any]:
        if value is None:
            return []
        if not isinstance(value, list):
            raise self.fail(key, f"expected a list, got {type(value).__name__}")
        return value

    def number(self, value: Any, key: str, positive: bool = False) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise self.fail(key, f"expected a finite number, got {value!r}")
        if positive and value <= 0:
            raise self.fail(key, f"expected a positive number, got {value!r}")
        return float(value)

    def vector(self, value: Any, key: str, positive: bool = False) -> Tuple[float, float]:
        if not isinstance(value, (list, tuple)) or len(value) != 2:
            raise self.fail(key, f"expected a list of 2 numbers, got {value!r}")
        return (self.number(value[0], key, positive), self.number(value[1], key, positive))

    def inside(self, xy: Tuple[float, float], key: str, bounds: Tuple[float, float]) -> None:
        if abs(xy[0]) > bounds[0] or abs(xy[1]) > bounds[1]:
            raise self.fail(key, f"({xy[0]:g}, {xy[1]:g}) lies outside the room "
                                 f"[{-bounds[0]:g}, {bounds[0]:g}] x [{-bounds[1]:g}, {bounds[1]:g}]")
