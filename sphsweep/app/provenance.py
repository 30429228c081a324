"""What made a result: the package's sources, the versions of what it runs on, and the key that
joins them with a case's resolved config.

A finished case is reused (skipped on a re-run) only when its stored `result_key` equals the key
of the case about to run:

    result_key = sha256(resolved config, sources hash, versions)

- the resolved config: `RunConfig.resolved()`, every value that determines the results (the scene
  and all its parameters, every model field, μ, the recording and snapshot settings), run
  switches (config.SWITCHES) left out;
- the sources hash: every file of the installed `sphsweep` package (its .py sources and data
  files), so an edit of a scene, the diagnostics or the I/O reruns the case, as an edit of the core
  does;
- the versions: Python, numpy, numba, llvmlite, xarray, netCDF4, rerun-sdk, hydra-core, and the
  package's own.
"""

import functools
import hashlib
import json
import platform
import subprocess
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1]


@functools.lru_cache(maxsize=4)
def sources_hash(root: Path = PACKAGE) -> str:
    """sha256 (16 hex digits) of every file of the sphsweep package (root): relative paths and bytes."""
    digest = hashlib.sha256()
    for path in sorted(Path(root).rglob("*")):
        if not path.is_file() or "__pycache__" in path.parts or path.suffix in (".pyc", ".nbi", ".nbc"):
            continue
        digest.update(str(path.relative_to(root)).encode())
        digest.update(b"\0")
        digest.update(path.read_bytes())
        digest.update(b"\0")
    return digest.hexdigest()[:16]


@functools.lru_cache(maxsize=1)
def versions() -> dict:
    """The versions a result depends on."""
    import hydra
    import llvmlite
    import netCDF4
    import numba
    import numpy
    import rerun
    import xarray

    from .. import __version__

    return dict(sphsweep=__version__, python=platform.python_version(), numpy=numpy.__version__,
                numba=numba.__version__, llvmlite=llvmlite.__version__, xarray=xarray.__version__,
                netCDF4=netCDF4.__version__, rerun_sdk=rerun.__version__,
                hydra_core=hydra.__version__)


def result_key(resolved: dict) -> str:
    """The key of a case's results (module docstring): 32 hex digits."""
    text = json.dumps(dict(config=resolved, sources=sources_hash(), versions=versions()),
                      sort_keys=True, default=repr)
    return hashlib.sha256(text.encode()).hexdigest()[:32]


def git_revision() -> str:
    """The commit of the source tree, when it is a git checkout (informative: not part of the key,
    which hashes the files themselves)."""
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True, timeout=5,
                             cwd=PACKAGE)
        return out.stdout.strip() if out.returncode == 0 else ""
    except (OSError, subprocess.SubprocessError):
        return ""
