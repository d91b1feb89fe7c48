"""common/contract.py, common/files.py and common/host.py: the contract's constants as the
contract states them, and the helpers every command shares."""
import os
import re
import stat
from pathlib import Path

import pytest

from common import contract, keys
from common.files import atomic_write
from common.host import describe, machine

CONTRACT = (Path(__file__).resolve().parents[2] / "shared" / "contract" / "CONTRACT.md").read_text()
FLAT = " ".join(CONTRACT.split())   # the contract's sentences wrap over lines


def test_levels_and_thresholds_are_the_contracts():
    assert contract.LEVELS == ("low", "medium", "high")
    m = re.search(r"`high` for risk >= ([\d.]+), `medium` for ([\d.]+) <= risk", FLAT)
    assert (contract.RISK_HIGH, contract.RISK_MEDIUM) == (float(m[1]), float(m[2])) == (0.85, 0.50)
    m = re.search(r"uncertainty `high` for u >= ([\d.]+), `medium` for ([\d.]+) <= u", FLAT)
    assert (contract.U_HIGH, contract.U_MEDIUM) == (float(m[1]), float(m[2])) == (0.15, 0.10)
    assert "`none` when uncertainty is not used" in FLAT and contract.NO_LEVEL == "none"


def test_modes_worlds_robot_and_keys_are_the_contracts():
    assert f"`--mode {'|'.join(contract.MODES)}`" in FLAT
    assert "(`empty`, `house`, `turtlebot3_world`, or an MJCF file" in FLAT
    assert contract.WORLDS == ("empty", "house", "turtlebot3_world")
    assert f"| `--robot NAME` | `NAV_ROBOT` | `{contract.DEFAULT_ROBOT}` |" in FLAT
    assert f"`{keys.train('<r>')}` takes a msgpack map" in FLAT
    assert set(contract.REASONS) == set(re.findall(r"`(ok|stale|invalid)` when", FLAT))


def test_the_seed_bands_are_the_readmes():
    # README: "the seed's bands (risk 1.0 below 0.05 m, 0.5 below 0.10 m, 0.1 below 0.20 m)".
    assert contract.SEED_BANDS == ((0.05, 1.0), (0.10, 0.5), (0.20, 0.1))


def test_an_atomic_write_appears_whole_and_readable_by_all(tmp_path):
    path = tmp_path / "sub" / "model.pt"
    with atomic_write(path) as f:
        f.write(b"half")
        assert not path.exists()   # nothing at the path until the file is complete
        f.write(b" and the rest")
    assert path.read_bytes() == b"half and the rest"
    assert stat.S_IMODE(path.stat().st_mode) == 0o644
    with atomic_write(tmp_path / "t.csv", text=True) as f:
        f.write("a,b\r\n")
    assert (tmp_path / "t.csv").read_bytes() == b"a,b\r\n"


def test_a_failed_atomic_write_leaves_the_old_file_and_no_litter(tmp_path):
    path = tmp_path / "model.pt"
    path.write_bytes(b"old")
    with pytest.raises(RuntimeError):
        with atomic_write(path) as f:
            f.write(b"new, half")
            raise RuntimeError("disk full")
    assert path.read_bytes() == b"old" and os.listdir(tmp_path) == ["model.pt"]


def test_the_machine_is_described_with_its_cpu_cores_and_load():
    m = machine()
    assert m["cpu"] and m["cores"] == os.cpu_count() and len(m["load_at_start"]) == 3
    assert describe(m) == f"{m['cpu']}, {os.cpu_count()} cores"
