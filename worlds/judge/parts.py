"""Building parts for the held-out judge worlds: walls with openings, partitions, tables and
chairs seen by their legs, shelving, poles. Each adds named `Geom` records (worlds/layout.py)
to a `Scene`; lengths in metres, rounded to the millimetre so the files are byte-stable.

What the Burger meets (worlds/robots/turtlebot3_burger.xml): its hull spans 0.0085-0.1515 m
above the floor, its wheels 0-0.066 m, its LiDAR scans at 0.171 m. Every part that can touch
the robot therefore also reaches through the scan plane (nothing low and invisible, which would
make a world unfair); parts wholly above 0.19 m (table tops, seats, shelves) cannot touch it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from worlds.layout import Geom, mm

WALL_HEIGHT = 1.0          # m; only drawing sees above the scan plane
PARTITION_HEIGHT = 1.2     # m, an office cubicle panel
TABLE_HEIGHT = 0.74        # m, underside of a table top
SEAT_HEIGHT = 0.45         # m, top of a chair seat
CHAIR_SIDE = 0.42          # m, a chair's footprint
TOP_THICKNESS = 0.03       # m

# Colours by class, written into the file's <default> block.
CLASSES = {
    "wall": "0.85 0.83 0.78 1", "block": "0.75 0.73 0.68 1", "door_frame": "0.55 0.4 0.25 1",
    "door_leaf": "0.65 0.5 0.3 1", "partition": "0.45 0.55 0.6 1", "table_top": "0.6 0.45 0.3 1",
    "table_leg": "0.35 0.25 0.15 1", "chair_seat": "0.3 0.35 0.5 1", "chair_leg": "0.2 0.2 0.2 1",
    "furniture": "0.4 0.45 0.6 1", "counter": "0.7 0.7 0.72 1", "rack_post": "0.25 0.35 0.7 1",
    "shelf": "0.8 0.6 0.2 1", "goods": "0.7 0.55 0.35 1", "pole": "0.6 0.6 0.6 1",
    "plant": "0.3 0.55 0.3 1",
}


@dataclass(frozen=True)
class World:
    name: str
    about: list[str]             # the file's opening comment, one line each
    half: tuple[float, float]    # outer faces of the outer walls: +-x, +-y
    spawn: tuple[float, float, float]
    geoms: list[Geom]


@dataclass
class Scene:
    """The geoms of one world; names must be unique (collision events report them)."""

    geoms: list[Geom] = field(default_factory=list)

    def add(self, geom: Geom) -> None:
        if any(g.name == geom.name for g in self.geoms):
            raise ValueError(f"geom name {geom.name!r} used twice")
        if geom.cls not in CLASSES:
            raise ValueError(f"geom {geom.name!r}: unknown class {geom.cls!r}")
        self.geoms.append(geom)

    def box(self, name: str, cls: str, x0: float, y0: float, x1: float, y1: float,
            top: float, bottom: float = 0.0) -> None:
        """An axis-aligned box over the footprint (x0, y0)-(x1, y1), from `bottom` to `top`."""
        x0, x1, y0, y1 = min(x0, x1), max(x0, x1), min(y0, y1), max(y0, y1)
        self.add(Geom(name, cls, "box", mm((x0 + x1) / 2), mm((y0 + y1) / 2), mm((top + bottom) / 2),
                      (mm((x1 - x0) / 2), mm((y1 - y0) / 2), mm((top - bottom) / 2))))

    def turned_box(self, name: str, cls: str, x: float, y: float, half: tuple[float, float],
                   top: float, yaw: float, bottom: float = 0.0) -> None:
        """A box centred on (x, y), half sizes `half` along its own axes, turned by `yaw`."""
        self.add(Geom(name, cls, "box", mm(x), mm(y), mm((top + bottom) / 2),
                      (mm(half[0]), mm(half[1]), mm((top - bottom) / 2)), mm(yaw)))

    def post(self, name: str, cls: str, x: float, y: float, radius: float, top: float,
             bottom: float = 0.0) -> None:
        """A vertical cylinder: a leg, a pole, a column."""
        self.add(Geom(name, cls, "cylinder", mm(x), mm(y), mm((top + bottom) / 2),
                      (mm(radius), mm((top - bottom) / 2))))

    def run(self, name: str, cls: str, along_x: bool, coord: float, lo: float, hi: float,
            thickness: float, openings=(), height: float = WALL_HEIGHT, frame: float = 0.0) -> None:
        """A wall or partition along x at y = coord (else along y at x = coord) from lo to hi,
        broken by each (start, end) opening; `frame`: jambs that wide each side of an opening,
        standing 0.02 m proud of both faces (the opening's clear width stays end - start)."""
        edges = [lo]
        for k, (start, end) in enumerate(sorted(openings)):
            edges += [start - frame, end + frame]
            if frame:
                for side, (a, b) in (("a", (start - frame, start)), ("b", (end, end + frame))):
                    self._span(f"{name}_door_{k}_{side}", "door_frame", along_x, coord, a, b,
                               thickness + 0.04, height + 0.02)
        edges.append(hi)
        pieces = [(a, b) for a, b in zip(edges[::2], edges[1::2]) if b > a]
        for j, (a, b) in enumerate(pieces):
            self._span(name if len(pieces) == 1 else f"{name}_{j}", cls, along_x, coord, a, b,
                       thickness, height)

    def _span(self, name, cls, along_x, coord, a, b, thickness, height) -> None:
        t = thickness / 2
        if along_x:
            self.box(name, cls, a, coord - t, b, coord + t, height)
        else:
            self.box(name, cls, coord - t, a, coord + t, b, height)

    def outer_walls(self, half_x: float, half_y: float, thickness: float = 0.15) -> None:
        """Four walls whose outer faces are at +-half_x, +-half_y (the reachability grid's
        extent) and whose corners overlap, so they close."""
        self.box("wall_north", "wall", -half_x, half_y - thickness, half_x, half_y, WALL_HEIGHT)
        self.box("wall_south", "wall", -half_x, -half_y, half_x, -half_y + thickness, WALL_HEIGHT)
        self.box("wall_east", "wall", half_x - thickness, -half_y, half_x, half_y, WALL_HEIGHT)
        self.box("wall_west", "wall", -half_x, -half_y, -half_x + thickness, half_y, WALL_HEIGHT)

    def block(self, name: str, x0: float, y0: float, x1: float, y1: float) -> None:
        """Solid building the robot never enters (rooms behind a corridor's walls): to the scan
        and the hull it is the wall face it presents."""
        self.box(name, "block", x0, y0, x1, y1, WALL_HEIGHT)

    def table(self, name: str, x: float, y: float, length: float, width: float,
              leg_radius: float = 0.025, yaw: float = 0.0, height: float = TABLE_HEIGHT) -> None:
        """Four legs under a top above the robot: the scan sees only the legs."""
        self.turned_box(f"{name}_top", "table_top", x, y, (length / 2, width / 2),
                        height + TOP_THICKNESS, yaw, bottom=height)
        inset = 0.05
        self._legs(name, "table_leg", x, y, length / 2 - inset, width / 2 - inset, yaw, leg_radius, height)

    def chair(self, name: str, x: float, y: float, yaw: float, leg_radius: float = 0.012) -> None:
        """A four-legged chair facing `yaw` (its back behind it): the scan sees four legs."""
        half = CHAIR_SIDE / 2
        self.turned_box(f"{name}_seat", "chair_seat", x, y, (half, half), SEAT_HEIGHT, yaw,
                        bottom=SEAT_HEIGHT - 0.03)
        bx, by = x - math.cos(yaw) * (half - 0.02), y - math.sin(yaw) * (half - 0.02)
        self.turned_box(f"{name}_back", "chair_seat", bx, by, (0.02, half), 0.85, yaw, bottom=SEAT_HEIGHT)
        self._legs(name, "chair_leg", x, y, half - 0.02, half - 0.02, yaw, leg_radius, SEAT_HEIGHT - 0.03)

    def _legs(self, name, cls, x, y, hx, hy, yaw, radius, height) -> None:
        c, s = math.cos(yaw), math.sin(yaw)
        for j, (sx, sy) in enumerate(((-1, -1), (-1, 1), (1, -1), (1, 1))):
            lx, ly = sx * hx, sy * hy
            self.post(f"{name}_leg_{j}", cls, x + c * lx - s * ly, y + s * lx + c * ly, radius, height)

    def shelving(self, name: str, x0: float, y0: float, x1: float, y1: float, bays: int,
                 back_high: bool, goods=(), post_half: float = 0.03, lowest_shelf: float = 0.30,
                 top: float = 2.0) -> None:
        """A shelving unit over the footprint, `bays` bays along its long side: a post at each
        bay corner, a solid back panel on its high (else low) side, shelves from `lowest_shelf`
        up (above the robot, so it may drive under them into an empty bay), and under the
        lowest shelf `goods`: (bay, depth, height) boxes standing against the back."""
        along_x = (x1 - x0) >= (y1 - y0)
        (a0, a1), (c0, c1) = ((x0, x1), (y0, y1)) if along_x else ((y0, y1), (x0, x1))
        pitch = (a1 - a0) / bays
        back = c1 - 0.02 if back_high else c0 + 0.02

        def rect(alo, ahi, clo, chi):
            return (alo, clo, ahi, chi) if along_x else (clo, alo, chi, ahi)

        for k in range(bays + 1):
            a = min(max(a0 + k * pitch - post_half, a0), a1 - 2 * post_half)
            for side, c in (("a", c0), ("b", c1 - 2 * post_half)):
                self.box(f"{name}_post_{k}{side}", "rack_post", *rect(a, a + 2 * post_half, c, c + 2 * post_half), top)
        self.box(f"{name}_back", "rack_post", *rect(a0, a1, back, c1 if back_high else c0), top)
        for level, z in enumerate((lowest_shelf, (lowest_shelf + top) / 2, top - 0.05)):
            self.box(f"{name}_shelf_{level}", "shelf", *rect(a0, a1, c0, c1), z + 0.03, bottom=z)
        for j, (bay, depth, height) in enumerate(goods):
            lo, hi = a0 + bay * pitch + 0.08, a0 + (bay + 1) * pitch - 0.08
            self.box(f"{name}_goods_{j}", "goods", *rect(lo, hi, back, back - depth if back_high else back + depth),
                     height)

    def wire_rack(self, name: str, x0: float, y0: float, x1: float, y1: float,
                  post_radius: float = 0.006) -> None:
        """A wire-frame rack: posts at the corners and half way along the long sides, wire
        shelves at 0.30, 0.80 and 1.30 m (above the robot and the scan plane: only the posts
        are seen, and the robot may drive under the lowest shelf)."""
        xm, ym = (x0 + x1) / 2, (y0 + y1) / 2
        along_x = (x1 - x0) >= (y1 - y0)
        mids = [(xm, y0), (xm, y1)] if along_x else [(x0, ym), (x1, ym)]
        for k, (x, y) in enumerate([(x0, y0), (x1, y0), (x0, y1), (x1, y1)] + mids):
            self.post(f"{name}_post_{k}", "pole", x, y, post_radius, 1.6)
        for level, z in enumerate((0.30, 0.80, 1.30)):
            self.box(f"{name}_shelf_{level}", "shelf", x0, y0, x1, y1, z + 0.005, bottom=z)
