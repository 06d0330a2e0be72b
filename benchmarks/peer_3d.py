"""A pore-network peer for the 3D case: YADE's TwoPhaseFlowEngine and the fixed-grain level set drain one sample.

The prepared sample of ``cases/fracture3d.py`` (500 spheres, radii uniform
in [r_min, 2 r_min], compacted to sigma'_v = 10 kPa in a box of six walls;
loaded from the sample cache, or prepared in about two minutes) is drained
quasi-statically with its grains fixed: gas (non-wetting, contact angle 0)
at the top face (y max; y is up), water at the bottom face (y min), the
four lateral walls closed, gamma = 0.05 N/m, on the curvature schedule
``--c-start:--c-stop:--c-step`` (C in 1/r_min, Pc = gamma C / r_min;
1:5:0.25 by default, the step of the case's schedule), by

* the level set: lsmpqs ``PQSSolver`` (inlet 'y+', outlet 'y-', trapping,
  ``--voxels-per-r-min`` nodes per smallest radius, the lateral walls
  mirror planes) through ``lsmpqs.run.run_schedule`` with fixed grains;
* the pore network: ``yade_bridge.network_peer`` (TwoPhaseFlowEngine's
  invasion of the Delaunay tetrahedra, MS-P throat entry pressures,
  trapping; its docstring gives the boundary conditions), on the same
  schedule, and again on one ``FINE`` times finer from near Pc = 0, which
  costs a fraction of a second and shows where between the schedule's
  steps the network's events lie.

Per method it prints and writes:

entry Pc
    The first step whose Sw is at least ``ENTRY_DROP`` (0.02) below 1;
    "≤" when that is the schedule's first step.
percolation Pc
    The first step at which gas connected to its reservoir reaches the
    water reservoir.  The level set: gas in the node plane next to the
    outlet face (``StepRecord.percolated``).  The network: gas in a pore
    that shares a facet with one of the water reservoir's pores (the
    tetrahedra touching the bottom wall, held at saturation 1).  The engine
    reports no percolation of its own; this is the level set's test in the
    network's terms, rather than a change of Sw near the outlet, which
    would need a height to call "near".
final Sw
    At the schedule's last step.
wall time
    The level set: the solver's construction and every curvature step
    (numba's kernels compiled before, ``lsmpqs.warmup``); the network: its
    triangulation, pore geometry and every invasion.

Each method's Sw is its own: the level set's over the box's whole pore
space, the network's without the reservoir pores at the top and bottom
walls (held at saturation 0 and 1) but with those at the lateral walls.
The page gives the top layer's share of the pore volume, which the level
set drains at the first steps and the network starts with as gas.

    NUMBA_NUM_THREADS=1 nice /usr/bin/python3 benchmarks/peer_3d.py [--voxels-per-r-min 5] [--c-step 0.5] [--out DIR]

Writes DIR/peer_3d.md (default docs/results) and DIR/peer_3d.png and .pdf
(both Pc-Sw curves in kPa); a run replaces the page's section.

Resolution and cost, measured with one numba thread on a 2-core machine
whose other core was busy: the level set drained the 500 spheres through
C = 1:5:0.5 in 470 s at 3 voxels per r_min (grid 71 x 80 x 71) and
through 1:5:0.25 in 3890 s at 4 (95 x 106 x 95, load average 1.6 to 4);
the network takes 0.1 to 0.2 s.  The defaults are that second run's: at
a step of 0.5 both methods percolate at the same step on this sample and
cannot be told apart, and at 3 voxels per r_min the schedule's C > 3 lie
beyond 1/spacing, where the grid holds no meniscus at all
(``lsmpqs.resolution``), and a coarse grid's breakthrough comes early
(the 3D pack of ``docs/results/accuracy_cost.md``).  The case's own 5
voxels per r_min has twice the nodes of 4 (one to two hours, not run).
"""
import argparse
from dataclasses import dataclass
import os
import platform
import sys
import time
import types

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))            # this checkout's lsmpqs and yade_bridge

