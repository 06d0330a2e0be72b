"""Can the grid represent the packing and the schedule?

Throats narrower than two node spacings, closed reservoir faces, and
curvatures above 1/spacing.

What counts as a throat here (kept simple on purpose):

* 2D: the gap between two disks along their line of centres.  Gas crossing
  between two disks passes this gap, whose half-width h sets the entry
  curvature 1/h (docs/physics.md).
* 3D: the same gap between two spheres.  It is not the opening gas passes
  (that is the throat of three or more spheres around it), but it is the
  narrowest part of every such throat the pair borders: a gap the grid
  cannot resolve is closed or open depending on where the nodes fall, and
  the entry curvature of those throats moves with it (MS-P for three equal
  spheres: C R = 11.3 touching, 8.2 with gap 0.1 R).

Pairs are taken among the grains and between a grain and the mirror image
of a grain across a closed box face (every face but the inlet and the
outlet, which are reservoirs): ``half_throat_2d``-like geometries have their
throat against a mirror plane.  The box faces of the packing are used, not
the grid's last node planes, which may miss them by up to half a spacing
(``Grid.for_box`` logs that).  A throat counts only where its middle (the
midpoint of the gap on the line of centres) lies in the box, within half a
spacing (elsewhere the mirror planes replace the geometry), and in the pore
space, no nearer to any other grain or image than to the pair: the image of
a grain whose centre is inside the box lies, inside the box, within the
grain itself, so a gap to that image is often no gap at all.  Images across
two faces at once (corners, edges) are not considered, and a grain whose
centre lies outside the box is taken whole, though the grid sees only its
part inside the box.

A gap narrower than ``CONTACT_TOLERANCE`` times the smaller radius is a
contact (touching grains, or touching up to rounding), not a throat; no grid
resolves it, and it should not make a packing with contacts warn.  A gap
narrower than ``MIN_THROAT_SPACINGS`` = 2 node spacings is unresolved: its
entry curvature (2/gap for a 2D throat or a slit) lies above 1/spacing, the
largest curvature the grid holds (the curvature kernel clamps kappa there),
so gas crosses it at 1.2-2/spacing instead, or never, depending on where the
nodes fall (tests/test_hard_grids.py).  Accurate entry curvatures need more:
the throat tests use 8 spacings across the gap for 2 %.
"""
from dataclasses import dataclass
import math
import warnings

import numpy as np
from scipy.spatial import cKDTree

from .connectivity import FACE_NAMES

MIN_THROAT_SPACINGS = 2.0   # a throat narrower than this many node spacings is unresolved
CONTACT_TOLERANCE = 1e-6    # gaps below this fraction of the smaller radius are contacts
_ROUNDING = 1e-9            # relative slack, so that a gap of exactly two spacings is resolved


class ResolutionWarning(UserWarning):
    """The grid cannot represent part of the pore space (``warnings.simplefilter`` can silence it)."""


@dataclass(frozen=True)
class Throat:
    """A gap between two grains (or a grain and a mirror image of one).

    ``mirror`` is the box face across which grain ``second`` is mirrored, or
    None for two grains of the packing.  ``middle`` is the midpoint of the
    gap on the line of centres.
    """

    first: int
    second: int
    mirror: str   # or None
    gap: float
    middle: np.ndarray

    def describe(self):
        other = f"the mirror image of grain {self.second} across face {self.mirror}" if self.mirror \
            else f"grain {self.second}"
        return f"between grain {self.first} and {other}, at {np.round(self.middle, 4).tolist()}"


