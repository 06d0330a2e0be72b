"""Command line: ``python -m lsmpqs drain|imbibe ...``.

Examples
--------
::

    python -m lsmpqs drain pack.txt --box 0,0,10,6 --curvature 1:8:0.25 \\
        --voxels-per-radius 8 --out run.h5
    python -m lsmpqs drain pack.txt ... --out run.h5 --resume   # continue after a stop
    python -m lsmpqs drain pack.txt ... --grains kinematic --k0 0.2 --rigid-fraction 0.8
    python -m lsmpqs imbibe run.h5 --curvature 8:0.5:-0.25      # writes run-imbibition.h5
    python -m lsmpqs paraview run.h5 --out run-paraview           # gas.pvd, grains.pvd for ParaView
"""
import argparse
import hashlib
import json
import logging
import math
import os
import sys

import numpy as np

from .io import RunFile, RunFileError
from .memory import check_schedule_length
from .packing import Packing, PackingError, read_text
from .vacated import VACATED_SPACE
from .schedule import parse_schedule
from .run import drain, grain_model, imbibe, resume
from .scene import Scene
from .settings import SolverSettings


def _box(text):
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not a comma-separated list of numbers") from None
    if len(values) not in (4, 6):
        raise argparse.ArgumentTypeError(f"--box takes X0,Y0,X1,Y1 (2D) or X0,Y0,Z0,X1,Y1,Z1 (3D), got {len(values)} numbers")
    half = len(values) // 2
    return np.array([values[:half], values[half:]])


def _bytes(text):
    """'4G', '512M', '2.5e9': a number of bytes (K, M, G, T are powers of 1024)."""
    units = {"K": 2 ** 10, "M": 2 ** 20, "G": 2 ** 30, "T": 2 ** 40}
    scale = units.get(text[-1:].upper(), 1)
    try:
        value = float(text[:-1] if scale > 1 else text) * scale
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not a size such as 4G, 512M or 2.5e9") from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"--max-memory must be finite and positive, got '{text}'")
    return value


def _parser():
    parser = argparse.ArgumentParser(prog="python -m lsmpqs", description=__doc__.split("\n")[0])
    commands = parser.add_subparsers(dest="command", required=True)

    drain_cmd = commands.add_parser("drain", help="primary drainage with fixed grains")
    drain_cmd.add_argument("packing", help="packing in YADE text format (#format x_y_z_r)")
    drain_cmd.add_argument("--box", type=_box, required=True, help="X0,Y0[,Z0],X1,Y1[,Z1]")
    drain_cmd.add_argument("--curvature", required=True, help="START:STOP:STEP, rising (1/length)")
    drain_cmd.add_argument("--voxels-per-radius", type=float, required=True,
                           help="grid nodes per smallest grain radius: 10 for 3D entry curvatures, 5-6 for 3D pack curves, in 2D at least 2 spacings across the narrowest half-gap (README, Choosing a resolution; docs/solver.md)")
    drain_cmd.add_argument("--out", required=True, help="run file (HDF5) to write")
    drain_cmd.add_argument("--inlet", default="x-", help="gas reservoir face (default x-)")
    drain_cmd.add_argument("--outlet", default="x+", help="water exit face (default x+)")
    drain_cmd.add_argument("--no-trapping", action="store_true", help="let cut-off water drain")
    drain_cmd.add_argument("--dim", type=int, choices=(2, 3), help="force 2D or 3D (default: 2D if all z are equal)")
    drain_cmd.add_argument("--grains", choices=("fixed", "kinematic"), default="fixed",
                           help="fixed grains, or the report's kinematic rule after every step")
    drain_cmd.add_argument("--k0", type=float, help="kinematic: largest grain step (packing length unit)")
    drain_cmd.add_argument("--rigid-fraction", type=float,
                           help="kinematic: centres stay at least RF (r_i + r_j) apart (default 0.8)")
    drain_cmd.add_argument("--vacated-space", choices=VACATED_SPACE, default="touching",
                           help="kinematic: space a grain leaves fills with the fluid that touched it there "
                                "(default) or with water (docs/kinematic_cases.md)")
    drain_cmd.add_argument("--contact-angle", type=float, default=0.0, metavar="DEGREES",
                           help="theta through water, degrees, in [0, 90) (default 0: perfectly water-wet)")
    drain_cmd.add_argument("--gamma", type=float, default=1.0,
                           help="interfacial tension for the stored forces (default 1: forces in units of gamma)")
    drain_cmd.add_argument("--resume", action="store_true",
                           help="continue --out from its last complete step (the same packing and settings)")
    drain_cmd.add_argument("--overwrite", action="store_true", help="replace --out if it exists")
    drain_cmd.add_argument("--max-memory", type=_bytes,
                           help="refuse a grid estimated to need more (e.g. 4G; default: the memory available)")
    drain_cmd.add_argument("--scheme", choices=("weno5", "eno2"), default="weno5")
    drain_cmd.add_argument("--speed-tolerance", type=float, default=SolverSettings.speed_tolerance,
                           help="interface at rest below this fraction of the driving speed")
    drain_cmd.add_argument("--field-stride", type=int, default=1, help="store phi every N steps")
    _add_output_options(drain_cmd)

    imbibe_cmd = commands.add_parser("imbibe", help="imbibition from the end of a drainage run")
    imbibe_cmd.add_argument("run", help="drainage run file to start from")
    imbibe_cmd.add_argument("--curvature", required=True, help="START:STOP:STEP, falling")
    imbibe_cmd.add_argument("--out", help="run file to write (default RUN-imbibition.h5)")
    imbibe_cmd.add_argument("--overwrite", action="store_true", help="replace --out if it exists")
    imbibe_cmd.add_argument("--field-stride", type=int, default=1, help="store phi every N steps")
    _add_output_options(imbibe_cmd)

    paraview_cmd = commands.add_parser("paraview", help="ParaView files (.vti, .vtu, .pvd) of a run file")
    paraview_cmd.add_argument("run", help="run file to export")
    paraview_cmd.add_argument("--out", help="folder to write (default RUN-paraview)")
    return parser


