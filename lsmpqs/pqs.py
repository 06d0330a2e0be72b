"""Progressive quasi-static (PQS) drainage and imbibition with the level-set method.

At each imposed curvature C the gas/water interface is evolved with
``phi_t + (C - kappa) |grad phi| = 0`` until it rests (Prodanovic & Bryant
2006).  phi < 0 is gas, psi > 0 is solid; after every Runge-Kutta stage

    phi = max(min(phi, upper), lower),
    lower = max(psi, water lock),  upper = min(gas source, gas lock),

so gas never enters a grain (zero contact angle), the gas source stays gas,
and trapped phases keep their place.  The gas source is the reservoir
beyond the inlet face, or an injection region (``gas_source``, e.g. gas put
into a few pores), or both.  The water lock holds
the level set of water that lost its connection to the outlet: trapped water
cannot shrink, though water reaching it may merge with it.  The gas lock does
the same for gas cut off from the source.  Both are rebuilt by
``scipy.ndimage.label`` at every steady-state check.

Steady state is checked every few time steps (see ``PQSSolver.equilibrate``):
the interface is at rest when its largest displacement between checks
corresponds to less than ``speed_tolerance`` times the driving speed C, and
the saturation changed by less than ``saturation_tolerance``.
"""
from dataclasses import dataclass
import logging
import time
import warnings

import numpy as np
from scipy import ndimage

from .connectivity import (dilate, face_mask, face_slice, gas_connected_to_inlet, parse_face, percolates,
                           water_connected_to_outlet)
from .geometry import mask_level_set
from .grid import Grid
from .morphology import sphere_invasion
from .levelset import (GHOST, RUNGE_KUTTA_STAGES, SCHEMES, PaddedLayout, cfl_time_step, clamp_nodes,
                       curvature_at, gradient_drift, interface_displacement, nodes_near, nodes_within, pqs_stage, reinitialise_step,
                       subcell_distances)
from .settings import SolverSettings

LOG = logging.getLogger(__name__)
CHECK_TRAVEL = 0.75   # node spacings the interface may travel in one check interval, and between rebuilds
GRADIENT_TOLERANCE = 0.1  # growth of mean | |grad phi| - 1 | at the interface that calls for reinitialisation
SETTLE_INTERVALS = 2  # check intervals after a reinitialisation that are not measured
BUFFER = 3.0          # node spacings of reinitialised buffer beyond the band (the WENO5 reach)
REINIT_DTAU = 0.3     # reinitialisation pseudo-time step, in node spacings
REINIT_NUDGE = 0.02   # node spacings: interface shift that reinitialisation itself causes next to grains
MEAN_FRACTION = 0.1   # ...accepted as rest when the mean motion is 10x below the speed tolerance
VACATED_SPACE = ("touching", "water")  # how move_grains fills space a grain vacated
TIME_STEPS_PER_VOXEL2 = 300  # default cap on time steps per curvature, per voxels_per_radius^2 (SolverSettings)


@dataclass
class StepRecord:
    """What one converged (or capped) curvature step produced."""

    curvature: float
    water_saturation: float
    interface_area: float
    percolated: bool
    time_steps: int
    node_updates: int
    converged: bool
    wall_seconds: float
    levelset_seconds: float
    reinit_seconds: float
    connectivity_seconds: float


def parse_schedule(text, direction):
    """Curvatures from 'START:STOP:STEP' (STOP included when the steps land on it).

    ``direction`` is +1 for drainage (C must rise) and -1 for imbibition.
    """
    try:
        start, stop, step = (float(v) for v in text.split(":"))
    except ValueError:
        raise ValueError(f"curvature schedule '{text}' is not START:STOP:STEP") from None
    return curvature_schedule(start, stop, step, direction)


