"""A one-node SLURM cluster on this machine, for a test's lifetime: munged, slurmctld and slurmd in a folder.

Everything the daemons read and write is in the folder: a munge key of
their own (not /etc/munge's), the sockets, the configuration, the state and
the logs; the ports are free ones picked when the cluster starts.  The
daemons run in the foreground as children of the test and are stopped
(terminate, then kill) when the ``with`` block ends, whatever happened in
it.  slurmctld and slurmd listen on all interfaces (SLURM has no option to
bind them to localhost); munge authenticates every message with the key
only this cluster knows.  Needs root (slurmd runs jobs as their user) and
Debian's ``slurm-wlm`` and ``munge`` (docker/install.sh installs them).
"""
from contextlib import contextmanager
from dataclasses import dataclass
import os
import socket
import subprocess
import time

DAEMONS = ("munged", "slurmctld", "slurmd")


def _free_port():
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def _configuration(folder, host, cpus):
    ctld, slurmd = _free_port(), _free_port()
    return f"""ClusterName=lsmpqs-test
SlurmctldHost={host}(127.0.0.1)
SlurmUser=root
SlurmdUser=root
SlurmctldPort={ctld}
SlurmdPort={slurmd}
AuthType=auth/munge
AuthInfo=socket={folder}/munge/munge.socket
CredType=cred/munge
StateSaveLocation={folder}/state
SlurmdSpoolDir={folder}/spool
SlurmctldPidFile={folder}/slurmctld.pid
SlurmdPidFile={folder}/slurmd.pid
SlurmctldLogFile={folder}/log/slurmctld.log
SlurmdLogFile={folder}/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
NodeName={host} NodeAddr=127.0.0.1 CPUs={cpus} State=UNKNOWN
PartitionName=test Nodes={host} Default=YES MaxTime=INFINITE State=UP
"""


@dataclass
class Cluster:
    """The environment for sbatch, squeue and scancel (SLURM_CONF set), and the daemons' processes by name."""

    env: dict
    daemons: dict


@contextmanager
def one_node_cluster(folder, timeout=60):
    """Start the cluster in ``folder``; yields its ``Cluster``, and stops the daemons when the block ends.

    Raises RuntimeError, with the daemons' logs, when the node is not idle within ``timeout`` seconds.
    """
    folder = os.path.abspath(folder)
    for part in ("munge", "state", "spool", "log"):
        os.makedirs(os.path.join(folder, part), mode=0o700, exist_ok=True)
    key = os.path.join(folder, "munge", "munge.key")
    with open(key, "wb") as handle:
        handle.write(os.urandom(1024))
    os.chmod(key, 0o400)
    host = socket.gethostname().split(".")[0]
    conf = os.path.join(folder, "slurm.conf")
    with open(conf, "w") as handle:
        handle.write(_configuration(folder, host, os.cpu_count()))
    env = dict(os.environ, SLURM_CONF=conf)
    commands = {
        "munged": ["munged", "--foreground", "--force", f"--key-file={key}",
                   f"--socket={folder}/munge/munge.socket", f"--pid-file={folder}/munge/munged.pid",
                   f"--log-file={folder}/log/munged.log", f"--seed-file={folder}/munge/seed"],
        "slurmctld": ["slurmctld", "-D"],
        "slurmd": ["slurmd", "-D"],
    }
    daemons = {}
    try:
        for name in DAEMONS:
            with open(os.path.join(folder, "log", f"{name}.out"), "w") as out:
                daemons[name] = subprocess.Popen(commands[name], env=env, stdout=out, stderr=subprocess.STDOUT)
            if name == "munged":
                _wait_for(lambda: os.path.exists(f"{folder}/munge/munge.socket"), timeout, "munged's socket",
                          folder, daemons)
        _wait_for(lambda: _node_idle(env), timeout, "an idle node", folder, daemons)
        yield Cluster(env, daemons)
    finally:
        for name in reversed(DAEMONS):
            if name in daemons:
                _stop(daemons[name])


def _node_idle(env):
    state = subprocess.run(["sinfo", "-h", "-o", "%t"], env=env, capture_output=True, text=True)
    return state.returncode == 0 and state.stdout.strip() == "idle"


def _wait_for(ready, timeout, what, folder, daemons):
    deadline = time.monotonic() + timeout
    while not ready():
        dead = [name for name, process in daemons.items() if process.poll() is not None]
        if dead or time.monotonic() > deadline:
            logs = "".join(f"\n--- {name}\n{_tail(os.path.join(folder, 'log', name))}" for name in
                           ("munged.log", "munged.out", "slurmctld.log", "slurmctld.out", "slurmd.log", "slurmd.out"))
            raise RuntimeError(f"one-node SLURM cluster: no {what} after {timeout} s"
                               + (f" ({', '.join(dead)} exited)" if dead else "") + logs)
        time.sleep(0.2)


def _tail(path, characters=1500):
    if not os.path.exists(path):
        return "(none)"
    with open(path, errors="replace") as handle:
        return handle.read()[-characters:]


def _stop(process, grace=15):
    if process.poll() is None:
        process.terminate()
        try:
            process.wait(grace)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()
