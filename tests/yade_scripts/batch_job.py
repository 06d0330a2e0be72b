"""A yade-batch job (run under yade -x): prints the TCP sockets its yade-batch and itself listen on."""
import os


def listening(pid):
    """(address, port) of the sockets in LISTEN state that process ``pid`` holds (from /proc)."""
    inodes = set()
    for fd in os.listdir(f"/proc/{pid}/fd"):
        try:
            target = os.readlink(f"/proc/{pid}/fd/{fd}")
        except OSError:
            continue
        if target.startswith("socket:["):
            inodes.add(target[8:-1])
    found = set()
    for table in ("tcp", "tcp6"):
        with open(f"/proc/{pid}/net/{table}") as f:
            next(f)
            for line in f:
                fields = line.split()
                if fields[3] == "0A" and fields[9] in inodes:  # 0A = LISTEN
                    address, port = fields[1].split(":")
                    found.add((address, int(port, 16)))
    return sorted(found)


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
