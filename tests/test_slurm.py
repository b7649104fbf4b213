"""The project's SLURM scripts on a real single-node SLURM cluster.

The cluster (munged, slurmctld, slurmd from Debian's slurm-wlm and munge,
which .ci/run installs) is started by this test's fixture in a temporary
folder and stopped after it. Where it cannot be started (not root, the
packages missing) the test is skipped with the reason.
"""

import os
import re
import shutil
import socket
import subprocess
import time
from pathlib import Path

import pytest

import sam_cli as sam

from test_api import assert_same_results

pytestmark = pytest.mark.xdist_group("slurm")  # one cluster, started once, in one test process

SCRIPTS = Path(__file__).resolve().parents[1] / "scripts" / "slurm"
DAEMONS = ("munged", "slurmctld", "slurmd", "sbatch", "scontrol")


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _conf(folder, host, cpus, memory_mb):
    return "\n".join([
        "ClusterName=samtest", f"SlurmctldHost={host}", "SlurmUser=root", "SlurmdUser=root", "AuthType=auth/munge",
        "ProctrackType=proctrack/linuxproc", "TaskPlugin=task/none", "SchedulerType=sched/backfill",
        "SelectType=select/cons_tres", "SelectTypeParameters=CR_CPU", "ReturnToService=2", "MpiDefault=none",
        "JobAcctGatherType=jobacct_gather/none", "AccountingStorageType=accounting_storage/none",
        f"StateSaveLocation={folder}/state", f"SlurmdSpoolDir={folder}/spool",
        f"SlurmctldPidFile={folder}/slurmctld.pid", f"SlurmdPidFile={folder}/slurmd.pid",
        f"SlurmctldLogFile={folder}/slurmctld.log", f"SlurmdLogFile={folder}/slurmd.log",
        f"SlurmctldPort={_free_port()}", f"SlurmdPort={_free_port()}",
        f"NodeName={host} CPUs={cpus} RealMemory={memory_mb} State=UNKNOWN",
        f"PartitionName=test Nodes={host} Default=YES MaxTime=INFINITE State=UP", "",
    ])


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """A running one-node SLURM cluster: the environment for its commands."""
    if os.geteuid() != 0:
        pytest.skip("SLURM: the test cluster needs root (slurmd runs as root)")
    missing = [d for d in DAEMONS if shutil.which(d) is None and not Path(f"/usr/sbin/{d}").exists()]
    if missing:
        pytest.skip(f"SLURM: {', '.join(missing)} not installed (apt-get install slurm-wlm munge; .ci/run does)")
    folder = tmp_path_factory.mktemp("slurm")
    (folder / "state").mkdir()
    (folder / "spool").mkdir()
    host = socket.gethostname().split(".")[0]
    memory_mb = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") // 2**20 // 2
    conf = folder / "slurm.conf"
    conf.write_text(_conf(folder, host, os.cpu_count(), memory_mb))
    env = dict(os.environ, SLURM_CONF=str(conf))
    started = []
    if subprocess.run(["pgrep", "-x", "munged"], capture_output=True).returncode != 0:
        Path("/run/munge").mkdir(parents=True, exist_ok=True)
        shutil.chown("/run/munge", "munge", "munge")
        if subprocess.run(["munged", "--force"], capture_output=True).returncode != 0:
            pytest.skip("SLURM: munged does not start")
        started.append("munged")
    for daemon in ("slurmctld", "slurmd"):
        if subprocess.run([daemon, "-f", str(conf)], env=env, capture_output=True).returncode != 0:
            pytest.skip(f"SLURM: {daemon} does not start: {(folder / (daemon + '.log')).read_text()[-500:]}")
        started.append(daemon)
    deadline = time.monotonic() + 60
    while "idle" not in subprocess.run(["sinfo", "-h", "-o", "%T"], env=env, capture_output=True, text=True).stdout:
        if time.monotonic() > deadline:
            pytest.skip("SLURM: the node did not become idle within 60 s")
        time.sleep(0.5)
    yield env
    for daemon in ("slurmd", "slurmctld"):
        pid = folder / f"{daemon}.pid"
        if daemon in started and pid.exists():
            subprocess.run(["kill", pid.read_text().strip()])
    if "munged" in started:
        subprocess.run(["pkill", "-x", "munged"])


def _state(env, job):
    out = subprocess.run(["scontrol", "show", "job", job], env=env, capture_output=True, text=True).stdout
    return out.split("JobState=")[1].split()[0] if "JobState=" in out else "GONE"


