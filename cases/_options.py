"""The command-line options the kinematic cases share, the folder of each sample of an ensemble (``_ensemble``) and
of the results page (``_page``)."""
import os

from lsmpqs.outputs import add_units_arguments
from lsmpqs.pages import RESULTS
from lsmpqs.vacated import VACATED_SPACE


def add_case_arguments(parser):
    """The options every kinematic case takes alike: the rule's R_f, what fills vacated space, the units, the
    results page, reusing finished runs."""
    parser.add_argument("--rigid-fraction", type=float, default=0.8, help="R_f of the kinematic rule")
    add_vacated_space_argument(parser)
    add_units_arguments(parser)
    add_results_argument(parser)
    parser.add_argument("--reuse", action="store_true",
                        help="read back run files in --out that hold the whole schedule")


def add_seeds_argument(parser, default):
    """``--seeds`` (also ``--seed``): one seed, or several for an ensemble (``sample_folder``, ``_ensemble``)."""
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


def add_results_argument(parser):
    """``--results DIR``: where the case writes its section of the results page (``results_folder``)."""
    parser.add_argument("--results", metavar="DIR",
                        help="folder of the results page kinematic_cases.md, where the run writes its "
                             "section (default docs/results; with --smoke, --out)")


def results_folder(args):
    """The folder of the results page: ``--results``, else docs/results, or ``--out`` for a ``--smoke`` run.

    A smoke run never overwrites the committed page unless asked to.
    """
    if args.results is not None:
        return args.results
    return args.out if args.smoke else RESULTS
