"""The README's way to a `my_building.xml`, run as written in a fresh folder: the commands
of its block after "`my_building.xml` is the building", with .venv/bin/ the checkout's."""
from __future__ import annotations

import re
import shlex
import subprocess
import sys
from pathlib import Path

from tests.conftest import ROOT


def readme_world_commands() -> list[str]:
    text = (ROOT / "README.md").read_text()
    after = text[text.index("`my_building.xml` is the building"):]
    block = re.search(r"```sh\n(.*?)```", after, re.S)[1]
    return [line.split("  #")[0].strip() for line in block.splitlines() if line.strip()]


def test_the_readme_says_how_to_make_my_building_xml_and_its_commands_work(tmp_path):
    text = (ROOT / "README.md").read_text()
    assert "worlds/README.md" in text and "services/sim/README.md#worlds" in text
    commands = readme_world_commands()
    assert any("worlds.generate" in c for c in commands), commands
    venv_bin = Path(sys.executable).parent
    for command in commands:
        argv = [str(venv_bin / a.removeprefix(".venv/bin/")) if a.startswith(".venv/bin/") else a
                for a in shlex.split(command.split(" > ")[0])]
        done = subprocess.run(argv, cwd=tmp_path, capture_output=True, text=True, timeout=120)
        assert done.returncode == 0, (command, done.stderr)
    world = tmp_path / "my_building.xml"
    assert world.is_file() and "<mujoco" in world.read_text()
