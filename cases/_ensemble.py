"""Several samples of one case: the measures as mean and spread, the findings by majority, one figure.

One sample's gas path decides some findings by a step or two (the
kinematic coupling amplifies small differences), so a case can drain
several samples (seeds) of its packing (``_options``): a finding is
reproduced on the ensemble if it holds in more than half of them, and the
measures are shown as mean and spread over the samples.
"""
import os

import numpy as np

from lsmpqs import plot
from lsmpqs.pages import Column, markdown_table, printed_header, printed_row

from _findings import verdict


def report_ensemble(runs_by_sample, findings_by_sample, seeds, out, title):
    """For several seeds: print the ensemble's table and findings, draw ``out/ensemble.png``; the two as markdown.

    Returns
    -------
    str
        ``ensemble_text``, for the case's section of the results page.
    """
    samples = [f"seed {s}" for s in seeds]
    print_ensemble_table(runs_by_sample, title)
    print_ensemble_findings(findings_by_sample, samples)
    path = os.path.join(out, "ensemble.png")
    plot_ensemble(runs_by_sample, seeds, path, f"{title}, seeds {', '.join(map(str, seeds))}")
    print(f"ensemble figure: {path}")
    return ensemble_text(runs_by_sample, findings_by_sample, samples)


SAMPLE_MEASURES = (("entry C", "entry"), ("percolation C", "percolation"), ("largest Sw drop", "largest_drop"),
                   ("final Sw", "final_saturation"), ("area/vol at perc.", "specific_area_at_percolation"),
                   ("tips/vol at perc.", "branch_density"))


def _measure(run, attribute):
    value = getattr(run, attribute)
    return np.nan if value is None else float(value)


def _spread(runs, attribute):
    """Mean +- standard deviation of ``attribute`` over one run's samples; how many have it, where some have not."""
    values = np.array([_measure(run, attribute) for run in runs])
    values = values[np.isfinite(values)]
    cell = "-" if values.size == 0 else f"{values.mean():.3f} +- {values.std():.3f}"
    return cell + (f" ({values.size})" if 0 < values.size < len(runs) else "")


ENSEMBLE_COLUMNS = [Column("run", 22, lambda runs: runs[0].label, "<")] + [   # a row: one run in every sample
    Column(name, 17, lambda runs, attribute=attribute: _spread(runs, attribute))
    for name, attribute in SAMPLE_MEASURES]


def print_ensemble_table(runs_by_sample, title):
    """Mean and standard deviation over the samples of each measure, one line per run (same order in each sample).

    A run that never percolates has no percolation C or area per volume;
    the count of samples that have a value is given where it is short.
    """
    print(f"\n{title}: mean +- standard deviation over {len(runs_by_sample)} samples")
    print(printed_header(ENSEMBLE_COLUMNS))
    for runs in zip(*runs_by_sample):
        print(printed_row(ENSEMBLE_COLUMNS, runs))


def ensemble_verdicts(findings_by_sample, samples):
    """Each finding over the samples: (its text, the samples it holds in, reproduced: in more than half of them).

    ``findings_by_sample`` holds one list of Findings per sample, the same
    findings in the same order; ``samples`` names the samples (e.g. seeds).
    """
    verdicts = []
    for per_sample in zip(*findings_by_sample):
        holding = [str(sample) for sample, f in zip(samples, per_sample) if f.holds]
        verdicts.append((per_sample[0].text, holding, 2 * len(holding) > len(samples)))
    return verdicts


def _ensemble_tally(verdicts):
    """How many of ``ensemble_verdicts`` are reproduced, as 'n of m reproduced on the ensemble'."""
    return f"{sum(reproduced for *_, reproduced in verdicts)} of {len(verdicts)} reproduced on the ensemble"


def print_ensemble_findings(findings_by_sample, samples):
    """Each finding with the samples it holds in (``ensemble_verdicts``); the number not reproduced."""
    print(f"\nfindings of the report over {len(samples)} samples (reproduced if in more than half):")
    verdicts = ensemble_verdicts(findings_by_sample, samples)
    for text, holding, reproduced in verdicts:
        print(f"  [{verdict(reproduced)} in {len(holding)} of {len(samples)}] {text}\n"
              f"      holds for: {', '.join(holding) or 'none'}")
    print(_ensemble_tally(verdicts))
    return sum(not reproduced for *_, reproduced in verdicts)


def ensemble_text(runs_by_sample, findings_by_sample, samples):
    """The ensemble's table and findings (``print_ensemble_table``, ``print_ensemble_findings``) as markdown."""
    verdicts = ensemble_verdicts(findings_by_sample, samples)
    bullets = [f"- **{verdict(reproduced)} in {len(holding)} of {len(samples)}**: {text}\n"
               f"  - holds for: {', '.join(holding) or 'none'}" for text, holding, reproduced in verdicts]
    return "\n".join([f"Mean +- standard deviation over {len(samples)} samples:", "",
                      markdown_table(ENSEMBLE_COLUMNS, zip(*runs_by_sample)), "",
                      "Findings of the report over the samples (reproduced if in more than half):", ""]
                     + bullets + ["", f"{_ensemble_tally(verdicts)}."])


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
