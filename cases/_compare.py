"""What the kinematic cases share (report section 3): fixed against movable grains on one packing.

A case script builds its packing and chooses the grid, the curvature
schedule and k0; this module drains the packing once with fixed grains and
once per k0 with the kinematic rule (``lsmpqs.grains.KinematicGrains``),
reads the run files back, measures what the report describes, prints it,
checks it, and draws the figures.  The measures, defined once here:

entry C
    The first curvature at which Sw has fallen ``ENTRY_DRAINED`` (0.05) below
    the reference: Sw after the first equilibration on the original packing
    (the fixed run's first step, the same for every run).  Drainage starts
    there, past the pockets at the inlet face that the first curvature
    already fills.
percolation C
    The first curvature at which the gas spans inlet to outlet.
largest drop
    The largest fall of Sw between two consecutive steps, the first step
    counted from the reference (so the inlet pockets do not count, and what
    the first grain moves drain does), and the curvature it ends at: one
    big drop is the fixed lattice's single jump; a more gradual curve has a
    smaller one.
final Sw
    Sw at the last curvature of the schedule, the same for every run: the
    irreducible water saturation the run reaches.
interface area
    Gas/water interface area (2D: length per unit depth) at percolation.
branches
    Tips of the skeleton (``lsmpqs.patterns``) of the inlet-connected gas
    at percolation, the planes next to the inlet left out
    (``SKELETON_SKIP``): one straight channel has one tip, a ramified,
    branching gas many.  Junctions are the clusters of skeleton nodes with
    three or more neighbours.
gas volume
    Volume of the inlet-connected gas at percolation (the body the skeleton
    is taken from).
specific interface area, branch density
    Interface area and skeleton tips at percolation per unit gas volume:
    measures of the gas's shape, not of its size.  Movable grains drain
    earlier, so at percolation their gas is larger, and a larger body has
    more area and more tips whatever its shape; a channel has little area
    and few tips for its volume, a ramified gas of thin branches much.
openings
    The openings (``lsmpqs.patterns``) of the inlet-connected gas at
    percolation (or after any step, to follow a crack's growth): the gaps
    the gas opened (the report's fracture-like openings, Fig. 9).
crack plane
    For one orientation of a crystal's planes (a normal), the gap between
    two consecutive planes of centres that the most openings cross: gas
    that fractures the crystal along its ordering opens mostly across one
    such gap, a diffuse loosening across many.
"""
from dataclasses import dataclass, field
from functools import cached_property
import os
import time

import numpy as np

from lsmpqs import patterns, plot
from lsmpqs.connectivity import face_mask, gas_connected_to_inlet, parse_face
from lsmpqs.grid import Grid
from lsmpqs.outputs import GAMMA, UNIT_RADIUS_M, write_case_outputs
from lsmpqs.io import RunFileError
from lsmpqs.packing import Packing
from lsmpqs.pqs import VACATED_SPACE
from lsmpqs.results import Results
from lsmpqs.scene import Scene
from lsmpqs.run import drain

ENTRY_DRAINED = 0.05      # entry curvature: first C at which Sw has fallen this much below the first step's
SKELETON_SKIP = 2         # node planes next to the inlet left out of the skeleton (the reservoir's gas sheet)
SKELETON_METHOD = "lee"   # Lee's thinning in 2D as in 3D (scikit-image's 2D default is Zhang's)


