"""Write the held-out judge worlds: `python -m worlds.judge.build` rewrites worlds/judge/*.xml
from the plans in worlds/judge/plans.py (no randomness: the same bytes every time), checks each
one as the generator checks its worlds, and `--check` only compares the files with the plans.

Each world is centred on the origin with its outer walls' outer faces on the reachability
grid's edge; rooms a world does not use are solid blocks, so the grid's free floor is the
building's. The checks (worlds/clutter.py's occupancy grid, the generator's own): every free
cell, obstacles grown by 0.1 m, is reachable from every other; the spawn is at least 0.3 m
from every obstacle whatever the yaw.
"""
from __future__ import annotations

import argparse
import math
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from common.options import OneLineParser
from worlds.clutter import _clearance_grid, _connected
from worlds.generate import _geom_xml, _num
from worlds.judge import plans
from worlds.judge.parts import CLASSES, World
from worlds.layout import Geom
from worlds.params import IndoorParams

FOLDER = Path(__file__).resolve().parent
# The generator's robot and grid: 0.1 m half-width, 0.19 m hull top, 0.05 m cells.
CHECK = IndoorParams()


def world_xml(world: World) -> str:
    """The MJCF text of a judge world."""
    # No double hyphen in the comment: XML forbids it there.
    lines = [f"<!-- Held-out judge world '{world.name}' (worlds/README.md, \"Held-out judge\"): never",
             "  used for training, tuning, calibration or any design choice; only for reporting.",
             "  Written by worlds/judge/build.py (python -m worlds.judge.build); edit that, not this."]
    lines += [f"  {line}" for line in world.about]
    lines[-1] += " -->"
    lines += [f'<mujoco model="judge_{world.name}">', "  <custom>",
              f'    <numeric name="spawn" data="{_num(*world.spawn)}"/>', "  </custom>", "  <default>"]
    lines += [f'    <default class="{name}"><geom rgba="{rgba}"/></default>' for name, rgba in CLASSES.items()]
    lines += ["  </default>", "  <worldbody>", '    <light pos="0 0 6" dir="0 0 -1" directional="true"/>',
              f'    <geom name="floor" type="plane" size="{_num(world.half[0] + 1, world.half[1] + 1, 0.1)}" '
              f'rgba="0.9 0.9 0.9 1"/>']
    lines += [_geom_xml(g) for g in world.geoms]
    lines += ["  </worldbody>", "</mujoco>", ""]
    return "\n".join(lines)


def read_world(path: Path) -> tuple[tuple[float, float], tuple[float, float, float], list[Geom]]:
    """(half extents, spawn, obstacle geoms) of a judge world's MJCF file, read back from the
    file itself so the checks judge what is committed."""
    root = ET.parse(path).getroot()
    spawn = tuple(float(v) for v in root.find("custom/numeric[@name='spawn']").get("data").split())
    geoms, half = [], None
    for g in root.find("worldbody").iter("geom"):
        size = tuple(float(v) for v in g.get("size").split())
        if g.get("type") == "plane":
            # world_xml writes the floor 1 m beyond the outer walls' outer faces.
            half = (size[0] - 1, size[1] - 1)
            continue
        x, y, z = (float(v) for v in g.get("pos").split())
        w, _, _, qz = (float(v) for v in g.get("quat", "1 0 0 0").split())
        geoms.append(Geom(g.get("name"), g.get("class"), g.get("type"), x, y, z, size, 2 * math.atan2(qz, w)))
    return half, spawn, geoms


def problems(path: Path) -> list[str]:
    """What a judge world fails of the generator's checks (empty: it passes)."""
    half, spawn, geoms = read_world(path)
    gx, gy, dist = _clearance_grid(CHECK, half, geoms)
    found = []
    if not _connected(dist > CHECK.robot_half_width):
        found.append(f"{path.name}: some free floor is cut off for a {2 * CHECK.robot_half_width} m wide robot")
    # The spawn's clearance is read at its nearest cell centre, as the generator picks spawns.
    i, j = np.unravel_index(np.argmin(np.hypot(gx - spawn[0], gy - spawn[1])), gx.shape)
    need = CHECK.spawn_clearance + CHECK.robot_reach
    if dist[i, j] < need:
        found.append(f"{path.name}: spawn ({spawn[0]}, {spawn[1]}) is {dist[i, j]:.3f} m from an obstacle, "
                     f"needs {need:.3f} m")
    return found


def main(argv: list[str] | None = None) -> int:
    parser = OneLineParser(prog="python -m worlds.judge.build", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--check", action="store_true",
                        help="write nothing: exit 1 if a file differs from its plan or fails a check")
    args = parser.parse_args(argv)
    failed = []
    for world in plans.WORLDS:
        path = FOLDER / f"{world.name}.xml"
        text = world_xml(world)
        if args.check:
            if not path.is_file() or path.read_text() != text:
                failed.append(f"{path.name}: differs from worlds/judge/plans.py (run python -m worlds.judge.build)")
        else:
            path.write_text(text)
            print(f"wrote {path}", flush=True)
        if path.is_file():
            failed += problems(path)
    for line in failed:
        print(f"error: {line}", file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
