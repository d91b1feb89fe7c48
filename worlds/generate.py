"""A seeded generator of procedural indoor worlds for the stress campaign.

    python -m worlds.generate --seed 0 --count 10 --out /tmp/worlds   # indoor_0.xml ... indoor_9.xml
    python -m services.sim --world /tmp/worlds/indoor_3.xml ...

An apartment (outer walls), split by interior walls into rooms, sometimes along a corridor;
a doorway in every interior wall that separates two rooms (each room of a corridor opens onto
it), so every room is reachable; clutter of boxes, cylinders and tables (four legs under a
top above the robot, so only the legs can be hit, as in the house). Everything comes from one
numpy Generator seeded with the seed, so the same seed and parameters give byte-identical MJCF.

What is checked before a world is written, on an occupancy grid of the floor: every free cell
(obstacles grown by the robot's half-width) is reachable from every other one, so no room and
no pocket is cut off for a 0.2 m wide robot; clutter stays out of a clear zone through each
doorway; the spawn is at least `spawn_clearance` from every obstacle whatever the yaw. When a
clutter draw fails the check it is drawn again, with less clutter each time (the last try has
none, and walls alone always pass).

Geom names say what each obstacle is, so collision events name it: wall_north/south/east/west
(outer), wall_<i>_<piece> (interior wall i, pieces between doorways), door_frame_<k>_a/_b (the
jambs of doorway k; the doorway's width is the gap between them), box_<k>, cylinder_<k>,
table_<k>_top, table_<k>_leg_<j>.
"""
from __future__ import annotations

import argparse
import dataclasses
import math
import sys
from collections import deque
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np


def _param(default, help: str):
    return field(default=default, metadata={"help": help})


@dataclass(frozen=True)
class IndoorParams:
    """What a generated world may contain; (lo, hi) pairs are drawn uniformly per world."""

    width: tuple[float, float] = _param((4.0, 7.0), "outside size along x, m")
    depth: tuple[float, float] = _param((3.0, 6.0), "outside size along y, m")
    wall_thickness: float = _param(0.10, "every wall, m")
    wall_height: float = _param(0.50, "m; the LiDAR plane is at 0.171 m")
    rooms: tuple[int, int] = _param((2, 5), "rooms, a corridor not counted (fewer when the "
                                            "apartment cannot hold that many of min_room_side)")
    min_room_side: float = _param(1.2, "m between wall centre lines, any room")
    corridor_probability: float = _param(0.4, "chance that the rooms open onto a corridor along "
                                              "the long side instead of onto each other")
    corridor_width: tuple[float, float] = _param((0.9, 1.2), "clear width of a corridor, m")
    door_width: tuple[float, float] = _param((0.5, 0.8), "clear opening between the frames, m")
    door_frame: float = _param(0.04, "jamb width along the wall, m; jambs stand 0.02 m proud of "
                                     "each face")
    door_margin: float = _param(0.2, "m of wall kept between a jamb and a wall that meets or "
                                     "ends this one")
    door_clear_depth: float = _param(0.6, "clutter-free zone either side of a doorway, m")
    clutter_density: tuple[float, float] = _param((0.3, 0.7), "clutter items per m^2 of floor")
    clutter_mix: tuple[float, float, float] = _param((0.45, 0.35, 0.2), "chances of a box, "
                                                                        "a cylinder, a table")
    clutter_gap: float = _param(0.05, "least gap between two clutter items, m")
    box_side: tuple[float, float] = _param((0.15, 0.6), "each side of a box's footprint, m")
    box_height: tuple[float, float] = _param((0.25, 0.9), "m; above the LiDAR plane")
    cylinder_radius: tuple[float, float] = _param((0.05, 0.25), "m")
    cylinder_height: tuple[float, float] = _param((0.3, 1.0), "m")
    table_size: tuple[float, float] = _param((1.0, 0.6), "top length and width, m")
    table_height: float = _param(0.72, "underside of the top, m; the hull is 0.19 m tall")
    table_leg_radius: float = _param(0.02, "m; leg centres 0.05 m in from the top's corners")
    robot_half_width: float = _param(0.10, "obstacles grow by this in the reachability check, m")
    robot_height: float = _param(0.19, "geoms wholly above it cannot be hit, m")
    robot_reach: float = _param(0.125, "farthest hull point from the axle centre, m (the "
                                       "Burger's rear box corners)")
    spawn_clearance: float = _param(0.30, "least gap from the hull to any obstacle at the spawn, m")
    grid_resolution: float = _param(0.05, "cell side of the reachability grid, m")
    clutter_tries: int = _param(12, "clutter draws, each sparser than the last (the last has "
                                         "none) until one passes the checks")

    def __post_init__(self):
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            numbers = value if isinstance(value, tuple) else (value,)
            if not all(isinstance(v, (int, float)) and math.isfinite(v) and v >= 0 for v in numbers):
                raise ValueError(f"IndoorParams.{f.name} must be non-negative numbers, got {value!r}")
            if f.name in _RANGES and not (len(value) == 2 and value[0] <= value[1]):
                raise ValueError(f"IndoorParams.{f.name} must be (lo, hi) with lo <= hi, got {value!r}")
        # A doorway of the least width must fit in the shortest wall a room can have.
        shortest = self.wall_thickness + 2 * (self.door_margin + self.door_frame) + self.door_width[0]
        if self.min_room_side < shortest:
            raise ValueError(f"IndoorParams.min_room_side {self.min_room_side} m cannot hold a "
                             f"{self.door_width[0]} m doorway with its jambs and margins "
                             f"(needs {shortest:.3f} m)")
        if self.door_width[0] <= 2 * self.robot_half_width:
            raise ValueError(f"IndoorParams.door_width {self.door_width} must be wider than the "
                             f"robot ({2 * self.robot_half_width} m)")
        if min(self.width[0], self.depth[0]) < self.min_room_side + self.wall_thickness:
            raise ValueError(f"IndoorParams.width and depth must be at least min_room_side + "
                             f"wall_thickness = {self.min_room_side + self.wall_thickness:.2f} m")
        if self.rooms[0] < 1 or self.clutter_tries < 1 or sum(self.clutter_mix) <= 0:
            raise ValueError("IndoorParams: rooms and clutter_tries must be at least 1 and "
                             "clutter_mix must have a positive chance")