def _add_output_options(command):
    command.add_argument("--quiet", action="store_true", help="no progress lines")
    command.add_argument("--progress", action="store_true",
                         help="a heartbeat line every 30 s of a long step even when stderr is not a terminal "
                              "(on a terminal it is on unless --quiet)")
    command.add_argument("-v", "--verbose", action="store_true",
                         help="the solver's debug log: every steady-state check of every step")


def _progress(args):
    """(progress lines, heartbeat): the heartbeat follows the terminal unless --progress or --quiet."""
    if args.quiet and args.progress:
        raise ValueError("--quiet turns progress lines off and --progress on: give one of them")
    return not args.quiet, (True if args.progress else None)


def _drain(args):
    _check_options(args)
    progress, heartbeat = _progress(args)
    schedule = _schedule(args.curvature, +1)
    _check_grain_options(args)
    numerics = {"scheme": args.scheme, "speed_tolerance": args.speed_tolerance}
    if _same_file(args.packing, args.out):
        raise ValueError(f"--out {args.out} is the packing file; give another --out")
    centres, radii = read_text(args.packing, dim=args.dim)
    if args.box.shape[1] != centres.shape[1]:
        raise PackingError(f"the packing is {centres.shape[1]}D but --box gives {args.box.shape[1]}D corners")
    packing = Packing(centres, radii, args.box)
    scene = _scene(args, packing.dim)
    if os.path.exists(args.out):
        if args.resume:
            _check_resumable(args, packing, schedule, scene, scene.solver_settings(**numerics))
            return resume(args.out, progress, heartbeat)
        _refuse_existing(args.out, args.overwrite, "--resume to continue it, ")
    return drain(packing, schedule, args.voxels_per_radius, args.out, scene, numerics, inlet=args.inlet,
                 outlet=args.outlet, progress=progress, heartbeat=heartbeat, field_stride=args.field_stride,
                 max_memory=args.max_memory)


def _check_options(args):
    """Refuse unusable options before any file is read or written."""
    _check_out(args.out)
    _check_stride(args.field_stride)
    if args.resume and args.overwrite:
        raise ValueError("--resume continues --out and --overwrite replaces it: give one of them")
    if not (math.isfinite(args.voxels_per_radius) and args.voxels_per_radius >= 2):
        raise ValueError(f"--voxels-per-radius must be a finite number of at least 2, got {args.voxels_per_radius}")
    for option, value in (("--gamma", args.gamma), ("--speed-tolerance", args.speed_tolerance),
                          ("--k0", args.k0)):
        if value is not None and not (math.isfinite(value) and value > 0):
            raise ValueError(f"{option} must be finite and positive, got {value}")
    if args.rigid_fraction is not None and not 0 < args.rigid_fraction <= 1:
        raise ValueError(f"--rigid-fraction must lie in (0, 1], got {args.rigid_fraction}")


