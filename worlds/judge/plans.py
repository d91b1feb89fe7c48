"""The five held-out judge worlds, each a plan of named parts (worlds/judge/parts.py).

Sizes are those of real furniture and buildings; every passage the robot is meant to use is
at least 0.8 m clear (a doorway 0.9 m, as building codes ask), so the 0.2 m wide Burger can
pass with room to turn. Nothing low and invisible to the scan plane stands where the robot can
reach it: an office chair's five-star base or a pallet on the floor would be a hazard no
LiDAR-only driver can see, which would judge the sensor, not the driver.
"""
from __future__ import annotations

import math

from worlds.judge.parts import PARTITION_HEIGHT, WALL_HEIGHT, Scene, World

NORTH, SOUTH, EAST, WEST = math.pi / 2, -math.pi / 2, 0.0, math.pi
DOOR = 0.9                 # m clear between the jambs
JAMB = 0.05                # m along the wall
INNER_WALL = 0.1           # m, drywall
PANEL = 0.06               # m, a cubicle partition


def _chairs_around(s: Scene, name: str, x: float, y: float, length: float, width: float,
                   per_side: int, ends: bool, leg_radius: float = 0.012) -> None:
    """Chairs pulled up to a table at (x, y) whose top is length along x, width along y:
    `per_side` along each long side, one at each end when `ends`, their seats half under it."""
    k = 0
    for j in range(per_side):
        cx = x - length / 2 + length * (j + 0.5) / per_side
        for side, facing in ((-1, NORTH), (1, SOUTH)):
            s.chair(f"{name}_chair_{k}", cx, y + side * (width / 2 + 0.1), facing, leg_radius)
            k += 1
    if ends:
        for side, facing in ((-1, EAST), (1, WEST)):
            s.chair(f"{name}_chair_{k}", x + side * (length / 2 + 0.1), y, facing, leg_radius)
            k += 1


# -- office: cubicles of partitions, meeting rooms behind doorways ---------------------------

def _cubicle_cluster(s: Scene, name: str, x0: float, spine_y: float, cubicles: int) -> None:
    """Cubicles 1.6 m wide and 1.5 m deep back to back either side of a spine partition, each
    open onto the aisle, a desk against the spine with a drawer pedestal under one end and a
    chair in front."""
    width, depth = 1.6, 1.5
    x1 = x0 + cubicles * width
    s.run(f"{name}_spine", "partition", True, spine_y, x0, x1, PANEL, height=PARTITION_HEIGHT)
    for k in range(cubicles + 1):
        s.run(f"{name}_side_{k}", "partition", False, x0 + k * width, spine_y - depth, spine_y + depth,
              PANEL, height=PARTITION_HEIGHT)
    for k in range(cubicles):
        cx = x0 + (k + 0.5) * width
        for side, facing in ((1, SOUTH), (-1, NORTH)):
            desk_y = spine_y + side * (PANEL / 2 + 0.35)
            s.table(f"{name}_desk_{k}{'n' if side > 0 else 's'}", cx, desk_y, 1.4, 0.7)
            px = cx + (0.45 if k % 2 else -0.45)
            s.box(f"{name}_pedestal_{k}{'n' if side > 0 else 's'}", "furniture", px - 0.2, desk_y - 0.25,
                  px + 0.2, desk_y + 0.25, 0.62)
            s.chair(f"{name}_chair_{k}{'n' if side > 0 else 's'}", cx - 0.1 * side, desk_y + side * 0.5,
                    facing, leg_radius=0.015)