@dataclass
class Run:
    """One drainage run read back from its run file, with the measures of the module doc."""

    label: str
    k0: float
    path: str
    curvature: np.ndarray
    saturation: np.ndarray
    percolated: np.ndarray
    area: np.ndarray
    converged: np.ndarray
    moved: np.ndarray
    centres: np.ndarray            # (steps, N, d) at the end of each step
    packing: Packing               # the packing at the start
    grid: Grid
    source: np.ndarray             # the nodes gas enters by: the run's inlet face
    wall_seconds: float = np.nan
    reference: float = None        # Sw of the first equilibration on the original packing (module doc)
    branches: int = None
    junctions: int = None
    gas_volume: float = None       # inlet-connected gas at percolation (module doc)
    extra: dict = field(default_factory=dict)

    @property
    def movable(self):
        return self.k0 is not None

    @property
    def entry(self):
        drained = np.flatnonzero(self.saturation <= self._reference - ENTRY_DRAINED)
        return float(self.curvature[drained[0]]) if drained.size else None

    @property
    def percolation_index(self):
        return int(np.argmax(self.percolated)) if self.percolated.any() else None

    @property
    def percolation(self):
        i = self.percolation_index
        return None if i is None else float(self.curvature[i])

    @property
    def shown_index(self):
        """The percolation step, or the last one if the gas never spans."""
        i = self.percolation_index
        return len(self.curvature) - 1 if i is None else i

    @property
    def mid_index(self):
        """A step before percolation (or the last step) where Sw is nearest half-way from the first to that one."""
        last = self.shown_index
        if last == 0:
            return 0
        target = 0.5 * (self.saturation[0] + self.saturation[last])
        return int(np.argmin(np.abs(self.saturation[:last] - target)))

    @property
    def drops(self):
        return -np.diff(np.concatenate([[self._reference], self.saturation]))

    @property
    def _reference(self):
        return self.saturation[0] if self.reference is None else self.reference

    @property
    def largest_drop(self):
        return float(self.drops.max())

    @property
    def largest_drop_at(self):
        return float(self.curvature[int(np.argmax(self.drops))])

    @property
    def final_saturation(self):
        return float(self.saturation[-1])

    @property
    def area_at_percolation(self):
        i = self.percolation_index
        return None if i is None else float(self.area[i])

    @property
    def specific_area_at_percolation(self):
        """Interface area at percolation per unit gas volume (None if the gas never spans)."""
        area = self.area_at_percolation
        return None if area is None else area / self.gas_volume

    @property
    def branch_density(self):
        """Skeleton tips at percolation (or the last step) per unit gas volume."""
        return self.branches / self.gas_volume

    @cached_property
    def results(self):
        """The run file read back (once)."""
        return Results.read(self.path)

    def snapshot(self, index):
        """phi after step ``index`` (the run must store every step: field_stride 1)."""
        return self.results.phi(index).astype(float)

    def gas(self, index):
        """Gas connected to the inlet after step ``index``."""
        return gas_connected_to_inlet(self.snapshot(index) < 0, self.source)

    def openings(self, index=None):
        """The openings (``lsmpqs.patterns``) after step ``index``, by default ``shown_index``: (n, 2) grain indices."""
        index = self.shown_index if index is None else index
        return patterns.openings(self.packing.centres, self.centres[index], self.gas(index), self.grid)


def read_run(path, label, k0=None, wall_seconds=None):
    """A ``Run`` from a run file written by ``drain``.

    ``wall_seconds`` defaults to the time the file's steps record
    (equilibrations, forces, grain moves).
    """
    results = Results.read(path)
    steps, grid = results.steps, results.grid
    if wall_seconds is None:
        wall_seconds = float(sum(steps[name].sum() for name in ("wall_seconds", "forces_seconds", "motion_seconds")))
    inlet = parse_face(results.attributes["inlet"], grid.dim)
    return Run(label=label, k0=k0, path=path, curvature=results.curvature, saturation=results.water_saturation,
               percolated=results.percolated, area=results.interface_area, converged=results.converged,
               moved=steps["moved"], centres=steps["centres"], packing=results.packing, grid=grid,
               source=face_mask(grid.shape, inlet), wall_seconds=wall_seconds)


def rcp_time_step_cap(voxels_per_radius):
    """The 3D random pack's cap per curvature step: 160 x voxels_per_radius^2 (4000 at 5), as dt ~ dx^2."""
    return int(160 * voxels_per_radius ** 2)


