"""The report's findings: a behaviour, whether a case reproduced it, and what was measured; printed and as markdown.

The three findings every case checks are here; a case adds its own
(``_cracks.fracture_finding`` for the crystal's openings).
"""
from dataclasses import dataclass

import numpy as np

from _report import fmt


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


def verdict(holds):
    """REPRODUCED or NOT REPRODUCED."""
    return "REPRODUCED" if holds else "NOT REPRODUCED"


def tally(findings):
    """How many of ``findings`` hold, as 'n of m reproduced'."""
    return f"{sum(f.holds for f in findings)} of {len(findings)} reproduced"


def print_findings(findings):
    """Print each finding as REPRODUCED or NOT REPRODUCED with its numbers; the number not reproduced."""
    print("\nfindings of the report:")
    for f in findings:
        print(f"  [{verdict(f.holds)}] {f.text}\n      {f.measured}")
    print(tally(findings))
    return sum(not f.holds for f in findings)


def findings_text(findings):
    """The findings of ``print_findings`` as markdown: a bullet each (verdict, behaviour, its numbers), the tally."""
    bullets = [f"- **{verdict(f.holds)}**: {f.text}\n  - {f.measured}" for f in findings]
    return "\n".join(["Findings of the report:", ""] + bullets + ["", f"{tally(findings)}."])
