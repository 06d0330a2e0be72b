"""Speed of the fixed-grain solver on two reference packings.

For a 3D random pack of 100 spheres at 10 voxels per radius and a 2D pack of
300 disks (and, with ``--only 3D-1000``, a 3D pack of 1000 spheres at 6
voxels per radius from C 2 to 5 by 0.25, the size a 3D coupled case needs),
drain with fixed grains through a few curvature steps (each a
``lsmpqs.step.curvature_step``, as a run does) and print, per step: time
steps, wall time of the equilibration, its split into level-set time,
reinitialisation and connectivity, the seconds the grains' forces took,
nanoseconds per node update (one node, one Runge-Kutta stage) and the
process's peak resident memory so far, in MiB, and above what it held
before the solver was built, in bytes per padded grid node.  With
``--compare`` the solver also runs without its morphological start on the
same packing in the same process, and the wall-time ratio of the two is
printed.  After each packing, the time step (both Runge-Kutta stages, the
parallel kernel) is timed from the final state on one thread and on all of
numba's threads, and their ratio printed.

    python3 benchmarks/speed.py [--quick] [--compare] [--only 3D|2D|3D-1000]
    python3 benchmarks/speed.py --kernel      # the time-step kernel alone, ns per node and stage
    python3 benchmarks/speed.py --throats     # 2D and 3D throats drained to their entry, CPU seconds
    python3 benchmarks/speed.py ... --record-baseline   # this run becomes the baseline of its workloads

A workload with a recorded baseline (``_baseline``: one CSV per workload in
``benchmarks/speed_baseline/``, committed) is compared with it step by
step: the baseline's wall time, the speed-up and the difference in Sw (or,
for the throats, CPU seconds and the entry step), and over the schedule.
The speed-ups are this machine's against the recording one's; a fixed
workload timed on both (``_baseline.machine_seconds``) says how much of a
speed-up is the machine's.

Each workload (each packing, the kernel, the throats) writes its section of
``speed.md`` in ``--results`` (default docs/results): a run replaces the
sections of the workloads it ran and keeps the others.  The 3D pack of 100
spheres at 10 voxels per radius takes most of an hour on one thread, the
1000-sphere pack hours; the 2D pack, the kernel and the throats minutes.
"""
import argparse
import os
import resource
import sys
import time

import numba
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))            # this checkout's lsmpqs

import _baseline  # noqa: E402
from lsmpqs import Packing, PQSSolver, SolverSettings, curvature_schedule  # noqa: E402
from lsmpqs.levelset import SCHEMES, PaddedLayout, pqs_stage  # noqa: E402
from lsmpqs.pages import RESULTS, Column, markdown_table, printed_header, printed_row, provenance, write_page  # noqa: E402
from lsmpqs.generators import random_packing  # noqa: E402
from lsmpqs.grains import FixedGrains  # noqa: E402
from lsmpqs.step import curvature_step  # noqa: E402
from lsmpqs.throats import three_sphere_throat, throat_2d  # noqa: E402

KERNEL_HEADING, THROATS_HEADING = "time-step kernel", "throats"
ABOUT = """Written by `benchmarks/speed.py`; its docstring says what each workload drains and times.
Each section is replaced by a run of its workload, on a machine that may have been shared: the
header line of each section says how and when it was made."""
STEP_COLUMNS = [
    Column("case", 18, lambda r: r["case"], "<"), Column("start", 7, lambda r: r["start"], "<"),
    Column("C", 5, lambda r: f"{r['C']:.2f}"), Column("Sw", 6, lambda r: f"{r['Sw']:.3f}"),
    Column("steps", 7, lambda r: f"{r['steps']:d}"), Column("wall s", 7, lambda r: f"{r['wall']:.2f}"),
    Column("levelset", 8, lambda r: f"{r['levelset']:.2f}"), Column("reinit", 7, lambda r: f"{r['reinit']:.2f}"),
    Column("connect", 7, lambda r: f"{r['connect']:.2f}"), Column("forces", 6, lambda r: f"{r['forces']:.2f}"),
    Column("ns/update", 9, lambda r: f"{r['ns']:.1f}"),
    Column("peak MiB", 8, lambda r: f"{r['MiB']:.0f}"), Column("B/node", 6, lambda r: f"{r['B_node']:.0f}"),
    Column(" converged", 0, lambda r: f" {r['converged']}", "<")]
