"""Progressive quasi-static (PQS) drainage and imbibition with the level-set method.

At each imposed curvature C the gas/water interface is evolved with
``phi_t + (C - kappa) |grad phi| = 0`` until it rests (Prodanovic & Bryant
2006).  phi < 0 is gas, psi > 0 is solid; after every Runge-Kutta stage

    phi = max(min(phi, upper), lower),
    lower = max(psi, water lock),  upper = min(gas source, gas lock),

so gas never enters a grain (zero contact angle), the gas source stays gas,
and trapped phases keep their place.  With a contact angle 0 < theta < 90
degrees the grains are no obstacle: phi is continued into them so that the
interface meets them at theta (``lsmpqs.levelset.wetting``), ``lower``
holds only the water locks, and every measurement reads the gas in the pore
space, max(phi, psi) < 0.  The gas source is the reservoir
beyond the inlet face, or an injection region (``gas_source``, e.g. gas put
into a few pores), or both (``lsmpqs.reservoirs``).  The locks hold water
cut off from the outlet and gas cut off from the source
(``lsmpqs.trapping``); they are updated by ``scipy.ndimage.label`` at every
steady-state check.

Steady state is checked every few time steps (``lsmpqs.rest``): the
interface is at rest when its largest displacement between checks
corresponds to less than ``speed_tolerance`` times the driving speed C, and
the saturation changed by less than ``saturation_tolerance``.
"""
import logging
import time
import warnings

import numpy as np
from . import trapping
from .connectivity import ConnectedPart, face_mask, face_slice, parse_face, percolates
from .geometry import mask_level_set
from .grid import Grid
from .morphology import sphere_invasion
from .levelset import (RUNGE_KUTTA_STAGES, SCHEMES, PaddedLayout, clamp_nodes, continue_into_solid, curvature_at,
                       nodes_near, nodes_within, pqs_stage, reinitialise_step, solid_normals, subcell_distances)
from .records import StepRecord
from .reservoirs import Reservoirs
from .rest import CHECK_TRAVEL, GRADIENT_TOLERANCE, RestTest, march_parameters
from .settings import SolverSettings
from .vacated import check_vacated_space, fill_vacated