from lsmpqs import Packing, PQSSolver, curvature_schedule, plot  # noqa: E402
from lsmpqs.grains import FixedGrains  # noqa: E402
from lsmpqs.pages import REPOSITORY, RESULTS, Column, markdown_table, printed_header, printed_row, write_page  # noqa: E402
from lsmpqs.run import run_schedule  # noqa: E402
from lsmpqs.warmup import compile_kernels  # noqa: E402
from yade_bridge.build import yade  # noqa: E402
from yade_bridge.fracture_case import scene  # noqa: E402
from yade_bridge.network_peer import network_drainage  # noqa: E402
from yade_bridge.prepare import Preparation, prepare_sample  # noqa: E402

# the 3D case's material (cases/fracture3d.py, PARAMETERS): it names the cached sample
MATERIAL = dict(gamma=0.05, friction_angle=30.0, c0=1e4, young=1e8, density=2650.0)
ENTRY_DROP = 0.02   # entry: Sw this far below 1
FINE = 20           # the network's second schedule is this many times finer
NAME, HEADING = "peer_3d", "Primary drainage of the 3D case's sample"
ABOUT = """Written by `benchmarks/peer_3d.py`; its docstring says how each number is measured.  The prepared
sample of `cases/fracture3d.py`, grains fixed, gas at the top wall and water at the bottom wall, drained
by the level set (lsmpqs) and by YADE's pore network (TwoPhaseFlowEngine, MS-P throats).

![Pc-Sw curves of both methods](peer_3d.png)
"""


@dataclass(frozen=True)
class Curve:
    """One method's drainage: Pc (Pa) per step, Sw, whether gas spans the sample, the wall seconds."""

    method: str
    capillary_pressure: np.ndarray
    water_saturation: np.ndarray
    percolated: np.ndarray
    seconds: float

    @property
    def entry(self):
        """Index of the first step with Sw at least ENTRY_DROP below 1, or None."""
        return _first(self.water_saturation <= 1.0 - ENTRY_DROP)

    @property
    def percolation(self):
        """Index of the first step that percolates, or None."""
        return _first(self.percolated)

    def kpa(self, index):
        """Pc of step ``index``, kPa."""
        return self.capillary_pressure[index] / 1e3


def _first(flags):
    found = np.flatnonzero(flags)
    return int(found[0]) if found.size else None


def _pressure_cell(curve, index):
    if index is None:
        return "not reached"
    return ("≤ " if index == 0 else "") + f"{curve.kpa(index):.1f}"


COLUMNS = [Column("method", 34, lambda c: c.method, "<"),
           Column("entry Pc (kPa)", 14, lambda c: _pressure_cell(c, c.entry)),
           Column("percolation Pc (kPa)", 20, lambda c: _pressure_cell(c, c.percolation)),
           Column("final Sw", 8, lambda c: f"{c.water_saturation[-1]:.3f}"),
           Column("wall time (s)", 13, lambda c: f"{c.seconds:.3g}")]


def parse_args():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--n-grains", type=int, default=500)
    parser.add_argument("--r-min", type=float, default=1e-6, help="smallest radius, m")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--sigma-v", type=float, default=1e4, help="vertical effective stress of the sample, Pa")
    parser.add_argument("--voxels-per-r-min", type=float, default=4.0, help="the level set's grid (the case's: 5)")
    parser.add_argument("--c-start", type=float, default=1.0, help="first curvature, 1/r_min")
    parser.add_argument("--c-stop", type=float, default=5.0, help="last curvature, 1/r_min")
    parser.add_argument("--c-step", type=float, default=0.25, help="curvature step, 1/r_min")
    parser.add_argument("--cache", default=os.path.join(REPOSITORY, "runs", "cache"), help="folder of prepared samples")
    parser.add_argument("--out", default=RESULTS, help="folder of the page and the figure")
    return parser.parse_args()


def level_set_drainage(sample, r_min, voxels_per_r_min, schedule, gamma):
    """The fixed-grain level set through ``schedule`` (1/r_min); (Curve, solver, steps stopped at the cap)."""
    lengths = sample.packing
    packing = Packing(lengths.centres / r_min, lengths.radii / r_min, lengths.box / r_min)
    started = time.perf_counter()
    solver = PQSSolver(packing, voxels_per_r_min, inlet="y+", outlet="y-", trapping=True)
    records = run_schedule(solver, schedule, grains=FixedGrains())
    curve = Curve(f"level set, {voxels_per_r_min:g} voxels per r_min", gamma * schedule / r_min,
                  np.array([r.water_saturation for r in records]), np.array([r.percolated for r in records]),
                  time.perf_counter() - started)
    return curve, solver, sum(not r.converged for r in records)


