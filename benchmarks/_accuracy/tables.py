"""The results as tables: printed when the runs end, written as CSV and as sections of the results page."""
import csv

import numpy as np

from lsmpqs.pages import Column, markdown_table, printed_header, printed_row

CSV_COLUMNS = ["case", "knob", "value", "vpr", "scheme", "speed_tol", "step", "narrow_band", "nodes",
               "spacings_across_gap", "mirror_mismatch", "entry", "entry_low", "entry_high", "entry_err", "read_err",
               "mid_err", "mean_dSw", "max_dSw", "force_err", "force_err_analytic", "wall_s", "time_steps",
               "curvature_steps", "unconverged", "unconverged_at", "max_steps_per_vpr2", "peak_MB", "sw_curve"]


def log(text=""):
    print(text, flush=True)


def pct(x, signed=True):
    """A relative error in per cent, '-' where there is none."""
    if x is None or not np.isfinite(x):
        return "-"
    return f"{100 * x:+.2f}" if signed else f"{100 * x:.2f}"


def entry_text(row):
    """The refined entry curvature, or the side of the schedule it lies beyond."""
    low, high = row["entry_low"], row["entry_high"]
    if low is None:
        return f"<={high:.4f}"
    if high is None:
        return f">{low:.4f}"
    return f"{0.5 * (low + high):.4f}"


def _setting_columns(vpr_width):
    return [Column("knob", 20, lambda r: r["knob"], "<"), Column("value", 7, lambda r: r["value"], "<"),
            Column("vpr", vpr_width, lambda r: f"{r['vpr']:.3g}"), Column("nodes", 7, lambda r: f"{r['nodes']}")]


_ENTRY_COLUMNS = [Column("entry C", 9, entry_text), Column("entry err %", 11, lambda r: pct(r["entry_err"])),
                  Column("read err %", 10, lambda r: pct(r["read_err"])),
                  Column("mid err %", 9, lambda r: pct(r["mid_err"]))]
_COST_COLUMNS = [Column("wall s", 7, lambda r: f"{r['wall_s']:.1f}"),
                 Column("steps", 7, lambda r: f"{r['time_steps']}"),
                 Column("C-steps", 7, lambda r: f"{r['curvature_steps']}"),
                 Column("peak MB", 7, lambda r: f"{r['peak_MB']:.1f}"),
                 Column("unconv", 6, lambda r: f"{r['unconverged']}")]
CASE_COLUMNS = {
    "throat2d": _setting_columns(6) + _ENTRY_COLUMNS
    + [Column("F err %", 8, lambda r: pct(r.get("force_err"), False)),
       Column("F vs exact %", 12, lambda r: pct(r.get("force_err_analytic"), False))] + _COST_COLUMNS,
    "throat2d_angle": _setting_columns(6) + _ENTRY_COLUMNS + _COST_COLUMNS,
    "throat3d": _setting_columns(6) + _ENTRY_COLUMNS
    + [Column("mirror", 6, lambda r: f"{r['mirror_mismatch']:.2f}")] + _COST_COLUMNS,
    "pack3d": _setting_columns(4)
    + [Column("mean|dSw|", 9, lambda r: f"{r['mean_dSw']:.4f}"), Column("max|dSw|", 8, lambda r: f"{r['max_dSw']:.4f}"),
       Column("F err %", 8, lambda r: pct(r["force_err"], False))]
    + _COST_COLUMNS + [Column("Sw at C", 0, lambda r: r["sw_curve"], "<")]}
# heading on the results page, and the table's title
CASE_TITLES = {"throat2d": ("2D throat", "2D throat: entry against 1/h = 5; forces at C = 4.5 (rel. RMS)"),
               "throat2d_angle": ("2D throat at 30 degrees",
                                  "2D throat, contact angle 30 degrees: entry against the circular meniscus, C = 4.4475"),
               "throat3d": ("3D three-sphere throat", "3D three-sphere throat: entry against MS-P"),
               "pack3d": ("3D pack", "3D pack: C-Sw curve and per-grain forces against the reference (finest) row")}
SCALING_HEADING = "Scaling"
SCALING_COLUMNS = [Column("vpr", 4, lambda r: f"{r['vpr']}"), Column("nodes", 7, lambda r: f"{r['nodes']}"),
                   Column("band nodes", 10, lambda r: f"{r['band']:.0f}"),
                   Column("steps/C-step", 12, lambda r: f"{r['steps']:.0f}"),
                   Column("s/C-step", 9, lambda r: f"{r['wall']:.2f}"),
                   Column("us/step", 8, lambda r: f"{1e6 * r['wall'] / r['steps']:.1f}"),
                   Column("unconverged", 0, lambda r: f"{r['unconverged']}")]
_EXPONENT_COLUMNS = [Column("y ~ x^p", 0, lambda item: item[0]), Column("p", 0, lambda item: f"{item[1]:.2f}")]


def print_tables(rows, exponents):
    """Print each problem's table, then the scaling exponents."""
    for case, (_, title) in CASE_TITLES.items():
        sel = [r for r in rows if r["case"] == case]
        if sel:
            log(f"\n{title}")
            log(printed_header(CASE_COLUMNS[case]))
            for r in sel:
                log(printed_row(CASE_COLUMNS[case], r))
    if exponents:
        log("\nscaling exponents (y ~ x^p)")
        for name, p in exponents.items():
            log(f"  {name:<55} p = {p:.2f}")


def markdown_sections(rows, throat_exponents, scaling):
    """{heading: markdown} of the results page for the problems that ran, and for ``scaling`` unless None."""
    sections = {}
    for case, (heading, title) in CASE_TITLES.items():
        sel = [r for r in rows if r["case"] == case]
        if sel:
            sections[heading] = f"{title}\n\n{markdown_table(CASE_COLUMNS[case], sel)}"
    if throat_exponents:
        sections[CASE_TITLES["throat3d"][0]] += "\n\n" + markdown_table(_EXPONENT_COLUMNS, throat_exponents.items())
    if scaling is not None:
        sections[SCALING_HEADING] = (f"{scaling.title}; per curvature step, the means over its curvatures\n\n"
                                     f"{markdown_table(SCALING_COLUMNS, scaling.rows)}\n\n"
                                     f"{markdown_table(_EXPONENT_COLUMNS, scaling.exponents.items())}")
    return sections


def write_csv(rows, path):
    """Every row, one line each; floats to 6 significant digits."""
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, CSV_COLUMNS, extrasaction="ignore")
        writer.writeheader()
        for r in rows:
            writer.writerow({k: (f"{v:.6g}" if isinstance(v, float) else ("" if v is None else v))
                             for k, v in r.items() if k in CSV_COLUMNS})
