"""The kinematic cases' section of the results page (``cases/_page.py``): written where the case is told, from the
tables and findings the case prints."""
import argparse
import os
import sys
from types import SimpleNamespace

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "cases"))
from _ensemble import ensemble_text  # noqa: E402
from _findings import Finding, print_findings  # noqa: E402
from _options import add_results_argument, results_folder  # noqa: E402
from _page import PAGE, case_text, samples_text, section_heading, write_case_section  # noqa: E402
from _report import print_table  # noqa: E402
from lsmpqs.pages import RESULTS, read_sections  # noqa: E402


def fake_run(label, entry, percolation):
    """What the run table and the ensemble read of a ``_runs.Run``."""
    return SimpleNamespace(
        label=label, k0=None, entry=entry, percolation=percolation, largest_drop=0.5, largest_drop_at=5.2,
        final_saturation=0.25, area_at_percolation=None if percolation is None else 1.5, gas_volume=12.0,
        specific_area_at_percolation=None if percolation is None else 0.125, branches=3, branch_density=0.25,
        junctions=1, converged=np.array([True, False, True]), wall_seconds=42.0)


RUNS = [fake_run("fixed grains", 5.0, 6.0), fake_run("movable, k0 = 0.1", 4.0, None)]
FINDINGS = [Finding("movable grains start earlier", True, "entry C 4 vs 5"),
            Finding("movable grains end wetter", False, "final Sw 0.25 vs 0.25")]


def test_a_case_writes_the_tables_it_prints_into_its_results_folder(tmp_path, capsys):
    heading = section_heading("triangular lattice", ["half-gap 0.2 R", "10 voxels per radius"], "touching")
    assert heading == "triangular lattice, half-gap 0.2 R, 10 voxels per radius"
    text = case_text("18 disks", [1.0, 1.5, 2.0], 100, RUNS, FINDINGS)
    path = write_case_section(str(tmp_path), heading, text)
    assert path == os.path.join(str(tmp_path), f"{PAGE}.md")
    section = read_sections(path)[heading]
    assert "\n\n18 disks; C from 1 by 0.5 to 2 (1/radius), at most 100 time steps a curvature step.\n" in section
    assert "| movable, k0 = 0.1 | 4.00 | - | 0.500 | 5.20 | 0.250 | - | 12.0 | - | 3 | 0.250 | 1 | 1 | 42 |" in section
    assert "- **REPRODUCED**: movable grains start earlier\n  - entry C 4 vs 5" in section
    assert "- **NOT REPRODUCED**: movable grains end wetter" in section and section.endswith("1 of 2 reproduced.")
    # the markdown rows hold the printed rows' cells, and the printed tally is the written one
    capsys.readouterr()
    print_table(RUNS, "title")
    print_findings(FINDINGS)
    printed = capsys.readouterr().out.splitlines()
    assert printed[4].split() == "movable, k0 = 0.1 4.00 - 0.500 5.20 0.250 - 12.0 - 3 0.250 1 1 42".split()
    assert printed[-1] == "1 of 2 reproduced"


def test_another_case_keeps_the_section_of_the_first(tmp_path):
    write_case_section(str(tmp_path), "first case", "first text")
    ensemble = ensemble_text([RUNS, RUNS], [FINDINGS, FINDINGS], ["seed 4", "seed 6"])
    path = write_case_section(str(tmp_path), "second case, water vacated",
                              samples_text([4, 6], ["seed 4 text", "seed 6 text"], ensemble))
    sections = read_sections(path)
    assert list(sections) == ["first case", "second case, water vacated"]
    assert sections["first case"].endswith("\n\nfirst text")
    second = sections["second case, water vacated"]
    assert "### seed 4\n\nseed 4 text\n\n### seed 6\n\nseed 6 text\n\n### ensemble of seeds 4, 6\n" in second
    assert "| movable, k0 = 0.1 | 4.000 +- 0.000 | - |" in second
    assert "- **NOT REPRODUCED in 0 of 2**: movable grains end wetter\n  - holds for: none" in second


def test_a_smoke_run_writes_into_its_out_folder_and_a_full_run_into_docs_results():
    parser = argparse.ArgumentParser()
    parser.add_argument("--out")
    parser.add_argument("--smoke", action="store_true")
    add_results_argument(parser)
    assert results_folder(parser.parse_args(["--out", "runs/x", "--smoke"])) == "runs/x"
    assert results_folder(parser.parse_args(["--out", "runs/x"])) == RESULTS
    assert results_folder(parser.parse_args(["--out", "runs/x", "--smoke", "--results", "elsewhere"])) == "elsewhere"
    assert RESULTS == os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "docs", "results")