_RANGES = ("width", "depth", "rooms", "corridor_width", "door_width", "clutter_density",
           "box_side", "box_height", "cylinder_radius", "cylinder_height")


# Jambs stand this far proud of each wall face.
_FRAME_PROUD = 0.02
# Leg centres sit this far in from the table top's corners.
_LEG_INSET = 0.05
_TABLE_TOP_THICKNESS = 0.03
# Placements tried per clutter item before it is left out.
_PLACE_TRIES = 30
# A cylinder's footprint in the placement test: a polygon around the circle.
_CIRCLE_SIDES = 12
# Clutter kinds, in the order of IndoorParams.clutter_mix.
_KINDS = ("box", "cylinder", "table")


@dataclass
class _Wall:
    along_x: bool          # runs along x at y = coord, else along y at x = coord
    coord: float
    lo: float              # extent along the wall (centre lines of the walls it meets)
    hi: float
    doors: list = field(default_factory=list)   # (start, end) of each clear opening


@dataclass(frozen=True)
class _Geom:
    name: str
    cls: str
    kind: str              # "box" or "cylinder"
    x: float
    y: float
    z: float               # centre height
    size: tuple            # MJCF half-sizes: box (hx, hy, hz), cylinder (r, half height)
    yaw: float = 0.0

    @property
    def bottom(self) -> float:
        return self.z - self.size[-1]


# A rectangle between wall centre lines: (x0, y0, x1, y1).
Rect = tuple[float, float, float, float]


def _mm(value: float) -> float:
    return round(float(value), 3) + 0.0


def _uniform(rng: np.random.Generator, bounds) -> float:
    return _mm(rng.uniform(bounds[0], bounds[1]))


# -- layout: outer walls, rooms, interior walls with doorways ------------------------------

def _door_on(rng, p: IndoorParams, wall: _Wall, lo: float, hi: float) -> None:
    """A doorway in `wall` between lo and hi (the centre lines of the walls bounding it)."""
    keep = p.wall_thickness / 2 + p.door_margin + p.door_frame
    first, last = lo + keep, hi - keep
    width = _uniform(rng, (p.door_width[0], min(p.door_width[1], last - first)))
    start = _uniform(rng, (first, last - width))
    wall.doors.append((start, _mm(start + width)))