LOG = logging.getLogger(__name__)
BUFFER = 3.0          # node spacings of reinitialised buffer beyond the band (the WENO5 reach)
REINIT_DTAU = 0.3     # reinitialisation pseudo-time step, in node spacings
STAGE_CONTINUATIONS = 2    # continuation steps into the grains after every Runge-Kutta stage (contact angle)
INSTALL_CONTINUATIONS = 20  # ...after a field is installed, reinitialised or jumped morphologically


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
        The numerical options (default ``SolverSettings()``).
    trapping : bool
        Water cut off from the outlet stays water, and gas cut off from every
        gas source stays gas (the scene's ``trapping``).  False: both are free
        to drain or vanish.
    initial_gas : ndarray, optional
        Level set (negative inside) of gas present from the start besides the
        inlet reservoir, on the solver's grid.
    gas_source : ndarray, optional
        Level set (negative inside) of an injection region on the solver's
        grid: gas held at the imposed pressure throughout, like the inlet
        reservoir.  Gas cut off from every source is trapped (see ``trapping``).
    contact_angle : float
        theta through water, degrees, in [0, 90) (the scene's ``contact_angle``).
        0: the grains are an obstacle to the gas; above 0 the interface meets
        them at theta (``lsmpqs.levelset.wetting``).
    """

    def __init__(self, packing, voxels_per_radius, inlet="x-", outlet="x+", settings=None, trapping=True,
                 initial_gas=None, gas_source=None, contact_angle=0.0):
        if not voxels_per_radius >= 2:
            raise ValueError(f"voxels_per_radius must be at least 2 (got {voxels_per_radius}); "
                             "4 or more across the narrowest throat is needed for accurate entry curvatures")
        if not (np.isfinite(contact_angle) and 0.0 <= contact_angle < 90.0):
            raise ValueError(f"contact_angle is theta through water in degrees, in [0, 90); got {contact_angle!r}")
        self.contact_angle = float(contact_angle)
        self._cos_theta = np.cos(np.radians(self.contact_angle))
        self.packing = packing
        self.settings = settings or SolverSettings()
        self.trapping = trapping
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
        for face in (self.inlet, self.outlet):  # the reservoirs are not part of the sample
            if face is not None:
                self._weights[face_slice(self.grid.shape, face)] = 0.0
        dx = self.grid.spacing
        self._band = self.settings.band_width * dx
        self._outer = self._band + BUFFER * dx
        self._mask_grains()
        self.water_lock = np.full(self.grid.shape, -np.inf)
        self.gas_lock = np.full(self.grid.shape, np.inf)
        self.gas_source = None if gas_source is None else np.asarray(gas_source, dtype=float)
        self.reservoirs = Reservoirs(self.grid, self.layout, self.inlet, self.outlet, self.gas_source)
        self._water_part = ConnectedPart(face_mask(self.grid.shape, self.outlet), full_connectivity=True)
        self._gas_part = ConnectedPart(self.source_nodes(), full_connectivity=False)
        self._phi = None  # the padded fields are allocated by the first _install
        phi = np.minimum(self.layout.interior(self.reservoirs.gas), self._outer)
        if initial_gas is not None:
            phi = np.minimum(phi, initial_gas)
        self._install(np.maximum(np.maximum(phi, self.psi), self.layout.interior(self.reservoirs.water)))
        self.last_curvature = -np.inf
        self.heartbeat = None  # a progress.Heartbeat, told how each long step goes
        from .resolution import check_resolution
        check_resolution(self)  # warns of throats narrower than two spacings and of closed reservoir faces
        if self.trapping:
            # water with no path to the outlet from the start (behind a wall of touching grains, or
            # with the outlet face covered) is trapped before the first step's morphological jump can
            # drain it; otherwise the result would depend on morphological_start
            self._update_trapping()

    # --- state ---------------------------------------------------------------------------
    @property
    def phi(self):
        """The interface level set on the grid nodes, masked by the grains (max(phi, psi), a copy)."""
        return self._pore_phi().copy()

    def state(self):
        """Everything needed to continue from here: phi (inside the grains too) and the two trapping locks."""
        return {"phi": self.layout.interior(self._phi).copy(), "water_lock": self.water_lock.copy(),
                "gas_lock": self.gas_lock.copy()}

    def restore(self, state):
        """Continue from a ``state()`` (e.g. one read back from a run file)."""
        for name in ("phi", "water_lock", "gas_lock"):
            if state[name].shape != self.grid.shape:
                raise ValueError(f"saved {name} has shape {state[name].shape}, the grid is {self.grid.shape}")
        self.water_lock = np.array(state["water_lock"], dtype=float)
        self.gas_lock = np.array(state["gas_lock"], dtype=float)
        self._install(np.asarray(state["phi"], dtype=float))

    @property
    def wetting(self):
        """True when the interface meets the grains at a contact angle above zero."""
        return self.contact_angle > 0.0

    def _install(self, phi):
        """Take ``phi`` (interior nodes) and the bounds from the current locks.

        The padded fields are written in place, allocated at the first call
        only: on a 3D grid each is 8 bytes per node, and the locks change
        many times a step.
        """
        if self._phi is None:
            self._lower, self._upper, self._phi = (np.empty(self.layout.padded_shape) for _ in range(3))
            self._buffers = [self._phi] + [np.empty_like(self._phi) for _ in range(self.settings.runge_kutta - 1)]
            # the rest test measures the free interface in the pore space: at an angle grain nodes count as held
            self._held_below = np.empty_like(self._phi) if self.wetting else self._lower
        inner = self.layout.interior
        obstacle = -np.inf if self.wetting else self.psi
        lower, upper = inner(self._lower), inner(self._upper)
        np.maximum(obstacle, inner(self.reservoirs.water), out=lower)
        np.maximum(lower, self.water_lock, out=lower)
        np.minimum(inner(self.reservoirs.gas), self.gas_lock, out=upper)
        inner(self._phi)[...] = phi
        for field in (self._lower, self._upper, self._phi):
            self.layout.fill_ghosts(field)
        self.reservoirs.hold_in_ghosts(self._lower, self._upper)
        if self.wetting:
            held = inner(self._held_below)
            np.copyto(held, lower)
            held[self.psi > 0] = np.inf
            self.layout.fill_ghosts(self._held_below)
        self._phases_without_news = None  # see _update_trapping
        for extra in self._buffers[1:]:
            np.copyto(extra, self._phi)
        if self.wetting:
            self._select_solid()

    def _mask_grains(self):
        """psi and the pore volume of the current packing, and at a contact angle the grain nodes and their normals."""
        self.psi = mask_level_set(self.packing, self.grid, reach=max(self._outer, self.packing.radii.max()))
        self._pore_volume = self._volume(self.psi)
        if self.wetting:
            self._psi_padded = self.layout.pad(self.psi)
            self._solid = self.layout.interior_index[self.psi.ravel() > 0]
            self._normals = solid_normals(self._psi_padded, self._solid, self.layout.strides)
            self._scratch = np.empty_like(self._psi_padded)

    def _select_solid(self):
        """The grain nodes within the reinitialised reach of the interface, whose phi the contact angle sets."""
        near = np.abs(self._phi.ravel()[self._solid]) < self._outer
        self._solid_band, self._solid_normals = self._solid[near], self._normals[near]
        self._continue(INSTALL_CONTINUATIONS)

    def _continue(self, iterations, field=None):
        """Continue phi into the grains at the contact angle (no-op at zero angle)."""
        if not self.wetting:
            return
        field = self._phi if field is None else field
        self._fill_ghosts(field)
        continue_into_solid(field.ravel(), self._scratch.ravel(), self._solid_band, self._solid_normals,
                            self.layout.strides, self._cos_theta, iterations)

    def _pore_phi(self):
        """Interior phi with the gas confined to the pore space: max(phi, psi) (phi itself at zero angle)."""
        phi = self.layout.interior(self._phi)
        return np.maximum(phi, self.psi) if self.wetting else phi

    def source_nodes(self):
        """Boolean mask of the nodes gas can be connected to: the inlet face and the injection region."""
        return self.reservoirs.source_nodes

    def move_grains(self, centres, vacated_space="touching"):
        """Put the grains at new ``centres`` and re-mask the interface on the new pore space.

        psi is rebuilt; gas cannot sit inside a grain (phi >= psi).  Locked
        gas under a grain's new position is released, and the next drainage
        step starts from a fresh morphological jump, since pores may have
        opened at the current curvature.  Water in the space a grain moves
        into is removed, as if it left by the outlet, connected or not.
        Space a grain vacated is filled according to ``vacated_space``, one
        of ``lsmpqs.vacated.VACATED_SPACE``.
        """
        check_vacated_space(vacated_space)
        old_solid = self.psi >= 0
        self.packing = self.packing.moved(centres)
        self._mask_grains()
        self.gas_lock[self.psi > 0] = np.inf
        phi = self.phi
        fill_vacated(phi, old_solid, self.psi, vacated_space)
        self._install(np.maximum(phi, self.psi))
        self.last_curvature = -np.inf

    # --- measurements --------------------------------------------------------------------
    def _volume(self, level_set):
        """Volume where level_set < 0, with sub-voxel fractions and trapezoid face weights."""
        fraction = level_set / self.grid.spacing
        np.subtract(0.5, fraction, out=fraction)
        np.clip(fraction, 0.0, 1.0, out=fraction)
        fraction *= self._weights
        return float(np.sum(fraction)) * self.grid.voxel_volume

    @property
    def pore_volume(self):
        """Pore volume (area in 2D) the saturation is measured against: sub-voxel fractions, face weights."""
        return self._pore_volume

    def water_saturation(self):
        """Water volume over pore volume."""
        return 1.0 - self._volume(self._pore_phi()) / self._pore_volume

    def gas(self):
        """Boolean gas mask on the grid nodes (pore space only)."""
        return self._pore_phi() < 0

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
        phi = self._pore_phi()
        width = 1.5 * dx
        # delta * |grad phi| * free * weights, computed in place (the 3D grids are large)
        integrand = np.multiply(np.pi, phi)
        integrand /= width
        np.cos(integrand, out=integrand)
        integrand += 1.0
        integrand /= 2.0 * width
        integrand[np.abs(phi) >= width] = 0.0
        integrand *= self._gradient_norm()
        free = np.maximum(self.layout.interior(self._lower), self.psi)
        np.subtract(phi, free, out=free)
        free /= dx
        np.clip(free, 0.0, 1.0, out=free)
        integrand *= free
        integrand *= self._weights
        return float(np.sum(integrand)) * self.grid.voxel_volume

    def _gradient_norm(self):
        """|grad phi| at the interior nodes by central differences, one axis' temporary at a time."""
        inner = self.layout.inner
        norm = None
        for axis in range(self.grid.dim):
            ahead, behind = list(inner), list(inner)
            ahead[axis] = slice(inner[axis].start + 1, inner[axis].stop + 1)
            behind[axis] = slice(inner[axis].start - 1, inner[axis].stop - 1)
            slope = self._phi[tuple(ahead)] - self._phi[tuple(behind)]
            slope /= 2.0 * self.grid.spacing
            np.square(slope, out=slope)
            norm = slope if norm is None else np.add(norm, slope, out=norm)
        return np.sqrt(norm, out=norm)

    def free_interface_curvature(self, clearance):
        """Curvature of the free interface, sampled at the nodes next to it farther than ``clearance`` from grains.

        The curvature at a node lies on the level set through that node, a
        distance phi from the interface; it is carried to the interface as
        for an umbilic surface, kappa_0 = kappa / (1 - phi kappa / (d - 1)),
        exact for circles and spheres.
        """
        phi = self._pore_phi()
        selected = (np.abs(phi) < self.grid.spacing) & (self.psi < -clearance) \
            & (self.water_lock == -np.inf) & (self.gas_lock == np.inf)
        nodes = self.layout.interior_index.reshape(self.grid.shape)[selected]
        kappa = curvature_at(self._phi.ravel(), nodes, self.layout.strides, self.grid.spacing)
        return kappa / (1.0 - phi[selected] * kappa / (self.grid.dim - 1))

    # --- evolution -----------------------------------------------------------------------
    def _fill_ghosts(self, field):
        self.layout.fill_ghosts(field)
        self.reservoirs.clamp_ghosts(field, self._lower, self._upper)

    def _time_step(self, curvature, dt, band):
        alphas = RUNGE_KUTTA_STAGES[self.settings.runge_kutta]
        buffers = self._buffers
        for stage, alpha in enumerate(alphas):
            source = buffers[stage]
            out = buffers[stage + 1] if stage + 1 < len(alphas) else self._phi
            self._fill_ghosts(source)
            pqs_stage(source.ravel(), self._phi.ravel(), out.ravel(), alpha, band, self.layout.strides,
                      self.grid.spacing, dt, curvature, self._scheme, self._lower.ravel(), self._upper.ravel())
            self._continue(STAGE_CONTINUATIONS, out)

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
        spare = self._buffers[1]  # the Runge-Kutta scratch field, refilled from phi below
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
        if self.wetting:
            self._select_solid()
        for extra in self._buffers[1:]:
            np.copyto(extra, phi)
        band = nodes_within(flat, self.layout.interior_index, self._band) if self.settings.narrow_band \
            else self.layout.interior_index
        if self.wetting:  # grain nodes follow the pore space by the continuation alone
            band = band[self._psi_padded.ravel()[band] <= 0]
        return band

    def _update_trapping(self):
        """Lock water cut off from the outlet and gas cut off from the source; True if anything new.

        The check is skipped, with the same answer, when the phases (the
        signs of phi) are node for node those of the last check that found
        nothing new and nothing was installed since: the same phases,
        grains and locks have the same connected parts.  Otherwise the
        connected parts are followed from the last check where the phases
        changed (``connectivity.ConnectedPart``), labelling the grid only
        where that cannot tell.
        """
        phi = self._pore_phi()
        phases = (phi < 0, phi > 0)
        if self._phases_without_news is not None and all(
                np.array_equal(a, b) for a, b in zip(phases, self._phases_without_news)):
            return False
        new_water, new_gas = trapping.newly_trapped(phases, self.psi, self._water_part, self._gas_part,
                                                    self.water_lock, self.gas_lock)
        if not (new_water.any() or new_gas.any()):
            self._phases_without_news = phases
            return False
        trapping.lock(phi, new_water, new_gas, self.water_lock, self.gas_lock)
        self._install(self.layout.interior(self._phi).copy())
        return True

    def _invade_by_spheres(self, curvature):
        """Add to the gas every ball of the meniscus radius that can slide there from the gas."""
        balls = sphere_invasion(self.psi, self.gas(), self.source_nodes(), curvature,
                                self.grid.spacing)
        if balls is None:
            return
        phi = self.layout.interior(self._phi)
        # max(min(phi, max(balls, -outer)), lower), in the balls' array: no full-grid temporaries
        np.maximum(balls, -self._outer, out=balls)
        np.minimum(phi, balls, out=balls)
        np.maximum(balls, self.layout.interior(self._lower), out=phi)
        self._fill_ghosts(self._phi)
        self._continue(INSTALL_CONTINUATIONS)

    def _restart_cycle(self, rest):
        """Reinitialise and rebuild the band, and tell the rest test what to measure against; returns the band."""
        band = self._reinitialise()
        rest.restart(band, self._phi.ravel().copy(), self._held_below.ravel(), self._upper.ravel())
        return band

    def equilibrate(self, curvature):
        """Evolve the interface to rest at ``curvature``; returns a StepRecord.

        The field is advanced in check intervals (``lsmpqs.rest``).  After each
        the trapping locks are updated and the motion of the free interface
        since the previous check is measured.  Reinitialisation (which also
        rebuilds the band) happens only when needed: once the interface has
        moved ``CHECK_TRAVEL`` since the last one, when phi near the interface
        has drifted ``GRADIENT_TOLERANCE`` further from a signed distance than
        right after the last one, or when the trapping locks change.  The
        interface is at rest when the interval test or, just before a
        reinitialisation, the span test passes
        (``RestTest``).
        """
        s = self.settings
        start = time.perf_counter()
        timing = {"levelset": 0.0, "reinit": 0.0, "connectivity": 0.0}
        dt, interval, threshold, max_steps = march_parameters(curvature, self.grid, s, self.voxels_per_radius,
                                                              self.packing.radii.max())
        drainage_jumps = s.morphological_start and curvature > max(self.last_curvature, 0.0)
        if drainage_jumps:
            self._invade_by_spheres(curvature)
        invaded_at = self.water_saturation()
        self.last_curvature = curvature
        tick = time.perf_counter()
        rest = RestTest(self, threshold, interval, s.saturation_tolerance)
        band = self._restart_cycle(rest)
        timing["reinit"] += time.perf_counter() - tick
        saturation = self.water_saturation()
        steps, updates, converged = 0, 0, False
        if self.heartbeat is not None:
            self.heartbeat.start(curvature, max_steps)
        while steps < max_steps:
            tick = time.perf_counter()
            for _ in range(interval):
                self._time_step(curvature, dt, band)
            steps += interval
            updates += interval * band.shape[0] * s.runge_kutta
            current = self._phi.ravel()
            measured, drift, gradient_growth = rest.measure(current)
            timing["levelset"] += time.perf_counter() - tick
            relocked, change, saturation = self._check_phases(saturation, timing)
            tick = time.perf_counter()
            moved = rest.moved if measured else np.nan
            LOG.debug("C=%g step %d: moved %.3g (at rest below %.3g), drift %.3g, |grad phi| error grown %.3g, "
                      "dSw %.3g%s", curvature, steps, moved, threshold, drift, gradient_growth, change,
                      ", new trapping" if relocked else "")
            if self.heartbeat is not None:
                self.heartbeat.beat(steps, saturation, moved, threshold)
            if rest.interval_at_rest(measured, change):
                converged = True
                break
            if not (relocked or drift > CHECK_TRAVEL or gradient_growth > GRADIENT_TOLERANCE):
                rest.keep(current)
                continue
            if rest.span_at_rest(current, saturation, relocked):
                converged = True
                break
            if drainage_jumps and drift > CHECK_TRAVEL and saturation < invaded_at - s.saturation_tolerance:
                # the gas is sweeping into new pores: finish the jump at once
                self._invade_by_spheres(curvature)
                invaded_at = self.water_saturation()
            band = self._restart_cycle(rest)
            timing["reinit"] += time.perf_counter() - tick
        if not converged:
            warnings.warn(f"the interface did not come to rest at C = {curvature:g} within "
                          f"{max_steps} time steps (largest motion {rest.moved:.3g} node spacings "
                          f"per check, at rest below {threshold:.3g}); raise max_time_steps or the tolerances",
                          stacklevel=2)
        return self._record(curvature, saturation, steps, updates, converged, start, timing)

    def _check_phases(self, saturation, timing):
        """After a check interval: update the trapping locks and measure Sw; (locks changed, |dSw|, Sw)."""
        tick = time.perf_counter()
        relocked = self.trapping and self._update_trapping()
        now = self.water_saturation()
        timing["connectivity"] += time.perf_counter() - tick
        return relocked, abs(now - saturation), now

    def _record(self, curvature, saturation, steps, updates, converged, start, timing):
        """The StepRecord of an equilibration that began at ``start`` (perf_counter) with these timings."""
        tick = time.perf_counter()
        spans = self.percolated()
        timing["connectivity"] += time.perf_counter() - tick
        return StepRecord(
            curvature=float(curvature), water_saturation=saturation, interface_area=self.interface_area(),
            percolated=spans, time_steps=steps, node_updates=updates, converged=converged,
            wall_seconds=time.perf_counter() - start, levelset_seconds=timing["levelset"],
            reinit_seconds=timing["reinit"], connectivity_seconds=timing["connectivity"])
