"""numba's on-disk cache: safe when several processes start together, and used by the next one."""

import json
import os
import subprocess
import sys

SCRIPT = """
import json, time
t0 = time.perf_counter()
from sphsweep.core.models import get_model
from sphsweep.core.solver import Solver, advance
from sphsweep.scenes import get_scene
case = get_scene("dam").build(get_model("wcsph"), 0.25, n_particles=60, duration=0.05)
s = Solver(case.particles, case.domain, case.params, case.emitters)
r = s.run(case.end_time)
hits = sum(advance.stats.cache_hits.values())
misses = sum(advance.stats.cache_misses.values())
print(json.dumps(dict(status=r.status, steps=r.steps, hits=hits, misses=misses,
                      seconds=time.perf_counter() - t0)))
"""


def run_many(n, cache_dir):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache_dir), NUMBA_NUM_THREADS="1")
    procs = [subprocess.Popen([sys.executable, "-c", SCRIPT], env=env, stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True) for _ in range(n)]
    outs = []
    for p in procs:
        out, err = p.communicate(timeout=900)
        assert p.returncode == 0, err[-2000:]
        outs.append(json.loads(out.strip().splitlines()[-1]))
    return outs


def test_cache_is_safe_under_concurrent_cold_starts(tmp_path):
    first = run_many(3, tmp_path)
    assert all(o["status"] == "completed" for o in first)
    # Same physics whichever process compiled: identical step counts.
    assert len({o["steps"] for o in first}) == 1
    later = run_many(1, tmp_path)[0]
    assert later["hits"] >= 1 and later["misses"] == 0, later
    assert later["steps"] == first[0]["steps"]
    print("cold starts (s):", [round(o["seconds"], 1) for o in first], "cached start (s):",
          round(later["seconds"], 2))
