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
    base = row["float64"]
    for name in ("float64", "float64_pad8", "float32", "float32_pad16"):
        assert row[name]["ms"] > 0
        assert row[name]["ratio_float64_over_this"] == pytest.approx(base["ms"] / row[name]["ms"])
    # Padding only adds candidates (beyond h, weighing nothing).
    assert base["candidates_per_particle"] <= row["float32_pad16"]["candidates_per_particle"]
    # The loops sum the same pairs: float32's 6e-8 rounding over ~70 candidates and the
    # divergence's cancellation left 8e-6 of the largest result at 10,000 particles (measured); a
    # loop that summed other pairs, or kept float64 somewhere, would be far off or exactly equal.
    for name in ("float32", "float32_pad16"):
        assert 0 < row[name]["max_relative_difference"] < 1e-4
