"""Fracturing or capillary invasion: the map over grain size and confining stress, a sweep of cases/fracture.py.

    python3 cases/crossover.py table runs/crossover            # the quick map's table: 8 r_min x 3 sigma'_v x 2 seeds
    python3 cases/crossover.py run runs/crossover              # its lines with yade-batch, two at once, one thread each
    python3 cases/crossover.py gather runs/crossover           # crossover.csv and the figures, from the finished runs
    make crossover                                             # the three, about 13 min on 2 cores

    sbatch --array=1-48 --output='runs/crossover/logs/slurm-%A_%a.log' cases/crossover.sbatch runs/crossover
                                                               # the same lines as a SLURM job array (docs/crossover.md)

``table`` writes ``FOLDER/crossover.table`` from the ranges of a setting
(``--setting quick``, ``full`` or ``smoke``; ``--r-min``, ``--sigma-v``,
``--seeds`` override its ranges); each line is one run of the coupled case
in ``FOLDER/runs/<description>``, all on one sample cache
``FOLDER/cache``, with ``resume`` on: a line run again continues its run
files, and a finished run (its ``outcome.json`` written) is not run again.
``run`` and the SLURM array run the table's lines; ``task`` runs one of
them (the array's tasks call it).  ``gather`` reads every finished run and
writes ``FOLDER/crossover.csv`` and the map (``--results`` also writes the
results page section).  ``cases/_crossover.py`` classifies and draws.
"""
import argparse
import os
import shlex
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import _crossover  # noqa: E402

CASES = os.path.dirname(os.path.abspath(__file__))
FRACTURE = os.path.join(CASES, "fracture.py")
TABLE = "crossover.table"
MICRO = 1e-6
# the grid, grains and schedule of each setting; the quick map takes about 13 min on a 2-core machine
SETTINGS = {
    "quick": dict(r_min=(1, 3, 10, 20, 30, 50, 100, 300), sigma_v=(1e3, 1e4, 1e5), seeds=(1, 2), n_grains=60,
                  voxels_per_r_min=5, c_start=0.5, c_stop=8.0, c_step=0.5, max_dem_steps=30000),
    "full": dict(r_min=(1, 3, 10, 20, 30, 50, 100, 300), sigma_v=(1e3, 1e4, 1e5), seeds=(1, 2, 3), n_grains=300,
                 voxels_per_r_min=6, c_start=0.25, c_stop=8.0, c_step=0.25, max_dem_steps=60000),
    "smoke": dict(r_min=(1, 100), sigma_v=(1e4,), seeds=(1,), n_grains=60,
                  voxels_per_r_min=4, c_start=0.5, c_stop=1.5, c_step=0.5, max_dem_steps=30000),
}
COLUMNS = ("description", "n_grains", "r_min", "sigma_v", "seed", "voxels_per_r_min", "c_start", "c_stop", "c_step",
           "max_dem_steps", "resume", "progress", "out", "cache")


def write_table(folder, setting, r_min=None, sigma_v=None, seeds=None):
    """Write ``folder``/crossover.table for ``setting`` (``SETTINGS``), ranges overridden; returns its path and lines.

    r_min in micrometres, sigma_v in Pa.  Paths in the table are absolute,
    so that any process, from any folder, writes where the table says.
    """
    chosen = dict(SETTINGS[setting])
    chosen.update({name: value for name, value in (("r_min", r_min), ("sigma_v", sigma_v), ("seeds", seeds))
                   if value})
    folder = os.path.abspath(folder)
    rows = []
    for sigma in chosen["sigma_v"]:
        for radius in chosen["r_min"]:
            for seed in chosen["seeds"]:
                name = f"r{radius:g}um-s{sigma / 1e3:g}kPa-seed{seed}"
                values = {"description": name, "n_grains": chosen["n_grains"], "r_min": f"{radius * MICRO:.6g}",
                          "sigma_v": f"{sigma:g}", "seed": seed, "voxels_per_r_min": chosen["voxels_per_r_min"],
                          "c_start": chosen["c_start"], "c_stop": chosen["c_stop"], "c_step": chosen["c_step"],
                          "max_dem_steps": chosen["max_dem_steps"], "resume": 1, "progress": "'off'",
                          "out": repr(os.path.join(folder, "runs", name)), "cache": repr(os.path.join(folder, "cache"))}
                rows.append([str(values[column]) for column in COLUMNS])
    widths = [max(len(column), *(len(row[i]) for row in rows)) for i, column in enumerate(COLUMNS)]
    os.makedirs(folder, exist_ok=True)
    path = os.path.join(folder, TABLE)
    with open(path, "w") as handle:
        handle.write(f"# cases/fracture.py runs of the '{setting}' crossover map (cases/crossover.py table)\n")
        for row in [list(COLUMNS)] + rows:
            handle.write("  ".join(cell.ljust(width) for cell, width in zip(row, widths)).rstrip() + "\n")
    return path, len(rows)


