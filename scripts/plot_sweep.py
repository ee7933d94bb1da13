#!/usr/bin/python3
"""Summary figures and table of a sweep folder (`counterpoise plot --sweep DIR`, docs/sweeps.md).

Usage: plot_sweep.py [--dpi N] [--] SWEEP_DIR

Reads DIR/summary.csv. The x axis is the swept payload mass when there is one (a column ending in
'.mass'), else the first numeric swept column; one line per combination of the other swept columns
(seeds averaged, their range shaded). Writes DIR/sweep_<metric>.png for each plotted metric and
DIR/summary.md (per metric, a table of lines against x, in mm).

Each file is written to a temporary name and renamed. The written paths are printed, one a line.
Exit codes: 0, 2 when the summary cannot be plotted (bad input: no runs, no complete run with a
plotted metric, no numeric swept column), 1 for any other failure.

`counterpoise plot --sweep DIR` checks the folder and runs this with Debian's interpreter (it has
python3-matplotlib): /usr/bin/python3 -E plot_sweep.py --dpi 100 -- DIR
"""
import argparse
import csv
import math
import os
import sys

METRICS = [
    ("com_shift_toward_load_plateau_m", "true CoM shift toward the load at full load [mm]"),
    ("zmp_shift_toward_load_plateau_m", "ZMP shift toward the load at full load [mm]"),
    ("pelvis_shift_toward_load_plateau_m", "pelvis shift toward the load at full load [mm]"),
    ("com_deviation_steady_max_m", "largest steady-state CoM deviation [mm]"),
    ("zmp_deviation_max_m", "largest ZMP deviation (loads included) [mm]"),
]
FIXED = {"run_id", "status", "error"}


class PlotError(Exception):
    pass


def read_summary(path):
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        header = reader.fieldnames or []
        if not header or header[0] != "run_id" or "status" not in header:
            raise PlotError(f"{path}: expected a header 'run_id,<swept columns>,status,error,<metrics>', "
                            f"found '{','.join(header)[:60]}'")
        rows = list(reader)
    if not rows:
        raise PlotError(f"{path}: no runs; expected at least one row")
    swept = header[1:header.index("status")]
    return rows, swept


def save(fig, path, dpi):
    temporary = os.path.join(os.path.dirname(path), "." + os.path.basename(path) + ".tmp")
    try:
        fig.savefig(temporary, format="png", dpi=dpi)
        os.replace(temporary, path)
    finally:
        if os.path.exists(temporary):
            os.remove(temporary)


def write_text(path, text):
    temporary = os.path.join(os.path.dirname(path), "." + os.path.basename(path) + ".tmp")
    try:
        with open(temporary, "w") as f:
            f.write(text)
        os.replace(temporary, path)
    finally:
        if os.path.exists(temporary):
            os.remove(temporary)


