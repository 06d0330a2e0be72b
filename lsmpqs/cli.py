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
import os
import sys

import numpy as np

from .io import RunFile, RunFileError
from .packing import Packing, PackingError, read_text
from .grains import FixedGrains, KinematicGrains
from .kinematic import KinematicRule
from .pqs import VACATED_SPACE, parse_schedule
from .run import drain, imbibe, resume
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


def _parser():
    parser = argparse.ArgumentParser(prog="python -m lsmpqs", description=__doc__.split("\n")[0])
    commands = parser.add_subparsers(dest="command", required=True)

    drain_cmd = commands.add_parser("drain", help="primary drainage with fixed grains")
    drain_cmd.add_argument("packing", help="packing in YADE text format (#format x_y_z_r)")
    drain_cmd.add_argument("--box", type=_box, required=True, help="X0,Y0[,Z0],X1,Y1[,Z1]")
    drain_cmd.add_argument("--curvature", required=True, help="START:STOP:STEP, rising (1/length)")
    drain_cmd.add_argument("--voxels-per-radius", type=float, required=True,
                           help="grid nodes per smallest grain radius: 10 for 3D entry curvatures, 5-6 for 3D pack curves, in 2D at least 2 spacings across the narrowest half-gap (README, Choosing a resolution)")
    drain_cmd.add_argument("--out", required=True, help="run file (HDF5) to write")
    drain_cmd.add_argument("--inlet", default="x-", help="gas reservoir face (default x-)")
    drain_cmd.add_argument("--outlet", default="x+", help="water exit face (default x+)")
    drain_cmd.add_argument("--no-trapping", action="store_true", help="let cut-off water drain")
    drain_cmd.add_argument("--dim", type=int, choices=(2, 3), help="force 2D or 3D (default: 2D if all z are equal)")
    drain_cmd.add_argument("--grains", choices=("fixed", "kinematic"), default="fixed",
                           help="fixed grains, or the report's kinematic rule after every step")
    drain_cmd.add_argument("--k0", type=float, help="kinematic: largest grain step (packing length unit)")
    drain_cmd.add_argument("--rigid-fraction", type=float, default=0.8,
                           help="kinematic: centres stay at least RF (r_i + r_j) apart (default 0.8)")
    drain_cmd.add_argument("--vacated-space", choices=VACATED_SPACE, default="touching",
                           help="kinematic: space a grain leaves fills with the fluid that touched it there "
                                "(default) or with water (README, the kinematic cases)")
    drain_cmd.add_argument("--gamma", type=float, default=1.0,
                           help="interfacial tension for the stored forces (default 1: forces in units of gamma)")
    drain_cmd.add_argument("--resume", action="store_true", help="continue --out from its last complete step")
    drain_cmd.add_argument("--scheme", choices=("weno5", "eno2"), default="weno5")
    drain_cmd.add_argument("--speed-tolerance", type=float, default=SolverSettings.speed_tolerance,
                           help="interface at rest below this fraction of the driving speed")
    drain_cmd.add_argument("--field-stride", type=int, default=1, help="store phi every N steps")
    drain_cmd.add_argument("--quiet", action="store_true", help="no progress lines")

    imbibe_cmd = commands.add_parser("imbibe", help="imbibition from the end of a drainage run")
    imbibe_cmd.add_argument("run", help="drainage run file to start from")
    imbibe_cmd.add_argument("--curvature", required=True, help="START:STOP:STEP, falling")
    imbibe_cmd.add_argument("--out", help="run file to write (default RUN-imbibition.h5)")
    imbibe_cmd.add_argument("--field-stride", type=int, default=1, help="store phi every N steps")
    imbibe_cmd.add_argument("--quiet", action="store_true", help="no progress lines")

    paraview_cmd = commands.add_parser("paraview", help="ParaView files (.vti, .vtu, .pvd) of a run file")
    paraview_cmd.add_argument("run", help="run file to export")
    paraview_cmd.add_argument("--out", help="folder to write (default RUN-paraview)")
    return parser


def _drain(args):
    if args.resume and os.path.exists(args.out):
        _check_resumable(args)
        return resume(args.out, progress=not args.quiet)
    centres, radii = read_text(args.packing, dim=args.dim)
    if args.box.shape[1] != centres.shape[1]:
        raise PackingError(f"the packing is {centres.shape[1]}D but --box gives {args.box.shape[1]}D corners")
    packing = Packing(centres, radii, args.box)
    settings = SolverSettings(trapping=not args.no_trapping, scheme=args.scheme,
                              speed_tolerance=args.speed_tolerance)
    schedule = parse_schedule(args.curvature, +1)
    return drain(packing, schedule, args.voxels_per_radius, out=args.out, inlet=args.inlet, outlet=args.outlet,
                 settings=settings, progress=not args.quiet, field_stride=args.field_stride,
                 grains=_grain_model(args))


def _grain_model(args):
    if args.grains == "fixed":
        if args.k0 is not None:
            raise ValueError("--k0 only applies with --grains kinematic")
        if args.vacated_space != "touching":
            raise ValueError("--vacated-space only applies with --grains kinematic")
        return FixedGrains(gamma=args.gamma)
    if args.k0 is None:
        raise ValueError("--grains kinematic needs --k0 LENGTH (the largest grain step, in the packing's unit)")
    return KinematicGrains(gamma=args.gamma, rule=KinematicRule(args.k0, args.rigid_fraction,
                                                                 vacated_space=args.vacated_space))


def _check_resumable(args):
    """--resume continues only the run these arguments describe."""
    with RunFile.open(args.out, "r") as run_file:
        saved = run_file.schedule
        wanted = parse_schedule(args.curvature, +1)
        if saved.shape != wanted.shape or not np.allclose(saved, wanted):
            raise RunFileError(f"{args.out} was run with another curvature schedule; "
                               "remove --resume or the file to start afresh")
        if float(run_file.attrs["voxels_per_radius"]) != args.voxels_per_radius:
            raise RunFileError(f"{args.out} was run at {run_file.attrs['voxels_per_radius']} voxels per radius")
        if run_file.attrs["grains"] != _grain_model(args).to_json():
            raise RunFileError(f"{args.out} was run with other grain settings ({run_file.attrs['grains']})")


def _imbibe(args):
    out = args.out or os.path.splitext(args.run)[0] + "-imbibition.h5"
    return imbibe(args.run, parse_schedule(args.curvature, -1), out, progress=not args.quiet,
                  field_stride=args.field_stride)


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
    try:
        _, records = _drain(args) if args.command == "drain" else _imbibe(args)
    except (PackingError, RunFileError, ValueError, OSError) as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(_stopped(args), file=sys.stderr)
        return 130
    if records and not all(r.converged for r in records):
        print("warning: some steps did not come to rest (see NOT CONVERGED above)", file=sys.stderr)
    return 0