def data_lines(table):
    """File line numbers (from 1, as yade-batch counts) of the runs in ``table``: not comments, not the header."""
    return [number for number, _ in _crossover.table_lines(table)[1:]]


def one_thread(environment):
    """``environment`` with every thread pool of a run at one thread: the runs share the cores, not the runs' loops."""
    return dict(environment, OMP_NUM_THREADS="1", NUMBA_NUM_THREADS="1")


def run_table(table, logs, jobs):
    """Run the lines of ``table`` (cases/fracture.py's parameters) with yade-batch, ``jobs`` at once, logs in ``logs``.

    Without yade-batch's web overview or the jobs' network servers; each job on one thread.
    """
    os.makedirs(logs, exist_ok=True)
    command = ["yade-batch", "-L", "yade_bridge.nohttp", "--executable", "yade -L yade_bridge.noremote",
               "--log", os.path.join(os.path.abspath(logs), "@.log"), "-j", str(jobs), "--job-threads", "1",
               os.path.abspath(table), FRACTURE]
    print("$ " + shlex.join(command), flush=True)
    return subprocess.run(command, cwd=os.path.dirname(CASES), env=one_thread(os.environ)).returncode


def run_task(folder, index):
    """Run the ``index``-th run (from 1) of the table in ``folder``: one task of a SLURM array."""
    table = os.path.join(os.path.abspath(folder), TABLE)
    lines = data_lines(table)
    if not 1 <= index <= len(lines):
        sys.exit(f"task {index}: {table} has runs 1 to {len(lines)}; submit the array as --array=1-{len(lines)}")
    env = one_thread(os.environ)
    env["YADE_BATCH"] = f"{table}:{lines[index - 1]}"
    os.chdir(os.path.dirname(CASES))
    os.execvpe("yade", ["yade", "-L", "yade_bridge.noremote", "-x", FRACTURE], env)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    commands = parser.add_subparsers(dest="command", required=True)
    table = commands.add_parser("table", help="write FOLDER/crossover.table")
    table.add_argument("folder")
    table.add_argument("--setting", choices=sorted(SETTINGS), default="quick")
    table.add_argument("--r-min", type=float, nargs="+", metavar="MICROMETRES", help="r_min values, micrometres")
    table.add_argument("--sigma-v", type=float, nargs="+", metavar="PA", help="sigma'_v values, Pa")
    table.add_argument("--seeds", type=int, nargs="+", help="sample seeds (non-negative)")
    run = commands.add_parser("run", help="run the table's lines with yade-batch")
    run.add_argument("folder")
    run.add_argument("-j", "--jobs", type=int, default=os.cpu_count(), help="runs at once (default: the cores)")
    task = commands.add_parser("task", help="run one line of the table (a SLURM array task)")
    task.add_argument("folder")
    task.add_argument("index", type=int, help="the run's number, from 1 (SLURM_ARRAY_TASK_ID)")
    gather = commands.add_parser("gather", help="crossover.csv and the figures from the finished runs")
    gather.add_argument("folder")
    gather.add_argument("--results", metavar="FOLDER", help="also write the section of FOLDER/crossover.md")
    args = parser.parse_args(argv)
    if args.command == "table":
        if any(value <= 0 for value in (args.r_min or []) + (args.sigma_v or [])) or \
                any(seed < 0 for seed in args.seeds or []):
            parser.error("r_min and sigma'_v must be positive and seeds non-negative")
        path, count = write_table(args.folder, args.setting, args.r_min, args.sigma_v, args.seeds)
        print(f"written: {path} ({count} runs)\n"
              f"run them: python3 cases/crossover.py run {args.folder}\n"
              f"      or: sbatch --array=1-{count} --output='{args.folder}/logs/slurm-%A_%a.log' "
              f"cases/crossover.sbatch {args.folder}")
        return 0
    if not os.path.exists(os.path.join(args.folder, TABLE)):
        parser.error(f"{args.folder} has no {TABLE}: write it first (python3 cases/crossover.py table {args.folder})")
    if args.command == "run":
        return run_table(os.path.join(args.folder, TABLE), os.path.join(args.folder, "logs"), args.jobs)
    if args.command == "task":
        return run_task(args.folder, args.index)
    return _crossover.gather(args.folder, os.path.join(args.folder, TABLE), args.results)


if __name__ == "__main__":
    sys.exit(main())
