"""The one jit policy of the core: every compiled function goes through `jit` or `pjit`.

Decided once, here:
- ``fastmath`` without ``nnan``/``ninf``: the divergence guards test ``np.isfinite``, and the full
  fastmath set lets LLVM assume that never fails (tests/unit/test_solver.py::test_guard_non_finite).
  ``reassoc`` stays: without it the pair loops do not vectorise (the force pass at 10k particles,
  2 threads: 1.14 ms with it, 2.73 ms without, measured in one run).
- ``cache=True``, in a folder keyed by a hash of every source file of the core (numba checks only
  the file of the function it loads, so a cached caller would keep running an old callee after
  an edit; a new hash means a clean folder). The base folder is NUMBA_CACHE_DIR, else
  $XDG_CACHE_HOME/sphsweep (else ~/.cache/sphsweep); if it cannot be written, a keyed folder under
  the system's temporary folder; if none can, no cache at all, and one warning line. Never
  numba's own fallback beside the sources (`__pycache__`), which no hash keys.
- **Every process runs the cached code, never code compiled in-process.** With ``parallel`` and
  ``reassoc`` together, the code numba runs right after compiling a pair loop and the code it
  stores in the cache are two separately optimised copies of the parfor, which LLVM may
  reassociate differently: they differ in the last bit (a dam case's accelerations by 2e-16
  m/s² after 20 steps), and a splashing flow amplifies that (final kinetic energy 12.84 against
  12.37 J/m at 6 s). So `ensure_cached` compiles in a child process (one at a time per cache
  folder, under a file lock) and the caller then loads what the child stored: the first run of a
  fresh checkout and every later one execute the same machine code
  (tests/unit/test_jit_cache.py requires bit-identical diagnostics from both).
- ``pjit`` adds ``parallel=True`` for the pair loops only; the thread count is numba's
  (``numba.set_num_threads``), chosen by the caller.
- Every load from the cache starts numba's threading layer first (`ThreadedCache`): numba 0.68
  starts it only for a cached function whose own record says it runs parallel code, and a
  function compiled where its parallel callee was loaded from the cache gets no such record
  (numba issues #8578, #4807, #9938); its first call in a fresh process then jumps into a
  threading layer that was never started (a SIGSEGV in ``build_grid``, measured).
"""

import functools
import hashlib
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numba
from numba.core.caching import FunctionCache
from numba.core.dispatcher import Dispatcher

FASTMATH = frozenset({"nsz", "arcp", "contract", "afn", "reassoc"})
# Set in the warm-up child (and by anyone who wants in-process compiles, e.g. to profile).
NO_WARMUP_ENV = "SPHSWEEP_NO_WARMUP"


@functools.lru_cache(maxsize=1)
def source_hash() -> str:
    """A hash of numba's version and the core's sources: it keys the cache folder."""
    digest = hashlib.sha256(numba.__version__.encode())
    root = Path(__file__).parent
    for path in sorted(root.rglob("*.py")):
        digest.update(path.relative_to(root).as_posix().encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def _writable(folder: str) -> bool:
    """True if folder exists (or can be made) and a file can be written in it."""
    try:
        os.makedirs(folder, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=folder, prefix=".write-test-"):
            pass
        return True
    except OSError:
        return False


def _warn(message: str) -> None:
    """One line on stderr (a Python warning would add the source line under it)."""
    print(f"sphsweep: warning: {message}", file=sys.stderr, flush=True)


def _cache_dir() -> str | None:
    """The keyed cache folder this process uses, or None (no cache; warned once)."""
    key = "core-" + source_hash()
    base = os.environ.get("NUMBA_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache"), "sphsweep")
    first = os.path.join(base, key)
    if _writable(first):
        return first
    uid = os.getuid() if hasattr(os, "getuid") else "user"
    second = os.path.join(tempfile.gettempdir(), f"sphsweep-cache-{uid}", key)
    if _writable(second):
        _warn(f"the numba cache folder {first} cannot be written; caching in {second}")
        return second
    _warn(f"no writable numba cache folder ({first}, {second}): every process compiles the solver "
          "itself (15–40 s on 2 cores for each combination of terms)")
    return None


CACHE_DIR = _cache_dir()
if CACHE_DIR is not None:
    numba.config.CACHE_DIR = CACHE_DIR


def _stable(value):
    """A description of a closure variable that is the same in every process (see StableCache)."""
    if isinstance(value, Dispatcher):
        f = value.py_func
        return ("jit", f.__module__, f.__qualname__,
                tuple(_stable(c.cell_contents) for c in (f.__closure__ or ())))
    if isinstance(value, tuple):
        return (type(value).__name__,) + tuple(_stable(v) for v in value)
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    raise TypeError(f"a compiled closure captures {value!r}: only compiled functions, tuples and "
                    "scalars have a cache key that is the same in every process")


class ThreadedCache(FunctionCache):
    """numba's cache, which starts numba's threading layer before it hands out loaded code.

    numba records the parallel backend's start-up (``reload_init``) in a compiled function only
    when the function, or a callee compiled in the same process, holds parallel code: a callee
    loaded from the cache brings its code into the caller's library but not its record. So
    `build_grid` (jit) compiled in a process that loaded `_assign_cells` (pjit) from the cache
    was stored without the record, and a fresh process whose first compiled call was that stored
    `build_grid` crashed in its parfor, the thread pool never started (tests/unit/
    test_jit_cache.py::test_a_caller_of_cached_parallel_code_loads_in_a_fresh_process).
    Starting the layer is idempotent and costs nothing once started; the core's pair loops
    start it in every run anyway.
    """

    def load_overload(self, sig, target_context):
        # Before the load, not after: the loaded machine code is linked as it loads, and the parfor
        # entry points (numba_parallel_for, ...) are defined for the linker only by the start-up;
        # started afterwards, the first call still jumps to an unresolved address (measured).
        numba.get_num_threads()  # starts the threading layer if it is not running
        return super().load_overload(sig, target_context)