def run_name(k0, vacated_space="touching"):
    """``fixed``, ``k0_<k0>``, or ``k0_<k0>_water`` (fixed runs serve both vacated-space rules)."""
    if k0 is None:
        return "fixed"
    return f"k0_{k0:g}" if vacated_space == "touching" else f"k0_{k0:g}_{vacated_space}"


def _complete(path, schedule):
    """Does ``path`` hold a finished run of ``schedule``?"""
    if not os.path.exists(path):
        return False
    try:
        results = Results.read(path)
    except (OSError, RunFileError):
        return False
    return results.schedule.shape == np.shape(schedule) and np.allclose(results.schedule, schedule) \
        and results.completed


def drain_fixed_and_movable(packing, schedule, voxels_per_radius, out, k0s, rigid_fraction=0.8, settings=None,
                            pinned=(), progress=True, initial_gas=None, reuse=False, vacated_space="touching",
                            units=(UNIT_RADIUS_M, GAMMA)):
    """Drain ``packing`` with fixed grains, then with the kinematic rule for each k0; the Runs.

    Run files go to ``out/fixed.h5`` and ``out/<run_name>.h5``, with phi stored
    after every step (the figures and the branch counts read them).  With
    ``reuse``, a run file that already holds the whole schedule is read
    back instead of run again (the caller vouches that it was made with the
    same packing and settings).  Then ``out/pc_sw.csv`` and the ParaView
    files of every run are written (``lsmpqs.outputs``), with the unit
    radius and gamma ``units`` (metres, N/m; ``lsmpqs.outputs.add_units_arguments``).
    """
    os.makedirs(out, exist_ok=True)
    runs = []
    for k0 in [None] + list(k0s):
        if k0 is None:
            grains, label = Scene("fixed", packing.dim).fixed_grains(), "fixed grains"
        else:
            scene = Scene("kinematic", packing.dim, k0=k0, rigid_fraction=rigid_fraction)
            grains = scene.kinematic_grains(pinned, vacated_space)
            label = f"movable, k0 = {k0:g}" + ("" if vacated_space == "touching" else f", vacated: {vacated_space}")
        path = os.path.join(out, run_name(k0, vacated_space) + ".h5")
        if progress:
            print(f"--- {label}: {path}", flush=True)
        if reuse and _complete(path, schedule):
            runs.append(read_run(path, label, k0))
            if progress:
                print("    complete: read back, not run again", flush=True)
            continue
        tick = time.perf_counter()
        drain(packing, schedule, voxels_per_radius, out=path, settings=settings, progress=progress,
              field_stride=1, grains=grains, initial_gas=initial_gas)
        runs.append(read_run(path, label, k0, time.perf_counter() - tick))
    for run in runs:
        run.reference = float(runs[0].saturation[0])
    for path in write_case_outputs({run_name(run.k0, vacated_space): run.path for run in runs}, out, *units):
        if progress:
            print(f"    written: {path}", flush=True)
    return runs


# --- crack planes ---------------------------------------------------------------------------

def crack_plane(centres, opened, normal):
    """The crack plane (module doc) for planes normal to ``normal``: (position along it, openings crossing it).

    ``centres`` are the original packing's, ``opened`` the pairs of
    ``Run.openings``; the planes of centres are the distinct positions of the
    centres along the unit normal (to 1e-6).
    """
    normal = np.asarray(normal, dtype=float) / np.linalg.norm(normal)
    along = centres @ normal
    planes = np.unique(np.round(along, 6))
    gaps = (planes[1:] + planes[:-1]) / 2
    if len(opened) == 0 or len(gaps) == 0:
        return None, 0
    low = np.minimum(along[opened[:, 0]], along[opened[:, 1]])
    high = np.maximum(along[opened[:, 0]], along[opened[:, 1]])
    crossing = ((low[:, None] < gaps) & (high[:, None] > gaps)).sum(axis=0)
    best = int(np.argmax(crossing))
    return float(gaps[best]), int(crossing[best])