def _check_out(out):
    if out is not None and not out.strip():
        raise ValueError("--out is empty: give the run file to write")
    if out is not None and os.path.isdir(out):
        raise ValueError(f"--out {out} is a folder; give a file name")
    folder = os.path.dirname(os.path.abspath(out)) if out else "."
    if not os.path.isdir(folder):
        raise ValueError(f"the folder of --out {out} does not exist")


def _check_stride(stride):
    if stride < 1:
        raise ValueError(f"--field-stride must be at least 1 (phi is stored every N steps), got {stride}")


def _schedule(text, direction):
    """The curvature schedule, its length checked before it is built."""
    try:
        start, stop, step = (float(v) for v in text.split(":"))
    except ValueError:
        start = stop = step = math.nan  # parse_schedule says what is wrong
    if all(math.isfinite(v) for v in (start, stop, step)) and step != 0:
        check_schedule_length(start, stop, step)
    return parse_schedule(text, direction)


def _same_file(a, b):
    return os.path.exists(a) and os.path.exists(b) and os.path.samefile(a, b)


def _refuse_existing(out, overwrite, alternative=""):
    if not overwrite:
        raise RunFileError(f"{out} exists; give --overwrite to replace it, {alternative}or another --out")


def _check_grain_options(args):
    if args.grains == "fixed":
        for option, value, default in (("--k0", args.k0, None), ("--rigid-fraction", args.rigid_fraction, None),
                                       ("--vacated-space", args.vacated_space, "touching")):
            if value != default:
                raise ValueError(f"{option} only applies with --grains kinematic")
    elif args.k0 is None:
        raise ValueError("--grains kinematic needs --k0 LENGTH (the largest grain step, in the packing's unit)")


def _scene(args, dim):
    """The Scene the options describe: both force terms are stored, in units of --gamma."""
    rigid_fraction = 0.8 if args.rigid_fraction is None else args.rigid_fraction
    return Scene(args.grains, dim, surface_tension=True, trapping=not args.no_trapping, gamma=args.gamma,
                 k0=args.k0, rigid_fraction=rigid_fraction, vacated_space=args.vacated_space,
                 contact_angle=args.contact_angle)


SETTING_OPTIONS = {"trapping": "--no-trapping", "scheme": "--scheme", "speed_tolerance": "--speed-tolerance"}


def _check_resumable(args, packing, schedule, scene, settings):
    """--resume continues only the run these arguments describe: every difference is named."""
    with RunFile.open(args.out, "r") as run_file:
        attrs = run_file.attrs
        saved = run_file.packing()
        differences = []
        if saved.dim != packing.dim:
            differences.append(f"dimension: the run is {saved.dim}D, {args.packing} gives {packing.dim}D")
        else:
            if not np.array_equal(saved.box, packing.box):
                differences.append(f"--box: run {_corners(saved.box)}, now {_corners(packing.box)}")
            if _digest(saved) != _digest(packing):
                differences.append(f"packing: {args.packing} ({packing.n_grains} grains, sha256 {_digest(packing)}) "
                                   f"is not the one the run started from ({saved.n_grains} grains, sha256 "
                                   f"{_digest(saved)})")
        done = run_file.schedule
        if done.shape != schedule.shape or not np.allclose(done, schedule):
            differences.append(f"--curvature: another curvature schedule (run {done[0]:g} to {done[-1]:g} in "
                               f"{len(done)} steps, now {schedule[0]:g} to {schedule[-1]:g} in {len(schedule)})")
        if float(attrs["voxels_per_radius"]) != args.voxels_per_radius:
            differences.append(f"--voxels-per-radius: run {float(attrs['voxels_per_radius']):g}, "
                               f"now {args.voxels_per_radius:g}")
        for option, key in (("--inlet", "inlet"), ("--outlet", "outlet")):
            if attrs[key] != getattr(args, key):
                differences.append(f"{option}: run {attrs[key]}, now {getattr(args, key)}")
        run_settings = run_file.settings().to_dict() | {"trapping": run_file.trapping()}
        now = settings.to_dict() | {"trapping": scene.trapping}
        for key in run_settings:
            if run_settings[key] != now[key]:
                differences.append(f"{SETTING_OPTIONS.get(key, key)}: run {key} = {run_settings[key]!r}, "
                                   f"now {now[key]!r}")
        run_grains = json.loads(grain_model(run_file).to_json())  # refuses a model lsmpqs cannot continue
        new_grains = json.loads(scene.grain_model().to_json())
        for key in sorted(set(run_grains) | set(new_grains)):
            if run_grains.get(key) != new_grains.get(key):
                option = "--grains" if key == "name" else "--" + key.replace("_", "-")
                differences.append(f"{option}: run {run_grains.get(key)!r}, now {new_grains.get(key)!r}")
        if int(attrs["field_stride"]) != args.field_stride:
            differences.append(f"--field-stride: run {int(attrs['field_stride'])}, now {args.field_stride}")
    if differences:
        raise RunFileError(f"{args.out} was run with other input than this --resume gives: " + "; ".join(differences)
                           + ". Give the run's own input to continue it, or --overwrite to start afresh")