def _wait(env, job, states, timeout):
    deadline = time.monotonic() + timeout
    while (state := _state(env, job)) not in states:
        assert time.monotonic() < deadline, f"job {job} still {state} after {timeout} s"
        time.sleep(0.5)
    return state


@pytest.mark.slow
def test_four_shards_and_the_merge_on_a_real_cluster_equal_one_run(cluster, tmp_path):
    from sam_cli.kernels import jit

    env = dict(cluster, SAM=str(Path(os.sys.executable).with_name("sam")),
               NUMBA_CACHE_DIR=str(jit.CACHE_DIR.parent))  # the kernels this session compiled
    config = tmp_path / "silo.toml"
    config.write_text(Path("configs/silo.toml").read_text().replace("n_silos = 10000", "n_silos = 600000"))
    out = subprocess.run([str(SCRIPTS / "submit.sh"), str(config), "4", str(tmp_path / "run"),
                          "--set", "lattice.H=400", "--checkpoint-every", "0.2"],
                         env=env, capture_output=True, text=True, cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    array, merge = re.match(r"array (\d+), merge (\d+): ", out.stdout).groups()
    # preempt task 2 once it has kept a checkpoint: it must resume, not restart
    checkpoint = tmp_path / "run" / "shards" / "shard_2_of_4.h5.partial"
    deadline = time.monotonic() + 240
    while not checkpoint.exists():
        assert time.monotonic() < deadline, "task 2 wrote no checkpoint"
        time.sleep(0.05)
    subprocess.run(["scontrol", "requeue", f"{array}_2"], env=env, check=True)
    _wait(cluster, f"{array}_2", {"PENDING"}, 60)
    subprocess.run(["scontrol", "update", f"JobId={array}_2", "StartTime=now"], env=env, check=True)
    assert _wait(cluster, merge, {"COMPLETED", "FAILED", "CANCELLED", "TIMEOUT"}, 400) == "COMPLETED"
    log = next((tmp_path / "run" / "logs").glob(f"sam-silo_{array}_2.out")).read_text()
    # SLURM's SIGTERM reaches sam, and the batch shell passes it on as SIGUSR1: either stops it
    assert re.search(r"stopped by SIG(TERM|USR1): \d+ of \d+ units done", log) and "restart 1 --resume" in log, log
    merged = sam.open(tmp_path / "run" / "silo.h5")
    single = sam.run(sam.load_spec(config, {"lattice.H": 400}))
    assert_same_results(merged, single)
    assert all(f"{k}/4" in merged.provenance["shards"] for k in range(1, 5))


@pytest.mark.slow
def test_a_four_point_campaign_on_a_real_cluster(cluster, tmp_path):
    """campaign.sh: one array task per point, then the gather; every point
    equals its direct run and the table lists all four."""
    from sam_cli.kernels import jit

    env = dict(cluster, SAM=str(Path(os.sys.executable).with_name("sam")), NUMBA_CACHE_DIR=str(jit.CACHE_DIR.parent))
    base = tmp_path / "base.toml"
    base.write_text(Path("configs/silo.toml").read_text().replace("n_silos = 10000", "n_silos = 3000"))
    config = tmp_path / "c.toml"
    config.write_text(f'kind = "campaign"\nbase = "base.toml"\n[grid]\n"arching.R_c" = [0.3, 0.7]\n'
                      f'"lattice.L" = [10, 20]\n[output]\ndir = "{tmp_path / "camp"}"\n')
    out = subprocess.run([str(SCRIPTS / "campaign.sh"), str(config)], env=env, capture_output=True, text=True,
                         cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    array, gather = re.match(r"array (\d+), gather (\d+): 4 points -> ", out.stdout).groups()
    assert _wait(cluster, gather, {"COMPLETED", "FAILED", "CANCELLED", "TIMEOUT"}, 300) == "COMPLETED"
    table = sam.open(tmp_path / "camp" / "table.h5")
    assert list(table.data["campaign/status"]) == ["done"] * 4
    assert (tmp_path / "camp" / "table.csv").exists()
    for k, (R_c, L) in enumerate([(0.3, 10), (0.3, 20), (0.7, 10), (0.7, 20)]):
        point = sam.open(tmp_path / "camp" / f"point-{k:03d}.h5")
        assert_same_results(point, sam.run(sam.load_spec(base, {"arching.R_c": R_c, "lattice.L": L})))
        assert table.data["campaign/W_relstd"][k] == point.summary["W_relstd"]