def narrow_throats(packing, spacing, closed_faces, min_spacings=MIN_THROAT_SPACINGS):
    """The throats of ``packing`` narrower than ``min_spacings`` node spacings, narrowest first.

    Parameters
    ----------
    packing : Packing
    spacing : float
        Grid spacing.
    closed_faces : iterable of str
        Box faces that are mirror planes ('x-', 'y+', ...): all but the inlet and outlet.
    min_spacings : float

    Returns
    -------
    list of Throat
    """
    centres, radii, box = packing.centres, packing.radii, packing.box
    limit = min_spacings * spacing * (1.0 - _ROUNDING)
    reach = 2.0 * radii.max() + limit
    tree = cKDTree(centres)
    images = []   # (face, indices of the mirrored grains, mirrored centres)
    for face in closed_faces:
        axis, side = FACE_NAMES[face]
        plane = box[0 if side < 0 else 1, axis]
        offset = np.abs(centres[:, axis] - plane)
        # a grain centred on the face is its own image
        near = np.flatnonzero((offset < radii + reach) & (offset > 1e-9 * radii))
        mirrored = centres[near].copy()
        mirrored[:, axis] = 2.0 * plane - mirrored[:, axis]
        images.append((face, near, mirrored))
    solid_centres = np.vstack([centres] + [m for _, _, m in images])
    solid_radii = np.concatenate([radii] + [radii[n] for _, n, _ in images])
    solid = cKDTree(solid_centres)
    throats, seen = {}, set()

    def consider(i, j, others, face):
        delta = others - centres[i]
        distance = np.linalg.norm(delta, axis=1)
        gap = distance - radii[i] - radii[j]
        narrow = (gap > CONTACT_TOLERANCE * np.minimum(radii[i], radii[j])) & (gap < limit)
        if not narrow.any():
            return
        i, j, delta, distance, gap = i[narrow], j[narrow], delta[narrow], distance[narrow], gap[narrow]
        middle = centres[i] + delta * ((radii[i] + 0.5 * gap) / distance)[:, None]
        inside = np.all((middle >= box[0] - 0.5 * spacing) & (middle <= box[1] + 0.5 * spacing), axis=1)
        for a, b, g, m in zip(i[inside], j[inside], gap[inside], middle[inside]):
            key = (face, min(a, b), max(a, b))   # (i, image of j) mirrors (j, image of i)
            place = tuple(np.round(m / spacing, 6))
            if key in throats or place in seen:
                continue
            # the middle of a throat lies in the pore space, half the gap from the nearest grain;
            # if a third grain (or the real grain behind an image) covers it, that is no throat
            nearby = solid.query_ball_point(m, radii.max() + g)
            depth = np.max(solid_radii[nearby] - np.linalg.norm(solid_centres[nearby] - m, axis=1))
            if depth <= -0.5 * g * (1.0 - 1e-6):
                throats[key] = Throat(int(a), int(b), face, float(g), m)
                seen.add(place)

    pairs = tree.query_pairs(reach, output_type="ndarray")
    if len(pairs):
        consider(pairs[:, 0], pairs[:, 1], centres[pairs[:, 1]], None)
    for face, near, mirrored in images:
        if near.size == 0:
            continue
        found = tree.sparse_distance_matrix(cKDTree(mirrored), reach, output_type="ndarray")
        if len(found):
            i, k = found["i"].astype(np.int64), found["j"].astype(np.int64)
            consider(i, near[k], mirrored[k], face)
    return sorted(throats.values(), key=lambda t: t.gap)


