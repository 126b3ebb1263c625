"""simulate, read_session and report: against the CLI and an independent MCAP reader."""

import collections
import json
import os

import numpy as np
import pytest
from mcap.reader import make_reader

import rehab_layout as rl

START_S = 1_700_000_000


def topic_counts(path):
    with open(path, "rb") as f:
        return collections.Counter(ch.topic for _, ch, _ in make_reader(f).iter_messages())


def test_simulate_writes_the_cli_log_byte_for_byte(cli, tmp_path):
    ours = tmp_path / "python.mcap"
    theirs = tmp_path / "cli.mcap"
    report = rl.simulate(ours, mode="medium", reps=2, seed=7, start_ns=START_S * 10**9)
    ref = cli("simulate", "--mode", "medium", "--reps", "2", "--seed", "7",
              "--start-time", str(START_S), "--out", str(theirs))
    assert ours.read_bytes() == theirs.read_bytes()
    ref["file"] = report["file"]
    assert report == ref


def test_simulate_in_a_station_writes_the_cli_log_byte_for_byte(cli, repo, tmp_path):
    scenario = repo / "data" / "scenarios" / "clinic-h170.toml"
    ours = tmp_path / "python.mcap"
    theirs = tmp_path / "cli.mcap"
    rl.simulate(ours, reps=1, seed=7, base=[0.35, 0.45, 0.0], scenario=scenario,
                start_ns=START_S * 10**9)
    cli("simulate", "--reps", "1", "--seed", "7", "--base", "0.35,0.45,0", "--scenario",
        str(scenario), "--start-time", str(START_S), "--out", str(theirs))
    assert ours.read_bytes() == theirs.read_bytes()
    counts = topic_counts(ours)
    # The station's scene: the frame tree with the patient's arm, and the scene's solids.
    assert counts["/tf"] > 0 and counts["/scene"] > 0
    assert "/robot/joints" in rl.read_session(ours)


def test_read_session_arrays_match_an_independent_reader(tmp_path):
    path = tmp_path / "s.mcap"
    rl.simulate(path, mode="easy", reps=1, seed=3, start_ns=START_S * 10**9)
    log = rl.read_session(path)
    counts = topic_counts(path)
    n = len(log["/handle/pose"]["t"])
    for topic in ["/handle/pose", "/patient/force", "/robot/force", "/exercise/state"]:
        assert counts[topic] == n, topic
        assert all(len(v) == n for v in log[topic].values()), topic
    assert log["messages"] == sum(counts.values())
    assert len(log["/robot/joints"]["t"]) == counts["/robot/joints"]
    t = log["/handle/pose"]["t"]
    assert np.all(np.diff(t) > 0)
    # 500 Hz control, every step logged.
    np.testing.assert_allclose(np.diff(t), 1 / log["config"]["rate_hz"], rtol=1e-6)
    assert log["start_ns"] == START_S * 10**9
    assert set(log["/exercise/state"]["phase"]) <= {"setup", "hold", "guided", "return", "done"}


def test_read_session_reads_json_channels_as_the_mcap_reader_decodes_them(repo):
    path = repo / "crates" / "cli" / "tests" / "golden" / "session-seed7-json-state.mcap"
    log = rl.read_session(path)
    with open(path, "rb") as f:
        states = [
            json.loads(m.data)
            for _, ch, m in make_reader(f).iter_messages(topics=["/exercise/state"])
        ]
    assert ch_encoding(path, "/exercise/state") == "json"
    assert log["/exercise/state"]["phase"] == [s["phase"] for s in states]
    np.testing.assert_array_equal(log["/exercise/state"]["repetition"], [s["repetition"] for s in states])
    np.testing.assert_array_equal(log["/exercise/state"]["saturated"], [s["saturated"] for s in states])


def ch_encoding(path, topic):
    with open(path, "rb") as f:
        for _, ch, _ in make_reader(f).iter_messages(topics=[topic]):
            return ch.message_encoding


def test_report_matches_the_cli(cli, tmp_path):
    paths = []
    for i, mode in enumerate(["easy", "hard"]):
        p = tmp_path / f"{mode}.mcap"
        rl.simulate(p, mode=mode, reps=1, seed=i, scene=False, start_ns=START_S * 10**9)
        paths.append(p)
    got = rl.report(paths)
    ref = cli("report", *map(str, paths))
    assert got["sessions"] == ref["sessions"]
    assert [m["mode"] for m in got["modes"]] == ["easy", "hard"]


def test_simulate_refuses_to_replace_a_folder_and_keeps_a_file_on_bad_input(tmp_path):
    folder = tmp_path / "log.mcap"
    folder.mkdir()
    with pytest.raises(ValueError, match="not a regular file"):
        rl.simulate(folder)
    keep = tmp_path / "keep.mcap"
    keep.write_bytes(b"precious")
    with pytest.raises(ValueError, match="mode"):
        rl.simulate(keep, mode="extreme")
    with pytest.raises(ValueError, match="repetitions"):
        rl.simulate(keep, reps=0)
    with pytest.raises(ValueError, match="base: 2 values"):
        rl.simulate(keep, base=[0.3, 0.4])
    with pytest.raises(ValueError, match="scene"):
        rl.simulate(keep, robot="ur5e", scene=False)
    with pytest.raises(ValueError, match="nope"):
        rl.simulate(keep, robot="nope")
    assert keep.read_bytes() == b"precious"
    assert sorted(os.listdir(tmp_path)) == ["keep.mcap", "log.mcap"]


def test_bad_logs_raise_value_error(tmp_path):
    junk = tmp_path / "junk.mcap"
    junk.write_bytes(b"not an mcap file")
    with pytest.raises(ValueError, match="junk.mcap"):
        rl.read_session(junk)
    with pytest.raises(ValueError, match="missing.mcap"):
        rl.report([tmp_path / "missing.mcap"])
    with pytest.raises(ValueError, match="no session logs"):
        rl.report([])