def office() -> World:
    s = Scene()
    s.outer_walls(5.0, 4.0)
    # Two meeting rooms along the north wall, a kitchenette open to the floor east of them.
    s.run("wall_meeting", "wall", True, 1.5, -4.85, 2.5, INNER_WALL,
          openings=[(-2.6, -2.6 + DOOR), (0.1, 0.1 + DOOR)], frame=JAMB)
    s.run("wall_meeting_divider", "wall", False, -1.0, 1.55, 3.85, INNER_WALL)
    s.run("wall_meeting_east", "wall", False, 2.5, 1.45, 3.85, INNER_WALL)
    s.table("meeting_a_table", -2.95, 2.95, 2.0, 0.9)
    _chairs_around(s, "meeting_a", -2.95, 2.95, 2.0, 0.9, per_side=2, ends=True)
    s.table("meeting_b_table", 0.9, 3.0, 1.6, 0.8)
    _chairs_around(s, "meeting_b", 0.9, 3.0, 1.6, 0.8, per_side=2, ends=False)
    s.post("meeting_b_plant", "plant", 2.15, 1.85, 0.18, 0.9)
    s.box("kitchen_counter", "counter", 3.1, 3.25, 4.85, 3.85, 0.92)
    s.box("kitchen_fridge", "furniture", 2.55, 3.15, 3.1, 3.85, 1.8)
    s.table("kitchen_table", 3.75, 2.2, 0.8, 0.8, height=1.02)
    # The open plan: two clusters of four cubicles, aisles 1.0-1.15 m between them.
    _cubicle_cluster(s, "cubicles_west", -3.8, -1.2, 2)
    _cubicle_cluster(s, "cubicles_east", 0.6, -1.2, 2)
    s.box("printer", "furniture", 3.95, -3.85, 4.55, -3.35, 1.1)
    s.box("filing_cabinet", "furniture", -4.85, -3.85, -4.4, -3.25, 1.3)
    return World("office", [
        "An open-plan office, 10 x 8 m: two clusters of four cubicles (partitions 0.06 m thick,",
        "1.2 m tall; desks seen by their legs, drawer pedestals, four-legged chairs), aisles",
        "1.0-1.15 m; two meeting rooms behind 0.9 m doorways, tables and chairs; a kitchenette.",
        "Spawn in the west meeting room facing east, along its table towards the doorway."],
        (5.0, 4.0), (-4.3, 2.0, EAST), s.geoms)


# -- cafeteria: tables and chairs, benches, stools, a serving counter ------------------------

def cafeteria() -> World:
    s = Scene()
    s.outer_walls(5.0, 4.0)
    # The serving counter stands free, staff passing behind it from either end.
    s.box("serving_counter", "counter", -3.0, 2.6, 2.0, 3.1, 0.95)
    s.box("drinks_fridge", "furniture", 3.4, 3.2, 4.85, 3.85, 1.9)
    # Tables for two, a chair each side, along the counter's queue.
    for k, x in enumerate((-3.3, -0.9, 1.5, 3.7)):
        s.table(f"table_{k}", x, 1.0, 0.8, 0.8)
        _chairs_around(s, f"table_{k}", x, 1.0, 0.8, 0.8, per_side=0, ends=True)
    # Long tables with solid benches (seen whole in the scan plane), a column between them.
    for k, x in enumerate((-2.3, 2.3)):
        s.table(f"long_table_{k}", x, -1.0, 2.4, 0.8, leg_radius=0.03)
        for side in (-1, 1):
            y = -1.0 + side * 0.575
            s.box(f"long_table_{k}_bench_{'n' if side > 0 else 's'}", "furniture", x - 1.1, y - 0.175,
                  x + 1.1, y + 0.175, 0.45)
    s.box("column", "wall", -0.2, -1.2, 0.2, -0.8, WALL_HEIGHT)
    # A window bar along the south wall with drum stools, a tray return and bins.
    s.box("window_bar", "counter", -4.85, -3.85, 1.0, -3.45, 1.05)
    for k in range(5):
        s.post(f"stool_{k}", "chair_seat", -4.1 + 1.1 * k, -3.05, 0.17, 0.75)
    s.box("tray_return", "furniture", 4.3, -3.2, 4.85, -2.0, 1.0)
    s.post("bin_0", "furniture", 2.6, -3.6, 0.22, 0.8)
    s.post("bin_1", "furniture", 3.08, -3.6, 0.22, 0.8)
    return World("cafeteria", [
        "A cafeteria hall, 10 x 8 m: a free-standing serving counter with a staff aisle behind",
        "it, four tables for two (four legs, four-legged chairs), two long tables with solid",
        "benches either side of a column, a window bar with drum stools, a tray return, bins.",
        "Spawn between the long tables facing north."], (5.0, 4.0), (0.0, -0.2, NORTH), s.geoms)


# -- corridor: a long corridor with alcoves, doorways into rooms, a turn ---------------------

