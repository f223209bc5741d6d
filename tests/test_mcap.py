"""MCAP logs: a run's file read back with the mcap reader: topics, counts and values."""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

import supertwist as st
from supertwist.cli import main
from supertwist.errors import ConfigError
from supertwist.run import run_scenario
from supertwist.sim.mcap_log import TOPICS


def read(path: Path) -> dict[str, list]:
    out: dict[str, list] = defaultdict(list)
    with open(path, "rb") as fh:
        reader = make_reader(fh, decoder_factories=[DecoderFactory()])
        for schema, channel, message, msg in reader.iter_decoded_messages():
            out[channel.topic].append((message.log_time, schema.name, msg))
    return out


def test_cli_run_writes_an_mcap_whose_values_are_the_results_arrays(tmp_path):
    log = tmp_path / "run.mcap"
    code = main(["run", "panda-enc16", "--set", "duration=0.3", "--out", str(tmp_path / "r"),
                 "--mcap", str(log), "--quiet", "--no-figures"])  # fmt: skip
    assert code == 0
    r = st.SimResult.load(tmp_path / "r")
    got = read(log)
    assert set(got) == set(TOPICS)
    N = len(r.t)
    for topic, msgs in got.items():
        assert len(msgs) == N, topic
        assert all(schema == TOPICS[topic] for _, schema, _ in msgs)
        stamps = np.array([t for t, _, _ in msgs]) * 1e-9
        np.testing.assert_allclose(stamps, r.t, atol=1e-9)

    def rows(topic: str, field: str) -> np.ndarray:
        return np.array([list(getattr(m, field)) for _, _, m in got[topic]])

    # float64 fields: exact
    assert np.array_equal(rows("/supertwist/measured", "position"), r.q_meas)
    assert np.array_equal(rows("/supertwist/estimated", "position"), r.q_hat)
    assert np.array_equal(rows("/supertwist/estimated", "velocity"), r.v_hat)
    assert np.array_equal(rows("/supertwist/true", "velocity"), r.v)
    assert np.array_equal(rows("/supertwist/effort_command", "effort"), r.tau)
    assert np.array_equal(rows("/supertwist/reference", "positions"), r.q_des)
    assert np.array_equal(rows("/supertwist/reference", "accelerations"), r.a_des)
    names = got["/supertwist/measured"][0][2].name
    assert list(names) == r.joint_names
    # the health of every period: one status per joint, innovation as recorded, no fault
    health = [m for _, _, m in got["/supertwist/health"]]
    assert all(len(h.status) == r.dof for h in health)
    assert all(s.level in (0, 1) for h in health for s in h.status)
    innov = np.array([[float(s.values[0].value) for s in h.status] for h in health])
    assert health[0].status[0].values[0].key == "innovation [rad]"
    assert innov.max() > 0 and np.all(innov < 0.1)


def test_to_mcap_without_a_health_log_uses_the_result_and_marks_a_failure(tmp_path):
    sc = st.load_scenario("paper", ["duration=0.02"])
    r = st.simulate(sc)
    r.meta["failure"] = "stopped for the test"
    got = read(r.to_mcap(tmp_path / "p.mcap"))
    health = [m for _, _, m in got["/supertwist/health"]]
    assert len(health) == len(r.t)
    gap = np.array([[float(s.values[0].value) for s in h.status] for h in health])
    np.testing.assert_allclose(gap, np.abs(r.q_meas - r.q_hat), rtol=0, atol=0)
    assert [s.level for s in health[-1].status] == [2, 2]
    assert health[-1].status[0].message == "stopped for the test"
    assert all(s.level == 0 for s in health[-2].status)


def test_mcap_path_is_checked_before_the_run(tmp_path):
    with pytest.raises(ConfigError, match="does not exist"):
        run_scenario("paper", tmp_path / "o", ["duration=0.01"], mcap=tmp_path / "no/x.mcap")
    assert not (tmp_path / "o").exists()  # nothing was written
    with pytest.raises(ConfigError, match="must be a file path"):
        run_scenario("paper", tmp_path / "o", ["duration=0.01"], mcap=tmp_path)


def test_recording_the_health_does_not_change_the_run(tmp_path):
    a = run_scenario("panda-enc16", tmp_path / "a", ["duration=0.2"], progress=False,
                     figures=False, mcap=tmp_path / "a.mcap")  # fmt: skip
    b = run_scenario("panda-enc16", tmp_path / "b", ["duration=0.2"], progress=False,
                     figures=False)  # fmt: skip
    assert np.array_equal(a.result.tau, b.result.tau)
    assert np.array_equal(a.result.q, b.result.q)