def crack_planes(run, plane_normals, index=None):
    """``crack_plane`` for each orientation of ``plane_normals`` ({name: normal}) after step ``index``.

    Returns the openings and {name: (position, crossing)}, ordered as ``plane_normals``.
    """
    opened = run.openings(index)
    return opened, {name: crack_plane(run.packing.centres, opened, normal) for name, normal in plane_normals.items()}


def most_crossed(cracks):
    """The orientation, position and crossing count of the gap most openings cross, of ``crack_planes``' dict."""
    name, (position, crossing) = max(cracks.items(), key=lambda item: item[1][1])
    return name, position, crossing


def crack_growth(run, plane_normals):
    """Step by step: (C, openings, orientation, position, crossing) of the most crossed gap (``crack_plane``).

    Shows whether the openings line up as the gas advances and what
    breakthrough does to them; ``fracture_finding`` judges percolation alone.
    """
    rows = []
    for index, curvature in enumerate(run.curvature):
        opened, cracks = crack_planes(run, plane_normals, index)
        rows.append((float(curvature), len(opened)) + most_crossed(cracks))
    return rows


def fracture_finding(movable, plane_normals):
    """The report's finding for an ordered packing (Fig. 9): fracture-like openings along its ordering.

    It holds if the movable run percolates and more than half of its
    openings at percolation cross one crack plane, for one of the crystal's
    plane orientations ``plane_normals`` ({name: normal}).
    """
    opened, cracks = crack_planes(movable, plane_normals)
    name, position, crossing = most_crossed(cracks)
    where = "" if position is None else f", {name} at {position:.3f},"
    return Finding(
        f"k0 = {movable.k0:g}: fracture-like openings along the crystal's ordering (most openings at percolation "
        "cross one gap between planes of the crystal)",
        movable.percolation is not None and crossing > len(opened) / 2,
        f"{len(opened)} openings at percolation C {movable.percolation}; the most crossed gap{where} is crossed by "
        f"{crossing}; the most crossed per orientation: " + ", ".join(f"{n} {c}" for n, (_, c) in cracks.items()))


def add_shape_measures(runs):
    """Skeleton tips, junctions and gas volume at percolation (or the last step) for each run."""
    for run in runs:
        gas = run.snapshot(run.shown_index) < 0
        pattern = patterns.gas_pattern(gas, run.source, run.grid.spacing, skip=SKELETON_SKIP, method=SKELETON_METHOD)
        run.branches, run.junctions, run.gas_volume = pattern.branches, pattern.junctions, pattern.volume


# --- report ----------------------------------------------------------------------------------

def fmt(value, spec=".3g"):
    """``value`` formatted by ``spec``; None as '-', right-aligned to the spec's width."""
    if value is not None:
        return format(value, spec)
    width = "".join(c for c in spec.split(".")[0] if c.isdigit())
    return "-".rjust(int(width) if width else 1)


def print_table(runs, title):
    """One line per run with the module doc's measures."""
    print(f"\n{title}")
    print(f"{'run':<22} {'entry C':>8} {'perc. C':>8} {'max dSw':>8} {'at C':>6} {'final Sw':>8} "
          f"{'area@perc':>9} {'gas vol':>7} {'area/vol':>8} {'tips':>5} {'tips/vol':>8} {'junct':>5} "
          f"{'unconv':>6} {'wall s':>7}")
    for r in runs:
        print(f"{r.label:<22} {fmt(r.entry, '8.2f')} {fmt(r.percolation, '8.2f')} {r.largest_drop:8.3f} "
              f"{r.largest_drop_at:6.2f} {r.final_saturation:8.3f} {fmt(r.area_at_percolation, '9.2f')} "
              f"{r.gas_volume:7.1f} {fmt(r.specific_area_at_percolation, '8.3f')} {r.branches:5d} "
              f"{r.branch_density:8.3f} {r.junctions:5d} {int((~r.converged).sum()):6d} {r.wall_seconds:7.0f}")