def _corridor_rooms(s: Scene) -> None:
    """Three rooms south of the corridor, each through a 0.9 m doorway whose door stands open
    against the room's wall."""
    south_wall = -1.775            # centre of the corridor's 0.15 m south wall
    s.run("wall_corridor_south", "wall", True, south_wall, -7.35, 3.0, 0.15,
          openings=[(-5.9, -5.9 + DOOR), (-2.6, -2.6 + DOOR), (0.8, 0.8 + DOOR)], frame=JAMB)
    s.run("wall_rooms_0", "wall", False, -3.925, -4.35, -1.85, 0.15)
    s.run("wall_rooms_1", "wall", False, -0.425, -4.35, -1.85, 0.15)
    for k, start in enumerate((-5.9, -2.6, 0.8)):
        s.box(f"door_leaf_{k}", "door_leaf", start - 0.04, -2.74, start, -1.87, 2.0)
    s.table("office_desk", -6.5, -4.0, 1.2, 0.6)
    s.chair("office_chair", -6.5, -3.5, SOUTH, leg_radius=0.015)
    s.box("office_bookshelf", "furniture", -4.4, -4.35, -4.0, -3.45, 1.8)
    for k, (x0, y0, x1, y1, h) in enumerate(((-3.85, -4.35, -3.0, -3.75, 0.6), (-2.9, -4.35, -2.3, -3.95, 0.9),
                                             (-1.2, -4.35, -0.5, -3.4, 1.2))):
        s.box(f"storage_box_{k}", "furniture", x0, y0, x1, y1, h)
    s.table("meeting_table", 1.35, -3.45, 1.4, 0.8)
    _chairs_around(s, "meeting", 1.35, -3.45, 1.4, 0.8, per_side=1, ends=False)
    s.block("block_south_east", 3.0, -4.5, 7.5, -1.7)


def corridor() -> World:
    s = Scene()
    s.outer_walls(7.5, 4.5)
    _corridor_rooms(s)
    # North of the corridor: the building's other rooms (solid), three alcoves cut into them.
    face = -0.3                    # the corridor's north face; it runs 1.4 m wide from -1.7
    alcoves = [(-6.0, -4.8, 0.7), (-2.0, -0.8, 0.7), (2.0, 3.6, 0.8)]
    edges = [-7.5] + [a for x0, x1, _ in alcoves for a in (x0, x1)] + [5.95]
    for k, (x0, x1) in enumerate(zip(edges[::2], edges[1::2])):
        s.block(f"block_north_{k}", x0, face, x1, 1.2)
    for k, (x0, x1, depth) in enumerate(alcoves):
        s.block(f"block_alcove_{k}", x0, face + depth, x1, 1.2)
    s.box("water_fountain", "furniture", -1.65, 0.1, -1.2, 0.4, 0.9)
    s.box("alcove_bench", "furniture", 2.2, 0.1, 3.4, 0.5, 0.45)
    s.block("block_north_far", -7.5, 1.2, 2.8, 4.5)
    # The turn: a second leg north along the east wall, a lounge off it through a doorway.
    s.run("wall_lounge_east", "wall", False, 5.875, 1.2, 4.35, 0.15, openings=[(2.4, 2.4 + DOOR)], frame=JAMB)
    s.box("lounge_sofa", "furniture", 3.0, 3.45, 4.8, 4.3, 0.8)
    s.table("lounge_coffee_table", 3.9, 2.6, 1.0, 0.5, height=0.42)
    s.post("lounge_plant", "plant", 3.05, 1.45, 0.2, 1.0)
    s.box("radiator_east", "furniture", 7.25, 1.0, 7.35, 2.2, 0.6)
    s.box("radiator_south", "furniture", -3.6, -1.7, -2.8, -1.6, 0.6)
    s.post("corridor_bin", "furniture", 4.6, -1.5, 0.15, 0.7)
    return World("corridor", [
        "A corridor 1.4 m wide: 14 m west to east, then a turn north for 5.4 m (about 19 m",
        "along its centre line). Three rooms south of it through 0.9 m doorways (doors open",
        "against the rooms' walls), three alcoves 0.7-0.8 m deep cut into the north side, a",
        "lounge off the second leg, radiators and a bin narrowing it. Rooms the robot never",
        "enters are solid blocks. Spawn at the west end facing east."],
        (7.5, 4.5), (-6.6, -1.0, EAST), s.geoms)


# -- warehouse: narrow aisles between shelving, a cross aisle --------------------------------

def _goods(unit: int, bays: int) -> list[tuple[int, float, float]]:
    """Bins on the floor under a unit's lowest shelf, in a fixed pattern: two bays of three
    filled, bins 0.35-0.5 m deep and 0.22-0.27 m tall (through the scan plane)."""
    return [(b, 0.35 + 0.05 * ((unit + b) % 4), 0.22 + 0.01 * ((unit * 3 + b) % 6))
            for b in range(bays) if (unit + b) % 3 != 0]