def check_resolution(solver):
    """Warn (``ResolutionWarning``) about what ``solver``'s grid cannot represent; returns the narrow throats.

    * throats narrower than ``MIN_THROAT_SPACINGS`` node spacings (see the
      module doc), with the ``voxels_per_radius`` that would resolve the
      narrowest;
    * an inlet or outlet face with no node in the pore space: gas cannot
      enter, or water cannot leave, so drainage will not start.
    """
    packing, grid = solver.packing, solver.grid
    dim = packing.dim
    reservoirs = [face for face in (solver.inlet, solver.outlet) if face is not None]
    closed = [name for name, face in FACE_NAMES.items() if face[0] < dim and face not in reservoirs]
    throats = narrow_throats(packing, grid.spacing, closed)
    if throats:
        narrowest = throats[0]
        needed = _tenths_up(MIN_THROAT_SPACINGS * packing.radii.min() / narrowest.gap)
        count, them = (f"{len(throats)} throats are", "them") if len(throats) > 1 else ("a throat is", "it")
        warnings.warn(
            f"{count} narrower than {MIN_THROAT_SPACINGS:g} node spacings ({MIN_THROAT_SPACINGS * grid.spacing:.3g}), "
            f"which the grid does not resolve: it holds no meniscus of curvature above about "
            f"1/spacing = {1.0 / grid.spacing:.3g}, and gas may cross {them} from there on, below the entry "
            f"curvature, or never, depending on where the nodes fall. "
            f"The narrowest, {narrowest.describe()}, is {narrowest.gap:.3g} wide "
            f"({narrowest.gap / grid.spacing:.2f} spacings); voxels_per_radius >= {needed:.3g} would resolve it "
            f"(now {solver.voxels_per_radius:g}). If such gaps stand for contacts, make the grains touch.",
            ResolutionWarning, stacklevel=3)
    names = {face: name for name, face in FACE_NAMES.items()}
    trapping = solver.trapping
    outcomes = {
        "inlet": "gas cannot enter, and drainage leaves the sample water-saturated (Sw = 1)",
        "outlet": "water cannot leave, " + ("so it is all trapped from the start and drainage leaves Sw = 1"
                                            if trapping else "and without trapping it vanishes as the gas enters"),
    }
    for face, role in ((solver.inlet, "inlet"), (solver.outlet, "outlet")):
        if face is None or (role == "inlet" and getattr(solver, "gas_source", None) is not None):
            continue   # no inlet face, or an injection region that gas enters from anyway
        index = [slice(None)] * dim
        index[face[0]] = 0 if face[1] < 0 else grid.shape[face[0]] - 1
        if not (solver.psi[tuple(index)] < 0).any():
            warnings.warn(
                f"the {role} face {names[face]} is covered by grains (none of its nodes lies in the pore space): "
                f"{outcomes[role]}. Choose another {role} face, or move or shrink the grains that cover it.",
                ResolutionWarning, stacklevel=3)
    return throats


def check_schedule(solver, schedule):
    """Warn (``ResolutionWarning``) about curvatures of ``schedule`` above 1/spacing; returns them.

    The level-set update clamps the interface's curvature to one per node
    spacing (``levelset.advance.pqs_stage``), so at a larger C no meniscus
    can be at rest: the interface advances wherever it is free, and a step
    ends only where locks stop all of it, or at the time-step cap.  On the
    3D rcp case (5 voxels per radius, C to 11) such steps took 59 % of the
    wall time and moved Sw by less than 0.001 each.
    """
    limit = 1.0 / solver.grid.spacing
    beyond = [float(c) for c in schedule if abs(c) > limit * (1.0 + _ROUNDING)]
    if beyond:
        largest = max(abs(c) for c in beyond)
        needed = _tenths_up(largest * solver.packing.radii.min())
        warnings.warn(
            f"{len(beyond)} of the schedule's {len(schedule)} curvatures (C = {beyond[0]:g} to {beyond[-1]:g}) lie "
            f"above 1/spacing = {limit:.3g}, the largest curvature the grid holds: no meniscus rests there, so each "
            f"such step runs until the gas stops at grains and trapped water or to the time-step cap "
            f"(max_time_steps), and gas crosses throats the grid does not resolve. End the schedule at "
            f"{limit:.3g}, or use voxels_per_radius >= {needed:.3g} (now {solver.voxels_per_radius:g}).",
            ResolutionWarning, stacklevel=3)
    return beyond


def _tenths_up(voxels_per_radius):
    """A voxels_per_radius to suggest: rounded up to a tenth (a value a hair above a tenth stays on it)."""
    return math.ceil(10.0 * voxels_per_radius - 1e-6) / 10.0
