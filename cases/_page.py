"""What the kinematic cases write of their runs: their sections of the results page ``kinematic_cases.md``.

Each case prints its table of runs and its findings as it goes; at the end
of its run it writes the same tables, under a line of its settings, as its
section of one page for the four cases (``lsmpqs.pages``), in its
``--results`` folder (``_options.results_folder``).  The section's heading
names the case and its main settings, so a run replaces the section of its
own settings and keeps the others.
"""
from lsmpqs.pages import write_page

from _findings import findings_text
from _report import run_table

PAGE, TITLE = "kinematic_cases", "Kinematic cases"
ABOUT = """Fixed against movable grains on the four packings of [the kinematic cases](../kinematic_cases.md),
which says what each case shows and why.  Each section is written by the case script it names
(`cases/kinematic_*.py`) at the end of its run and headed by the case and its main settings; a run replaces only
its own section.  To regenerate a section, run the command on its first line (a `--smoke` run writes into its
`--out` folder instead, unless given `--results`).

The measures of the tables are defined in `cases/_runs.py`.  *entry C* and *perc. C*: the curvatures where Sw
has fallen 0.05 below the first step's and where the gas first spans inlet to outlet; *max dSw* and *at C*:
the largest single-step fall of Sw and the curvature it ends at; *final Sw*: at the schedule's last curvature;
*area@perc*, *gas vol*, *tips* and *junct*: the gas/water interface area, the volume of the inlet-connected gas
and its skeleton's tips and junctions at percolation (at the last step if the gas never spans), *area/vol*
and *tips/vol* the same per unit gas volume; *unconv*: steps stopped by the cap on time steps; *wall s*: the
run's wall time in seconds.  Lengths are in unit radii (the grains' radius; in the 2D section, the radius of
the spheres it cuts), so curvatures are in 1/radius; in 2D an area is a length and a volume an area."""


def schedule_text(schedule):
    """The curvature schedule in words: its first C, step and last C."""
    return f"C from {schedule[0]:g} by {schedule[1] - schedule[0]:.3g} to {schedule[-1]:g} (1/radius)"


def case_text(settings, schedule, max_time_steps, runs, findings):
    """One drained packing as markdown: its settings, the table of its runs, its findings.

    Parameters
    ----------
    settings : str
        The line the case prints of its packing, grid and kinematic rule.
    schedule : array
        The curvatures of the runs.
    max_time_steps : int
        The cap on time steps per curvature step.
    runs : list of _runs.Run
    findings : list of _findings.Finding

    Returns
    -------
    str
    """
    return (f"{settings}; {schedule_text(schedule)}, at most {max_time_steps} time steps a curvature step.\n\n"
            f"{run_table(runs)}\n\n{findings_text(findings)}")


def write_case_section(folder, heading, text):
    """Write ``text`` as the section ``heading`` of ``folder/kinematic_cases.md``.

    Parameters
    ----------
    folder : str
        The case's results folder (``_options.results_folder``).
    heading : str
        The case and its main settings: a run of the same settings
        replaces the section, a run of others writes its own.
    text : str
        The section's markdown: ``case_text`` and what the case adds, under
        headings of level 3 if it has several parts.

    Returns
    -------
    str
        The page's path.
    """
    path = write_page(folder, PAGE, TITLE, ABOUT, {heading: text})
    print(f"section '{heading}' written to {path}")
    return path


def section_heading(case, settings, vacated_space):
    """The heading of a case's section: the case, its main ``settings`` (strings), the vacated space if not the
    default's."""
    return ", ".join([case] + list(settings) + ([] if vacated_space == "touching" else [f"{vacated_space} vacated"]))


def seeds_setting(seeds):
    """'seed 7' or 'seeds 4, 6, 7', for a section's heading."""
    return f"seed{'s' if len(seeds) > 1 else ''} {', '.join(map(str, seeds))}"


def samples_text(seeds, texts, ensemble):
    """The section of one or several samples: one sample's ``case_text``, or each under its seed, then ``ensemble``.

    Parameters
    ----------
    seeds : sequence of int
    texts : sequence of str
        ``case_text`` of each seed's sample.
    ensemble : str or None
        The ensemble's markdown (``_ensemble.report_ensemble``), for several seeds.

    Returns
    -------
    str
    """
    if len(seeds) == 1:
        return texts[0]
    parts = [f"### seed {seed}\n\n{text}" for seed, text in zip(seeds, texts)]
    return "\n\n".join(parts + [f"### ensemble of {seeds_setting(seeds)}\n\n{ensemble}"])