@dataclass
class Finding:
    """A behaviour of the report, whether it came out, and what was measured."""

    text: str
    holds: bool
    measured: str


def _lower(a, b):
    """a < b with None as 'never' (+infinity)."""
    return (np.inf if a is None else a) < (np.inf if b is None else b)


def common_findings(fixed, movable):
    """The three findings every case checks, for one movable run against the fixed one."""
    tag = f"k0 = {movable.k0:g}"
    return [
        Finding(f"{tag}: movable grains start to drain at a lower C than fixed grains",
                _lower(movable.entry, fixed.entry),
                f"entry C {fmt(movable.entry)} (movable) vs {fmt(fixed.entry)} (fixed)"),
        Finding(f"{tag}: the movable C-Sw curve is more gradual (smaller largest single-step drop)",
                movable.largest_drop < fixed.largest_drop,
                f"largest Sw drop {movable.largest_drop:.3f} at C = {movable.largest_drop_at:.2f} (movable) vs "
                f"{fixed.largest_drop:.3f} at C = {fixed.largest_drop_at:.2f} (fixed)"),
        Finding(f"{tag}: movable grains end at a higher irreducible water saturation",
                movable.final_saturation > fixed.final_saturation,
                f"final Sw {movable.final_saturation:.3f} (movable) vs {fixed.final_saturation:.3f} (fixed) "
                f"at C = {fixed.curvature[-1]:.2f}"),
    ]


def print_findings(findings):
    """Print each finding as REPRODUCED or NOT REPRODUCED with its numbers; the number not reproduced."""
    print("\nfindings of the report:")
    for f in findings:
        print(f"  [{'REPRODUCED' if f.holds else 'NOT REPRODUCED'}] {f.text}\n      {f.measured}")
    missing = sum(not f.holds for f in findings)
    print(f"{len(findings) - missing} of {len(findings)} reproduced")
    return missing


# --- several samples of one case -------------------------------------------------------------
#
# One sample's gas path decides some findings by a step or two (the kinematic coupling amplifies
# small differences), so a case can drain several samples (seeds) of its packing: a finding is
# reproduced on the ensemble if it holds in more than half of them, and the measures are shown
# as mean and spread over the samples.

def add_seeds_argument(parser, default):
    """``--seeds`` (also ``--seed``): one seed, or several for an ensemble (``sample_folder``, ``report_ensemble``)."""
    parser.add_argument("--seed", "--seeds", dest="seeds", type=int, nargs="+", default=[default],
                        help=f"packing seed (default {default}); several drain one sample each, in --out/seed_<N>, "
                             "and add the ensemble")


def add_vacated_space_argument(parser):
    """``--vacated-space touching|water``: what fills the space a moved grain leaves (PQSSolver.move_grains)."""
    parser.add_argument("--vacated-space", choices=VACATED_SPACE, default="touching",
                        help="space a grain leaves fills with the fluid that touched it there (default) or with "
                             "water; water runs go to k0_<k0>_water.h5 beside the same fixed run")


def sample_folder(out, seeds, seed):
    """The folder of one sample's runs: ``out`` for a single seed, ``out/seed_<seed>`` for several."""
    return out if len(seeds) == 1 else os.path.join(out, f"seed_{seed}")


def report_ensemble(runs_by_sample, findings_by_sample, seeds, out, title):
    """For several seeds: the ensemble's table, its findings and ``out/ensemble.png``; the number not reproduced."""
    print_ensemble_table(runs_by_sample, title)
    missing = print_ensemble_findings(findings_by_sample, [f"seed {s}" for s in seeds])
    path = os.path.join(out, "ensemble.png")
    plot_ensemble(runs_by_sample, seeds, path, f"{title}, seeds {', '.join(map(str, seeds))}")
    print(f"ensemble figure: {path}")
    return missing


