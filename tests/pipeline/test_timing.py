"""The jobs' phase timings (scallop.pipeline.timing): the arithmetic the benchmark reads."""

from __future__ import annotations

import json
import subprocess
import sys
import time

from scallop.pipeline.timing import Stopwatch, process_age_s, union_length, write_timings


def test_union_length_merges_nested_and_overlapping_spans():
    # a trace nested in another, an overlap, a disjoint span: (0, 4) u (3, 5) u (7, 8)
    assert union_length([(0.0, 4.0), (1.0, 2.0), (3.0, 5.0), (7.0, 8.0)]) == 6.0
    assert union_length([]) == 0.0


def test_phase_leaves_out_the_compilation_seen_during_it():
    watch = Stopwatch()
    with watch.phase("integration"):
        now = time.time()
        watch.spans += [(now - 0.05, now), (now - 0.04, now - 0.01)]  # 50 ms, nested
        time.sleep(0.1)
    assert abs(watch.seconds["compile"] - 0.05) < 1e-6  # the nested span counts once
    assert 0.05 <= watch.seconds["integration"] < 0.5  # slept 0.1 s, less the 0.05 s
    assert watch.cpu_seconds["integration"] < 0.05  # it slept


def test_process_age_counts_from_the_process_start():
    code = ("import time; time.sleep(0.5); from scallop.pipeline.timing import process_age_s; "
            "print(process_age_s())")
    start = time.perf_counter()
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert 0.5 <= float(out) <= time.perf_counter() - start + 0.02  # clock ticks: 10 ms
    assert process_age_s() > 0


def test_timings_file_holds_the_phases_and_the_instants(tmp_path):
    watch = Stopwatch()
    watch.add("balance", 1.5)
    watch.count("compiled")
    before = time.time()
    write_timings(tmp_path / "t.json", watch, points=3, started_unix_s=before - 2)
    record = json.loads((tmp_path / "t.json").read_text())
    assert record["seconds"] == {"balance": 1.5} and record["counts"] == {"compiled": 1}
    assert record["points"] == 3 and before <= record["ended_unix_s"] <= time.time()
