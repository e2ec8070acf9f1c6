"""A real one-node SLURM cluster on loopback for the launcher tests: munged, slurmctld and slurmd.

Debian's packages slurmctld, slurmd, slurm-client and munge provide the programs (.ci/run installs them when
`sbatch` is missing). Each cluster has a fresh munge key, a generated slurm.conf and its state, spool and
logs in one directory; its daemons listen on 127.0.0.1 only, on free ports, and run as the current user
(root in CI: slurmd starts jobs for their user). Clients find it through the SLURM_CONF variable.
"""

from __future__ import annotations

import contextlib
import getpass
import os
import shutil
import socket
import subprocess
import time
from pathlib import Path
from platform.launch import stop_server

DAEMONS = ("munged", "slurmctld", "slurmd")
CLIENTS = ("sbatch", "srun", "squeue", "sinfo", "scontrol", "scancel")
SEARCH_PATH = os.pathsep.join([os.environ.get("PATH", ""), "/usr/sbin", "/sbin"])  # daemons live in sbin
PARTITION = "debug"


def missing_programs() -> list[str]:
    return [name for name in DAEMONS + CLIENTS if shutil.which(name, path=SEARCH_PATH) is None]


def _free_ports(count: int) -> list[int]:
    """Distinct free ports on 127.0.0.1 (all probes are held open at once, so none is handed out twice)."""
    with contextlib.ExitStack() as stack:
        probes = [stack.enter_context(socket.socket()) for _ in range(count)]
        for probe in probes:
            probe.bind(("127.0.0.1", 0))
        return [probe.getsockname()[1] for probe in probes]


def slurm_conf(directory: Path, user: str) -> str:
    """One node `localhost` (2 CPUs, 4000 MB) in partition `debug`; no cgroups, no accounting database.

    NoCtldInAddrAny/NoInAddrAny bind the daemons to 127.0.0.1 instead of every address. cred_expire=10
    (default 120) is also how long a requeued job waits before it may start again."""
    ctld_port, slurmd_port = _free_ports(2)
    return "\n".join(
        [
            "ClusterName=loopback",
            "SlurmctldHost=localhost",
            f"SlurmctldPort={ctld_port}",
            f"SlurmdPort={slurmd_port}",
            f"SlurmUser={user}",
            f"SlurmdUser={user}",
            "CommunicationParameters=NoCtldInAddrAny,NoInAddrAny",
            "AuthType=auth/munge",
            "CredType=cred/munge",
            f"AuthInfo=socket={directory / 'munge.socket'},cred_expire=10",
            f"StateSaveLocation={directory / 'state'}",
            f"SlurmdSpoolDir={directory / 'spool'}",
            f"SlurmctldPidFile={directory / 'slurmctld.pid'}",
            f"SlurmdPidFile={directory / 'slurmd.pid'}",
            f"SlurmctldLogFile={directory / 'slurmctld.log'}",
            f"SlurmdLogFile={directory / 'slurmd.log'}",
            "ProctrackType=proctrack/linuxproc",
            "TaskPlugin=task/none",
            "SelectType=select/cons_tres",
            "SelectTypeParameters=CR_CPU",
            "JobAcctGatherType=jobacct_gather/none",
            "AccountingStorageType=accounting_storage/none",
            "MpiDefault=none",
            "MailProg=/bin/true",
            "ReturnToService=2",
            "SlurmdParameters=config_overrides",  # take the node's CPUs and memory from here, whatever the machine has
            "NodeName=localhost NodeAddr=127.0.0.1 CPUs=2 RealMemory=4000 State=UNKNOWN",
            f"PartitionName={PARTITION} Nodes=localhost Default=YES MaxTime=INFINITE State=UP",
            "",
        ]
    )


def _tails(directory: Path) -> str:
    logs = sorted(directory.glob("*.log")) + sorted(directory.glob("*.out"))
    return "\n".join(
        f"--- {log.name}\n" + "\n".join(log.read_text(errors="replace").splitlines()[-15:]) for log in logs
    )


def _wait_for(condition, what: str, directory: Path, timeout_s: float = 60) -> None:
    deadline = time.time() + timeout_s
    while not condition():
        if time.time() > deadline:
            raise RuntimeError(f"loopback SLURM: {what} within {timeout_s:.0f} s\n{_tails(directory)}")
        time.sleep(0.5)


def _node_state(env: dict) -> str:
    out = subprocess.run(
        ["sinfo", "--noheader", "--nodes=localhost", "--format=%T"], env=env, capture_output=True, text=True
    )
    return out.stdout.strip()


@contextlib.contextmanager
def loopback_cluster(directory: Path):
    """Start the cluster in `directory`, wait until its node is idle; yields the environment its clients need.

    At the end, its jobs are cancelled first (their processes would outlive slurmd), then the daemons stop."""
    missing = missing_programs()
    if missing:
        raise RuntimeError(
            f"SLURM is not installed (missing {', '.join(missing)}): "
            "apt-get install slurmctld slurmd slurm-client munge"
        )
    user = getpass.getuser()
    directory.mkdir(parents=True, exist_ok=True)
    for sub in ("state", "spool"):
        (directory / sub).mkdir(exist_ok=True)
    key = directory / "munge.key"
    key.write_bytes(os.urandom(1024))
    key.chmod(0o400)
    conf = directory / "slurm.conf"
    conf.write_text(slurm_conf(directory, user))
    env = {**os.environ, "SLURM_CONF": str(conf)}
    which = {name: shutil.which(name, path=SEARCH_PATH) for name in DAEMONS}
    commands = {
        "munged": [
            which["munged"],
            "--foreground",
            "--force",
            f"--socket={directory / 'munge.socket'}",
            f"--key-file={key}",
            f"--log-file={directory / 'munged.log'}",
            f"--pid-file={directory / 'munged.pid'}",
            f"--seed-file={directory / 'munged.seed'}",
        ],
        "slurmctld": [which["slurmctld"], "-D", "-f", str(conf)],
        "slurmd": [which["slurmd"], "-D", "-N", "localhost", "-f", str(conf)],
    }
    daemons: list[subprocess.Popen] = []
    try:
        for name, command in commands.items():
            with open(directory / f"{name}.out", "w") as out:
                daemons.append(subprocess.Popen(command, env=env, stdout=out, stderr=subprocess.STDOUT))
            if name == "munged":
                _wait_for((directory / "munge.socket").exists, "munged did not create its socket", directory)
        _wait_for(lambda: _node_state(env) == "idle", "the node did not become idle", directory)
        yield env
    finally:
        if len(daemons) == len(commands):
            subprocess.run(["scancel", f"--user={user}"], env=env, capture_output=True)
            with contextlib.suppress(RuntimeError):
                _wait_for(
                    lambda: (
                        not subprocess.run(
                            ["squeue", "--noheader"], env=env, capture_output=True, text=True
                        ).stdout.strip()
                    ),
                    "jobs did not end after scancel",
                    directory,
                    timeout_s=30,
                )
        for daemon in reversed(daemons):
            stop_server(daemon)