def curvature_schedule(start, stop, step, direction):
    """Validated array of curvatures from start to stop by step."""
    process = "drainage" if direction > 0 else "imbibition"
    if not all(np.isfinite([start, stop, step])):
        raise ValueError("the curvature schedule has a non-finite value")
    if step == 0:
        raise ValueError("the curvature step is zero")
    if np.sign(step) != direction or np.sign(stop - start) not in (0, direction):
        need = "rise (START < STOP, STEP > 0)" if direction > 0 else "fall (START > STOP, STEP < 0)"
        raise ValueError(f"in {process} the curvature must {need}; got {start:g}:{stop:g}:{step:g}")
    count = int(np.floor((stop - start) / step + 1e-9)) + 1
    return start + step * np.arange(count)


class PQSSolver:
    """Fixed-grain LSMPQS on one packing: the state of the interface and how to move it.

    Parameters
    ----------
    packing : Packing
    voxels_per_radius : float
        Nodes per smallest grain radius; the grid spacing is ``min(radii) / voxels_per_radius``.
    inlet, outlet : str
        Box faces ('x-', 'x+', 'y-', ...) of the gas reservoir and of the water exit.
        Every other face is a closed mirror plane.  ``inlet=None`` (only with
        ``gas_source``): no face reservoir, the injection region is the only source.
    settings : SolverSettings
    initial_gas : ndarray, optional
        Level set (negative inside) of gas present from the start besides the
        inlet reservoir, on the solver's grid.
    gas_source : ndarray, optional
        Level set (negative inside) of an injection region on the solver's
        grid: gas held at the imposed pressure throughout, like the inlet
        reservoir.  Gas cut off from every source is trapped (see ``settings.trapping``).
    """

    def __init__(self, packing, voxels_per_radius, inlet="x-", outlet="x+", settings=None,
                 initial_gas=None, gas_source=None):
        if not voxels_per_radius >= 2:
            raise ValueError(f"voxels_per_radius must be at least 2 (got {voxels_per_radius}); "
                             "4 or more across the narrowest throat is needed for accurate entry curvatures")
        self.packing = packing
        self.settings = settings or SolverSettings()
        self.voxels_per_radius = float(voxels_per_radius)
        self.grid = Grid.for_box(packing.box, packing.radii.min() / voxels_per_radius)
        if inlet is None and gas_source is None:
            raise ValueError("with no inlet face, give a gas_source (the injection region)")
        self.inlet = None if inlet is None else parse_face(inlet, packing.dim)
        self.outlet = parse_face(outlet, packing.dim)
        if self.inlet == self.outlet:
            raise ValueError("inlet and outlet are the same face")
        self.layout = PaddedLayout(self.grid.shape)
        self._scheme = SCHEMES[self.settings.scheme]
        self._weights = self.grid.node_weights()
        for face in self._reservoir_faces():  # the reservoirs are not part of the sample
            self._weights[face_slice(self.grid.shape, face)] = 0.0
        dx = self.grid.spacing
        self._band = self.settings.band_width * dx
        self._outer = self._band + BUFFER * dx
        self.psi = mask_level_set(packing, self.grid, reach=max(self._outer, packing.radii.max()))
        self._pore_volume = self._volume(self.psi)
        self.water_lock = np.full(self.grid.shape, -np.inf)
        self.gas_lock = np.full(self.grid.shape, np.inf)
        self.gas_source = None if gas_source is None else np.asarray(gas_source, dtype=float)
        self._gas_reservoir = self._source_distance()
        self._source_nodes = self._find_source_nodes()  # fixed for the run; every trapping check uses it
        self._water_reservoir = -self._reservoir_distance(self.outlet)
        phi = np.minimum(self.layout.interior(self._gas_reservoir), self._outer)
        if initial_gas is not None:
            phi = np.minimum(phi, initial_gas)
        self._install(np.maximum(np.maximum(phi, self.psi), self.layout.interior(self._water_reservoir)))
        self.last_curvature = -np.inf
        self.heartbeat = None  # a progress.Heartbeat, told how each long step goes
        from .resolution import check_resolution
        check_resolution(self)  # warns of throats narrower than two spacings and of closed reservoir faces
        if self.settings.trapping:
            # water with no path to the outlet from the start (behind a wall of touching grains, or
            # with the outlet face covered) is trapped before the first step's morphological jump can
            # drain it; otherwise the result would depend on morphological_start
            self._update_trapping()

    # --- state ---------------------------------------------------------------------------
    @property
    def phi(self):
        """The interface level set on the grid nodes (a copy)."""
        return self.layout.interior(self._phi).copy()

    def state(self):
        """Everything needed to continue from here: phi and the two trapping locks."""
        return {"phi": self.phi, "water_lock": self.water_lock.copy(), "gas_lock": self.gas_lock.copy()}

    def restore(self, state):
        """Continue from a ``state()`` (e.g. one read back from a run file)."""
        for name in ("phi", "water_lock", "gas_lock"):
            if state[name].shape != self.grid.shape:
                raise ValueError(f"saved {name} has shape {state[name].shape}, the grid is {self.grid.shape}")
        self.water_lock = np.array(state["water_lock"], dtype=float)
        self.gas_lock = np.array(state["gas_lock"], dtype=float)
        self._install(np.asarray(state["phi"], dtype=float))

    def _install(self, phi):
        inner = self.layout.interior
        lower = self.layout.pad(np.maximum(np.maximum(self.psi, inner(self._water_reservoir)), self.water_lock))
        upper = self.layout.pad(np.minimum(inner(self._gas_reservoir), self.gas_lock))
        for face, bound, reservoir in ((self.outlet, lower, self._water_reservoir),
                                       (self.inlet, upper, self._gas_reservoir)):
            if face is None:
                continue
            ghosts = self.layout.face_ghosts(*face)
            bound[ghosts] = reservoir[ghosts]
        self._lower, self._upper = lower, upper
        self._phi = self.layout.pad(phi)
        self._phases_without_news = None  # see _update_trapping
        self._buffers = [self._phi] + [self._phi.copy() for _ in range(self.settings.runge_kutta - 1)]

    def _reservoir_faces(self):
        return [face for face in (self.inlet, self.outlet) if face is not None]

    def _source_distance(self):
        """Padded signed distance to the gas source: the inlet reservoir and/or the injection region."""
        distance = np.full(self.layout.padded_shape, np.inf)
        if self.inlet is not None:
            distance = self._reservoir_distance(self.inlet)
        if self.gas_source is not None:
            if self.gas_source.shape != self.grid.shape:
                raise ValueError(f"gas_source has shape {self.gas_source.shape}, the grid is {self.grid.shape}")
            distance = np.minimum(distance, self.layout.pad(self.gas_source))
        return distance

    def source_nodes(self):
        """Boolean mask of the nodes gas can be connected to: the inlet face and the injection region."""
        return self._source_nodes

    def _find_source_nodes(self):
        nodes = np.zeros(self.grid.shape, dtype=bool)
        if self.inlet is not None:
            nodes |= face_mask(self.grid.shape, self.inlet)
        if self.gas_source is not None:
            nodes |= self.gas_source < 0
        return nodes

    def _reservoir_distance(self, face):
        """Signed distance to a reservoir: the face's node plane thickened by half a node spacing."""
        axis, side = face
        dx = self.grid.spacing
        index = np.arange(-GHOST, self.grid.shape[axis] + GHOST) * dx
        distance = (index if side < 0 else index[-1 - GHOST] - index) - 0.5 * dx
        shape = [1] * self.grid.dim
        shape[axis] = -1
        return np.broadcast_to(distance.reshape(shape), self.layout.padded_shape).copy()

    def move_grains(self, centres, vacated_space="touching"):
        """Put the grains at new ``centres`` and re-mask the interface on the new pore space.

        psi is rebuilt; gas cannot sit inside a grain (phi >= psi).  Locked
        gas under a grain's new position is released, and the next drainage
        step starts from a fresh morphological jump, since pores may have
        opened at the current curvature.  Water in the space a grain moves
        into is removed, as if it left by the outlet, connected or not.
        Space a grain vacated is filled according to ``vacated_space``
        (``VACATED_SPACE``):

        ``"touching"`` (default)
            with the fluid that touched the grain's surface there: each
            vacated node takes phi from the nearest node of the old pore
            space.  Gas follows a grain it pushes.
        ``"water"``
            with water: vacated nodes keep the positive phi of the grain's
            old inside, which is what re-masking phi = max(phi, psi) alone
            gives.  Where gas touched the grain, the crescent left between
            gas and grain is water that was not there before, and gas
            enclosing it traps it at the next check.

        Neither conserves water (docs/kinematic_cases.md: the choice
        decides the wetter end in 2D, not in 3D).
        """
        if vacated_space not in VACATED_SPACE:
            raise ValueError(f"vacated_space must be one of {VACATED_SPACE}, got {vacated_space!r}")
        old_solid = self.psi >= 0
        self.packing = self.packing.moved(centres)
        self.psi = mask_level_set(self.packing, self.grid, reach=max(self._outer, self.packing.radii.max()))
        self._pore_volume = self._volume(self.psi)
        self.gas_lock[self.psi > 0] = np.inf
        phi = self.phi
        if vacated_space == "touching":
            vacated = old_solid & (self.psi < 0)
            if vacated.any():
                nearest_pore = ndimage.distance_transform_edt(old_solid, return_distances=False, return_indices=True)
                phi[vacated] = phi[tuple(axis[vacated] for axis in nearest_pore)]
        self._install(np.maximum(phi, self.psi))
        self.last_curvature = -np.inf

    # --- measurements --------------------------------------------------------------------
    def _volume(self, level_set):
        """Volume where level_set < 0, with sub-voxel fractions and trapezoid face weights."""
        fraction = np.clip(0.5 - level_set / self.grid.spacing, 0.0, 1.0)
        return float(np.sum(fraction * self._weights)) * self.grid.voxel_volume

    @property
    def pore_volume(self):
        """Pore volume (area in 2D) the saturation is measured against: sub-voxel fractions, face weights."""
        return self._pore_volume

    def water_saturation(self):
        """Water volume over pore volume."""
        return 1.0 - self._volume(self.layout.interior(self._phi)) / self._pore_volume

    def gas(self):
        """Boolean gas mask on the grid nodes."""
        return self.layout.interior(self._phi) < 0

    def percolated(self):
        """Does gas connected to the source reach the outlet (the node plane next to its reservoir)?"""
        return percolates(self.gas(), self.source_nodes(), self.outlet)

    def interface_area(self):
        """Area (2D: length per unit depth) of the gas/water interface, not counting gas/grain contact.

        Smoothed-delta integral of |grad phi| over the zero level set, weighted
        by how far the level set is from the grain mask (1 beyond one node
        spacing, 0 where gas touches a grain).
        """
        dx = self.grid.spacing
        phi = self.layout.interior(self._phi)
        width = 1.5 * dx
        near = np.abs(phi) < width
        gradient = np.gradient(self._phi, dx)
        norm = np.sqrt(sum(self.layout.interior(g) ** 2 for g in gradient))
        delta = np.where(near, (1.0 + np.cos(np.pi * phi / width)) / (2.0 * width), 0.0)
        free = np.clip((phi - self.layout.interior(self._lower)) / dx, 0.0, 1.0)
        return float(np.sum(delta * norm * free * self._weights)) * self.grid.voxel_volume

    def free_interface_curvature(self, clearance):
        """Curvature of the free interface, sampled at the nodes next to it farther than ``clearance`` from grains.

        The curvature at a node lies on the level set through that node, a
        distance phi from the interface; it is carried to the interface as
        for an umbilic surface, kappa_0 = kappa / (1 - phi kappa / (d - 1)),
        exact for circles and spheres.
        """
        phi = self.layout.interior(self._phi)
        selected = (np.abs(phi) < self.grid.spacing) & (self.psi < -clearance) \
            & (self.water_lock == -np.inf) & (self.gas_lock == np.inf)
        nodes = self.layout.interior_index.reshape(self.grid.shape)[selected]
        kappa = curvature_at(self._phi.ravel(), nodes, self.layout.strides, self.grid.spacing)
        return kappa / (1.0 - phi[selected] * kappa / (self.grid.dim - 1))

    # --- evolution -----------------------------------------------------------------------
    def _fill_ghosts(self, field):
        self.layout.fill_ghosts(field)
        for face in self._reservoir_faces():
            ghosts = self.layout.face_ghosts(*face)
            field[ghosts] = np.maximum(np.minimum(field[ghosts], self._upper[ghosts]), self._lower[ghosts])

    def _time_step(self, curvature, dt, band):
        alphas = RUNGE_KUTTA_STAGES[self.settings.runge_kutta]
        buffers = self._buffers
        for stage, alpha in enumerate(alphas):
            source = buffers[stage]
            out = buffers[stage + 1] if stage + 1 < len(alphas) else self._phi
            self._fill_ghosts(source)
            pqs_stage(source.ravel(), self._phi.ravel(), out.ravel(), alpha, band, self.layout.strides,
                      self.grid.spacing, dt, curvature, self._scheme, self._lower.ravel(), self._upper.ravel())

    def _reinitialise(self):
        """Signed distance within the band plus buffer; returns the new band."""
        phi = self._phi
        self._fill_ghosts(phi)
        flat = phi.ravel()
        region = nodes_near(flat, self.layout.interior_index, self._outer, 2, self.layout.strides)
        phi0 = flat.copy()
        near = np.empty(region.shape[0], dtype=np.bool_)
        distance = np.empty(region.shape[0])
        strides = self.layout.strides
        subcell_distances(phi0, region, strides, near, distance)
        spare = np.empty_like(phi)
        np.copyto(spare, phi)
        source, out = phi, spare
        for _ in range(self.settings.reinit_iterations):
            self._fill_ghosts(source)
            reinitialise_step(source.ravel(), out.ravel(), phi0, region, near, distance, strides,
                              self.grid.spacing, REINIT_DTAU * self.grid.spacing, self._scheme)
            source, out = out, source
        if source is not phi:
            np.copyto(phi, source)
        clamp_nodes(flat, region, self._lower.ravel(), self._upper.ravel(), self._outer)
        self._fill_ghosts(phi)
        for extra in self._buffers[1:]:
            np.copyto(extra, phi)
        if self.settings.narrow_band:
            return nodes_within(flat, self.layout.interior_index, self._band)
        return self.layout.interior_index

    def _update_trapping(self):
        """Lock water cut off from the outlet and gas cut off from the source; True if anything new.

        The labelling is skipped, with the same answer, when the phases
        (the signs of phi) are node for node those of the last check that
        found nothing new and nothing was installed since: the same
        phases, grains and locks have the same connected parts.
        """
        phi = self.layout.interior(self._phi)
        gas, positive = phases = (phi < 0, phi > 0)
        if self._phases_without_news is not None and all(
                np.array_equal(a, b) for a, b in zip(phases, self._phases_without_news)):
            return False
        water = positive & (self.psi < 0)
        new_water = water & ~water_connected_to_outlet(water, self.outlet, self.psi < 0) & (self.water_lock == -np.inf)
        new_gas = gas & ~gas_connected_to_inlet(gas, self.source_nodes()) & (self.gas_lock == np.inf)
        if not (new_water.any() or new_gas.any()):
            self._phases_without_news = phases
            return False
        if new_water.any():
            region = dilate(new_water)
            self.water_lock[region] = np.maximum(self.water_lock[region], phi[region])
        if new_gas.any():
            region = dilate(new_gas)
            self.gas_lock[region] = np.minimum(self.gas_lock[region], phi[region])
        self._install(phi.copy())
        return True

    def _invade_by_spheres(self, curvature):
        """Add to the gas every ball of the meniscus radius that can slide there from the gas."""
        balls = sphere_invasion(self.psi, self.gas(), self.source_nodes(), curvature,
                                self.grid.spacing)
        if balls is None:
            return
        phi = self.layout.interior(self._phi)
        phi[...] = np.maximum(np.minimum(phi, np.maximum(balls, -self._outer)), self.layout.interior(self._lower))
        self._fill_ghosts(self._phi)

    def _restart_cycle(self):
        """Reinitialise and rebuild the band; the references a check cycle measures against.

        Returns the band, the reinitialised field (flat copy), and flat views
        of the current locks.
        """
        band = self._reinitialise()
        return band, self._phi.ravel().copy(), self._lower.ravel(), self._upper.ravel()

    def equilibrate(self, curvature):
        """Evolve the interface to rest at ``curvature``; returns a StepRecord.

        The field is advanced in intervals short enough that the interface
        cannot cross ``CHECK_TRAVEL`` node spacings in one.  After each interval
        the trapping locks are updated and the motion of the free interface
        since the previous check is measured.  Reinitialisation (which also
        rebuilds the band) happens only when needed: once the interface has
        moved ``CHECK_TRAVEL`` since the last one, when phi near the interface
        has drifted ``GRADIENT_TOLERANCE`` further from a signed distance than
        right after the last one, or when
        the trapping locks change.  Reinitialisation nudges the zero level
        set next to grains by a few hundredths of a node spacing, which is
        not motion of the interface; so the first ``SETTLE_INTERVALS``
        intervals after one are not measured.  Where curvature spreads the
        level sets fast enough that reinitialisation recurs before the nudge
        has relaxed, the interval test never passes; then the state just
        before one reinitialisation is compared with the state just before
        the previous one (the same phase of the cycle), against the same
        speed tolerance; or, since reinitialisation itself nudges the level
        set by up to ``REINIT_NUDGE`` spacings, the cycle counts as at rest
        when no edge moved more than that while the interface as a whole,
        the volume it swept spread over its area, moved ``MEAN_FRACTION``
        times slower than the speed tolerance (reinitialisation recurring
        every two intervals otherwise never lets a resting interface pass).
        The mean motion, unlike the saturation change, does not grow with
        the sample.
        """
        s = self.settings
        dx = self.grid.spacing
        start = time.perf_counter()
        timing = {"levelset": 0.0, "reinit": 0.0, "connectivity": 0.0}
        dt, interval, threshold, max_steps = self._march_parameters(curvature)
        strides = self.layout.strides
        drainage_jumps = s.morphological_start and curvature > max(self.last_curvature, 0.0)
        if drainage_jumps:
            self._invade_by_spheres(curvature)
        invaded_at = self.water_saturation()
        self.last_curvature = curvature
        tick = time.perf_counter()
        band, reinitialised, lower, upper = self._restart_cycle()
        timing["reinit"] += time.perf_counter() - tick
        previous, settle = None, SETTLE_INTERVALS
        cycle_start, cycle_steps, cycle_saturation = None, 0, np.nan
        saturation = self.water_saturation()
        steps, updates, converged, moved = 0, 0, False, np.inf
        if self.heartbeat is not None:
            self.heartbeat.start(curvature, max_steps)
        while steps < max_steps:
            tick = time.perf_counter()
            for _ in range(interval):
                self._time_step(curvature, dt, band)
            steps += interval
            updates += interval * band.shape[0] * s.runge_kutta
            cycle_steps += interval
            current = self._phi.ravel()
            measured = previous is not None and settle <= 0
            if measured:
                moved = interface_displacement(previous, current, band, strides, lower, upper, dx)
            drift = interface_displacement(reinitialised, current, band, strides, lower, upper, dx)
            gradient_growth = gradient_drift(current, reinitialised, band, strides, lower, upper, dx)
            tock = time.perf_counter()
            timing["levelset"] += tock - tick
            relocked = s.trapping and self._update_trapping()
            now = self.water_saturation()
            change, saturation = abs(now - saturation), now
            tick = time.perf_counter()
            timing["connectivity"] += tick - tock
            LOG.debug("C=%g step %d: moved %.3g (at rest below %.3g), drift %.3g, |grad phi| error grown %.3g, "
                      "dSw %.3g%s", curvature, steps, moved if measured else np.nan, threshold, drift,
                      gradient_growth, change, ", new trapping" if relocked else "")
            if self.heartbeat is not None:
                self.heartbeat.beat(steps, saturation, moved if measured else np.nan, threshold)
            if measured and moved < threshold and change < s.saturation_tolerance:
                converged = True
                break
            settle -= 1
            if not (relocked or drift > CHECK_TRAVEL or gradient_growth > GRADIENT_TOLERANCE):
                previous = current.copy()
                continue
            if cycle_start is not None and not relocked:
                converged, moved = self._cycle_at_rest(cycle_start, current, band, lower, upper,
                                                       threshold * cycle_steps / interval,
                                                       abs(saturation - cycle_saturation), cycle_steps)
                if converged:
                    break
            cycle_start, cycle_steps, cycle_saturation = current.copy(), 0, saturation
            if drainage_jumps and drift > CHECK_TRAVEL and saturation < invaded_at - s.saturation_tolerance:
                # the gas is sweeping into new pores: finish the jump at once
                self._invade_by_spheres(curvature)
                invaded_at = self.water_saturation()
            band, reinitialised, lower, upper = self._restart_cycle()
            previous, settle = None, SETTLE_INTERVALS
            timing["reinit"] += time.perf_counter() - tick
        if not converged:
            warnings.warn(f"the interface did not come to rest at C = {curvature:g} within "
                          f"{max_steps} time steps (largest motion {moved:.3g} node spacings "
                          f"per check, at rest below {threshold:.3g}); raise max_time_steps or the tolerances",
                          stacklevel=2)
        tick = time.perf_counter()
        spans = self.percolated()
        timing["connectivity"] += time.perf_counter() - tick
        return StepRecord(
            curvature=float(curvature), water_saturation=saturation, interface_area=self.interface_area(),
            percolated=spans, time_steps=steps, node_updates=updates, converged=converged,
            wall_seconds=time.perf_counter() - start, levelset_seconds=timing["levelset"],
            reinit_seconds=timing["reinit"], connectivity_seconds=timing["connectivity"])

    def _march_parameters(self, curvature):
        """Time step, time steps per check interval, the interval's rest threshold (node spacings), step cap."""
        s = self.settings
        dx = self.grid.spacing
        dt = cfl_time_step(curvature, dx, self.grid.dim, s.cfl)
        travel_per_step = (abs(curvature) + 1.0 / dx) * dt
        interval = max(1, int(CHECK_TRAVEL * dx / travel_per_step))
        driving = max(abs(curvature), 1.0 / self.packing.radii.max())
        threshold = s.speed_tolerance * driving * interval * dt / dx
        max_steps = s.max_time_steps or int(TIME_STEPS_PER_VOXEL2 * self.voxels_per_radius ** 2)
        return dt, interval, threshold, max_steps

    def _cycle_at_rest(self, cycle_start, current, band, lower, upper, cycle_threshold, cycle_change, cycle_steps):
        """The test across reinitialisations (see ``equilibrate``): (at rest, largest edge motion in spacings).

        Compares the state just before this reinitialisation with the state
        just before the previous one.
        """
        dx = self.grid.spacing
        moved = interface_displacement(cycle_start, current, band, self.layout.strides, lower, upper, dx)
        mean_motion = np.nan
        if moved < REINIT_NUDGE:  # in spacings: swept volume over area
            mean_motion = cycle_change * self._pore_volume / (max(self.interface_area(), 1e-300) * dx)
        LOG.debug("  over the %d steps since the last reinitialisation: moved %.3g, mean %.3g (at rest "
                  "below %.3g), dSw %.3g", cycle_steps, moved, mean_motion, cycle_threshold, cycle_change)
        at_rest = (moved < cycle_threshold and cycle_change < self.settings.saturation_tolerance) or \
            mean_motion < MEAN_FRACTION * cycle_threshold
        return at_rest, moved
