"""compose.yaml's structure and how `wary up` plans from it (tests/test_compose_up.py runs it in Docker)."""
import argparse
import dataclasses
import subprocess
import sys

import pytest
import yaml

from common.bus import BusOptions
from common.contract import ARBITER_DEADLINE_S
from wary import stack, up
from wary.compose import COMPOSE_FILE, ROOT, ComposeError, ServiceSpec, stack_services
from wary.stack.config import service_config

DOC = yaml.safe_load(COMPOSE_FILE.read_text())


def test_one_compose_service_per_service_folder_plus_the_router():
    folders = {p.parent.name for p in (ROOT / "services").glob("*/__main__.py")}
    # The ros2 bridge is the sim's stand-in for a real robot: `wary up --ros2` puts it in the
    # sim's place (with the sim's environment and depends_on), so compose lists only the sim.
    assert set(DOC["services"]) == folders - {"ros2"} | {"zenoh"}


def test_router_is_eclipse_zenoh_without_multicast():
    router = DOC["services"]["zenoh"]
    assert router["image"].startswith("eclipse/zenoh")
    assert "--no-multicast-scouting" in router["command"]


@pytest.mark.parametrize("name", [n for n in DOC["services"] if n != "zenoh"])
def test_each_service_runs_its_package_from_the_one_image_on_the_router(name):
    svc = DOC["services"][name]
    assert svc["image"] == "wary:latest"
    assert svc["command"][:3] == ["python", "-m", f"services.{name}"]
    assert svc["environment"]["NAV_CONNECT"] == "tcp/zenoh:7447"
    # The check runs beside the service in its container, so not on the service's port.
    assert svc["healthcheck"]["test"] == ["CMD", "python", "-m", "common.health", name, "--listen", "tcp/127.0.0.1:0"]
    assert svc["depends_on"]["zenoh"]["condition"] == "service_started"


def test_depends_on_names_services_that_exist_and_have_healthchecks():
    for name, svc in DOC["services"].items():
        for dep, cond in (svc.get("depends_on") or {}).items():
            assert dep in DOC["services"], f"{name} depends on unknown {dep}"
            if cond["condition"] == "service_healthy":
                assert "healthcheck" in DOC["services"][dep]


def test_one_service_builds_the_image_from_the_dockerfile():
    # compose exports an image once per service with a build section: one is enough.
    builders = [n for n, svc in DOC["services"].items() if "build" in svc]
    assert builders == ["policy"]
    assert DOC["services"]["policy"]["build"]["context"] == "."
    text = (ROOT / "Dockerfile").read_text()
    assert text.startswith("#") and "ARG BASE=python:3.11-slim\nFROM ${BASE}\n" in text
    assert "pip install" in text


def test_the_local_file_swaps_the_router_and_the_base_image_only():
    local = yaml.safe_load((ROOT / "compose.local.yaml").read_text())
    assert set(local["services"]) == {"zenoh", "policy"}
    assert local["services"]["zenoh"]["image"] == "wary:latest"
    assert local["services"]["zenoh"]["command"][:3] == ["python", "-m", "common.router"]
    assert local["services"]["policy"] == {"build": {"args": {"BASE": "wary-base:bookworm"}, "network": "host"}}


def test_stack_order_puts_dependencies_first():
    order = [s.name for s in stack_services()]
    for spec in stack_services():
        for dep in spec.depends_on:
            assert order.index(dep) < order.index(spec.name)


def test_a_dependency_cycle_is_named(tmp_path):
    bad = tmp_path / "compose.yaml"
    bad.write_text(yaml.safe_dump({"services": {
        "a": {"command": ["x"], "depends_on": {"b": {"condition": "service_started"}}},
        "b": {"command": ["y"], "depends_on": {"a": {"condition": "service_started"}}}}}))
    with pytest.raises(ComposeError, match="cycle: a -> b -> a"):
        stack_services(bad)


