"""supertwist latency: the paced loop's report, its table, its options and its errors."""

from __future__ import annotations

import re

import numpy as np
import pytest

from supertwist.cli import main
from supertwist.errors import ConfigError
from supertwist.latency import format_report, measure_latency


@pytest.fixture(scope="module")
def report():
    return measure_latency("paper-tuned", 400, gc_mode="default", warmup=50)


def test_report_times_every_call_in_order(report):
    r = report
    assert r.calls == 400 and r.update_us.shape == (400,) and r.late_us.shape == (400,)
    p = r.percentiles(r.update_us)
    assert 0 < p["p50"] <= p["p99"] <= p["p99.9"] <= p["max"] == r.update_us.max()
    assert r.period_us == pytest.approx(100.0)  # paper-tuned runs at 10 kHz
    assert 0 <= r.overruns <= r.calls
    assert r.overruns == int(np.count_nonzero(r.late_us + r.update_us > r.period_us))
    assert sum(r.gc_runs) >= 0 and r.gc_mode == "default"


def test_printed_table_has_the_percentiles_and_a_histogram_of_every_call(report):
    text = format_report(report)
    assert re.search(r"^update\s+[\d.]+\s+[\d.]+\s+[\d.]+\s+[\d.]+$", text, re.M)
    assert "p99.9" in text and "load average" in text
    counts = [int(m.group(1)) for m in re.finditer(r"us\s+#*\s+(\d+)$", text, re.M)]
    assert sum(counts) == report.calls


def test_cli_prints_the_table_and_writes_json(tmp_path, capsys):
    js = tmp_path / "lat.json"
    assert main(["latency", "paper-tuned", "--calls", "200", "--gc", "disable",
                 "--json", str(js)]) == 0  # fmt: skip
    out = capsys.readouterr().out
    assert "supertwist latency paper-tuned: 200 updates" in out and "gc disable" in out
    assert '"calls": 200' in js.read_text()


def test_bad_options_are_refused_with_the_fix(capsys):
    with pytest.raises(ConfigError, match="gc mode"):
        measure_latency("paper", 10, gc_mode="sometimes")  # type: ignore[arg-type]
    with pytest.raises(ConfigError, match="load must be"):
        measure_latency("paper", 10, load=-1)
    assert main(["latency", "paper", "--calls", "10", "--cpu", "4096"]) == 2
    assert "may run on CPUs" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["latency", "paper", "--calls", "0"])
