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


def report_ensemble(runs_by_sample, findings_by_sample, seeds, out, title):
    """For several seeds: the ensemble's table, its findings and ``out/ensemble.png``; the number not reproduced."""
    print_ensemble_table(runs_by_sample, title)
    missing = print_ensemble_findings(findings_by_sample, [f"seed {s}" for s in seeds])
    path = os.path.join(out, "ensemble.png")
    plot_ensemble(runs_by_sample, seeds, path, f"{title}, seeds {', '.join(map(str, seeds))}")
    print(f"ensemble figure: {path}")
    return missing


SAMPLE_MEASURES = (("entry C", "entry"), ("percolation C", "percolation"), ("largest Sw drop", "largest_drop"),
                   ("final Sw", "final_saturation"), ("area/vol at perc.", "specific_area_at_percolation"),
                   ("tips/vol at perc.", "branch_density"))


def _measure(run, attribute):
    value = getattr(run, attribute)
    return np.nan if value is None else float(value)


def print_ensemble_table(runs_by_sample, title):
    """Mean and standard deviation over the samples of each measure, one line per run (same order in each sample).

    A run that never percolates has no percolation C or area per volume;
    the count of samples that have a value is given where it is short.
    """
    print(f"\n{title}: mean +- standard deviation over {len(runs_by_sample)} samples")
    print(f"{'run':<22} " + " ".join(f"{name:>17}" for name, _ in SAMPLE_MEASURES))
    for position, first in enumerate(runs_by_sample[0]):
        cells = []
        for _, attribute in SAMPLE_MEASURES:
            values = np.array([_measure(runs[position], attribute) for runs in runs_by_sample])
            values = values[np.isfinite(values)]
            cell = "-" if values.size == 0 else f"{values.mean():.3f} +- {values.std():.3f}"
            if 0 < values.size < len(runs_by_sample):
                cell += f" ({values.size})"
            cells.append(f"{cell:>17}")
        print(f"{first.label:<22} " + " ".join(cells))


def print_ensemble_findings(findings_by_sample, samples):
    """Each finding with the samples it holds in; reproduced if it holds in more than half. The number not reproduced.

    ``findings_by_sample`` holds one list of Findings per sample, the same
    findings in the same order; ``samples`` names the samples (e.g. seeds).
    """
    print(f"\nfindings of the report over {len(samples)} samples (reproduced if in more than half):")
    missing = 0
    for per_sample in zip(*findings_by_sample):
        holding = [str(sample) for sample, f in zip(samples, per_sample) if f.holds]
        reproduced = 2 * len(holding) > len(samples)
        missing += not reproduced
        print(f"  [{'REPRODUCED' if reproduced else 'NOT REPRODUCED'} in {len(holding)} of {len(samples)}] "
              f"{per_sample[0].text}\n      holds for: {', '.join(holding) or 'none'}")
    total = len(findings_by_sample[0])
    print(f"{total - missing} of {total} reproduced on the ensemble")
    return missing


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
