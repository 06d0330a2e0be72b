"""Print the TCP ports this process listens on, before and after close_servers (run under yade -x)."""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))  # yade -x: the script is argv[0]
from sockets import listening  # noqa: E402


def listening_ports():
    """Ports in LISTEN state owned by this process."""
    return sorted({port for _, port in listening("self")})


print("PORTS_AT_START", listening_ports(), flush=True)
if "--close" in sys.argv:
    from yade_bridge.noremote import close_servers
    print("CLOSED", close_servers(), flush=True)
    print("PORTS_AFTER_CLOSE", listening_ports(), flush=True)
print("OMP_NUM_THREADS", os.environ.get("OMP_NUM_THREADS"), flush=True)
if "--ss" in sys.argv:
    os.system(f"ss -ltnp | grep 'pid={os.getpid()},' || echo 'ss: no listening socket of pid {os.getpid()}'")