def _no_split_zones(p: IndoorParams, walls: list[_Wall], along_x: bool, at: float,
                    lo: float, hi: float) -> list[tuple[float, float]]:
    """Where a new wall must not meet the wall at `at` (doorways in it, with their margins)."""
    keep = p.wall_thickness / 2 + p.door_margin + p.door_frame
    zones = []
    for wall in walls:
        if wall.along_x == along_x and wall.coord == at and wall.lo < hi and wall.hi > lo:
            zones += [(start - keep, end + keep) for start, end in wall.doors]
    return zones


def _allowed(lo: float, hi: float, forbidden: list[tuple[float, float]]) -> list[tuple[float, float]]:
    intervals = [(lo, hi)] if hi > lo else []
    for f_lo, f_hi in forbidden:
        intervals = [piece for a, b in intervals
                     for piece in ((a, min(b, f_lo)), (max(a, f_hi), b)) if piece[1] > piece[0]]
    return intervals


def _split_options(p: IndoorParams, room: Rect, walls: list[_Wall]):
    """(wall along x?, allowed coordinates) for each way `room` can be split in two."""
    x0, y0, x1, y1 = room
    side = p.min_room_side
    options = []
    # A wall along x at y = c meets the room's two side walls (along y at x0 and x1).
    forbidden = _no_split_zones(p, walls, False, x0, y0, y1) + _no_split_zones(p, walls, False, x1, y0, y1)
    options.append((True, _allowed(y0 + side, y1 - side, forbidden)))
    forbidden = _no_split_zones(p, walls, True, y0, x0, x1) + _no_split_zones(p, walls, True, y1, x0, x1)
    options.append((False, _allowed(x0 + side, x1 - side, forbidden)))
    return [(along_x, allowed) for along_x, allowed in options if allowed]


def _pick_interval_point(rng, intervals) -> float:
    lengths = np.array([b - a for a, b in intervals])
    k = int(rng.choice(len(intervals), p=lengths / lengths.sum()))
    return _uniform(rng, intervals[k])


def _split_layout(rng, p: IndoorParams, outer: Rect, walls: list[_Wall], count: int) -> list[Rect]:
    """Binary space partition: split a room in two by a wall with a doorway until `count`."""
    rooms = [outer]
    while len(rooms) < count:
        choices = []
        for i, room in enumerate(rooms):
            x0, y0, x1, y1 = room
            for along_x, allowed in _split_options(p, room, walls):
                # Splitting across the long side keeps rooms from turning into strips.
                across_long = (y1 - y0 > x1 - x0) == along_x
                choices.append((i, along_x, allowed, (x1 - x0) * (y1 - y0) * (3.0 if across_long else 1.0)))
        if not choices:
            break
        weights = np.array([c[3] for c in choices])
        i, along_x, allowed, _ = choices[int(rng.choice(len(choices), p=weights / weights.sum()))]
        x0, y0, x1, y1 = rooms.pop(i)
        c = _pick_interval_point(rng, allowed)
        if along_x:
            wall = _Wall(True, c, x0, x1)
            rooms += [(x0, y0, x1, c), (x0, c, x1, y1)]
        else:
            wall = _Wall(False, c, y0, y1)
            rooms += [(x0, y0, c, y1), (c, y0, x1, y1)]
        _door_on(rng, p, wall, wall.lo, wall.hi)
        walls.append(wall)
    return rooms


