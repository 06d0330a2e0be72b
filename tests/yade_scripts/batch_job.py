"""A yade-batch job (run under yade -x): prints the TCP sockets its yade-batch and itself listen on."""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))  # yade -x: the script is argv[0]
from sockets import listening  # noqa: E402


def batch_pid():
    """The yade-batch process this job descends from."""
    pid = os.getppid()
    while pid > 1:
        with open(f"/proc/{pid}/cmdline", "rb") as f:
            if b"yade-batch" in f.read():
                return pid
        with open(f"/proc/{pid}/stat") as f:
            pid = int(f.read().rsplit(")", 1)[1].split()[1])
    raise RuntimeError("no yade-batch among this process's ancestors")


print("BATCH_LISTENS", listening(batch_pid()), flush=True)
print("JOB_LISTENS", listening(os.getpid()), flush=True)