BASELINE_COLUMNS = [Column("base s", 7, lambda r: f"{r['base']:.2f}"), Column("speed-up", 8, lambda r: f"{r['ratio']:.2f}"),
                    Column("dSw", 7, lambda r: f"{r['dSw']:.4f}")]
BASELINE_FIELDS = ["C", "Sw", "steps", "wall", "converged"]
FIXED_GRAINS = FixedGrains()   # every workload drains with fixed grains, forces measured


def parse_args():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="coarser grids, for a smoke run")
    parser.add_argument("--max-time-steps", type=int, default=30000, help="cap per curvature step")
    parser.add_argument("--compare", action="store_true", help="also run without the morphological start")
    parser.add_argument("--only", choices=("3D", "2D", "3D-1000"),
                        help="run one packing (3D-1000 runs only when asked for)")
    parser.add_argument("--kernel", action="store_true",
                        help="only time one Runge-Kutta stage on every node of a 90^3 field (ns per node), and stop")
    parser.add_argument("--throats", action="store_true",
                        help="only drain the 2D two-disk and 3D three-sphere throats to their entry (CPU s), and stop")
    parser.add_argument("--results", default=RESULTS, help="folder of speed.md")
    parser.add_argument("--record-baseline", action="store_true",
                        help="record this run as the baseline later runs of its workloads are compared with")
    return parser.parse_args()


def open_disk_packing():
    """300 disks of a jammed 2D packing shrunk by 15 %: touching disks would close every 2D pore."""
    jammed = random_packing(300, 2, radius_range=(0.8, 1.2), seed=1)
    return Packing(jammed.centres, 0.85 * jammed.radii, jammed.box)


def packing_workloads(quick):
    """{--only name: (heading, packing builder, voxels per radius, curvatures in 1/radius)}."""
    return {"3D": ("3D, 100 spheres", lambda: random_packing(100, 3, seed=1), 5 if quick else 10,
                   [3.0, 4.0, 4.5, 5.0]),
            "2D": ("2D, 300 disks", open_disk_packing, 6 if quick else 8, [3.0, 4.0, 5.0, 6.0]),
            "3D-1000": ("3D-1000 spheres", lambda: random_packing(1000, 3, seed=1), 4 if quick else 6,
                        list(curvature_schedule(2.0, 5.0, 0.25, +1)))}


def run(name, packing, voxels, schedule, morphological_start, max_time_steps, step_done):
    """Drain with fixed grains on ``schedule``, passing each step's row to ``step_done`` as it ends.

    Each step is ``lsmpqs.step.curvature_step``: the equilibration, then the
    forces on the grains.  Returns the solver and the wall seconds of the
    whole schedule.
    """
    settings = SolverSettings(max_time_steps=max_time_steps, morphological_start=morphological_start)
    before = peak_rss_bytes()  # the interpreter, numpy, numba's kernels
    solver = PQSSolver(packing, voxels, settings=settings)
    started = time.perf_counter()
    padded_nodes = np.prod(solver.layout.padded_shape)
    for curvature in schedule:
        r, grain_step = curvature_step(solver, curvature, FIXED_GRAINS)
        rss = peak_rss_bytes()
        row = {"case": name, "start": "morph" if morphological_start else "march", "C": r.curvature,
               "Sw": r.water_saturation, "steps": r.time_steps, "wall": r.wall_seconds,
               "levelset": r.levelset_seconds, "reinit": r.reinit_seconds, "connect": r.connectivity_seconds,
               "forces": grain_step.forces_seconds, "ns": 1e9 * r.levelset_seconds / max(r.node_updates, 1),
               "MiB": rss / 2 ** 20, "B_node": (rss - before) / padded_nodes, "converged": r.converged}
        step_done(row)
    return solver, time.perf_counter() - started


def peak_rss_bytes():
    """Peak resident memory of this process so far (Linux reports ru_maxrss in KiB)."""
    return 1024 * resource.getrusage(resource.RUSAGE_SELF).ru_maxrss


def time_step_seconds(solver, curvature, thread_counts, repeats=20):
    """Seconds per time step (both Runge-Kutta stages) for each thread count, from the current state.

    Returns the seconds by thread count and the band size; the solver's state is put back.
    """
    band = solver._reinitialise()
    state = solver.state()
    dt = 0.1 * solver.grid.spacing ** 2
    seconds = {}
    for threads in thread_counts:
        numba.set_num_threads(threads)
        solver.restore(state)
        solver._time_step(curvature, dt, band)  # compiled and warm
        started = time.perf_counter()
        for _ in range(repeats):
            solver._time_step(curvature, dt, band)
        seconds[threads] = (time.perf_counter() - started) / repeats
    solver.restore(state)
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    return seconds, band.shape[0]


