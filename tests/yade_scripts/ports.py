"""Print the TCP ports this process listens on, before and after close_servers (run under yade -x)."""
import os
import sys


def listening_ports():
    """Ports in LISTEN state owned by this process (from /proc, no ss needed)."""
    inodes = set()
    for fd in os.listdir("/proc/self/fd"):
        try:
            target = os.readlink(f"/proc/self/fd/{fd}")
        except OSError:
            continue
        if target.startswith("socket:["):
            inodes.add(target[8:-1])
    ports = set()
    for table in ("/proc/self/net/tcp", "/proc/self/net/tcp6"):
        with open(table) as f:
            next(f)
            for line in f:
                fields = line.split()
                if fields[3] == "0A" and fields[9] in inodes:  # 0A = LISTEN
                    ports.add(int(fields[1].split(":")[1], 16))
    return sorted(ports)


print("PORTS_AT_START", listening_ports(), flush=True)
if "--close" in sys.argv:
    from yade_bridge.noremote import close_servers
    print("CLOSED", close_servers(), flush=True)
    print("PORTS_AFTER_CLOSE", listening_ports(), flush=True)
print("OMP_NUM_THREADS", os.environ.get("OMP_NUM_THREADS"), flush=True)
if "--ss" in sys.argv:
    os.system(f"ss -ltnp | grep 'pid={os.getpid()},' || echo 'ss: no listening socket of pid {os.getpid()}'")