def _corridor_layout(rng, p: IndoorParams, outer: Rect, walls: list[_Wall],
                     count: int) -> tuple[list[Rect], Rect] | None:
    """Rooms in one or two bands along a corridor on the long axis, each with a door onto it;
    None when the apartment is too narrow for a corridor and a band of rooms."""
    x0, y0, x1, y1 = outer
    along_x = x1 - x0 >= y1 - y0
    (a0, a1), (c0, c1) = ((x0, x1), (y0, y1)) if along_x else ((y0, y1), (x0, x1))
    width = _uniform(rng, p.corridor_width) + p.wall_thickness
    side = p.min_room_side
    spare = (c1 - c0) - width
    if spare < side:
        return None
    if spare >= 2 * side and count >= 2 and rng.random() < 0.5:
        low = _uniform(rng, (c0 + side, c1 - side - width))
        high = _mm(low + width)
        bands, corridor = [(c0, low), (high, c1)], (low, high)
    elif rng.random() < 0.5:
        low = _mm(c1 - width)
        bands, corridor = [(c0, low)], (low, c1)
    else:
        high = _mm(c0 + width)
        bands, corridor = [(high, c1)], (c0, high)
    capacity = int((a1 - a0) // side)    # rooms one band can hold
    count = min(count, capacity * len(bands))
    if len(bands) == 2:
        first = int(rng.integers(max(1, count - capacity), min(capacity, count - 1) + 1))
        per_band = [first, count - first]
    else:
        per_band = [count]

    def rect(along: tuple[float, float], across: tuple[float, float]) -> Rect:
        return (along[0], across[0], along[1], across[1]) if along_x else (across[0], along[0], across[1], along[1])

    rooms = []
    for (b0, b1), k in zip(bands, per_band):
        on_corridor = b1 if b1 == corridor[0] else b0
        corridor_wall = _Wall(along_x, on_corridor, a0, a1)
        spare_length = (a1 - a0) - k * side
        offsets = np.sort(rng.uniform(0.0, spare_length, k - 1))
        cuts = [a0] + [_mm(a0 + side * (i + 1) + offsets[i]) for i in range(k - 1)] + [a1]
        for lo, hi in zip(cuts[:-1], cuts[1:]):
            rooms.append(rect((lo, hi), (b0, b1)))
            _door_on(rng, p, corridor_wall, lo, hi)
        walls.append(corridor_wall)
        walls += [_Wall(not along_x, cut, b0, b1) for cut in cuts[1:-1]]
    return rooms, rect((a0, a1), corridor)


def _layout(rng, p: IndoorParams):
    """(outer half sizes, rooms, corridor or None, walls)."""
    half_w, half_d = _uniform(rng, p.width) / 2, _uniform(rng, p.depth) / 2
    t = p.wall_thickness
    x, y = _mm(half_w - t / 2), _mm(half_d - t / 2)
    outer = (-x, -y, x, y)
    walls = [_Wall(True, y, -x - t / 2, x + t / 2), _Wall(True, -y, -x - t / 2, x + t / 2),
             _Wall(False, x, -y, y), _Wall(False, -x, -y, y)]
    count = int(rng.integers(p.rooms[0], p.rooms[1] + 1))
    if rng.random() < p.corridor_probability:
        made = _corridor_layout(rng, p, outer, walls, count)
        if made is not None:
            return (half_w, half_d), *made, walls
    return (half_w, half_d), _split_layout(rng, p, outer, walls, count), None, walls


def _structure(p: IndoorParams, walls: list[_Wall]) -> list[_Geom]:
    """Wall pieces between doorways, and a jamb each side of every doorway."""
    t, h, f = p.wall_thickness, p.wall_height, p.door_frame
    geoms, door = [], 0
    outer_names = ("wall_north", "wall_south", "wall_east", "wall_west")

    def box(name, cls, along_x, coord, lo, hi, across_half, height):
        mid, half = (lo + hi) / 2, (hi - lo) / 2
        x, y, size = ((mid, coord, (half, across_half, height / 2)) if along_x
                      else (coord, mid, (across_half, half, height / 2)))
        return _Geom(name, cls, "box", x, y, height / 2, size)

    for i, wall in enumerate(walls):
        edges = [wall.lo]
        for start, end in sorted(wall.doors):
            edges += [start - f, end + f]
            jamb_height = h + _FRAME_PROUD
            geoms.append(box(f"door_frame_{door}_a", "door_frame", wall.along_x, wall.coord,
                             start - f, start, t / 2 + _FRAME_PROUD, jamb_height))
            geoms.append(box(f"door_frame_{door}_b", "door_frame", wall.along_x, wall.coord,
                             end, end + f, t / 2 + _FRAME_PROUD, jamb_height))
            door += 1
        edges.append(wall.hi)
        pieces = list(zip(edges[::2], edges[1::2]))
        for j, (lo, hi) in enumerate(pieces):
            name = outer_names[i] if i < 4 else (f"wall_{i - 4}" if len(pieces) == 1 else f"wall_{i - 4}_{j}")
            geoms.append(box(name, "wall", wall.along_x, wall.coord, lo, hi, t / 2, h))
    return geoms


def _door_zones(p: IndoorParams, walls: list[_Wall]) -> list[np.ndarray]:
    """A clutter-free rectangle through each doorway, jambs included."""
    zones = []
    reach = p.wall_thickness / 2 + p.door_clear_depth
    for wall in walls:
        for start, end in wall.doors:
            lo, hi = start - p.door_frame, end + p.door_frame
            a, b = wall.coord - reach, wall.coord + reach
            zones.append(_rect_polygon(lo, a, hi, b) if wall.along_x else _rect_polygon(a, lo, b, hi))
    return zones


# -- clutter --------------------------------------------------------------------------------

def _rect_polygon(x0, y0, x1, y1) -> np.ndarray:
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], float)


