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
from pathlib import Path

import numpy as np

from worlds.clutter import door_zones, draw_clutter, find_spawn
from worlds.layout import Geom, build_structure, plan_layout
from worlds.params import IndoorParams

__all__ = ["IndoorParams", "generate_world", "write_world"]


# -- MJCF ---------------------------------------------------------------------------------

def _num(*values: float) -> str:
    return " ".join(f"{round(v, 4) + 0.0:.4f}" for v in values)


def _geom_xml(g: Geom) -> str:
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
    half, rooms, corridor, walls = plan_layout(rng, p)
    structure = build_structure(p, walls)
    zones = door_zones(p, walls)
    regions = rooms + ([corridor] if corridor else [])
    for attempt in range(p.clutter_tries):
        # Less clutter each try; the last has none.
        scale = 1.0 - attempt / max(p.clutter_tries - 1, 1)
        clutter, counts = draw_clutter(rng, p, regions, zones, scale)
        spawn = find_spawn(rng, p, half, structure + clutter)
        if spawn is not None:
            break
    else:
        raise RuntimeError(f"indoor world {seed}: no layout passed the reachability check "
                           f"even without clutter (parameters {p})")
    doors = [end - start for wall in walls for start, end in wall.doors]
    # One room has no inner wall, so no doorway to give a width of.
    widths = f" {min(doors):.2f}-{max(doors):.2f} m wide" if doors else ""
    summary = (f"{2 * half[0]:.2f} x {2 * half[1]:.2f} m, {len(rooms)} rooms"
               f"{' along a corridor' if corridor else ''}, {len(doors)} doorways{widths}, boxes {counts['box']}, "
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
    return "generator parameters (IndoorParams in worlds/params.py):\n" + "\n".join(rows)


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

