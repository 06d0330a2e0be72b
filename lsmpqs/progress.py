"""Progress of long work: a heartbeat line during a curvature step that takes a while.

A 3D curvature step can run for many minutes between two per-step lines.
The heartbeat says, every ``HEARTBEAT_SECONDS``, how far the step has come:
time steps done, the water saturation, how fast the interface still moves
against the speed at which it counts as at rest, and an upper bound on the
time left (from the cap on time steps, at the pace so far).

Whether to show it: ``wanted(asked)``, on when asked, off when told, and
otherwise only when the stream is a terminal (so logs and CI output stay
one line per step).
"""
import sys
import time

HEARTBEAT_SECONDS = 30.0


def wanted(asked=None, stream=None):
    """True/False when ``asked`` says so; None: only when ``stream`` (default stderr) is a terminal."""
    if asked is not None:
        return bool(asked)
    stream = sys.stderr if stream is None else stream
    return bool(getattr(stream, "isatty", lambda: False)())


def duration(seconds):
    """'45 s', '12 min', '3.2 h'."""
    if seconds < 90:
        return f"{seconds:.0f} s"
    if seconds < 5400:
        return f"{seconds / 60:.0f} min"
    return f"{seconds / 3600:.1f} h"


class Heartbeat:
    """Prints a line at most every ``interval`` seconds of one curvature step.

    The solver calls ``start`` when a step begins and ``beat`` after each of
    its steady-state checks (``PQSSolver.equilibrate``).

    Parameters
    ----------
    interval : float
        Seconds between lines; the first comes ``interval`` seconds into a step.
    stream : file, optional
        Where the lines go (default stderr).
    prefix : str
        Put before each line, e.g. the name of the run.
    """

    def __init__(self, interval=HEARTBEAT_SECONDS, stream=None, prefix=""):
        self.interval = float(interval)
        self.stream = stream
        self.prefix = prefix
        self._started = self._last = None
        self._curvature, self._cap = None, None

    def start(self, curvature, max_steps):
        self._started = self._last = time.perf_counter()
        self._curvature, self._cap = curvature, max_steps

    def beat(self, steps, saturation, moved, threshold):
        """After a check: ``moved`` and ``threshold`` in node spacings per check (moved may be NaN or inf)."""
        now = time.perf_counter()
        if self._started is None or now - self._last < self.interval:
            return
        self._last = now
        elapsed = now - self._started
        if moved < float("inf") and threshold > 0:
            motion = f"interface moving {moved / threshold:.3g}x the speed at rest"
        else:
            motion = "interface motion not measured yet (just reinitialised)"
        left = elapsed / max(steps, 1) * max(self._cap - steps, 0)
        print(f"{self.prefix}  ... C = {self._curvature:.4g}: {steps} time steps in {duration(elapsed)}, "
              f"Sw = {saturation:.4f}, {motion}; at most {duration(left)} left (cap {self._cap} steps)",
              file=self.stream or sys.stderr, flush=True)
