"""A pore-network peer of the level set: YADE's TwoPhaseFlowEngine drains the sample in O, grains fixed.

Quasi-static primary drainage on the regular Delaunay triangulation of the
spheres (one pore per tetrahedron, one throat per facet; YADE's
``pkg/pfv/TwoPhaseFlowEngine``, Yuan, Chareyre & Darve 2016, Adv. Water
Resour. 95): at an imposed capillary pressure Pc every water-filled pore
next to gas connected to the gas reservoir is invaded when Pc exceeds both
its throat's entry pressure gamma / r_throat (``entryPressureMethod`` 1: the Mayer-Stowe-Princen
radius of the throat's three spheres, the inscribed radius on a throat
with a wall; zero contact angle) and gamma / r_body (the pore's inscribed
sphere), recursively; water cut off from its reservoir stays (trapping).

Boundary conditions, in the flow engine's boundary indices 0..5, which are
the wall ids xmin, xmax, ymin, ymax, zmin, zmax of :mod:`yade_bridge.build`:
ymax (3) is the gas reservoir at Pc, ymin (2) the water reservoir at 0,
the other four walls are closed.  The quasi-static invasion itself
hard-wires boundary 2 as water and 3 as gas (``initializeReservoirs``), so
``bndCondIsPressure`` and ``bndCondIsWaterReservoir`` below only say the
same.  The pores that touch the top or bottom wall are the reservoirs, at
saturation 0 and 1 throughout, and are not part of Sw.  The pores that touch
a lateral wall are (``getSaturation(True)``), as the level set counts the
pore space up to every wall.

The engine replaces O.engines, so nothing steps the DEM while it drains:
the grains stay where the sample left them, like the level set's fixed grains.
"""
from dataclasses import dataclass
import time

import numpy as np

from .build import O, W, WALL_IDS

BOUNDARIES = ("xmin", "xmax", "ymin", "ymax", "zmin", "zmax")  # the flow engine's boundary indices 0..5
GAS, WATER = BOUNDARIES.index("ymax"), BOUNDARIES.index("ymin")
GAS_WALL_ID, WATER_WALL_ID = WALL_IDS["ymax"], WALL_IDS["ymin"]  # as vertices of the triangulation


@dataclass(frozen=True)
class NetworkDrainage:
    """What :func:`network_drainage` measured, one entry per imposed capillary pressure.

    Attributes
    ----------
    capillary_pressure : ndarray
        Imposed Pc = p_gas - p_water, Pa.
    water_saturation : ndarray
        Water volume over pore volume, the reservoir pores at the top and
        bottom walls excluded.
    percolated : ndarray of bool
        Gas connected to the gas reservoir holds a pore next to the water
        reservoir: it has crossed the sample.
    pores : int
        Pores (tetrahedra) of the network, the reservoir pores included.
    inlet_pore_fraction : float
        Pore volume of the gas reservoir's pores (those touching the top
        wall) over that of every pore: the layer the level set counts in
        its Sw and the network does not.
    seconds : float
        Wall time of the triangulation, the pore geometry and every invasion.
    """

    capillary_pressure: np.ndarray
    water_saturation: np.ndarray
    percolated: np.ndarray
    pores: int
    inlet_pore_fraction: float
    seconds: float


def network_drainage(capillary_pressures, surface_tension):
    """Drain the sample in O through rising ``capillary_pressures`` with TwoPhaseFlowEngine.

    Parameters
    ----------
    capillary_pressures : sequence of float
        Rising Pc, Pa; the gas reservoir (top wall) is held at Pc, the water
        reservoir (bottom wall) at 0.
    surface_tension : float
        gamma, N/m.

    Returns
    -------
    NetworkDrainage

    Notes
    -----
    The simulation in O must have the six walls of :mod:`yade_bridge.build`
    (ids 0..5) and its spheres; its engines are replaced by the flow engine
    (dead: only called here), so the DEM cannot step afterwards without
    engines of its own.  Each call builds the network anew from the sphere
    positions, starting saturated.
    """
    pressures = np.asarray(capillary_pressures, dtype=float)
    if np.any(np.diff(pressures) < 0) or not np.all(np.isfinite(pressures)):
        raise ValueError("the capillary pressures of a drainage must be finite and rising")
    started = time.perf_counter()
    flow = W.TwoPhaseFlowEngine(dead=True, label="network")
    O.engines = [flow]
    flow.wallIds = [WALL_IDS[name] for name in BOUNDARIES]
    flow.boundaryUseMaxMin = [False] * 6  # the network ends on the walls, where the level set's box does
    flow.bndCondIsPressure = [index in (GAS, WATER) for index in range(6)]
    flow.bndCondIsWaterReservoir = [index == WATER for index in range(6)]
    flow.bndCondValue = [0.0] * 6
    flow.surfaceTension = surface_tension
    flow.entryPressureMethod = 1          # MS-P
    flow.isDrainageActivated, flow.isImbibitionActivated = True, False
    flow.isPhaseTrapped = True            # water cut off from its reservoir stays, as with lsmpqs trapping
    flow.isInvadeBoundary = True          # pores at the lateral walls can drain
    flow.initialization()
    outlet_pores, inlet_pore_fraction = _reservoir_neighbours(flow)
    saturation, percolated = [], []
    for pc in pressures:
        flow.bndCondValue = [pc if index == GAS else 0.0 for index in range(6)]
        flow.invasion()
        saturation.append(flow.getSaturation(True))
        percolated.append(any(flow.getCellIsNWRes(i) for i in outlet_pores))
    return NetworkDrainage(pressures, np.array(saturation), np.array(percolated, dtype=bool), flow.nCells(),
                           inlet_pore_fraction, time.perf_counter() - started)


def _reservoir_neighbours(flow):
    """The pores next to the water reservoir's pores, and the gas reservoir's share of the pore volume."""
    pores = range(flow.nCells())
    water = [i for i in pores if flow.getCellPImposed(i) and WATER_WALL_ID in flow.getVertices(i)]
    gas = [i for i in pores if flow.getCellPImposed(i) and GAS_WALL_ID in flow.getVertices(i)]
    outlet = sorted({j for i in water for j in flow.getNeighbors(i, False) if not flow.getCellPImposed(j)})
    total = sum(flow.getCellVoidVolume(i) for i in pores)
    return outlet, sum(flow.getCellVoidVolume(i) for i in gas) / total