SAMPLE_MEASURES = (("entry C", "entry"), ("percolation C", "percolation"), ("largest Sw drop", "largest_drop"),
                   ("final Sw", "final_saturation"), ("area/vol at perc.", "specific_area_at_percolation"),
                   ("tips/vol at perc.", "branch_density"))


def _measure(run, attribute):
    value = getattr(run, attribute)
    return np.nan if value is None else float(value)


def print_ensemble_table(runs_by_sample, title):
    """Mean and standard deviation over the samples of each measure, one line per run (same order in each sample).

    A run that never percolates has no percolation C or area per volume;
    the count of samples that have a value is given where it is short.
    """
    print(f"\n{title}: mean +- standard deviation over {len(runs_by_sample)} samples")
    print(f"{'run':<22} " + " ".join(f"{name:>17}" for name, _ in SAMPLE_MEASURES))
    for position, first in enumerate(runs_by_sample[0]):
        cells = []
        for _, attribute in SAMPLE_MEASURES:
            values = np.array([_measure(runs[position], attribute) for runs in runs_by_sample])
            values = values[np.isfinite(values)]
            cell = "-" if values.size == 0 else f"{values.mean():.3f} +- {values.std():.3f}"
            if 0 < values.size < len(runs_by_sample):
                cell += f" ({values.size})"
            cells.append(f"{cell:>17}")
        print(f"{first.label:<22} " + " ".join(cells))


def print_ensemble_findings(findings_by_sample, samples):
    """Each finding with the samples it holds in; reproduced if it holds in more than half. The number not reproduced.

    ``findings_by_sample`` holds one list of Findings per sample, the same
    findings in the same order; ``samples`` names the samples (e.g. seeds).
    """
    print(f"\nfindings of the report over {len(samples)} samples (reproduced if in more than half):")
    missing = 0
    for per_sample in zip(*findings_by_sample):
        holding = [str(sample) for sample, f in zip(samples, per_sample) if f.holds]
        reproduced = 2 * len(holding) > len(samples)
        missing += not reproduced
        print(f"  [{'REPRODUCED' if reproduced else 'NOT REPRODUCED'} in {len(holding)} of {len(samples)}] "
              f"{per_sample[0].text}\n      holds for: {', '.join(holding) or 'none'}")
    total = len(findings_by_sample[0])
    print(f"{total - missing} of {total} reproduced on the ensemble")
    return missing


# --- figures ---------------------------------------------------------------------------------

def plot_curves(runs, path, title):
    """The C-Sw curves of all runs in one axes, the first percolating steps starred, C > 1/spacing shaded."""
    fig, axes = plot.figure(1, width=4.8, height=3.8)
    for r in runs:
        plot.capillary_curve(axes[0], r.curvature, r.saturation, r.percolated, label=r.label)
    plot.shade_unresolved(axes[0], min(r.grid.spacing for r in runs), unit="1/radius")
    plot.legend_with_percolation(axes[0], fontsize=7)
    axes[0].set_ylabel("curvature $C$ (1/radius)")
    axes[0].set_title(title, fontsize=9)
    plot.save(fig, path)