def _plan(*argv, run_dir=None):
    """What the launcher plans for `wary up ARGV` (into `run_dir`, as wary up's run does)."""
    p = argparse.ArgumentParser()
    up.add_arguments(p)
    return stack.plan_services(up.config_from(p.parse_args(list(argv))), run_dir)


def test_plan_sets_the_run_s_options_in_each_config_and_uses_this_python():
    plan = {s.name: s for s in _plan("--world", "house", "--lockstep", "--spawn=-3,1,0", "--duration", "5")}
    sim = plan["sim"]
    assert sim.command[0] == sys.executable
    assert (sim.config.world, sim.config.spawn, sim.config.seed, sim.config.duration, sim.config.lockstep) == \
        ("house", "-3,1,0", 0, 5.0, True)
    # The command line is written once, from the config: it reads back to the very config.
    assert sim.command[1:3] == ["-m", "services.sim"]
    assert service_config(ServiceSpec("sim", sim.command)) == (sim.config, BusOptions())
    # README.md: 0.5 s under `wary up --lockstep`, where simulated time waits anyway.
    assert plan["arbiter"].config.deadline == 0.5
    # One --seed seeds the sim's LiDAR noise and the policy's dropout masks (issue 13, item 6).
    assert plan["policy"].config.seed == 0
    wall_clock = {s.name: s for s in _plan()}
    assert wall_clock["arbiter"].config.deadline == ARBITER_DEADLINE_S
    assert not any(a.startswith("--deadline") for a in wall_clock["arbiter"].command), \
        "a wall-clock run keeps the arbiter's own 0.1 s default"


def test_plan_passes_a_zero_seed_but_not_a_zero_duration():
    sim = next(s for s in _plan("--seed", "0", "--duration", "0") if s.name == "sim")
    assert (sim.config.seed, sim.config.duration) == (0, None)
    assert "--seed=0" in sim.command and not any(a.startswith("--duration") for a in sim.command)


def test_plan_only_skip_and_replace():
    plan = _plan("--skip", "sim", "--replace", "expert=python my_expert.py --fast")
    assert "sim" not in [s.name for s in plan]
    expert = next(s for s in plan if s.name == "expert")
    assert expert.command == [sys.executable, "my_expert.py", "--fast"] and expert.config is None
    # wary up's options for a replaced service, except those its command sets itself.
    policy = next(s for s in _plan("--seed", "4", "--replace", "policy=python -m services.policy --seed 7")
                  if s.name == "policy").command
    assert policy == [sys.executable, "-m", "services.policy", "--seed", "7"]
    sim = next(s for s in _plan("--seed", "4", "--replace", "sim=python -m services.sim --drive expert")
               if s.name == "sim").command
    assert sim == [sys.executable, "-m", "services.sim", "--drive", "expert", "--seed=4", "--duration=60.0"]
    assert [s.name for s in _plan("--only", "expert")] == ["expert"]


def test_a_service_s_options_are_read_over_compose_s_and_the_run_s_into_its_config(tmp_path):
    plan = {s.name: s for s in stack.plan_services(stack.StackConfig(lockstep=True, world="house", options={
        "sim": ("--drive", "expert", "--world=empty"), "arbiter": ("--deadline=0.4",),
        "recorder": ("--keys=a/**", "--keys", "b/**", "--robot=r2")}), tmp_path)}
    assert (plan["sim"].config.world, plan["sim"].config.drive, plan["sim"].config.lockstep) == ("empty", "expert", True)
    assert plan["arbiter"].config.deadline == 0.4, "an option given wins over the run's lockstep deadline"
    # A repeatable option's values replace compose's default; a bus option is the bus's.
    assert (plan["recorder"].config.keys, plan["recorder"].bus.robot) == (("a/**", "b/**"), "r2")
    assert plan["recorder"].command[3:] == [f"--out={tmp_path}", "--keys=a/**", "--keys=b/**", "--name=run", "--robot=r2"]
    # Each option once, with the value the service runs with.
    assert [a for a in plan["sim"].command if a.startswith("--world")] == ["--world=empty"]
    with pytest.raises(stack.LaunchError, match="^sim: argument --rate: invalid float value: 'fast'$"):
        stack.plan_services(stack.StackConfig(options={"sim": ("--rate", "fast")}))
    with pytest.raises(stack.LaunchError, match="^sim: unrecognized arguments: --nosuch$"):
        stack.plan_services(stack.StackConfig(options={"sim": ("--nosuch",)}))


