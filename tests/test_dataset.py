"""Extraction of training arrays from real MCAP files (written by the recorder's own writer)."""
import math

import msgpack
import numpy as np
import pytest

from common.messages import EPISODE, EXPERT, POLICY, SCAN, pack_ranges
from navpolicy.dataset import Dataset, DatasetError, ExtractOptions, concat, extract, load
from navpolicy.preprocess import Preprocessing, preprocess
from services.recorder.recorder import RunFile, publish_time

BEAMS = 360


def scan(seq, stamp, fill=1.0, beams=BEAMS):
    ranges = np.full(beams, fill, np.float32)
    ranges[0] = np.inf
    return SCAN.encode({"seq": seq, "stamp": stamp, "angle_min": 0.0, "angle_increment": 2 * math.pi / beams,
                        "range_min": 0.12, "range_max": 3.5, "ranges": pack_ranges(ranges)})


def expert(seq, stamp, v, w):
    return EXPERT.encode({"seq": seq, "stamp": stamp, "v": v, "w": w})


def policy(seq, stamp, u):
    return POLICY.encode({"seq": seq, "stamp": stamp, "v": 0.1, "w": 0.0, "sigma_v": u, "sigma_w": 0.0,
                          "u": u, "samples": 20, "model": "m", "infer_ms": 1.0})


def episode(stamp):
    return EPISODE.encode({"event": "start", "stamp": stamp, "world": "empty", "seed": 0, "reason": "start"})


def record(path, messages):
    """messages: (topic, payload, log_time_s) on robot r1, stamped as the recorder stamps them."""
    f = RunFile(str(path), {"test": "1"})
    for topic, payload, t in messages:
        try:
            decoded = msgpack.unpackb(payload)
        except Exception:
            decoded = None
        f.write(f"nav/r1/{topic}", int(t * 1e9), publish_time(decoded, int(t * 1e9)), payload)
    f.close()
    return path


def test_seq_join_pairs_each_scan_with_the_expert_command_of_its_seq(tmp_path):
    msgs = [("episode", episode(0.0), 0.0)]
    for k in range(5):
        msgs += [("scan", scan(k, k * 0.2, fill=1 + k * 0.1), k), ("policy", policy(k, k * 0.2, 0.01 * k), k)]
    # Labels out of order and one missing (seq 3): pairing is by seq, not by arrival.
    msgs += [("expert", expert(k, k * 0.2, 0.1, 0.5 * k), 10 + k) for k in (4, 0, 2, 1)]
    data = extract(record(tmp_path / "a.mcap", msgs), cache=None)
    assert data.seq.tolist() == [0, 1, 2, 4]
    assert data.y[:, 1].tolist() == [0.0, 0.5, 1.0, 2.0]
    assert np.allclose(data.u, [0.0, 0.01, 0.02, 0.04])
    assert data.report.scans == 5 and data.report.kept == 4 and data.report.dropped == {"no expert label": 1}
    expected = preprocess(np.frombuffer(SCAN.decode(scan(1, 0.2, fill=1.1))["ranges"], "<f4"), 0.12, Preprocessing())
    assert np.array_equal(data.x[1], expected) and data.x[1, 0] == 1.0   # +inf -> max range -> 1


def test_pairs_never_cross_episodes(tmp_path):
    # Two sim runs in one file: seq restarts, and the second run's label 0 belongs to its own scan 0.
    msgs = [("episode", episode(0.0), 0.0), ("scan", scan(0, 0.0), 0.1), ("expert", expert(0, 0.0, 0.1, 1.0), 0.2),
            ("episode", episode(0.0), 1.0), ("scan", scan(0, 0.0), 1.1), ("expert", expert(0, 0.0, 0.1, 2.0), 1.2),
            ("scan", scan(1, 0.2), 1.3)]
    data = extract(record(tmp_path / "b.mcap", msgs), cache=None)
    assert data.y[:, 1].tolist() == [1.0, 2.0] and data.report.dropped == {"no expert label": 1}


