"""The SLURM preset (conf/hydra/launcher/slurm.yaml) on a real SLURM: one node, this machine.

`make test-slurm` (root, Debian/Ubuntu: it installs slurmctld, slurmd, slurm-client and munge with
apt-get when they are missing) runs these; the default run leaves them out (marker `slurm`). The
fixture starts munged, slurmctld and slurmd as root on localhost, everything (key, sockets, state,
spool, logs) under a temporary folder and on ports of their own, so that it touches no /etc/slurm
or /etc/munge and no SLURM already running; it stops them after the module.

The cluster is set up the way a site's is, not the way the preset wants: its one partition is not
the default (a job must name it: hydra.launcher.partition) and allows 15 minutes (the preset's 60
are refused at submission: EnforcePartLimits), so the tests also show what a user sets on the
command line. There is no accounting database (slurmdbd needs MySQL): `sacct` answers "accounting
storage is disabled", and submitit, which polls it, waits for each job's result file instead
(it logs a warning per poll); a job that dies without one would leave the launcher waiting, so the
sweeps here run under a timeout.
"""

import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest
import xarray as xr

pytestmark = pytest.mark.slurm

ROOT = Path(__file__).resolve().parents[2]
PARTITION = "sphsweep-test"
# Two short dam cases, a few seconds each once compiled.
CASES = ["+scenario=dam", "viscosity=0.25,2.5", "scenario.n_particles=120", "scenario.duration=0.8",
         "scenario.output_every=0.1", "snapshots=2", "progress=false"]
# What the cluster needs from the command line: its partition, a time limit within its 15 minutes,
# and, on a 2-core node, one core and 1 GB a case so that both run at once.
SLURM = ["hydra/launcher=slurm", f"hydra.launcher.partition={PARTITION}",
         "hydra.launcher.timeout_min=5", "hydra.launcher.mem_gb=1"]
TOOLS = ("munged", "slurmctld", "slurmd", "sbatch", "sinfo", "scontrol")
# Per-case numbers that measure the machine, not the physics.
TIMINGS = {"wall_time", "total_wall_time", "stepping_wall_time", "compile_time", "case_dir"}


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _tail(path: Path, n: int = 30) -> str:
    if not path.exists():
        return f"({path} does not exist)"
    return f"--- {path}\n" + "\n".join(path.read_text(errors="replace").splitlines()[-n:])


class Cluster:
    """A one-node SLURM under `root`: env (SLURM_CONF set) for clients, logs for failure messages."""

    def __init__(self, root: Path):
        self.root = root
        self.env = dict(os.environ, SLURM_CONF=str(root / "slurm.conf"))
        self.logs = [root / "munge" / "munged.log", root / "log" / "slurmctld.log",
                     root / "log" / "slurmd.log"]

    def run(self, *cmd: str, check: bool = True) -> subprocess.CompletedProcess:
        return subprocess.run(cmd, env=self.env, capture_output=True, text=True, timeout=60,
                              check=check)

    def diagnose(self) -> str:
        """The logs' last lines, for an assertion message."""
        return "\n".join(_tail(p) for p in self.logs)


def _unavailable() -> str | None:
    """Why this machine cannot run the fixture, or None."""
    if sys.platform != "linux":
        return "SLURM runs on Linux only"
    if os.geteuid() != 0:
        return "slurmd must run as root (make test-slurm as root)"
    missing = [t for t in TOOLS if shutil.which(t) is None]
    if missing:
        return (f"missing {', '.join(missing)}: apt-get install slurmctld slurmd slurm-client munge "
                "(make test-slurm does it)")
    return None


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    reason = _unavailable()
    if reason:
        # make test-slurm sets SPHSWEEP_REQUIRE_SLURM=1: there a missing cluster is a failure, not
        # a skip that would look like a pass.
        if os.environ.get("SPHSWEEP_REQUIRE_SLURM"):
            pytest.fail(reason)
        pytest.skip(reason)
    # A short base path: munged's socket path must fit a Unix socket's 108 bytes.
    root = Path(tmp_path_factory.mktemp("slurm"))
    for sub in ("munge", "state", "spool", "log"):
        (root / sub).mkdir()
    munge = root / "munge"
    munge.chmod(0o700)
    key = munge / "munge.key"
    key.write_bytes(os.urandom(1024))
    key.chmod(0o400)
    c = Cluster(root)
    # munged refuses to run as root unless forced; its socket folder is root's only, which it
    # warns about (clients here are root too).
    subprocess.run(["munged", "--force", f"--key-file={key}", f"--socket={munge / 'socket'}",
                    f"--pid-file={munge / 'munged.pid'}", f"--log-file={munge / 'munged.log'}",
                    f"--seed-file={munge / 'munged.seed'}"], check=True, timeout=30)
    # The node as slurmd sees it (its name, real CPUs and memory): `slurmd -C`'s first line.
    node = subprocess.run(["slurmd", "-C"], capture_output=True, text=True, check=True,
                          timeout=30).stdout.splitlines()[0]
    host = re.search(r"NodeName=(\S+)", node).group(1)
    # No cgroups (a container may not delegate them): processes tracked through /proc, no task
    # binding, no memory enforcement; select/cons_tres counts cores and memory per job.
    (root / "slurm.conf").write_text(f"""\
ClusterName=sphsweep-test
SlurmctldHost={host}(127.0.0.1)
SlurmctldPort={_free_port()}
SlurmdPort={_free_port()}
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket={munge / 'socket'}
StateSaveLocation={root / 'state'}
SlurmdSpoolDir={root / 'spool'}
SlurmctldPidFile={root / 'slurmctld.pid'}
SlurmdPidFile={root / 'slurmd.pid'}
SlurmctldLogFile={root / 'log' / 'slurmctld.log'}
SlurmdLogFile={root / 'log' / 'slurmd.log'}
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
SchedulerType=sched/builtin
MpiDefault=none
MailProg=/bin/true
ReturnToService=2
EnforcePartLimits=ALL
{node.replace(f"NodeName={host}", f"NodeName={host} NodeAddr=127.0.0.1")} State=UNKNOWN
PartitionName={PARTITION} Nodes={host} Default=NO MaxTime=15 State=UP
""")
    try:
        for daemon in ("slurmctld", "slurmd"):
            started = c.run(daemon, "-f", str(root / "slurm.conf"), check=False)
            assert started.returncode == 0, f"{daemon}: {started.stderr}\n{c.diagnose()}"
        deadline = time.monotonic() + 60
        state = ""
        while time.monotonic() < deadline:
            state = c.run("sinfo", "-h", "-p", PARTITION, "-o", "%T", check=False).stdout.strip()
            if state == "idle":
                break
            time.sleep(1)
        assert state == "idle", f"the node did not come up (sinfo says {state!r})\n{c.diagnose()}"
        yield c
    finally:
        c.run("scontrol", "shutdown", check=False)  # stops slurmctld and slurmd
        subprocess.run(["munged", "--stop", f"--socket={munge / 'socket'}"], timeout=30,
                       capture_output=True)
        _stop(root / "slurmctld.pid", root / "slurmd.pid", munge / "munged.pid")