def packing_section(name, packing, voxels, schedule, args, write, workload, machine):
    """Drain one packing (and without the morphological start with --compare); print its rows and notes, write its section.

    ``write({heading: markdown})`` writes the page; it is called after every
    curvature step too, so a run stopped part-way keeps the steps it finished.
    Steps with the morphological start are compared with the baseline of
    ``workload`` when one is recorded (``_baseline``); ``machine`` is
    ``_baseline.machine_seconds()`` on this machine.
    """
    starts = (True, False) if args.compare else (True,)
    intro = (f"{voxels:g} voxels per radius, at most {args.max_time_steps} time steps per curvature step, "
             f"{numba.config.NUMBA_NUM_THREADS} numba thread(s)")
    how, recorded_machine, baseline = _baseline.read(workload)
    columns = STEP_COLUMNS + (BASELINE_COLUMNS if baseline else [])
    totals, rows = {}, []
    print(printed_header(columns), flush=True)

    def step_done(row):
        if baseline:
            _baseline.compare_steps([row], baseline if row["start"] == "morph" else [])
        rows.append(row)
        print(printed_row(columns, row), flush=True)
        write({name: f"{intro}\n\n{markdown_table(columns, rows)}\n\n- {len(rows)} of "
                     f"{len(starts) * len(schedule)} curvature steps done so far"})

    for start in starts:
        solver, totals[start] = run(name, packing, voxels, schedule, start, args.max_time_steps, step_done)
    notes = [f"{name}: grid {solver.grid.shape} ({solver.grid.size:,} nodes); whole schedule {totals[True]:.1f} s"]
    threads = numba.config.NUMBA_NUM_THREADS
    if threads > 1:
        seconds, band = time_step_seconds(solver, schedule[-1], (1, threads))
        notes.append(f"{name}: time step on {band:,} band nodes: {1e3 * seconds[1]:.1f} ms on 1 thread, "
                     f"{1e3 * seconds[threads]:.1f} ms on {threads}; ratio {seconds[1] / seconds[threads]:.2f}")
    if args.compare:
        notes.append(f"{name}: marching without the morphological start {totals[False]:.1f} s, "
                     f"ratio {totals[False] / totals[True]:.2f}")
    morph = [row for row in rows if row["start"] == "morph"]
    if baseline:
        notes.append(baseline_note(name, _baseline.compare_steps(morph, baseline), how))
        notes.append(f"{name}: {_baseline.machine_note(recorded_machine, machine)}")
    if args.record_baseline:
        recorded = _baseline.write(workload, morph, BASELINE_FIELDS, provenance(), machine)
        notes.append(f"{name}: recorded as the baseline, {recorded}")
    for note in notes:
        print(note, flush=True)
    write({name: f"{intro}\n\n{markdown_table(columns, rows)}\n\n" + "\n".join(f"- {note}" for note in notes)})


def baseline_note(name, summary, how):
    """One line: this run against the recorded baseline (``_baseline.compare_steps``'s summary)."""
    return (f"{name}: against the baseline ({how}): {summary['steps']} steps in {summary['wall']:.1f} s against "
            f"{summary['base_wall']:.1f} s, speed-up {summary['base_wall'] / summary['wall']:.2f}; largest Sw "
            f"difference {summary['max_dSw']:.4f}; every step converged in both: {summary['converged']}")


def kernel_nanoseconds(scheme, n=90, repeats=10):
    """CPU nanoseconds per node of one ``pqs_stage`` on every node of a perturbed n^3 sphere field."""
    layout = PaddedLayout((n, n, n))
    x = np.linspace(-1.0, 1.0, n)
    X, Y, Z = np.meshgrid(x, x, x, indexing="ij")
    phi = layout.pad(np.sqrt(X ** 2 + Y ** 2 + Z ** 2) - 0.5 + 0.05 * np.sin(7 * X) * np.cos(5 * Y)).ravel()
    out = phi.copy()
    free = np.full(phi.size, np.inf)
    stage = (phi, phi, out, 0.5, layout.interior_index, layout.strides, 2.0 / n, 1e-4, 4.0, SCHEMES[scheme], -free, free)
    pqs_stage(*stage)  # compiled and warm
    started = time.process_time()
    for _ in range(repeats):
        pqs_stage(*stage)
    return 1e9 * (time.process_time() - started) / repeats / layout.interior_index.size


