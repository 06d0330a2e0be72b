"""Run ``yade`` without its network servers.

``yade script.py`` (with or without ``-x``) starts a TCP Python prompt (ports
9000+) and an XML-RPC server (ports 21000+) bound to all interfaces; the
XML-RPC one has no authentication.  No command-line flag turns them off.  The
launcher starts them with ``yade.remote.runServers()`` just before the script
runs, and imports any ``-L`` module much earlier, before it imports yade at
all.  So::

    PYTHONPATH=/path/to/repo yade -L yade_bridge.noremote -x script.py

(or from the repository root, where the launcher finds the package because
``-L`` adds ``.`` to ``sys.path``; or with the repository installed) runs the
script with no port opened.  ``-L`` takes a dotted module name for
``importlib.import_module``, not a file path.

Importing this module

- sets ``OMP_NUM_THREADS=1`` in the environment (the launcher still
  overrides it with ``-j N``: yade is not imported here, so the thread count
  is read later, when the launcher imports it);
- replaces ``yade.remote.runServers`` by a no-op, either at once (yade.remote
  already imported) or the moment ``yade.remote`` is imported, through an
  import hook.  Nothing of yade is imported by this module itself.

A script that could not be started with ``-L`` can close the servers already
opened: call :func:`close_servers` first thing.  It finds the server objects
(the launcher keeps no reference to them) and shuts them down; the ports are
released at once.
"""
import gc
import importlib.abc
import importlib.machinery
import os
import socketserver
import sys
import threading

os.environ["OMP_NUM_THREADS"] = "1"

_REMOTE = "yade.remote"


def _no_servers():
    """Replacement for yade.remote.runServers: open nothing."""
    sys.stderr.write("yade_bridge.noremote: TCP python prompt and XML-RPC server not started\n")


def _patch(module):
    module.runServers = _no_servers


class _PatchRemote(importlib.abc.MetaPathFinder):
    """Finds yade.remote as usual, then patches it right after it has run."""

    def find_spec(self, name, path, target=None):
        if name != _REMOTE:
            return None
        spec = importlib.machinery.PathFinder.find_spec(name, path)
        if spec is None or spec.loader is None:
            return spec
        exec_module = spec.loader.exec_module

        def exec_and_patch(module):
            exec_module(module)
            _patch(module)

        spec.loader.exec_module = exec_and_patch
        return spec


def install():
    """Make yade.remote.runServers a no-op, now or when yade.remote is imported."""
    if _REMOTE in sys.modules:
        _patch(sys.modules[_REMOTE])
    elif not any(isinstance(f, _PatchRemote) for f in sys.meta_path):
        sys.meta_path.insert(0, _PatchRemote())


def close_servers():
    """Shut down every socketserver server of this process (yade's prompt and XML-RPC).

    Returns the list of ``(host, port)`` closed.  Safe to call when none is open.
    """
    closed = []
    for obj in gc.get_objects():
        if not isinstance(obj, socketserver.BaseServer):
            continue
        sock = getattr(obj, "socket", None)
        if sock is None or sock.fileno() < 0:
            continue
        address = obj.server_address
        # shutdown() waits for serve_forever to stop (it polls every 0.5 s) and would wait
        # forever for a server that never served: so wait in a thread, at most 1 s
        stopper = threading.Thread(target=obj.shutdown, daemon=True)
        stopper.start()
        stopper.join(1.0)
        obj.server_close()
        closed.append(address)
    return closed


install()