def _box_polygon(x, y, hx, hy, yaw) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    corners = np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]])
    return corners @ np.array([[c, s], [-s, c]]) + [x, y]


def _circle_polygon(x, y, r) -> np.ndarray:
    angles = 2 * np.pi * np.arange(_CIRCLE_SIDES) / _CIRCLE_SIDES
    outer = r / math.cos(math.pi / _CIRCLE_SIDES)
    return np.stack([x + outer * np.cos(angles), y + outer * np.sin(angles)], axis=1)


def _separation(a: np.ndarray, b: np.ndarray) -> float:
    """A lower bound on the distance between two convex polygons (negative: they overlap)."""
    best = -math.inf
    for poly in (a, b):
        edges = np.roll(poly, -1, axis=0) - poly
        normals = np.stack([edges[:, 1], -edges[:, 0]], axis=1)
        normals /= np.linalg.norm(normals, axis=1, keepdims=True)
        pa, pb = a @ normals.T, b @ normals.T
        gaps = np.maximum(pb.min(axis=0) - pa.max(axis=0), pa.min(axis=0) - pb.max(axis=0))
        best = max(best, float(gaps.max()))
    return best


def _draw_item(rng, p: IndoorParams, kind: int, x: float, y: float):
    """(footprint polygon, geoms) of one clutter item of _KINDS[kind] at (x, y); a table's
    geoms are named by their part, the others' names are placeholders."""
    yaw = _mm(rng.uniform(0, math.pi)) if rng.random() < 0.5 else 0.0
    if kind == 0:
        hx, hy = _uniform(rng, p.box_side) / 2, _uniform(rng, p.box_side) / 2
        hz = _uniform(rng, p.box_height) / 2
        return _box_polygon(x, y, hx, hy, yaw), [_Geom("box", "box", "box", x, y, hz, (hx, hy, hz), yaw)]
    if kind == 1:
        r, hz = _uniform(rng, p.cylinder_radius), _uniform(rng, p.cylinder_height) / 2
        return _circle_polygon(x, y, r), [_Geom("cylinder", "cylinder", "cylinder", x, y, hz, (r, hz))]
    hx, hy = p.table_size[0] / 2, p.table_size[1] / 2
    top_half = _TABLE_TOP_THICKNESS / 2
    top = _Geom("top", "table_top", "box", x, y, p.table_height + top_half, (hx, hy, top_half), yaw)
    c, s = math.cos(yaw), math.sin(yaw)
    legs = []
    for j, (sx, sy) in enumerate(((-1, -1), (-1, 1), (1, -1), (1, 1))):
        lx, ly = sx * (hx - _LEG_INSET), sy * (hy - _LEG_INSET)
        legs.append(_Geom(f"leg_{j}", "table_leg", "cylinder", _mm(x + c * lx - s * ly),
                          _mm(y + s * lx + c * ly), p.table_height / 2,
                          (p.table_leg_radius, p.table_height / 2)))
    return _box_polygon(x, y, hx, hy, yaw), [top] + legs


def _clutter(rng, p: IndoorParams, regions: list[Rect], zones: list[np.ndarray],
             scale: float) -> tuple[list[_Geom], dict[str, int]]:
    """Clutter in each region, `scale` times the drawn density; and how many of each kind."""
    placed: list[np.ndarray] = []
    items: list[tuple[str, list[_Geom]]] = []
    mix = np.array(p.clutter_mix) / sum(p.clutter_mix)
    inset = p.wall_thickness / 2
    for x0, y0, x1, y1 in regions:
        x0, y0, x1, y1 = x0 + inset, y0 + inset, x1 - inset, y1 - inset
        count = int(round((x1 - x0) * (y1 - y0) * rng.uniform(*p.clutter_density) * scale))
        for _ in range(count):
            kind = int(rng.choice(len(_KINDS), p=mix))
            for _ in range(_PLACE_TRIES):
                polygon, geoms = _draw_item(rng, p, kind, _uniform(rng, (x0, x1)), _uniform(rng, (y0, y1)))
                inside = (polygon.min(axis=0) >= [x0, y0]).all() and (polygon.max(axis=0) <= [x1, y1]).all()
                if (inside and all(_separation(polygon, z) >= 0 for z in zones)
                        and all(_separation(polygon, q) >= p.clutter_gap for q in placed)):
                    placed.append(polygon)
                    items.append((_KINDS[kind], geoms))
                    break
    named, counters = [], dict.fromkeys(_KINDS, 0)
    for kind, geoms in items:
        k = counters[kind]
        counters[kind] += 1
        for g in geoms:
            name = f"{kind}_{k}" if kind != "table" else f"table_{k}_{g.name}"
            named.append(dataclasses.replace(g, name=name))
    return named, counters


