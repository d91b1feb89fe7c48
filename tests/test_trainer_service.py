"""The trainer service over real Zenoh: requests good and bad, and trainer -> nav/model -> policy."""
import threading
import time

import msgpack
import pytest
from conftest import take
from test_dataset import expert, record, scan
from test_trainer import toy

from common.files import file_sha256
from common.messages import MODEL
from navpolicy.modelcard import DEFAULT_MODEL
from navpolicy.modelfile import load_model, save_model
from navpolicy.training import TrainConfig, model_card, train


def recording(path, n=40):
    msgs = []
    for k in range(n):
        msgs += [("scan", scan(k, k * 0.2, fill=0.5 + (k % 7) * 0.3), k * 0.2),
                 ("expert", expert(k, k * 0.2, 0.18, ((k % 7) - 3) * 0.3), k * 0.2)]
    return str(record(path, msgs))


def ask(bus, robot, request, timeout=10.0):
    """('ok' | 'err', decoded map) of the trainer's answer."""
    payload = request if isinstance(request, bytes) else msgpack.packb(request)
    for reply in bus.session.get(f"nav/{robot}/trainer/train", payload=payload, timeout=timeout):
        if reply.ok is not None:
            return "ok", msgpack.unpackb(reply.ok.payload.to_bytes())
        return "err", msgpack.unpackb(reply.err.payload.to_bytes())
    return None, None


def start_trainer(start_service, bus, robot, tmp_path):
    svc = start_service("trainer", "--out", str(tmp_path / "models"), "--data", str(tmp_path))
    assert bus.alive(f"nav/{robot}/alive/trainer"), svc.output()
    return svc


def test_requests_good_and_bad(bus, robot, start_service, tmp_path):
    rec = recording(tmp_path / "demo.mcap")
    unlabelled = str(record(tmp_path / "unlabelled.mcap", [("scan", scan(0, 0.0), 0.0)]))
    models = bus.listen("nav/model")
    svc = start_trainer(start_service, bus, robot, tmp_path)
    bad = [
        (b"\xc1", "not msgpack"),
        (msgpack.packb([1, 2]), "not a map"),
        ({"recordings": [rec], "epochs": 3}, "unknown field"),
        ({}, "nothing to train on"),
        ({"recordings": "demo.mcap"}, "must be a list of paths"),
        ({"recordings": [str(tmp_path / "missing.mcap")]}, "missing.mcap: no such file"),
        ({"recordings": [unlabelled]}, "no samples"),
        ({"recordings": [rec], "options": {"epochs": 0}}, "bad option: epochs must be at least 1"),
        ({"recordings": [rec], "options": {"epoch": 3}}, "unknown option"),
        ({"recordings": [rec], "options": {"join": "closest"}}, "bad option: join must be"),
        ({"recordings": [rec], "name": "../escape"}, "'name' must be"),
    ]
    for request, message in bad:
        kind, answer = ask(bus, robot, request)
        assert kind == "err" and message in answer["error"], (request, answer)
    kind, answer = ask(bus, robot, {"recordings": [rec], "name": "toy", "options": {"epochs": 2, "seed": 3}})
    assert kind == "ok" and answer["samples"] == 40, answer
    note = take(models, lambda m: m["model"] == "toy", timeout=60)
    assert note is not None, svc.output()
    MODEL.validate(note)
    assert note["path"] == str(tmp_path / "models" / "toy.pt") and file_sha256(note["path"]) == note["sha256"]
    model = load_model(note["path"], note["sha256"])
    card = model.card
    # It carries the shipped model's reference network, so the policy can serve it under u `reference`.
    assert model.reference is not None and card["reference"]["taken_from"].startswith(str(DEFAULT_MODEL))
    assert card["training"]["seed"] == 3 and card["command"].startswith(f"nav/{robot}/trainer/train request")
    status = bus.query(f"nav/{robot}/trainer/status")
    job = next(j for j in status["jobs"] if j["id"] == answer["id"])
    assert job["state"] == "done" and job["epoch"] == 2 and job["test_mse"] == pytest.approx(note["metrics"]["test_mse"])
    assert status["rejected"] == len(bad) and status["received"] == len(bad) + 1 and status["published"] == 1
    assert svc.stop() == 0


def test_trainer_to_nav_model_to_policy_swaps_under_a_running_loop(bus, robot, start_service, tmp_path):
    first = train(toy(), TrainConfig(epochs=1))
    initial = tmp_path / "initial.pt"
    save_model(initial, first.net, model_card(first, toy(), TrainConfig(epochs=1), "initial", "pytest"),
               first.novelty_reference)
    policy = start_service("policy", "--model", str(initial), "--seed", "1")
    assert bus.alive(f"nav/{robot}/alive/policy"), policy.output()
    start_trainer(start_service, bus, robot, tmp_path)
    answers = bus.listen(f"nav/{robot}/policy")
    every_answer = bus.listen(f"nav/{robot}/policy")   # take() consumes what it passes over
    models = bus.listen("nav/model")
    stop, sent = threading.Event(), []

    def drive():   # a scan every 0.1 s, as a 10 Hz loop would
        while not stop.is_set():
            bus.put(f"nav/{robot}/scan", scan(len(sent), len(sent) * 0.1, fill=1.0 + (len(sent) % 5) * 0.2))
            sent.append(len(sent))
            time.sleep(0.1)

    loop = threading.Thread(target=drive)
    loop.start()
    try:
        kind, answer = ask(bus, robot, {"recordings": [recording(tmp_path / "demo.mcap")], "name": "swapped",
                                        "options": {"epochs": 2}})
        assert kind == "ok", answer
        assert take(models, lambda m: m["model"] == "swapped", timeout=60) is not None
        assert take(answers, lambda m: m["model"] == "swapped", timeout=15) is not None, policy.output()
        time.sleep(0.5)
    finally:
        stop.set()
        loop.join()
    names = {}
    end = time.time() + 10
    while len(names) < len(sent) and time.time() < end:
        msg = take(every_answer, timeout=max(0.1, end - time.time()))
        if msg is not None:
            names[msg["seq"]] = msg["model"]
    assert sorted(set(sent) - set(names)) == []   # no scan went unanswered across the swap
    order = [names[s] for s in sorted(names)]
    switch = order.index("swapped")
    assert set(order[:switch]) <= {"initial"} and set(order[switch:]) == {"swapped"}
    status = bus.query(f"nav/{robot}/policy/status")
    assert status["swaps"] == 1 and status["model"] == "swapped" and status["dropped"] == 0
