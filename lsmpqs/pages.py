"""Markdown result pages that scripts write section by section, each section saying how it was made.

A benchmark or a case prints its tables as it runs and writes them as
markdown into a page of ``docs/results/``, so that the doc pages link to
the numbers the code gives instead of copying them.  A table is a list of
``Column``s, from which both its printed form (fixed-width columns) and its
markdown form are made.  A page is a title, a short text and sections; each
section starts with how its numbers were made (the command, the date, the
core count and load, the numpy and numba versions), so a run that makes
only some sections replaces those and keeps the others.

The paths are of this source checkout: the repository is the folder that
holds the ``lsmpqs`` package, its scripts are named relative to it.
"""
from dataclasses import dataclass
import datetime
import os
import shlex
import sys
from typing import Callable

import numba
import numpy as np

REPOSITORY = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RESULTS = os.path.join(REPOSITORY, "docs", "results")           # where the scripts write their pages by default
THREAD_VARIABLES = ("OMP_NUM_THREADS", "NUMBA_NUM_THREADS")   # part of the command when set


@dataclass(frozen=True)
class Column:
    """One column of a result table: its title, its width when printed, and the text of a row in it."""

    title: str
    width: int
    cell: Callable[[object], str]
    align: str = ">"


def printed_header(columns):
    """The title line of a table printed in fixed-width columns.

    Parameters
    ----------
    columns : sequence of Column

    Returns
    -------
    str
    """
    return " ".join(f"{c.title:{c.align}{c.width}}" for c in columns)


def printed_row(columns, row):
    """One row of a table printed in fixed-width columns.

    Parameters
    ----------
    columns : sequence of Column
    row : object
        What each column's ``cell`` makes its text from.

    Returns
    -------
    str
    """
    return " ".join(f"{c.cell(row):{c.align}{c.width}}" for c in columns)


def markdown_table(columns, rows):
    """The same table as markdown, one line per row.

    Parameters
    ----------
    columns : sequence of Column
    rows : iterable
        What the columns' ``cell`` make their text from, one per line.

    Returns
    -------
    str
        The table's lines; cells stripped of their padding, ``|`` escaped.
    """
    def line(cells):
        return "| " + " | ".join(cell.strip().replace("|", "\\|") for cell in cells) + " |"

    lines = [line(c.title for c in columns), "|" + "---|" * len(columns)]
    lines += [line(c.cell(row) for c in columns) for row in rows]
    return "\n".join(lines)


def provenance():
    """How this process was started and where.

    Returns
    -------
    str
        The command (with the thread variables that are set, the script
        relative to the repository), the date, the cores and their load,
        numpy's and numba's versions.
    """
    settings = [f"{name}={os.environ[name]}" for name in THREAD_VARIABLES if name in os.environ]
    script = os.path.relpath(os.path.abspath(sys.argv[0]), REPOSITORY)
    command = " ".join(settings + ["python3", shlex.join([script] + sys.argv[1:])])
    return (f"`{command}`, {datetime.date.today().isoformat()}, {os.cpu_count()} cores "
            f"(load average {os.getloadavg()[0]:.1f} when written), numpy {np.__version__}, numba {numba.__version__}")


def read_sections(path):
    """The sections of a page written by ``write_page``.

    Parameters
    ----------
    path : str

    Returns
    -------
    dict
        {heading: text}, in the page's order; empty if there is no page yet.
    """
    if not os.path.exists(path):
        return {}
    with open(path) as handle:
        parts = ("\n" + handle.read()).split("\n## ")[1:]
    return dict((heading, text.strip()) for heading, text in (part.split("\n", 1) for part in parts))


def write_page(folder, name, title, about, sections, order=()):
    """Write ``folder/name.md``: ``title``, ``about``, then ``sections`` and the page's other sections.

    Parameters
    ----------
    folder, name : str
        Where the page goes; its figures and CSV files are named relative to it.
    title, about : str
        The page's title and the text under it (what the page holds, where its
        columns are explained), written anew each time.
    sections : dict
        {heading: markdown} of what this run measured.  Each replaces the
        section of that heading, under a line saying how it was made; the
        sections of the page this run did not make are kept as they were.
        A section's markdown may have headings of level 3 and below.
    order : sequence of str
        The headings in the order the page shows them; others follow.

    Returns
    -------
    str
        The page's path.
    """
    path = os.path.join(folder, f"{name}.md")
    merged = read_sections(path)
    merged.update({heading: f"{provenance()}\n\n{text.strip()}" for heading, text in sections.items()})
    headings = [h for h in order if h in merged] + [h for h in merged if h not in order]
    os.makedirs(folder, exist_ok=True)
    with open(path, "w") as handle:
        handle.write(f"# {title}\n\n{about.strip()}\n")
        handle.writelines(f"\n## {heading}\n\n{merged[heading]}\n" for heading in headings)
    return path
