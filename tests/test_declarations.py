"""Each service's declared inputs and outputs, held against the documents that describe the
stack: the contract's key table, the README's service table and graph, and compose.yaml."""
import importlib
import re
from pathlib import Path

import pytest
import yaml
import zenoh

ROOT = Path(__file__).resolve().parents[1]
CONTRACT = (ROOT.parent / "shared" / "contract" / "CONTRACT.md").read_text()
README = (ROOT / "README.md").read_text()
COMPOSE = yaml.safe_load((ROOT / "compose.yaml").read_text())

# Where each service declares itself; wary.adversary stands in for the policy.
MODULES = {"sim": "services.sim.service", "policy": "services.policy.service",
           "safety": "services.safety.service", "arbiter": "services.arbiter.service",
           "expert": "services.expert.service", "recorder": "services.recorder.service",
           "trainer": "services.trainer.service", "adversary": "wary.adversary"}
NODES = {name: importlib.import_module(module).NODE for name, module in MODULES.items()}
STACK = [n for n in NODES if n != "adversary"]
ROBOT = "r7"


def concrete(key: str) -> str:
    """A declared key (`nav/{robot}/scan`) or a contract key (`nav/<r>/scan`) for one robot."""
    return key.replace("{robot}", ROBOT).replace("<r>", ROBOT)


def meet(a: str, b: str) -> bool:
    return zenoh.KeyExpr(concrete(a)).intersects(zenoh.KeyExpr(concrete(b)))


def short(key: str) -> str:
    """The README's name for a key: the topic for a per-robot key, else the key itself."""
    m = re.fullmatch(r"nav/(\{robot\}|\*)/(.+)", key)
    return m.group(2) if m else key


def contract_keys() -> dict[str, tuple[str, set[str]]]:
    """key -> (publisher, required fields), from the contract's Messages table."""
    rows = {}
    for line in CONTRACT.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 4 and cells[0].startswith("`nav/"):
            required = re.sub(r"\([^)]*\)", "", cells[3])   # drop "(`start` or `end`)", "(rad)"
            rows[cells[0].strip("`")] = (cells[1], set(re.findall(r"`(\w+)`", required)))
    return rows


KEYS = contract_keys()


def readme_table() -> dict[str, tuple[set[str], set[str]]]:
    """service -> (what it reads, what it publishes), the names in backticks."""
    table = {}
    for line in README.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 4 and re.fullmatch(r"`\w+`", cells[0]) and "README" in cells[3]:
            table[cells[0].strip("`")] = (set(re.findall(r"`([^`]+)`", cells[1])),
                                          set(re.findall(r"`([^`]+)`", cells[2])))
    return table


def readme_graph() -> str:
    stack = README[README.index("## The stack"):]
    return stack[stack.index("```") + 3:stack.index("```", stack.index("```") + 3)]


def test_the_contract_table_is_parsed_whole():
    assert len(KEYS) == 9
    assert KEYS["nav/<r>/scan"] == ("sim", {"seq", "stamp", "angle_min", "angle_increment",
                                            "range_min", "range_max", "ranges"})
    assert KEYS["nav/<r>/episode"][1] == {"event", "stamp", "world", "seed", "reason"}


@pytest.mark.parametrize("key", sorted(KEYS))
def test_each_contract_key_is_written_by_its_publisher_and_no_one_else(key):
    publisher = KEYS[key][0]
    writers = {node.service for node in NODES.values()
               for out in node.outputs.values() if meet(out.key, key)}
    assert writers == {publisher}


@pytest.mark.parametrize("name", sorted(NODES))
def test_every_declared_key_is_the_contracts_with_its_required_fields(name):
    node = NODES[name]
    for out in node.outputs.values():
        match = [k for k in KEYS if meet(out.key, k)]
        assert len(match) == 1, f"{name} writes {out.key}, which the contract does not list"
        publisher, required = KEYS[match[0]]
        assert publisher == node.service, f"{name} writes {out.key}, the contract's {publisher}'s key"
        assert {f.name for f in out.message.fields if not f.optional} == required
    for inp in node.inputs.values():
        written = [k for k in KEYS if meet(inp.key, k)]
        assert written, f"{name} reads {inp.key}, which no service of the contract writes"
        if inp.message is not None:
            assert len(written) == 1
            assert {f.name for f in inp.message.fields if not f.optional} == KEYS[written[0]][1]


def test_the_readme_table_lists_each_service_with_what_it_declares():
    table = readme_table()
    assert set(table) == set(STACK)
    for name in STACK:
        node = NODES[name]
        reads, publishes = table[name]
        declared_reads = {short(i.key) for i in node.inputs.values()} | {short(q) for q in node.queryables.values()}
        assert declared_reads == reads, name
        assert {short(o.key) for o in node.outputs.values()} == publishes, name


def test_the_readme_graph_names_every_key_between_services_and_no_other():
    graph = readme_graph()
    words = set(re.findall(r"[\w/<>*]+", graph.replace(",", " ")))
    declared = {short(o.key) for n in STACK for o in NODES[n].outputs.values()}
    declared |= {short(i.key) for n in STACK for i in NODES[n].inputs.values()}
    # A bare topic name in the graph continues a `nav/<r>/` list (odom, collision, episode).
    mentioned = {w.removeprefix("nav/<r>/") for w in words if w.startswith("nav/")}
    assert mentioned <= declared, mentioned - declared
    assert all(k in words or f"nav/<r>/{k}" in words for k in declared), declared - words
    for name in STACK:
        assert name in words


def test_compose_runs_every_declared_service():
    assert set(COMPOSE["services"]) - {"zenoh"} == set(STACK)
    for name in STACK:
        assert NODES[name].service == name


def test_the_sims_drive_key_in_compose_is_a_declared_input_written_by_a_compose_service():
    command = COMPOSE["services"]["sim"]["command"]
    drive = command[command.index("--drive") + 1]
    key = NODES["sim"].inputs[drive].key
    assert KEYS[key.replace("{robot}", "<r>")][0] in COMPOSE["services"]


def test_the_sim_waits_in_compose_for_exactly_the_services_that_read_its_scans():
    # compose.yaml: "the sim starts ticking only once its consumers listen".
    waits = {dep for dep, cond in COMPOSE["services"]["sim"]["depends_on"].items()
             if cond["condition"] == "service_healthy"}
    readers = {n for n in STACK if n != "sim"
               and any(meet(i.key, "nav/<r>/scan") for i in NODES[n].inputs.values())}
    assert waits == readers


def test_control_inputs_are_rings_and_the_recorder_a_blocking_fifo():
    # README: "a ring for control inputs, a blocking FIFO for the recorder".
    for name, node in NODES.items():
        for inp in node.inputs.values():
            assert inp.overflow == ("block" if name == "recorder" else "drop_oldest"), (name, inp)
            assert (inp.message is None) == (name == "recorder"), (name, inp)


def test_the_adversary_honours_the_policys_part_of_the_contract():
    adversary, policy = NODES["adversary"], NODES["policy"]
    assert adversary.service == "policy"
    assert adversary.outputs == policy.outputs
    assert adversary.inputs["scan"].key == policy.inputs["scan"].key
