"""Run ``yade-batch`` without its web overview.

``yade-batch`` serves an overview of the batch over HTTP, bound to all
interfaces (the first free port from 9080 on), with no authentication: the
job commands, their logs, the scripts and table, and a link that stops a
job.  It has no option to turn it off or to bind it to localhost.  It
imports the modules given with ``-L`` after reading its options and before
it starts that server, so::

    yade-batch -L yade_bridge.nohttp ... TABLE SCRIPT.py

(from the repository root, where yade-batch finds the package because it
adds ``.`` to ``sys.path``, or with the repository installed) replaces the
function that starts the server, ``runHttpStatsServer`` in yade-batch's
``__main__``, by one that only says so.  Imported in any other program the
module does nothing.  The jobs themselves are ``yade -x`` processes: give
``--executable 'yade -L yade_bridge.noremote'`` to keep them from opening
their own servers (:mod:`yade_bridge.noremote`).
"""
import sys


def _no_overview():
    """Replacement for yade-batch's runHttpStatsServer: serve nothing."""
    print("yade_bridge.nohttp: the batch overview (http) is not started", flush=True)


def install():
    """Make yade-batch's runHttpStatsServer a no-op; returns whether this is yade-batch."""
    main = sys.modules.get("__main__")
    if main is None or not callable(getattr(main, "runHttpStatsServer", None)):
        return False
    main.runHttpStatsServer = _no_overview
    return True


install()