class StableCache(ThreadedCache):
    """numba's cache for a closure, keyed by what its closure variables are, not how they pickle.

    numba keys a cached closure by the pickled bytes of its closure variables, and a compiled
    function pickles with a random uuid: a kernel built by a factory around another compiled
    function (rhs.py, integrators.py) would miss the cache in every new process. Here a captured
    compiled function is named by its module, qualified name and its own captured values,
    recursively; stale code is not a concern, since the folder is keyed by the sources' hash.
    """

    def _index_key(self, sig, codegen):
        f = self._py_func
        cells = tuple(c.cell_contents for c in (f.__closure__ or ()))
        digest = lambda b: hashlib.sha256(b).hexdigest()  # noqa: E731
        return (sig, codegen.magic_tuple(),
                (digest(f.__code__.co_code), digest(repr(_stable(cells)).encode())))


def jit(fn=None, **kwargs):
    """Compile `fn` in nopython mode with the project's cache and fastmath policy."""
    opts = dict(cache=CACHE_DIR is not None, fastmath=set(FASTMATH), nogil=True)
    opts.update(kwargs)

    def compile_(f):
        if f.__closure__:
            # A variant's machine code is named after its qualified name and a per-process counter:
            # two variants of one factory, compiled by separate processes and loaded into a third,
            # could carry the same symbol, and the linker would run one for the other (a dam run
            # diverged in 3 steps on another variant's kernel, measured). The variant's own key in
            # its name keeps every symbol distinct.
            cells = tuple(c.cell_contents for c in f.__closure__)
            f.__qualname__ += "_" + hashlib.sha256(repr(_stable(cells)).encode()).hexdigest()[:12]
        d = numba.njit(**opts)(f)
        if opts["cache"]:
            d._cache = StableCache(f) if f.__closure__ else ThreadedCache(f)
        return d

    return compile_ if fn is None else compile_(fn)


def pjit(fn=None, **kwargs):
    """As `jit`, with ``parallel=True`` for loops written with ``numba.prange``."""
    return jit(fn, parallel=True, **kwargs)


_WARMED: set = set()


def variant_key(payload: str, source_dir: str | None = None, cpu: tuple | None = None) -> str:
    """The marker key of a variant (its switch tuple's JSON) compiled from source_dir for cpu.

    numba files a cached function under its source folder's path and checks the CPU it was built
    for: a marker left by another checkout of the same sources, or by another node's CPU, says
    nothing about this one's (a second checkout then compiled in-process, and its first run
    differed in the last bits from the cached code's, measured). The key holds both.
    """
    where = (source_dir or os.path.dirname(os.path.abspath(__file__)), cpu or _cpu_key())
    return hashlib.sha256((payload + repr(where)).encode()).hexdigest()[:16]


def _cpu_key() -> tuple:
    """The target numba compiles for here (triple, CPU name, features): part of its cache key."""
    from numba.core.registry import cpu_target

    return tuple(cpu_target.target_context.codegen().magic_tuple())


def ensure_cached(variant) -> None:
    """Before a variant's first compiled call in this process: make sure the cache holds it (compile
    it in a child process if not), so that this process loads it instead of compiling it (see the
    module notes: the copy compiled in-process may differ in the last bit from the cached one).

    variant: the switch tuple of the compiled code to run (rhs.Switches), which the child rebuilds
    from its JSON. A marker file per variant records that the child compiled it into this folder.
    Without a cache, or in the warm-up child itself, nothing is done.
    """
    if CACHE_DIR is None or os.environ.get(NO_WARMUP_ENV):
        return
    payload = json.dumps(variant)
    key = variant_key(payload)
    if key in _WARMED:
        return
    _WARMED.add(key)
    marker = Path(CACHE_DIR) / f".compiled-{key}"
    if marker.exists():
        return
    with open(os.path.join(CACHE_DIR, ".compile.lock"), "a") as lock:
        try:
            import fcntl

            try:
                fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                # Not a silent minute: say whom this process waits for.
                print(f"sphsweep: another process is compiling the solver into {CACHE_DIR}; "
                      "waiting for it", file=sys.stderr, flush=True)
                fcntl.flock(lock, fcntl.LOCK_EX)  # released when the file closes
        except ImportError:  # no flock (Windows): at worst two processes compile at once
            pass
        if marker.exists():  # another process compiled it while this one waited
            return
        # The first compile into an empty cache folder is the longest (docs/speed.md: 63 s of a
        # 69 s dam case on the shared 2-core machine, 2 min with another case beside it); each
        # further combination of terms 15–40 s.
        first = not any(Path(CACHE_DIR).glob(".compiled-*"))
        print(f"sphsweep: compiling the solver once ({'1–2 min' if first else '15–40 s'} on "
              f"2 cores), into {CACHE_DIR}; later runs load it in about a second",
              file=sys.stderr, flush=True)
        env = dict(os.environ, NUMBA_CACHE_DIR=os.path.dirname(CACHE_DIR), **{NO_WARMUP_ENV: "1"})
        done = subprocess.run([sys.executable, "-m", "sphsweep.core.warmup", payload], env=env,
                              capture_output=True, text=True)
        if done.returncode != 0:
            tail = (done.stderr or done.stdout).strip().splitlines()[-1:] or ["no output"]
            _warn(f"the compile in a child process failed ({tail[0]}); compiling in this process")
            return
        marker.touch()
