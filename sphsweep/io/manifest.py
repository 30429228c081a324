"""Which cases a sweep ran: one small JSON file per job under `<sweep>/.sweeps/<sweep id>/`.

A sweep folder can hold cases of earlier sweeps (another list of values, a key added or dropped);
the gather must take exactly the cases of the sweep just run. Each job of a multirun writes its
entry (case folder, status, result key, coordinates) when it claims its case folder and again when
it ends, under its own name (`job-<n>.json`), so jobs of any launcher (basic, joblib, submitit,
SLURM) never write the same file. The sweep id is made once per launch in the launching process
(app/callbacks.py) and reaches the jobs in the environment (SPHSWEEP_SWEEP_ID).

Every write goes through a temporary name and a rename: an entry is whole or absent.
"""

import json
import os
import time
import uuid
from pathlib import Path

ENV = "SPHSWEEP_SWEEP_ID"
FOLDER = ".sweeps"


def new_sweep_id() -> str:
    """A sortable, unique id: the launch time and 8 random hex digits."""
    return time.strftime("%Y%m%dT%H%M%S") + "-" + uuid.uuid4().hex[:8]


def write_json_atomic(path: Path, data) -> None:
    """Write JSON to path through a temporary name in the same folder and a rename."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    try:
        tmp.write_text(json.dumps(data, indent=1, default=str))
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


class Membership:
    """One job's entry in one sweep's manifest."""

    def __init__(self, sweep_dir: Path, sweep_id: str, job: int):
        self.sweep_dir = Path(sweep_dir)
        self.folder = self.sweep_dir / FOLDER / sweep_id
        self.job = int(job)
        self.path = self.folder / f"job-{self.job}.json"

    def relative(self, case_dir: Path) -> str:
        """A case folder relative to the sweep folder (as the manifest stores it)."""
        case_dir = Path(case_dir).resolve()
        try:
            return str(case_dir.relative_to(self.sweep_dir.resolve()))
        except ValueError:
            return str(case_dir)

    def others(self) -> list[dict]:
        """The entries of this sweep's other jobs."""
        return [e for e in read_entries(self.folder) if e.get("job") != self.job]

    def write(self, **entry) -> None:
        write_json_atomic(self.path, dict(entry, job=self.job))


def read_entries(folder: Path) -> list[dict]:
    """Every readable entry of one sweep's manifest folder, by job number."""
    out = []
    for p in sorted(Path(folder).glob("job-*.json")):
        try:
            out.append(json.loads(p.read_text()))
        except (OSError, ValueError):
            continue
    return sorted(out, key=lambda e: e.get("job", 0))


def latest_sweep(sweep_dir: Path) -> Path | None:
    """The manifest folder of the newest sweep launched into sweep_dir, or None."""
    root = Path(sweep_dir) / FOLDER
    if not root.is_dir():
        return None
    folders = sorted(p for p in root.iterdir() if p.is_dir())
    return folders[-1] if folders else None
