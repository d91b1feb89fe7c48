"""common/options.py: each converted service's command line, --config FILE and README table
come from its config dataclass."""
import dataclasses
import subprocess
import sys
import typing

import pytest

from common import options
from common.options import readme_tables
from services.arbiter.config import ArbiterConfig
from services.arbiter.service import parse_args as arbiter_args
from services.expert.config import ExpertConfig
from services.policy.config import PolicyConfig
from services.recorder.config import RecorderConfig
from services.ros2.config import Ros2Config
from services.safety.config import SafetyConfig
from services.sim.config import SimConfig
from services.trainer.config import TrainerConfig
from tests.conftest import ROOT

# service -> its config class
CONVERTED = {"safety": SafetyConfig, "arbiter": ArbiterConfig, "recorder": RecorderConfig,
             "trainer": TrainerConfig, "expert": ExpertConfig,
             "ros2": Ros2Config, "policy": PolicyConfig,
             "sim": SimConfig}


def test_every_service_has_its_config_and_the_launcher_knows_it():
    from wary.stack.config import CONFIG_CLASSES

    folders = {p.parent.name for p in (ROOT / "services").glob("*/__main__.py")}
    assert set(CONVERTED) == folders
    assert {name: cls.__name__ for name, cls in CONVERTED.items()} == CONFIG_CLASSES


@pytest.mark.parametrize("name", CONVERTED)
def test_every_field_has_a_type_a_default_and_a_doc_and_the_config_is_frozen(name):
    cls = CONVERTED[name]
    assert cls.__dataclass_params__.frozen
    hints = typing.get_type_hints(cls)
    for f in dataclasses.fields(cls):
        assert hints[f.name] and f.metadata["doc"], f.name


@pytest.mark.parametrize("name", CONVERTED)
def test_the_readme_table_is_the_generated_one(name):
    text = (ROOT / "services" / name / "README.md").read_text()
    assert f"<!-- options: services.{name}.config." in text
    assert readme_tables(text) == text, f"run python -m common.options services/{name}/README.md"


def test_the_command_line_overrides_the_config_file_and_to_argv_gives_the_config_back(tmp_path):
    path = tmp_path / "arbiter.yaml"
    path.write_text("mode: safety\ndeadline: 1\nshield: 'off'\n")
    config, matrix, args = arbiter_args(["--config", str(path), "--mode", "passthrough", "--robot", "r1"])
    assert config == ArbiterConfig(mode="passthrough", deadline=1.0, shield="off")
    assert args.robot == "r1" and not hasattr(args, "mode")
    assert arbiter_args(options.to_argv(config))[0] == config
    assert options.to_argv(ArbiterConfig()) == []
    assert options.to_argv(SafetyConfig(fleet=True)) == ["--fleet"]
    assert options.to_argv(RecorderConfig(out="runs", keys=("nav/**", "0/**"))) == ["--out=runs", "--keys=nav/**",
                                                                                   "--keys=0/**"]


def test_a_required_option_may_come_from_the_file_and_is_named_when_missing(tmp_path):
    from services.recorder.service import parse_args as recorder_args

    path = tmp_path / "recorder.yaml"
    path.write_text("out: runs\nkeys: [nav/**, 0/**]\n")
    assert recorder_args(["--config", str(path)])[0] == RecorderConfig(out="runs", keys=("nav/**", "0/**"))
    done = subprocess.run([sys.executable, "-m", "services.recorder"], capture_output=True, text=True,
                          timeout=60, cwd=ROOT)
    assert done.returncode == 2 and done.stderr == "error: the following arguments are required: --out\n"


@pytest.mark.parametrize("text, problem", [
    ("mood: full\n", "unknown key 'mood' (known: deadline, mode, matrix, shield, recovery, stuck_after, fleet)"),
    ("deadline: soon\n", "deadline must be float, got 'soon'"),
    ("- full\n", "must be a map of option names to values"),
    ("mode: yolo\n", "unknown --mode 'yolo'"),
    ("recovery: maybe\n", "--recovery must be on or off, got 'maybe'"),
    ("stuck_after: 0\n", "--stuck-after must be a positive number of seconds"),
])
def test_a_bad_config_file_is_one_line_naming_what_is_wrong_and_exit_2(tmp_path, text, problem):
    path = tmp_path / "arbiter.yaml"
    path.write_text(text)
    done = subprocess.run([sys.executable, "-m", "services.arbiter", "--config", str(path)],
                          capture_output=True, text=True, timeout=60, cwd=ROOT)
    assert done.returncode == 2 and done.stdout == "", done
    assert done.stderr.count("\n") == 1 and problem in done.stderr, done.stderr


def test_the_help_shows_each_option_with_its_default():
    done = subprocess.run([sys.executable, "-m", "services.safety", "--help"],
                          capture_output=True, text=True, timeout=60, cwd=ROOT)
    assert done.returncode == 0
    assert "--risk-profile NAME" in done.stdout and "(default footprint)" in done.stdout
    assert "--config FILE" in done.stdout and "risk_profile: ... for --risk-profile" in done.stdout
    assert "--robot" in done.stdout
    done = subprocess.run([sys.executable, "-m", "services.ros2", "--help"], capture_output=True, text=True,
                          timeout=60, cwd=ROOT)
    assert "the robot's ROS_DOMAIN_ID (default 0)" in done.stdout, "a default of 0 is shown like any other"