def _stop(*pid_files: Path, wait: float = 15.0) -> None:
    """End what is still running of the daemons these pid files name (after a failed shutdown)."""
    pids = [int(p.read_text()) for p in pid_files if p.exists() and p.read_text().strip()]
    deadline = time.monotonic() + wait
    while pids and time.monotonic() < deadline:
        pids = [pid for pid in pids if Path(f"/proc/{pid}").exists()]
        time.sleep(0.5)
    for pid in pids:
        os.kill(pid, signal.SIGTERM)


def sphsweep(env: dict, *args: str, timeout: int = 900) -> subprocess.CompletedProcess:
    """A multirun of `args` (-m last: an option among the overrides ends them for argparse)."""
    env = dict(env, HYDRA_FULL_ERROR="0", NUMBA_NUM_THREADS="1")
    return subprocess.run([sys.executable, "-m", "sphsweep", *args, "-m"], cwd=ROOT, capture_output=True,
                          text=True, timeout=timeout, env=env)


def test_sweep_through_slurm_equals_the_basic_launcher(cluster, tmp_path):
    # A numba cache folder of its own: the basic run's warm-up child compiles the solver into it
    # once, and both sweeps then load that one copy of the machine code (core/jit.py), so the
    # comparison can be bit for bit.
    env = dict(cluster.env, NUMBA_CACHE_DIR=str(tmp_path / "numba"))
    basic = sphsweep(env, *CASES, f"hydra.sweep.dir={tmp_path / 'basic'}")
    assert basic.returncode == 0, basic.stderr[-3000:]
    r = sphsweep(env, *CASES, *SLURM, f"hydra.sweep.dir={tmp_path / 'slurm'}", timeout=600)
    assert r.returncode == 0, r.stderr[-3000:] + cluster.diagnose()

    # The cases ran as jobs of this cluster, with the resources asked for on the command line.
    submitted = sorted((tmp_path / "slurm" / ".submitit").glob("*_*/*_submitted.pkl"))
    assert len(submitted) == 2, submitted
    for pkl in submitted:
        job_id = pkl.name.removesuffix("_submitted.pkl")
        info = cluster.run("scontrol", "show", "job", job_id).stdout
        fields = dict(re.findall(r"(\w+)=(\S+)", info))
        assert fields["JobState"] == "COMPLETED" and fields["ExitCode"] == "0:0", info
        assert fields["Partition"] == PARTITION and fields["TimeLimit"] == "00:05:00", info
        assert fields["NumCPUs"] == "1" and fields["MinMemoryNode"] == "1G", info

    a = xr.open_dataset(tmp_path / "basic" / "sweep.nc")
    b = xr.open_dataset(tmp_path / "slurm" / "sweep.nc")
    assert a.sizes == b.sizes and a.sizes["viscosity"] == 2
    assert (b["status"].values == "completed").all()
    compared = sorted(set(a.data_vars) - TIMINGS)
    assert {"kinetic_energy", "front_position", "particle_x", "dt", "total_steps"} <= set(compared)
    for name in compared:
        xr.testing.assert_identical(a[name], b[name])
    # The two viscosities are two different flows (the comparison is not of two copies of one).
    ke = b["kinetic_energy"].isel(time=-1).values.ravel()
    assert abs(ke[0] - ke[1]) > 0.01 * ke.max(), ke


def test_the_presets_hour_is_refused_by_a_shorter_partition(cluster, tmp_path):
    # Without hydra.launcher.timeout_min the preset asks for 60 minutes; this cluster's sbatch
    # refuses that at submission and the sweep fails with SLURM's reason, instead of waiting in the
    # queue.
    args = [a for a in SLURM if not a.startswith("hydra.launcher.timeout_min")]
    r = sphsweep(cluster.env, *CASES, *args, f"hydra.sweep.dir={tmp_path}", timeout=300)
    assert r.returncode != 0
    assert "Requested time limit is invalid" in r.stderr, r.stderr[-3000:]
    assert not (tmp_path / "sweep.nc").exists()
