"""The float32 proxy benchmark (sphsweep/bench/float32.py) measures what it says (slow: two
compiles of the proxy loop and a 300-step dam)."""

import json

import pytest

from sphsweep.bench import float32

pytestmark = pytest.mark.slow


def test_float32_proxy_writes_both_timings_and_agrees_to_float32_precision(tmp_path):
    out = tmp_path / "f32.jsonl"
    float32.main(["--n", "500", "--threads", "1", "--repeats", "1", "--out", str(out)])
    (row,) = [json.loads(line) for line in out.read_text().splitlines()]
    assert row["threads"] == 1 and row["n_fluid"] > 400
    assert row["float64_ms"] > 0 and row["float32_ms"] > 0
    assert row["ratio_64_over_32"] == pytest.approx(row["float64_ms"] / row["float32_ms"])
    # The two loops sum the same pairs: float32's 6e-8 rounding over ~80 candidates and the
    # divergence's cancellation left 8e-6 of the largest result at 10,000 particles (measured); a
    # loop that summed other pairs, or kept float64 somewhere, would be far off or exactly equal.
    assert 0 < row["max_relative_difference"] < 1e-4