def plot_ensemble(runs_by_sample, samples, path, title):
    """One panel per measure of ``SAMPLE_MEASURES``: each sample's runs (fixed, then each k0) joined by a line.

    The mean over the samples in black, left out where a sample has no
    value (a run that never percolates).
    """
    fig, axes = plot.figure_grid(2, (len(SAMPLE_MEASURES) + 1) // 2, width=3.0, height=2.8)
    labels = [r.label.replace("movable, ", "") for r in runs_by_sample[0]]
    for ax, (name, attribute) in zip(axes.ravel(), SAMPLE_MEASURES):
        values = np.array([[_measure(r, attribute) for r in runs] for runs in runs_by_sample])
        for sample, row in zip(samples, values):
            ax.plot(row, marker="o", markersize=3, linewidth=0.8, label=str(sample))
        ax.plot(values.mean(axis=0), color="black", linewidth=2, label="mean")   # none where a sample has none
        ax.set_xticks(range(len(labels)))
        ax.set_xticklabels(labels, rotation=30, ha="right", fontsize=7)
        ax.set_title(name, fontsize=9)
    axes[0, 0].legend(title="seed", fontsize=7, title_fontsize=7)
    fig.suptitle(title, fontsize=9)
    plot.save(fig, path)


def plot_crack_growth(run, growth, path, title):
    """Openings and those across the most crossed gap against C (``crack_growth``), percolation marked."""
    fig, axes = plot.figure(1, width=4.5, height=3.2)
    curvature, total, crossing = (np.array([row[i] for row in growth], dtype=float) for i in (0, 1, 4))
    axes[0].plot(curvature, total, marker="o", markersize=3, label="openings")
    axes[0].plot(curvature, crossing, marker="o", markersize=3, label="across the most crossed gap")
    axes[0].plot(curvature, total / 2, color="grey", linestyle=":", linewidth=1, label="half the openings")
    if run.percolation is not None:
        axes[0].axvline(run.percolation, color="black", linewidth=0.8, linestyle="--", label="percolation")
    axes[0].set_xlabel("curvature $C$ (1/radius)")
    axes[0].set_ylabel("pairs of neighbours")
    axes[0].legend(fontsize=7)
    axes[0].set_title(title, fontsize=9)
    plot.save(fig, path)


def plot_configurations(runs, path, section_axis=2):
    """Gas of every run (one row each) at the same steps: the first, and each run's percolation step.

    Columns are steps of the common schedule, so every row is at the same C
    in a column.  Grains where the step left them outlined dark, their start
    positions dashed grey.  3D runs show the middle node plane across
    ``section_axis``.
    """
    shown = sorted({0} | {r.shown_index for r in runs})
    fig, axes = plot.figure_grid(len(runs), len(shown), width=3.0, height=3.2)
    for row, r in zip(axes, runs):
        for ax, index in zip(row, shown):
            phi = r.snapshot(index)
            moved = r.centres[index] if r.movable else None
            when = "percolation" if index == r.percolation_index else ("first step" if index == 0 else "")
            title = f"{r.label}\nC = {r.curvature[index]:.2f}, Sw = {r.saturation[index]:.2f}" \
                    + (f" ({when})" if when else "")
            if r.grid.dim == 2:
                gas = phi < 0
                plot.gas_configuration(ax, phi, r.grid, r.packing, title=title, moved_centres=moved,
                                       trapped=gas & ~gas_connected_to_inlet(gas, r.source))
            else:
                plot.gas_section(ax, phi, r.grid, r.packing, axis=section_axis, title=title, moved_centres=moved)
    fig.tight_layout(rect=(0, 0.4 / fig.get_figheight(), 1, 1))
    plot.phase_legend(fig, loc="lower center", fontsize=7, frameon=False)
    plot.save(fig, path, tight=False)


def reaching_plane(packing, height):
    """The spheres of a 3D packing whose section by the plane z = ``height`` reaches into the box's x-y face.

    ``cross_section`` keeps every sphere the plane cuts; a sphere centred
    outside the box (a periodic image of ``random_close_packing``) may reach
    into the box in 3D while its section disk lies wholly outside, which
    ``Packing`` refuses.
    """
    offset = packing.centres[:, 2] - height
    radius = np.sqrt(np.clip(packing.radii ** 2 - offset ** 2, 0.0, None))
    xy = packing.centres[:, :2]
    nearest = np.clip(xy, packing.box[0, :2], packing.box[1, :2])
    keep = (np.abs(offset) >= packing.radii) | (np.linalg.norm(xy - nearest, axis=1) < radius)
    return Packing(packing.centres[keep], packing.radii[keep], packing.box)


def voxels_for(packing, voxels_per_unit_radius, unit=1.0):
    """The solver's voxels_per_radius (nodes per smallest radius) for a spacing of unit / voxels_per_unit_radius."""
    return voxels_per_unit_radius * packing.radii.min() / unit
