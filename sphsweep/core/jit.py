"""The one jit policy of the core: every compiled function goes through `jit` or `pjit`.

Decided once, here:
- ``cache=True``: compiled code is stored on disk beside the sources (or under NUMBA_CACHE_DIR), so a
  second process starts without compiling. numba writes its cache files under a temporary name and
  renames them, so workers of a parallel sweep that start together at worst compile twice; they never
  read half a file (tests/unit/test_jit_cache.py starts several processes at once on one cache dir).
- ``fastmath`` without ``nnan``/``ninf``: the divergence guards test ``np.isfinite``, and the full
  fastmath set lets LLVM assume that never fails (tests/unit/test_solver.py::test_guard_non_finite).
- The cache lives in a folder named after a hash of every source file of the core. numba checks
  only the file of the function it loads, so a cached caller would keep running an old callee after
  an edit or an upgrade; a new hash means a clean cache. The base folder is NUMBA_CACHE_DIR, else
  $XDG_CACHE_HOME/sphsweep (else ~/.cache/sphsweep).
- ``pjit`` adds ``parallel=True`` for the pair loops only; the thread count is numba's
  (``numba.set_num_threads``), chosen by the caller.
"""

import functools
import hashlib
import os
from pathlib import Path

import numba

FASTMATH = frozenset({"nsz", "arcp", "contract", "afn", "reassoc"})


@functools.lru_cache(maxsize=1)
def source_hash() -> str:
    """A hash of numba's version and this package's sources: it keys the cache folder, and the
    app compares it before reusing a finished case's results."""
    digest = hashlib.sha256(numba.__version__.encode())
    for path in sorted(Path(__file__).parent.glob("*.py")):
        digest.update(path.name.encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def _cache_dir() -> str:
    base = os.environ.get("NUMBA_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache"), "sphsweep")
    return os.path.join(base, "core-" + source_hash())


CACHE_DIR = _cache_dir()
numba.config.CACHE_DIR = CACHE_DIR


def jit(fn=None, **kwargs):
    """Compile `fn` in nopython mode with the project's cache and fastmath policy."""
    opts = dict(cache=True, fastmath=set(FASTMATH), nogil=True)
    opts.update(kwargs)
    if fn is None:
        return lambda f: numba.njit(**opts)(f)
    return numba.njit(**opts)(fn)


def pjit(fn=None, **kwargs):
    """As `jit`, with ``parallel=True`` for loops written with ``numba.prange``."""
    return jit(fn, parallel=True, **kwargs)