def network_curve(method, schedule, r_min, gamma):
    """The pore network through ``schedule`` (1/r_min); (Curve, NetworkDrainage)."""
    drained = network_drainage(gamma * schedule / r_min, gamma)
    return Curve(method, drained.capillary_pressure, drained.water_saturation, drained.percolated,
                 drained.seconds), drained


def comparison(level_set, network, fine):
    """Sentences saying how far apart the methods' percolation, entry and final Sw are."""
    sentences = []
    for name in ("percolation", "entry"):
        ours, theirs, finer = (getattr(c, name) for c in (level_set, network, fine))
        if ours is None or theirs is None:
            sentences.append(f"The {name} Pc is not reached by {'the level set' if ours is None else 'the network'} "
                             "within the schedule.")
            continue
        text = (f"The network's {name} Pc is {network.kpa(theirs) / level_set.kpa(ours):.2f} times the level "
                f"set's ({network.kpa(theirs):.1f} against {_pressure_cell(level_set, ours)} kPa")
        steps = theirs - ours
        text += ", the same step)" if steps == 0 else f", {abs(steps)} step(s) {'earlier' if steps < 0 else 'later'})"
        if ours == 0:
            text += f"; the level set's Sw is {1 - ENTRY_DROP:g} or less at the schedule's first step already"
        if finer is not None:
            text += f"; on the fine schedule the network's is {fine.kpa(finer):.1f} kPa"
        sentences.append(text + ".")
    sentences.append(f"At the last step the network holds {network.water_saturation[-1]:.3f} water, the level set "
                     f"{level_set.water_saturation[-1]:.3f}.")
    return " ".join(sentences)


def why_they_differ(drained, level_set_unresolved_kpa):
    """What the two models do differently, with this run's numbers."""
    return f"""Why they differ:

- Wall pores.  The network's gas reservoir is the layer of tetrahedra touching the top wall,
  {100 * drained.inlet_pore_fraction:.0f} % of its pore volume, gas from the start and outside its Sw.  The level set
  counts that layer in Sw and drains it over its first steps (gas bulging from the flat inlet face between
  the grains that touch it), so its Sw falls below {1 - ENTRY_DROP:g} at low Pc and its entry Pc is that of the
  wall layer, not of the sample's first throats: compare the percolation Pc.  At the lateral walls the
  network enters a throat that has a wall at gamma / (inscribed radius), not by MS-P, which lowers its entry
  pressure; the level set's lateral walls are mirror planes (a 90 degree contact angle on the wall).
- Throat entry.  The network invades a tetrahedron through one Delaunay facet when Pc exceeds gamma / r of
  that facet's three spheres (MS-P, exact for a straight prismatic throat) and gamma / (inscribed radius) of
  the pore; a real constriction is often bounded by four or more spheres, and a facet that merely splits one
  pore into two tetrahedra is no constriction at all.  The level set finds the meniscus' own rest shape; on
  an isolated three-sphere throat it enters below MS-P, the more so the coarser the grid
  (`docs/results/accuracy_cost.md`, 3D three-sphere throat), and its grid holds no meniscus above
  C = 1/spacing, here Pc = {level_set_unresolved_kpa:.0f} kPa.
- Residual water.  A network pore is full or empty, so Sw moves by whole tetrahedra: water is trapped in
  whole pores (often flat slivers whose inscribed sphere is tiny, so gamma / r_body keeps them full to high
  Pc), with no pendular rings or films.  The level set keeps water where the interface rests (rings at the
  contacts, trapped clusters of any shape), as far as the grid resolves it."""