def warehouse() -> World:
    s = Scene()
    s.outer_walls(6.0, 5.0)
    depth = 0.6
    # West to east: a single unit on the wall, then double units back to back; aisles 0.8-1.0 m.
    aisles = (0.9, 0.85, 1.0, 0.8, 0.95)
    x, rows = -5.85, []
    rows.append((x, x + depth, False))
    x += depth
    for k, aisle in enumerate(aisles):
        x += aisle
        if k < len(aisles) - 1:
            rows += [(x, x + depth, True), (x + depth, x + 2 * depth, False)]
            x += 2 * depth
        else:
            rows.append((x, x + depth, True))
            x += depth
    # Racks in two runs either side of a 1.2 m cross aisle; a staging area south, pallets on it.
    unit = 0
    for r, (x0, x1, back_high) in enumerate(rows):
        for run, (y0, y1) in enumerate(((-3.2, -0.6), (0.6, 3.8))):
            s.shelving(f"rack_{r}_{run}", x0, y0, x1, y1, 3, back_high=back_high, goods=_goods(unit, 3))
            unit += 1
    s.box("pallet_0", "goods", -4.2, -4.85, -3.0, -4.05, 1.1)
    s.box("pallet_1", "goods", 0.4, -4.85, 1.6, -4.05, 0.8)
    s.box("charging_station", "furniture", 5.35, 4.25, 5.85, 4.85, 1.2)
    return World("warehouse", [
        "A warehouse, 12 x 10 m: shelving units 0.6 m deep in ten rows (a single unit on the",
        "west wall, four double rows back to back, a single unit beside the east aisle), bays of",
        "0.87-1.07 m, posts 0.06 m square, solid backs, the lowest shelf at 0.30 m so the robot",
        "can drive under it into a bay; bins on the floor under two bays of three. Aisles",
        "0.80-1.00 m clear between the posts; a 1.2 m cross aisle, a staging area with pallets",
        "south, a 1.05 m aisle north. Spawn at the south end of the 1.0 m aisle facing north."],
        (6.0, 5.0), (-0.6, -2.6, NORTH), s.geoms)


# -- thin: poles, thin chair legs and a wire rack that the scan barely sees ------------------

def thin() -> World:
    s = Scene()
    s.outer_walls(4.5, 3.5)
    s.run("wall_half", "wall", True, 0.8, -4.35, -1.2, INNER_WALL)
    poles = [(-3.2, -2.2, 0.01), (-2.0, -1.3, 0.015), (-0.8, -2.4, 0.02), (0.4, -1.4, 0.01),
             (1.6, -2.3, 0.012), (2.9, -1.5, 0.018), (3.6, -2.6, 0.01), (-3.4, -0.4, 0.02),
             (-1.9, 0.1, 0.01), (2.2, -0.2, 0.015), (3.5, 0.5, 0.01), (0.0, 2.0, 0.02),
             (1.6, 2.6, 0.01), (3.4, 2.5, 0.015), (-3.6, 2.5, 0.012), (-0.6, 0.4, 0.01),
             (1.3, 1.3, 0.015), (-1.3, -0.8, 0.01), (2.4, 1.0, 0.02), (0.2, -0.5, 0.012)]
    for k, (x, y, r) in enumerate(poles):
        s.post(f"pole_{k}", "pole", x, y, r, 1.2 + 0.1 * (k % 7))
    # A café corner: a small table on thin legs with thin-legged chairs.
    s.table("cafe_table", -2.0, 2.2, 0.7, 0.7, leg_radius=0.012)
    _chairs_around(s, "cafe", -2.0, 2.2, 0.7, 0.7, per_side=1, ends=False, leg_radius=0.008)
    s.chair("loose_chair", 0.9, 0.6, SOUTH, leg_radius=0.008)
    # Wire racks: posts 0.006 m in radius, wire shelves from 0.30 m up (the robot fits under).
    for name, (x0, y0, x1, y1) in (("wire_rack_free", (1.0, -0.5, 2.2, -0.05)),
                                   ("wire_rack_wall", (-0.2, 2.9, 1.0, 3.35))):
        s.wire_rack(name, x0, y0, x1, y1)
    return World("thin", [
        "A room of 9 x 7 m with thin things the LiDAR barely sees: twenty poles of radius",
        "0.010-0.020 m, a cafe table on 0.012 m legs with chairs on 0.008 m legs, a loose chair,",
        "two wire racks on 0.006 m posts with wire shelves from 0.30 m up (one free-standing, one",
        "on the north wall), a half wall. Spawn in the south-west facing east."],
        (4.5, 3.5), (-3.8, -2.8, EAST), s.geoms)


WORLDS = (office(), cafeteria(), corridor(), warehouse(), thin())