def _digest(packing):
    """Short sha256 of a packing's centres, radii and box (float64 bytes)."""
    digest = hashlib.sha256()
    for array in (packing.centres, packing.radii, packing.box):
        digest.update(np.ascontiguousarray(array, dtype=np.float64).tobytes())
    return digest.hexdigest()[:12]


def _corners(box):
    return ",".join(f"{v:g}" for v in np.asarray(box).ravel())


def _imbibe(args):
    progress, heartbeat = _progress(args)
    _check_out(args.out)
    _check_stride(args.field_stride)
    schedule = _schedule(args.curvature, -1)
    out = _run_file_out(args)
    if _same_file(args.run, out):
        raise ValueError(f"--out {out} is the drainage run imbibition starts from; give another --out")
    if os.path.exists(out):
        _refuse_existing(out, args.overwrite)
    return imbibe(args.run, schedule, out, progress=progress, field_stride=args.field_stride, heartbeat=heartbeat)


def _run_file_out(args):
    """The run file the command writes."""
    if args.command == "drain" or args.out:
        return args.out
    return os.path.splitext(args.run)[0] + "-imbibition.h5"


def _stopped(args):
    """What a stop by Ctrl-C left in the run file, read back from it."""
    out = _run_file_out(args)
    if not out or not os.path.exists(out):
        return "stopped before the run file was created"
    try:
        with RunFile.open(out, "r") as run_file:
            done, total = run_file.completed_steps, len(run_file.schedule)
    except RunFileError as error:
        return f"stopped; the run file cannot be read: {error}"
    if done == total:
        return f"stopped: {out} holds all {total} steps"
    again = "continue with --resume" if args.command == "drain" else "start it again with --overwrite"
    return (f"stopped: {out} holds {done} of {total} steps (the step in progress is not in it); {again}")


def _paraview(args):
    try:
        from .paraview import export
    except ImportError as error:
        print(f"error: the ParaView export needs VTK (python3-vtk9, or pip install vtk): {error}", file=sys.stderr)
        return 2
    out = args.out or os.path.splitext(args.run)[0] + "-paraview"
    try:
        written = export(args.run, out)
    except (RunFileError, OSError, ValueError) as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    print(f"{len(written['steps'])} steps written to {out}: open {os.path.basename(written['gas'])} and "
          f"{os.path.basename(written['grains'])} in ParaView")
    return 0


class _StderrHandler(logging.Handler):
    """The solver's log on whatever sys.stderr is when a record comes (-v)."""

    def emit(self, record):
        print(f"{record.name}: {record.getMessage()}", file=sys.stderr)


def _join_negative_values(argv):
    """Let '--box -1,0,1,1' mean '--box=-1,0,1,1' (argparse takes '-1,...' for an option)."""
    joined, pending = [], None
    for arg in argv:
        if pending is not None:
            joined.append(f"{pending}={arg}")
            pending = None
        elif arg in ("--box", "--curvature"):
            pending = arg
        else:
            joined.append(arg)
    return joined + ([pending] if pending else [])


def main(argv=None):
    args = _parser().parse_args(_join_negative_values(sys.argv[1:] if argv is None else argv))
    if args.command == "paraview":
        return _paraview(args)
    logger, handler, level = logging.getLogger("lsmpqs"), _StderrHandler(), None
    if args.verbose:  # for this command only: main() may be called again in the same process
        level = logger.level
        logger.addHandler(handler)
        logger.setLevel(logging.DEBUG)
    try:
        results = _drain(args) if args.command == "drain" else _imbibe(args)
    except (PackingError, RunFileError, ValueError, OSError) as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(_stopped(args), file=sys.stderr)
        return 130
    finally:
        if level is not None:
            logger.removeHandler(handler)
            logger.setLevel(level)
    if not results.converged.all():
        print("warning: some steps did not come to rest (see NOT CONVERGED above)", file=sys.stderr)
    return 0