# -- the checks: reachability and the spawn ------------------------------------------------

def _clearance_grid(p: IndoorParams, half: tuple[float, float], geoms: list[_Geom]):
    """Cell centres over the apartment and each one's distance to the nearest obstacle
    footprint that the robot can hit."""
    r = p.grid_resolution
    xs = np.arange(-half[0] + r / 2, half[0], r)
    ys = np.arange(-half[1] + r / 2, half[1], r)
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    dist = np.full(gx.shape, np.inf)
    for g in geoms:
        if g.bottom >= p.robot_height:
            continue
        dx, dy = gx - g.x, gy - g.y
        if g.kind == "cylinder":
            d = np.hypot(dx, dy) - g.size[0]
        else:
            c, s = math.cos(g.yaw), math.sin(g.yaw)
            qx = np.abs(c * dx + s * dy) - g.size[0]
            qy = np.abs(-s * dx + c * dy) - g.size[1]
            d = np.hypot(np.maximum(qx, 0), np.maximum(qy, 0)) + np.minimum(np.maximum(qx, qy), 0)
        np.minimum(dist, d, out=dist)
    return gx, gy, dist


def _connected(free: np.ndarray) -> bool:
    """Whether the free cells are one 4-connected region."""
    cells = np.argwhere(free)
    if not len(cells):
        return False
    seen = np.zeros_like(free)
    start = tuple(cells[0])
    seen[start] = True
    queue, reached = deque([start]), 1
    nx, ny = free.shape
    while queue:
        i, j = queue.popleft()
        for a, b in ((i + 1, j), (i - 1, j), (i, j + 1), (i, j - 1)):
            if 0 <= a < nx and 0 <= b < ny and free[a, b] and not seen[a, b]:
                seen[a, b] = True
                reached += 1
                queue.append((a, b))
    return reached == len(cells)


def _spawn(rng, p: IndoorParams, half, geoms: list[_Geom]):
    """A spawn (x, y, yaw) in free space, or None when the clutter cuts the floor apart or
    leaves nowhere to stand."""
    gx, gy, dist = _clearance_grid(p, half, geoms)
    if not _connected(dist > p.robot_half_width):
        return None
    ok = np.argwhere(dist >= p.spawn_clearance + p.robot_reach)
    if not len(ok):
        return None
    i, j = ok[int(rng.integers(len(ok)))]
    return _mm(gx[i, j]), _mm(gy[i, j]), _mm(rng.uniform(-math.pi, math.pi))


# -- MJCF ---------------------------------------------------------------------------------

def _num(*values: float) -> str:
    return " ".join(f"{round(v, 4) + 0.0:.4f}" for v in values)


def _geom_xml(g: _Geom) -> str:
    quat = f' quat="{_num(math.cos(g.yaw / 2), 0, 0, math.sin(g.yaw / 2))}"' if g.yaw else ""
    return (f'    <geom name="{g.name}" class="{g.cls}" type="{g.kind}" pos="{_num(g.x, g.y, g.z)}" '
            f'size="{_num(*g.size)}"{quat}/>')


_CLASSES = (("wall", "0.85 0.83 0.78 1"), ("door_frame", "0.55 0.4 0.25 1"), ("box", "0.7 0.55 0.35 1"),
            ("cylinder", "0.4 0.45 0.6 1"), ("table_top", "0.6 0.45 0.3 1"), ("table_leg", "0.35 0.25 0.15 1"))


