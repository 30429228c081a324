"""numba's on-disk cache: the first run of a fresh cache and every later one give bit-identical
results; several processes may start together; a folder that cannot be written is never
replaced by numba's own unkeyed one beside the sources."""

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

ROOT = Path(__file__).resolve().parents[2]
# A Fig. 1 dam at its default 500 particles for 2 √(L/g): on ebc35c3 a run that compiled and a
# run that loaded the cache parted at t = 0.08 s (1 ulp in the accelerations, then the splash).
CASE = ["+scenario=dam", "viscosity=0.25", "scenario.duration=2", "scenario.output_every=0.1",
        "recording=false", "progress=false", "snapshots=2"]


def start(cache_dir, out):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache_dir), NUMBA_NUM_THREADS="1", HYDRA_FULL_ERROR="0")
    return subprocess.Popen([sys.executable, "-m", "sphsweep", *CASE, f"hydra.run.dir={out}"],
                            cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def finish(proc):
    out, err = proc.communicate(timeout=900)
    assert proc.returncode == 0, err[-3000:]
    return err


@pytest.mark.slow  # three processes, two of them compiling: 66–69 s on 2 cores, the default run's slowest
def test_compile_then_load_gives_bit_identical_diagnostics(tmp_path):
    cache = tmp_path / "cache"
    # Two cold starts together on one empty cache folder (a parallel sweep's workers), then a
    # third process that only loads.
    t0 = time.perf_counter()
    first = [start(cache, tmp_path / f"cold{k}") for k in range(2)]
    errs = [finish(p) for p in first]
    cold = time.perf_counter() - t0
    # One of them compiled (in a child process, under the cache folder's lock), the other waited.
    assert sum("compiling the solver once (1–2 min" in e for e in errs) == 1, errs
    # ... and the other said what it waited for (a silent minute looks like a hang).
    assert sum("another process is compiling the solver" in e for e in errs) == 1, errs
    t0 = time.perf_counter()
    later = start(cache, tmp_path / "warm")
    assert "compiling" not in finish(later)
    warm = time.perf_counter() - t0
    runs = [xr.open_dataset(tmp_path / d / "diagnostics.nc").load() for d in ("cold0", "cold1", "warm")]
    for ds in runs[1:]:
        assert ds.attrs["steps"] == runs[0].attrs["steps"]
        for name in runs[0].data_vars:
            if name != "wall_time":
                np.testing.assert_array_equal(ds[name].values, runs[0][name].values, err_msg=name)
    print(f"cold starts together: {cold:.0f} s; a cached start: {warm:.1f} s")


def _jit_probe(tmp_path, env_extra, tmp_dir):
    """Import the jit policy under env_extra with tmp_dir as the system's temporary folder, compile
    a function from a module in tmp_path; return (its stderr, the CACHE_DIR it chose, the files
    numba wrote beside the module)."""
    mod = tmp_path / "probe_mod.py"
    mod.write_text("from sphsweep.core.jit import jit\n\n@jit\ndef f(x):\n    return x + 1.0\n")
    code = ("import sys, tempfile; tempfile.gettempdir = lambda: %r; sys.path.insert(0, %r); "
            "import probe_mod, sphsweep.core.jit as J; probe_mod.f(1.0); print(J.CACHE_DIR)"
            % (str(tmp_dir), str(tmp_path)))
    env = dict(os.environ, **env_extra)
    r = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    beside = [p.name for p in (tmp_path / "__pycache__").glob("*.nb*")] if (tmp_path / "__pycache__").exists() else []
    return r.stderr, r.stdout.strip().splitlines()[-1], beside


def test_unwritable_cache_falls_back_to_a_keyed_folder_or_none(tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder")
    # NUMBA_CACHE_DIR below a file cannot be made (root ignores permission bits; this it cannot).
    err, chosen, beside = _jit_probe(tmp_path, {"NUMBA_CACHE_DIR": str(blocker / "cache")},
                                     tmp_path / "tmp")
    assert chosen.startswith(str(tmp_path / "tmp")) and "/core-" in chosen, chosen
    assert "cannot be written" in err and not beside
    # Nothing writable at all: no cache, one warning line, and nothing beside the sources.
    err, chosen, beside = _jit_probe(tmp_path, {"NUMBA_CACHE_DIR": str(blocker / "cache")},
                                     blocker / "tmp")
    assert chosen == "None"
    warning = [line for line in err.splitlines() if "no writable numba cache folder" in line]
    assert len(warning) == 1, err
    assert not beside, beside


def test_variants_of_one_factory_have_distinct_names():
    """Compiled code is named by qualname and a per-process counter, so two variants of one factory
    compiled by separate processes could share a symbol, and a process that loads both would run
    one for the other (a dam with av = δ = 0 diverged in 3 steps after a Müller-kernel run in the
    same process, measured before the fix). jit() puts the variant's key in the qualname."""
    from sphsweep.core.passes import PairSwitches, pair_pass
    from sphsweep.core.rhs import make_rhs, switches
    from sphsweep.core.models import get_model, params
    from sphsweep.core.state import Domain

    a = PairSwitches(True, True, 2, True, True, False, False, False, True, False)
    b = a._replace(wendland=False)
    names = {pair_pass(s).py_func.__qualname__ for s in (a, b)}
    assert len(names) == 2 and all(n.startswith("pair_pass.<locals>.kernel_") for n in names), names
    assert pair_pass(a).py_func.__qualname__ == pair_pass(PairSwitches(*a)).py_func.__qualname__
    dom = Domain(0.0, 1.0, 0.0, 1.0)
    rhs = {make_rhs(switches(params(get_model(m), dx=0.05, mu=0.25, domain=dom, expected_speed=1.0)))
           .py_func.__qualname__ for m in ("wcsph", "paper")}
    assert len(rhs) == 2, rhs


def test_a_compile_marker_belongs_to_one_checkout_and_one_cpu():
    """numba's cache is per source folder and CPU: a marker made by another checkout of the same
    sources, or on another CPU, must not stop this one from compiling in the child."""
    from sphsweep.core.jit import _cpu_key, variant_key

    here = variant_key("[1, 2]")
    assert here == variant_key("[1, 2]")
    assert here != variant_key("[1, 3]")
    assert here != variant_key("[1, 2]", source_dir="/elsewhere/sphsweep/core")
    assert here != variant_key("[1, 2]", cpu=_cpu_key()[:1] + ("another-cpu",) + _cpu_key()[2:])


PARALLEL_PROBE = '''import numba
import numpy as np
from sphsweep.core.jit import jit, pjit


@pjit
def inner(a):
    for i in numba.prange(a.shape[0]):
        a[i] = 2.0 * i


@jit
def outer(a):
    inner(a)
    return a.sum()
'''


def test_a_caller_of_cached_parallel_code_loads_in_a_fresh_process(tmp_path):
    """A jit function compiled where its pjit callee came from the cache is stored without numba's
    note to start the threading layer (numba issues #8578, #9938); a fresh process that loads it
    first crashed with SIGSEGV (`build_grid` over `_assign_cells`: verification.py after a test run,
    measured). Three processes on one empty cache: the callee alone, the caller compiled over the
    cached callee, the caller loaded."""
    (tmp_path / "parallel_probe.py").write_text(PARALLEL_PROBE)
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"), NUMBA_NUM_THREADS="2",
               PYTHONPATH=os.pathsep.join([str(tmp_path), str(ROOT), os.environ.get("PYTHONPATH", "")]))
    env.pop("SPHSWEEP_NO_WARMUP", None)
    hits = []
    for name, fn in [("inner", "inner"), ("outer compiled", "outer"), ("outer loaded", "outer")]:
        code = (f"import numpy as np, parallel_probe as P; a = np.zeros(10); P.{fn}(a); "
                f"print(a.sum(), sum(P.{fn}.stats.cache_hits.values()))")
        r = subprocess.run([sys.executable, "-X", "faulthandler", "-c", code], cwd=tmp_path, env=env,
                           capture_output=True, text=True, timeout=300)
        assert r.returncode == 0, f"{name}: exit {r.returncode} (-11 is SIGSEGV)\n{r.stderr[-2000:]}"
        total, hit = r.stdout.split()[-2:]
        assert float(total) == 90.0, (name, r.stdout)
        hits.append(int(hit))
    # Compiled, compiled, loaded: the third process ran the code the second one stored.
    assert hits == [0, 0, 1], hits
