"""When the interface is at rest: how far to march between checks, and the two tests of rest.

The field is advanced in check intervals short enough that the interface
cannot cross ``CHECK_TRAVEL`` node spacings in one.  The interval test
compares the free interface with where it was one interval before.
Reinitialisation nudges the zero level set next to grains by a few
hundredths of a node spacing, which is not motion of the interface, so the
first ``SETTLE_INTERVALS`` intervals after one are not measured.  Where
curvature spreads the level sets fast enough that reinitialisation recurs
before the nudge has relaxed, the interval test never passes; then the span
test, just before a reinitialisation, compares the state with the one at
the start of a span of pseudo-time long enough that a front moving at the
speed tolerance travels ``CONFIRM_TRAVEL`` spacings in it, more than a
reinitialisation's nudge.  A front creeping through a throat just above
its entry moves steadily and fails the test however often phi is
reinitialised; the nudges of a resting interface do not add up and stay
below it.
"""
import logging

import numpy as np

from .levelset import cfl_time_step, gradient_drift, interface_displacement

LOG = logging.getLogger(__name__)
CHECK_TRAVEL = 0.75   # node spacings the interface may travel in one check interval, and between rebuilds
GRADIENT_TOLERANCE = 0.1  # growth of mean | |grad phi| - 1 | at the interface that calls for reinitialisation
SETTLE_INTERVALS = 2  # check intervals after a reinitialisation that are not measured
CONFIRM_TRAVEL = 0.06  # node spacings a front at the speed tolerance travels in a span; nudges measured up to 0.04
TIME_STEPS_PER_VOXEL2 = 300  # default cap on time steps per curvature, per voxels_per_radius^2 (SolverSettings)


def march_parameters(curvature, grid, settings, voxels_per_radius, largest_radius):
    """Time step, time steps per check interval, the interval's rest threshold (node spacings), step cap."""
    dx = grid.spacing
    dt = cfl_time_step(curvature, dx, grid.dim, settings.cfl)
    travel_per_step = (abs(curvature) + 1.0 / dx) * dt
    interval = max(1, int(CHECK_TRAVEL * dx / travel_per_step))
    driving = max(abs(curvature), 1.0 / largest_radius)
    threshold = settings.speed_tolerance * driving * interval * dt / dx
    max_steps = settings.max_time_steps or int(TIME_STEPS_PER_VOXEL2 * voxels_per_radius ** 2)
    return dt, interval, threshold, max_steps


class RestTest:
    """The measurements of one equilibration, check by check.

    Parameters
    ----------
    solver : PQSSolver
        Measured through ``layout`` and ``grid``.
    threshold : float
        Largest edge motion (node spacings) over one check interval that counts as rest.
    interval : int
        Time steps per check interval.
    saturation_tolerance : float
        Largest saturation change per check interval that counts as rest.
    """

    def __init__(self, solver, threshold, interval, saturation_tolerance):
        self._strides, self._dx = solver.layout.strides, solver.grid.spacing
        self.threshold, self._interval, self._tolerance = threshold, interval, saturation_tolerance
        self.moved = np.inf  # largest edge motion of the last measured interval or span
        self._span_start, self._span_steps, self._span_saturation = None, 0, np.nan

    def restart(self, band, reinitialised, lower, upper):
        """A reinitialisation happened: measure from the new band, field and bounds (flat arrays)."""
        self._band, self._reinitialised, self._lower, self._upper = band, reinitialised, lower, upper
        self._previous, self._settle = None, SETTLE_INTERVALS

    def measure(self, current):
        """After a check interval: (measured, drift, gradient growth).

        ``measured`` says whether the interval test applies (``self.moved`` was
        updated); drift is the largest edge motion since the last
        reinitialisation and the gradient growth the rise of mean
        | |grad phi| - 1 | since then.
        """
        self._span_steps += self._interval
        measured = self._previous is not None and self._settle <= 0
        if measured:
            self.moved = self._edge_motion(self._previous, current)
        return measured, self._edge_motion(self._reinitialised, current), \
            gradient_drift(current, self._reinitialised, *self._measured_on())

    def _measured_on(self):
        """The band, strides, bounds and spacing every measurement of this cycle is taken on."""
        return self._band, self._strides, self._lower, self._upper, self._dx

    def _edge_motion(self, before, current):
        return interface_displacement(before, current, *self._measured_on())

    def interval_at_rest(self, measured, saturation_change):
        """The interval test; counts the interval as one of those that settle after a reinitialisation."""
        at_rest = measured and self.moved < self.threshold and saturation_change < self._tolerance
        self._settle -= 1
        return at_rest

    def keep(self, current):
        """No reinitialisation follows: the next interval is measured against ``current``."""
        self._previous = current.copy()

    def span_at_rest(self, current, saturation, relocked):
        """The span test, just before a reinitialisation.

        Compares the state just before this reinitialisation with the state
        at the start of the span, once the span is long enough that an
        interface moving at the speed tolerance would have travelled
        ``CONFIRM_TRAVEL`` spacings.  If it moved less than that, it is at
        rest, provided the saturation changed by less than the tolerance per
        check interval; otherwise a new span starts at ``current``.  A change
        of the trapping locks starts a new span without a test.
        """
        if self._span_start is None or relocked:
            self._begin_span(current, saturation)
            return False
        intervals = self._span_steps / self._interval
        allowed = self.threshold * intervals
        if allowed < CONFIRM_TRAVEL:
            return False
        change, change_allowed = abs(saturation - self._span_saturation), self._tolerance * intervals
        self.moved = self._edge_motion(self._span_start, current)
        LOG.debug("  over the %d steps of the span: moved %.3g (at rest below %.3g), dSw %.3g (below %.3g)",
                  self._span_steps, self.moved, allowed, change, change_allowed)
        at_rest = self.moved < allowed and change < change_allowed
        if not at_rest:
            self._begin_span(current, saturation)
        return at_rest

    def _begin_span(self, current, saturation):
        self._span_start, self._span_steps, self._span_saturation = current.copy(), 0, saturation