@pytest.mark.parametrize("argv, problem", [
    (["--only", "nosuch"], "unknown service 'nosuch'"),
    (["--replace", "expert"], "NAME=COMMAND"),
    (["--compose", "/nonexistent/compose.yaml"], "no such file"),
])
def test_plan_errors_say_what_was_wrong(argv, problem):
    with pytest.raises(ComposeError, match=problem):
        _plan(*argv)


# What `wary up` sets in a service's config for a run of its own (wary/stack/config.py
# _settings), by argv; everything else each service runs with is compose's.
RUN_SETS = [
    ((), {"sim": {"seed": 0, "duration": 60.0}, "policy": {"seed": 0}, "recorder": {"name": "run"}}),
    (("--world", "house", "--spawn=-1,0.5,0", "--seed", "3", "--duration", "5", "--lockstep", "--mode", "safety",
      "--samples", "7", "--model", str(ROOT / "models" / "seed-phase2.5.pt")),
     {"sim": {"world": "house", "spawn": "-1,0.5,0", "seed": 3, "duration": 5.0, "lockstep": True},
      "policy": {"seed": 3, "samples": 7, "model": str(ROOT / "models" / "seed-phase2.5.pt")},
      "arbiter": {"mode": "safety", "deadline": 0.5}, "recorder": {"name": "run"}}),
]


@pytest.mark.parametrize("argv, run_sets", RUN_SETS)
def test_compose_and_wary_up_run_each_service_with_the_same_config_but_the_fields_the_run_sets(tmp_path, argv,
                                                                                               run_sets):
    compose = stack_services()
    planned = _plan(*argv, run_dir=tmp_path)
    assert [s.name for s in planned] == [s.name for s in compose]
    # The recorder writes into the run's folder, not compose's volume.
    run_sets = {**run_sets, "recorder": {**run_sets["recorder"], "out": str(tmp_path)}}
    for spec, ours in zip(compose, planned):
        theirs, bus = service_config(spec)
        assert ours.bus == bus == BusOptions(), spec.name
        assert ours.config == dataclasses.replace(theirs, **run_sets.get(spec.name, {})), spec.name
        assert (ours.environment, ours.depends_on) == (spec.environment, spec.depends_on), spec.name
        # What it is started with reads back to that config.
        assert service_config(ServiceSpec(spec.name, ours.command)) == (ours.config, bus), spec.name


def test_print_config_shows_every_option_of_every_service_and_starts_nothing(tmp_path):
    from services.sim.config import SimConfig

    done = subprocess.run([sys.executable, "-m", "wary.cli", "up", "--print-config", "--mode", "safety", "--lockstep",
                           "--physics-dt", "0.005", "--runs", str(tmp_path)], capture_output=True, text=True,
                          timeout=120, cwd=ROOT)
    assert done.returncode == 0, done.stderr
    shown = yaml.safe_load(done.stdout)
    assert list(shown) == [s.name for s in _plan()]
    assert (shown["arbiter"]["mode"], shown["arbiter"]["deadline"], shown["policy"]["uncertainty"]) == \
        ("safety", 0.5, "reference")
    assert shown["sim"]["physics_dt"] == 0.005
    assert list(shown["sim"]) == [f.name for f in dataclasses.fields(SimConfig)]
    assert list(tmp_path.iterdir()) == [], "a run folder was made"