def number(text):
    try:
        v = float(text)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def plot(folder, dpi):
    """Draws the figures and writes summary.md; returns the paths written."""
    summary = os.path.join(folder, "summary.csv")
    rows, swept = read_summary(summary)
    complete = [r for r in rows if r["status"] == "complete"]
    others = [c for c in swept if c != "seed"]
    x_col = next((c for c in others if c.endswith(".mass")), None)
    if x_col is None:
        x_col = next((c for c in others if all(number(r[c]) is not None for r in rows)), None)
    if x_col is None:
        raise PlotError(f"{summary}: expected a swept column of numbers to put on the x axis, found "
                        f"{'only ' + ', '.join(swept) if swept else 'no swept column'}")
    # Lines: the other swept columns that vary.
    line_cols = [c for c in others if c != x_col and len({r[c] for r in rows}) > 1]

    def line_of(r):
        return ", ".join(f"{r[c]}" for c in line_cols) or "all runs"

    groups = {}
    for r in complete:
        groups.setdefault(line_of(r), {}).setdefault(number(r[x_col]), []).append(r)
    metrics = [(m, label) for m, label in METRICS if any(number(r.get(m)) is not None for r in complete)]
    if not metrics:
        raise PlotError(f"{summary}: expected a complete run with one of the metrics "
                        f"{', '.join(m for m, _ in METRICS)}, found none ({len(complete)} of {len(rows)} runs "
                        "complete)")

    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as error:
        sys.exit(f"plot_sweep.py: matplotlib is not available to {sys.executable} ({error}); "
                 "install it with scripts/install-deps (Debian package python3-matplotlib)")

    written = []
    for metric, label in metrics:
        fig, ax = plt.subplots(figsize=(10, 5.5))
        colours = plt.cm.tab20.colors
        for i, name in enumerate(sorted(groups)):
            xs, mean, low, high = [], [], [], []
            for x in sorted(groups[name]):
                values = [1000.0 * number(r[metric]) for r in groups[name][x] if number(r.get(metric)) is not None]
                if not values:
                    continue
                xs.append(x)
                mean.append(sum(values) / len(values))
                low.append(min(values))
                high.append(max(values))
            if not xs:
                continue
            # Twenty colours, and a new line style every twenty lines.
            (drawn,) = ax.plot(xs, mean, marker="os^D"[i // 20 % 4], linestyle=["-", "--", ":", "-."][i // 20 % 4],
                               color=colours[i % 20], label=name)
            if any(h > l for h, l in zip(high, low)):
                ax.fill_between(xs, low, high, color=drawn.get_color(), alpha=0.15)
        ax.set_xlabel(x_col)
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        ax.axhline(0.0, color="black", linewidth=0.8)
        ax.legend(title=", ".join(line_cols) or None, fontsize=7, title_fontsize=8, loc="center left",
                  bbox_to_anchor=(1.01, 0.5))
        fig.tight_layout()
        path = os.path.join(folder, f"sweep_{metric}.png")
        try:
            save(fig, path, dpi)
        finally:
            plt.close(fig)
        written.append(path)

    # One table per metric: a row per line, a column per x value; seeds averaged, in mm.
    xs = sorted({x for g in groups.values() for x in g})
    lines = []
    for metric, label in metrics:
        lines.append(f"**{metric}**: {label}, by {x_col}\n")
        lines.append(f"| {', '.join(line_cols) or 'runs'} | " + " | ".join(f"{x:g}" for x in xs) + " |")
        lines.append("|---|" + "---:|" * len(xs))
        for name in sorted(groups):
            cells = []
            for x in xs:
                values = [1000.0 * number(r[metric]) for r in groups[name].get(x, []) if number(r.get(metric)) is not None]
                fell = any(r.get("outcome") not in ("completed", "") for r in groups[name].get(x, []))
                cell = f"{sum(values) / len(values):+.2f}" if values else "-"
                cells.append(cell + (" (fell)" if fell else ""))
            lines.append(f"| {name} | " + " | ".join(cells) + " |")
        lines.append("")
    failed = [r for r in rows if r["status"] != "complete"]
    fell = [r for r in complete if r.get("outcome") not in ("completed", None, "")]
    lines.append(f"{len(complete)} of {len(rows)} runs complete; {len(fell)} with an outcome other than "
                 f"'completed'; {len(failed)} not complete. Metrics in mm, mean over seeds.")
    text = "\n".join(lines) + "\n"
    path = os.path.join(folder, "summary.md")
    write_text(path, text)
    written.append(path)
    return written


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sweep_dir")
    parser.add_argument("--dpi", type=float, default=100.0)
    args = parser.parse_args()
    try:
        written = plot(args.sweep_dir, args.dpi)
    except PlotError as error:
        # Exit code 2: the summary is bad input, which `counterpoise plot --sweep` reports as such.
        print(f"plot_sweep.py: {error}", file=sys.stderr)
        sys.exit(2)
    except OSError as error:
        sys.exit(f"plot_sweep.py: {error}")
    for path in written:
        print(path)


if __name__ == "__main__":
    main()