def test_nearest_time_join_within_tolerance(tmp_path):
    # A teleop-like stream at its own rate and seq numbering.
    msgs = [("scan", scan(k, k * 0.2), k * 0.2) for k in range(4)]
    msgs += [("expert", expert(100 + j, 0.03 + j * 0.5, 0.1, float(j)), 5.0) for j in range(2)]  # 0.03, 0.53
    path = record(tmp_path / "c.mcap", msgs)
    data = extract(path, ExtractOptions(join="stamp", tolerance=0.1), cache=None)
    # scan 0 (t 0.0) <- label at 0.03; scan 3 (t 0.6) <- 0.53; scans 1 (0.2) and 2 (0.4) are > 0.1 away.
    assert data.seq.tolist() == [0, 3] and data.y[:, 1].tolist() == [0.0, 1.0]
    assert data.report.dropped == {"beyond tolerance": 2}
    wide = extract(path, ExtractOptions(join="stamp", tolerance=0.2), cache=None)
    assert wide.seq.tolist() == [0, 1, 2, 3] and wide.y[:, 1].tolist() == [0.0, 0.0, 1.0, 1.0]
    # By receipt time every label came at 5.0 s: all far from the scans.
    assert len(extract(path, ExtractOptions(join="log", tolerance=0.1), cache=None)) == 0


def test_drops_are_counted_by_reason(tmp_path):
    msgs = [("scan", scan(0, 0.0), 0.0), ("scan", scan(1, 0.2, beams=180), 0.1), ("scan", b"\x01garbage", 0.2),
            ("scan", scan(0, 0.0), 0.3), ("expert", expert(0, 0.0, 0.1, 0.0), 0.4),
            ("expert", expert(1, 0.2, 0.1, 0.0), 0.5), ("expert", msgpack.packb({"seq": 2}), 0.6),
            ("expert", expert(9, 1.8, 0.1, 0.0), 0.7)]
    data = extract(record(tmp_path / "d.mcap", msgs), cache=None)
    assert len(data) == 1
    assert data.report.as_dict() == {"scans": 4, "kept": 1, "dropped": {"bad beam count": 1, "invalid scan": 1,
                                                                      "duplicate seq": 1},
                                     "invalid_labels": 1, "unused_labels": 2, "notes": []}


def test_cache_is_keyed_by_file_and_options_and_datasets_round_trip(tmp_path):
    path = record(tmp_path / "e.mcap", [("scan", scan(0, 0.0), 0.0), ("expert", expert(0, 0.0, 0.1, 0.3), 0.1)])
    first = extract(path, cache=tmp_path / "cache")
    assert len(list((tmp_path / "cache").glob("*.npz"))) == 1
    again = extract(path, cache=tmp_path / "cache")
    assert again.sha256() == first.sha256() and again.sources == first.sources
    extract(path, ExtractOptions(join="stamp"), cache=tmp_path / "cache")
    assert len(list((tmp_path / "cache").glob("*.npz"))) == 2
    saved = tmp_path / "labels.npz"
    both = concat([first, first])
    both.save(saved)
    back = load([saved, path], cache=None)
    assert len(back) == 3 and back.origin.tolist() == [0, 1, 2] and back.sha256() == concat([both, first]).sha256()


def test_bad_inputs_are_named(tmp_path):
    with pytest.raises(DatasetError, match="no such file"):
        load([tmp_path / "missing.mcap"])
    (tmp_path / "junk.mcap").write_bytes(b"not mcap")
    with pytest.raises(DatasetError, match="not an MCAP file"):
        load([tmp_path / "junk.mcap"], cache=None)
    empty = record(tmp_path / "empty.mcap", [("scan", scan(0, 0.0), 0.0)])
    with pytest.raises(DatasetError, match="no samples.*1 no expert label"):
        load([empty], cache=None)
    (tmp_path / "none").mkdir()
    with pytest.raises(DatasetError, match="holds no .mcap"):
        load([tmp_path / "none"])
    with pytest.raises(ValueError, match="join must be"):
        ExtractOptions(join="nearest")
    assert isinstance(load([empty, record(tmp_path / "ok.mcap", [("scan", scan(0, 0.0), 0.0),
                                                                ("expert", expert(0, 0.0, 0.1, 0.0), 0.0)])],
                           cache=None), Dataset)