def generate_world(seed: int, params: IndoorParams = IndoorParams()) -> str:
    """The MJCF text of indoor world `seed` (a non-negative integer)."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    p = params
    rng = np.random.default_rng(int(seed))
    half, rooms, corridor, walls = _layout(rng, p)
    structure = _structure(p, walls)
    zones = _door_zones(p, walls)
    regions = rooms + ([corridor] if corridor else [])
    for attempt in range(p.clutter_tries):
        # Less clutter each try; the last has none.
        scale = 1.0 - attempt / max(p.clutter_tries - 1, 1)
        clutter, counts = _clutter(rng, p, regions, zones, scale)
        spawn = _spawn(rng, p, half, structure + clutter)
        if spawn is not None:
            break
    else:
        raise RuntimeError(f"indoor world {seed}: no layout passed the reachability check "
                           f"even without clutter (parameters {p})")
    doors = [end - start for wall in walls for start, end in wall.doors]
    summary = (f"{2 * half[0]:.2f} x {2 * half[1]:.2f} m, {len(rooms)} rooms"
               f"{' along a corridor' if corridor else ''}, {len(doors)} doorways "
               f"{min(doors):.2f}-{max(doors):.2f} m wide, boxes {counts['box']}, "
               f"cylinders {counts['cylinder']}, tables {counts['table']}")
    # No double hyphen in the comment: XML forbids it there, so no option names either.
    lines = [f"<!-- Indoor world {seed}, written by worlds/generate.py (python -m worlds.generate):",
             f"  {summary}.",
             f"  Spawn ({spawn[0]:.3f}, {spawn[1]:.3f}), at least {p.spawn_clearance} m from "
             f"every obstacle whatever the yaw. -->",
             f'<mujoco model="indoor_{seed}">',
             "  <custom>",
             f'    <numeric name="spawn" data="{_num(*spawn)}"/>',
             "  </custom>",
             "  <default>"]
    lines += [f'    <default class="{name}"><geom rgba="{rgba}"/></default>' for name, rgba in _CLASSES]
    lines += ["  </default>",
              "  <worldbody>",
              '    <light pos="0 0 4" dir="0 0 -1" directional="true"/>',
              f'    <geom name="floor" type="plane" size="{_num(half[0] + 1, half[1] + 1, 0.1)}" '
              f'rgba="0.9 0.9 0.9 1"/>']
    lines += [_geom_xml(g) for g in structure + clutter]
    lines += ["  </worldbody>", "</mujoco>", ""]
    return "\n".join(lines)


def write_world(seed: int, path: str | Path, params: IndoorParams = IndoorParams()) -> Path:
    """Write indoor world `seed` to `path`; returns the path."""
    path = Path(path)
    path.write_text(generate_world(seed, params))
    return path


# -- command line -------------------------------------------------------------------------

class _Parser(argparse.ArgumentParser):
    def error(self, message: str):
        self.exit(2, f"error: {message} (see --help)\n")


def _parameters_help() -> str:
    defaults = IndoorParams()
    rows = [f"  {f.name} = {getattr(defaults, f.name)}: {f.metadata['help']}"
            for f in dataclasses.fields(IndoorParams)]
    return "generator parameters (IndoorParams in worlds/generate.py):\n" + "\n".join(rows)


def main(argv: list[str] | None = None) -> int:
    parser = _Parser(prog="python -m worlds.generate",
                     description="Write seeded procedural indoor worlds (rooms, corridors, doorways\n"
                                 "0.5-0.8 m wide, boxes, cylinders, tables) as MJCF files for\n"
                                 "`python -m services.sim --world PATH`. The same seed always gives\n"
                                 "the same file; every room is reachable for a 0.2 m wide robot.",
                     epilog=_parameters_help(), formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seed", type=int, required=True, metavar="N",
                        help="first seed, a non-negative integer")
    parser.add_argument("--count", type=int, default=1, metavar="K",
                        help="worlds to write, seeds N to N+K-1 (default 1)")
    parser.add_argument("--out", type=Path, required=True, metavar="DIR",
                        help="folder for the files indoor_<seed>.xml (made if missing)")
    args = parser.parse_args(argv)
    if args.seed < 0:
        parser.error(f"--seed must be a non-negative integer, got {args.seed}")
    if args.count < 1:
        parser.error(f"--count must be at least 1, got {args.count}")
    if args.out.exists() and not args.out.is_dir():
        parser.error(f"--out {args.out} is a file, not a folder")
    try:
        args.out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        parser.error(f"--out {args.out}: cannot make the folder ({exc.strerror})")
    for seed in range(args.seed, args.seed + args.count):
        path = write_world(seed, args.out / f"indoor_{seed}.xml")
        print(f"wrote {path}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