def machine():
    """The processor's model name (from /proc/cpuinfo on Linux), else what ``platform`` knows."""
    try:
        with open("/proc/cpuinfo") as handle:
            for line in handle:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def figure(curves, path, r_min, gamma, n_grains):
    """Pc (kPa) against Sw of every curve, C r_min on the right axis, each first percolating step starred."""
    fig, axes = plot.figure(1, width=4.8, height=3.8)
    ax = axes[0]
    # the fine network curve underneath, marked at the schedule's step only (its own are too dense to mark)
    styles = [dict(color="#0072b2", zorder=3), dict(color="#d55e00", zorder=2),
              dict(color="#e69f00", linewidth=1.0, markevery=(FINE - 1, FINE), zorder=1)]
    for curve, style in zip(curves, styles):
        plot.capillary_curve(ax, curve.capillary_pressure / 1e3, curve.water_saturation, curve.percolated,
                             label=curve.method, **style)
    ax.set_ylabel("capillary pressure $P_c$ (kPa)")
    ax.set_ylim(bottom=0)
    right = ax.secondary_yaxis("right", functions=(lambda pc: pc * 1e3 * r_min / gamma,
                                                   lambda c: c * gamma / (1e3 * r_min)))
    right.set_ylabel("curvature $C\\,r_{min}$")
    ax.set_title(f"{n_grains} fixed spheres, r$_{{min}}$ = {r_min * 1e6:g} $\\mu$m, $\\gamma$ = {gamma:g} N/m",
                 fontsize=9)
    plot.legend_with_percolation(ax, fontsize=7, loc="upper right")
    return plot.save(fig, path)


def main():
    args = parse_args()
    gamma = MATERIAL["gamma"]
    schedule = curvature_schedule(args.c_start, args.c_stop, args.c_step, +1)
    fine_step = args.c_step / FINE
    fine_schedule = curvature_schedule(fine_step, args.c_stop, fine_step, +1)
    print(f"load average at start {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores", flush=True)

    sample = prepare_sample(scene(types.SimpleNamespace(**MATERIAL), dimension=3),
                            Preparation(n_grains=args.n_grains, r_min=args.r_min, seed=args.seed,
                                        sigma_v=args.sigma_v), cache_dir=args.cache)
    extent = (sample.packing.box[1] - sample.packing.box[0]) / args.r_min

    # the network first: it takes a fraction of a second, so a YADE abort would cost no level-set run
    network, drained = network_curve("pore network (TwoPhaseFlowEngine)", schedule, args.r_min, gamma)
    fine, _ = network_curve(f"pore network, C step {fine_step:g}/r_min", fine_schedule, args.r_min, gamma)
    print(f"network: {drained.pores} pores, {network.seconds:.2f} s; the top wall's reservoir pores hold "
          f"{100 * drained.inlet_pore_fraction:.1f} % of the pore volume", flush=True)

    print(f"numba kernels ready in {compile_kernels():.1f} s", flush=True)
    level_set, solver, unconverged = level_set_drainage(sample, args.r_min, args.voxels_per_r_min, schedule, gamma)
    unresolved_kpa = gamma / (solver.grid.spacing * args.r_min) / 1e3
    curves = [level_set, network, fine]

    print(printed_header(COLUMNS))
    for curve in curves:
        print(printed_row(COLUMNS, curve))
    compared = comparison(level_set, network, fine)
    print(compared)

    os.makedirs(args.out, exist_ok=True)
    png, pdf = figure(curves, os.path.join(args.out, f"{NAME}.png"), args.r_min, gamma, args.n_grains)
    box, shape = " x ".join(f"{e:.1f}" for e in extent), " x ".join(map(str, solver.grid.shape))
    text = f"""Machine: {machine()}, {os.cpu_count()} cores; YADE {yade.config.version}.

Sample: {args.n_grains} spheres, r_min {args.r_min:g} m, seed {args.seed}, sigma'_v {sample.sigma_v / 1e3:.1f} kPa,
box {box} r_min (x, y, z).  Schedule C = {args.c_start:g}:{args.c_stop:g}:{args.c_step:g}
/r_min ({len(schedule)} steps, Pc = gamma C / r_min, gamma {gamma:g} N/m); the network also on C step
{fine_step:g}/r_min from {fine_step:g}.  Level set: {args.voxels_per_r_min:g} voxels per r_min, grid
{shape} ({solver.grid.size:,} nodes), {unconverged} of {len(schedule)} steps
stopped at the time-step cap.  Network: {drained.pores} tetrahedra.

{markdown_table(COLUMNS, curves)}

{compared}

{why_they_differ(drained, unresolved_kpa)}
"""
    page = write_page(args.out, NAME, "Pore-network peer, 3D", ABOUT, {HEADING: text})
    print(f"wrote {page}, {png} and {pdf}")


if __name__ == "__main__":
    main()