def kernel_section():
    """Time the kernel of each scheme; the printed lines are the section."""
    lines = []
    for scheme in SCHEMES:
        lines.append(f"pqs_stage, {scheme}, 90^3 nodes, {numba.get_num_threads()} thread(s): "
                     f"{kernel_nanoseconds(scheme):.0f} ns per node and stage")
        print(lines[-1], flush=True)
    return "\n".join(f"- {line}" for line in lines)


def drain_to_entry(packing, voxels, schedule, max_time_steps):
    """CPU seconds, time steps and the first percolating curvature of a staircase stopped at the entry.

    Each step is ``lsmpqs.step.curvature_step`` with fixed grains, as a
    user's run: the equilibration and the forces on the grains.
    """
    solver = PQSSolver(packing, voxels, settings=SolverSettings(max_time_steps=max_time_steps))
    started, steps = time.process_time(), 0
    for curvature in schedule:
        record = curvature_step(solver, curvature, FIXED_GRAINS)[0]
        steps += record.time_steps
        if record.percolated:
            return time.process_time() - started, steps, record.curvature
    return time.process_time() - started, steps, None


def throats_section(args, machine):
    """Drain the two throats to their entry, against the recorded baseline if there is one; the printed lines are the section.

    ``machine`` is ``_baseline.machine_seconds()`` on this machine.
    """
    how, recorded_machine, baseline = _baseline.read("throats")
    baseline = {b["name"]: b for b in baseline}
    lines, rows = [], []
    for name, packing, voxels, schedule in (
            ("2D two-disk throat, half-gap 0.3 R, 16 voxels per radius, C R 2.5:4.2:0.02",
             throat_2d(1.0, 1.0, half_gap=0.3), 16, curvature_schedule(2.5, 4.2, 0.02, +1)),
            ("3D three-sphere throat, gap 0.2 R, 16 voxels per radius, C R 5.0:7.6:0.05",
             three_sphere_throat(1.0, 0.2, 16), 16, curvature_schedule(5.0, 7.6, 0.05, +1))):
        seconds, steps, entry = drain_to_entry(packing, voxels, schedule, args.max_time_steps)
        rows.append({"name": name, "seconds": seconds, "steps": steps, "entry": "none" if entry is None else f"{entry:.2f}"})
        lines.append(f"{name}: {seconds:.1f} CPU s, {steps} time steps, entry step C R = {rows[-1]['entry']}")
        if name in baseline:
            base = baseline[name]
            lines[-1] += (f"; baseline {float(base['seconds']):.1f} CPU s, speed-up {float(base['seconds']) / seconds:.2f}, "
                          f"entry step {'the same' if base['entry'] == rows[-1]['entry'] else base['entry']}")
        print(lines[-1], flush=True)
    if baseline:
        lines.append(f"baseline: {how}; {_baseline.machine_note(recorded_machine, machine)}")
    if args.record_baseline:
        recorded = _baseline.write("throats", rows, list(rows[0]), provenance(), machine)
        lines.append(f"recorded as the baseline, {recorded}")
    return "\n".join(f"- {line}" for line in lines)


def main():
    args = parse_args()
    workloads = packing_workloads(args.quick)
    order = [heading for heading, *_ in workloads.values()] + [KERNEL_HEADING, THROATS_HEADING]

    def write(sections):
        return write_page(args.results, "speed", "Speed", ABOUT, sections, order)

    machine = _baseline.machine_seconds()
    print(f"machine seconds (benchmarks/_baseline.machine_seconds): {machine:.3f}", flush=True)
    if args.throats:
        page = write({THROATS_HEADING: throats_section(args, machine)})
    elif args.kernel:
        page = write({KERNEL_HEADING: kernel_section()})
    else:
        for key in [args.only] if args.only else ["3D", "2D"]:
            heading, build, voxels, schedule = workloads[key]
            packing_section(heading, build(), voxels, schedule, args, write, key + ("-quick" if args.quick else ""),
                            machine)
        page = os.path.join(args.results, "speed.md")
    print(f"\nwrote {page}", flush=True)


if __name__ == "__main__":
    main()
