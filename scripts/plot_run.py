#!/usr/bin/python3
"""Plots one result folder of `counterpoise run` as PNG files inside it.

Usage: plot_run.py RUN_DIR [--spec JSON] [--dpi N]

`counterpoise plot RUN_DIR` validates the folder and calls this script with --spec, a JSON object
read from the folder's config.resolved.yaml and manifest.json:
  {"title": str, "subtitle": str, "duration": float, "estimator": str, "controller": str,
   "events": [{"time": s, "duration": s, "action": "load"|"unload", "mass": kg, "name": str}]}
Every key is optional.

A run of a humanoid carrying a load (trace columns true_com_*, zmp_*, true_pelvis_* and a load
direction, from metrics.json or from the basket's position at t = 0) gives the paper's Figs. 4-6:
  plot_com_zmp.png   true CoM and measured ZMP along the load direction, reference subtracted, and
                     the model CoM (the controller's trace column ctrl_com_*: what the robot
                     computes, all a real robot's plot can show) when the run has one
  plot_pelvis.png    the pelvis along the load direction, reference subtracted
  plot_mass.png      estimated against true payload mass (when the trace has them)
  plot_overview.png  the three stacked on one time axis
The reference is each quantity's mean over 1.0-2.5 s (the first sample when the run is shorter),
as in metrics.json. Any other run gets plot_overview.png: zmp_x and true_com_x (and the y
components unless they are all zero, and the payload mass when there is one) over time.
A walking run (walking.csv and footsteps.csv, written when the controller reports a footstep plan)
also gets plot_walking.png: a top view of the footsteps, planned and landed, with the ZMP and CoM
paths, and the ZMP's margin to the support polygon's edge over time.

Each PNG is written to a temporary name and renamed. The written paths are printed, one a line.
Exit codes: 0, 2 when the folder's files cannot be plotted (bad input), 1 for any other failure.
"""

import argparse
import csv
import json
import math
import os
import sys
import textwrap

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError as error:
    sys.exit(f"plot_run.py: matplotlib is not available to {sys.executable} ({error}); "
             "install it with scripts/install-deps (Debian package python3-matplotlib)")

REFERENCE_WINDOW = (1.0, 2.5)
LOAD_COLOUR = "tab:green"
UNLOAD_COLOUR = "tab:orange"
MIN_HALF_SPAN_MM = 5.0


class PlotError(Exception):
    pass


def read_trace(path, wanted):
    """The columns of `wanted` that the trace has, as lists of floats, keyed by name."""
    with open(path, newline="") as f:
        reader = csv.reader(f)
        try:
            header = next(reader)
        except StopIteration:
            raise PlotError(f"{path}: empty file, expected a header line")
        index = {name: i for i, name in enumerate(header)}
        if "t" not in index:
            raise PlotError(f"{path}: no column 't' in the header")
        keep = [(name, index[name]) for name in wanted if name in index]
        columns = {name: [] for name, _ in keep}
        for line_number, row in enumerate(reader, start=2):
            if not row:
                continue
            if len(row) != len(header):
                raise PlotError(f"{path}:{line_number}: expected {len(header)} values, found {len(row)}")
            try:
                for name, i in keep:
                    columns[name].append(float(row[i]))
            except ValueError as error:
                raise PlotError(f"{path}:{line_number}: {error}")
    if not columns["t"]:
        raise PlotError(f"{path}: no rows")
    return columns


def read_json(path):
    if not os.path.exists(path):
        return {}
    with open(path) as f:
        try:
            return json.load(f)
        except json.JSONDecodeError as error:
            raise PlotError(f"{path}: not valid JSON: {error}")


def reference_mean(t, values, duration):
    start, end = REFERENCE_WINDOW
    if duration < end:
        return values[0]
    window = [v for ti, v in zip(t, values) if start <= ti <= end]
    return sum(window) / len(window) if window else values[0]


def load_direction(metrics, trace):
    direction = metrics.get("load_direction")
    if isinstance(direction, list) and len(direction) == 2:
        return float(direction[0]), float(direction[1])
    needed = ("true_basket_x", "true_basket_y", "true_com_x", "true_com_y")
    if all(c in trace for c in needed):
        dx = trace["true_basket_x"][0] - trace["true_com_x"][0]
        dy = trace["true_basket_y"][0] - trace["true_com_y"][0]
        norm = math.hypot(dx, dy)
        if norm > 1e-9:
            return dx / norm, dy / norm
    return None


def along(trace, prefix, u, duration):
    """Displacement of (prefix_x, prefix_y) along u from its reference, in millimetres."""
    t = trace["t"]
    xs, ys = trace[prefix + "_x"], trace[prefix + "_y"]
    rx, ry = reference_mean(t, xs, duration), reference_mean(t, ys, duration)
    return [1000.0 * ((x - rx) * u[0] + (y - ry) * u[1]) for x, y in zip(xs, ys)]


def mark_events(ax, events, label_masses):
    if label_masses and events:
        low, high = ax.get_ylim()
        ax.set_ylim(low, high + 0.12 * (high - low))
    for e in events:
        start, length = float(e.get("time", 0.0)), float(e.get("duration", 0.0))
        colour = LOAD_COLOUR if e.get("action") == "load" else UNLOAD_COLOUR
        if length > 0:
            ax.axvspan(start, start + length, color=colour, alpha=0.18, lw=0)
        else:
            ax.axvline(start, color=colour, alpha=0.6, lw=1)
    if label_masses:
        for e in events:
            sign = "+" if e.get("action") == "load" else "\u2212"
            ax.annotate(f"{sign}{float(e.get('mass', 0.0)):g} kg",
                        xy=(float(e.get("time", 0.0)) + 0.5 * float(e.get("duration", 0.0)), 1.0),
                        xycoords=("data", "axes fraction"), xytext=(0, -2), textcoords="offset points",
                        ha="center", va="top", fontsize=7,
                        color=LOAD_COLOUR if e.get("action") == "load" else UNLOAD_COLOUR)


def mark_outcome(ax, metrics):
    outcome = metrics.get("outcome")
    if outcome and outcome != "completed" and "outcome_time_s" in metrics:
        ax.axvline(float(metrics["outcome_time_s"]), color="tab:red", ls="--", lw=1, label=outcome)


def title_text(spec, run_dir):
    title = spec.get("title") or os.path.basename(os.path.normpath(run_dir))
    subtitle = " ".join(str(spec.get("subtitle", "")).split())
    if subtitle:
        title += "\n" + "\n".join(textwrap.wrap(subtitle, 120, max_lines=2, placeholder=" \u2026"))
    return title


def at_least(ax, half_span_mm):
    """Widens the y range to at least +-half_span_mm around zero, so that noise does not fill it."""
    low, high = ax.get_ylim()
    ax.set_ylim(min(low, -half_span_mm), max(high, half_span_mm))


def draw_com_zmp(ax, trace, u, duration):
    t = trace["t"]
    ax.plot(t, along(trace, "zmp", u, duration), color="tab:blue", lw=0.8, label="measured ZMP")
    ax.plot(t, along(trace, "true_com", u, duration), color="black", lw=1.4, label="true CoM")
    if "ctrl_com_x" in trace and "ctrl_com_y" in trace:
        # What the robot computes (the paper's figures can show nothing else): without
        # augmentation it misses the load, with augmentation it holds the estimated one.
        ax.plot(t, along(trace, "ctrl_com", u, duration), color="tab:red", lw=1.0, ls="--",
                label="model CoM (robot's)")
    ax.axhline(0.0, color="grey", lw=0.6)
    at_least(ax, MIN_HALF_SPAN_MM)
    ax.set_ylabel("toward the load [mm]")
    ax.set_title("CoM (true and model) and ZMP along the load direction (reference subtracted)", fontsize=9,
                 loc="left")


def draw_pelvis(ax, trace, u, duration):
    ax.plot(trace["t"], along(trace, "true_pelvis", u, duration), color="tab:purple", lw=1.2,
            label="pelvis")
    ax.axhline(0.0, color="grey", lw=0.6)
    at_least(ax, MIN_HALF_SPAN_MM)
    ax.set_ylabel("toward the load [mm]")
    ax.set_title("Pelvis along the load direction (reference subtracted)", fontsize=9, loc="left")


def draw_mass(ax, trace, spec):
    t = trace["t"]
    if "true_payload_mass" in trace:
        ax.plot(t, trace["true_payload_mass"], color="black", lw=1.4, label="true payload")
    if "est_mass" in trace:
        estimator = spec.get("estimator")
        label = f"estimated ({estimator})" if estimator else "estimated"
        ax.plot(t, trace["est_mass"], color="tab:red", lw=0.9, label=label)
    ax.set_ylabel("payload mass [kg]")
    ax.set_title("Payload mass: estimated and true", fontsize=9, loc="left")


def finish(ax, events, metrics, label_masses=False):
    mark_events(ax, events, label_masses)
    mark_outcome(ax, metrics)
    ax.grid(True, lw=0.4, alpha=0.5)
    ax.legend(loc="best", fontsize=8, framealpha=0.8)


def save(fig, run_dir, name, dpi, written):
    final = os.path.join(run_dir, name)
    temporary = os.path.join(run_dir, "." + name + ".tmp")
    try:
        fig.savefig(temporary, format="png", dpi=dpi)
        os.replace(temporary, final)
    finally:
        plt.close(fig)
        if os.path.exists(temporary):
            os.remove(temporary)
    written.append(final)


def plot_load_run(run_dir, trace, metrics, spec, u, dpi):
    events = spec.get("events", [])
    duration = float(spec.get("duration", trace["t"][-1]))
    has_mass = "true_payload_mass" in trace or "est_mass" in trace
    title = title_text(spec, run_dir)
    written = []

    panels = [lambda ax: draw_com_zmp(ax, trace, u, duration),
              lambda ax: draw_pelvis(ax, trace, u, duration)]
    names = ["plot_com_zmp.png", "plot_pelvis.png"]
    if has_mass:
        panels.append(lambda ax: draw_mass(ax, trace, spec))
        names.append("plot_mass.png")

    for draw, name in zip(panels, names):
        fig, ax = plt.subplots(figsize=(8, 3.6), layout="constrained")
        draw(ax)
        finish(ax, events, metrics, label_masses=True)
        ax.set_xlabel("time [s]")
        fig.suptitle(title, fontsize=9)
        save(fig, run_dir, name, dpi, written)

    fig, axes = plt.subplots(len(panels), 1, figsize=(8, 2.5 * len(panels) + 0.9), sharex=True,
                             layout="constrained")
    for i, (draw, ax) in enumerate(zip(panels, axes)):
        draw(ax)
        finish(ax, events, metrics, label_masses=(i == 0))
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(title, fontsize=9)
    save(fig, run_dir, "plot_overview.png", dpi, written)
    return written


def plot_generic_run(run_dir, trace, metrics, spec, dpi):
    events = spec.get("events", [])
    t = trace["t"]
    # An axis whose columns are all zero (a planar model's y) is left out.
    axes_present = [a for a in ("x", "y")
                    if any(c in trace and max(abs(v) for v in trace[c]) > 1e-9
                           for c in (f"zmp_{a}", f"true_com_{a}"))]
    has_mass = "true_payload_mass" in trace or any(v != 0.0 for v in trace.get("est_mass", [0.0]))
    count = len(axes_present) + (1 if has_mass else 0)
    if count == 0:
        raise PlotError(f"{os.path.join(run_dir, 'trace.csv')}: none of the columns zmp_x, "
                        "true_com_x, zmp_y, true_com_y, est_mass, true_payload_mass to plot")
    fig, axes = plt.subplots(count, 1, figsize=(8, 2.6 * count + 0.9), sharex=True,
                             layout="constrained", squeeze=False)
    axes = [row[0] for row in axes]
    for ax, a in zip(axes, axes_present):
        if f"zmp_{a}" in trace:
            ax.plot(t, [1000.0 * v for v in trace[f"zmp_{a}"]], color="tab:blue", lw=0.8,
                    label=f"measured ZMP {a}")
        if f"true_com_{a}" in trace:
            ax.plot(t, [1000.0 * v for v in trace[f"true_com_{a}"]], color="black", lw=1.4,
                    label=f"true CoM {a}")
        ax.set_ylabel(f"{a} [mm]")
    if has_mass:
        draw_mass(axes[-1], trace, spec)
    for i, ax in enumerate(axes):
        finish(ax, events, metrics, label_masses=(i == 0))
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(title_text(spec, run_dir), fontsize=9)
    written = []
    save(fig, run_dir, "plot_overview.png", dpi, written)
    return written


def read_footsteps(path):
    """footsteps.csv of a walking run as a list of dicts of floats."""
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        steps = []
        for line_number, row in enumerate(reader, start=2):
            try:
                steps.append({k: float(v) for k, v in row.items()})
            except (TypeError, ValueError) as error:
                raise PlotError(f"{path}:{line_number}: {error}")
    return steps


def plot_walking(run_dir, metrics, spec, dpi, written):
    """plot_walking.png: the top view of the footsteps (planned and landed) with the ZMP and CoM
    paths, and the ZMP's support margin over time."""
    walk = read_trace(os.path.join(run_dir, "walking.csv"),
                      ["t", "zmp_x", "zmp_y", "zmp_margin", "com_x", "com_y", "com_ref_x", "com_ref_y"])
    steps = read_footsteps(os.path.join(run_dir, "footsteps.csv"))
    fig, (top, margin) = plt.subplots(2, 1, figsize=(8, 8), layout="constrained",
                                      gridspec_kw={"height_ratios": [3, 1.2]})
    top.plot(walk["zmp_x"], walk["zmp_y"], color="tab:blue", lw=0.7, label="measured ZMP (20 ms mean)")
    top.plot(walk["com_x"], walk["com_y"], color="black", lw=1.4, label="true CoM")
    if any(not math.isnan(v) for v in walk["com_ref_x"]):
        top.plot(walk["com_ref_x"], walk["com_ref_y"], color="tab:purple", lw=1.0, ls="--",
                 label="CoM reference (pattern)")
    colours = {0: "tab:red", 1: "tab:green"}
    for i, step in enumerate(steps):
        colour = colours.get(int(step["foot"]), "tab:gray")
        top.plot(step["planned_x"], step["planned_y"], marker="s", ms=9, mfc="none", mec=colour, ls="none",
                 label="planned footstep" if i == 0 else None)
        if step["completed"] == 1 and not math.isnan(step["landed_x"]):
            top.plot(step["landed_x"], step["landed_y"], marker="x", ms=7, color=colour, ls="none",
                     label="landed sole centre" if i == 0 else None)
        top.annotate(str(int(step["step"])), (step["planned_x"], step["planned_y"]), textcoords="offset points",
                     xytext=(6, 6), fontsize=7, color=colour)
    top.set_aspect("equal", adjustable="datalim")
    top.set_xlabel("x [m]")
    top.set_ylabel("y [m]")
    top.grid(alpha=0.3)
    top.legend(fontsize=7, loc="best")
    t = walk["t"]
    margin.plot(t, [1000.0 * v for v in walk["zmp_margin"]], color="tab:blue", lw=0.8)
    margin.axhline(0.0, color="black", lw=0.8)
    margin.axhline(10.0, color="tab:gray", lw=0.8, ls=":")
    for step in steps:
        margin.axvline(step["loaded_t"], color=colours.get(int(step["foot"]), "tab:gray"), lw=0.5, alpha=0.5)
    if "zmp_margin_min_m" in metrics:
        margin.set_title(f"ZMP margin to the support polygon's edge: smallest {1000.0 * metrics['zmp_margin_min_m']:.1f} mm "
                         f"(from 1 s; dotted: 10 mm; vertical: each footstep loaded)", fontsize=8)
    margin.set_xlabel("time [s]")
    margin.set_ylabel("margin [mm]")
    margin.grid(alpha=0.3)
    fig.suptitle(title_text(spec, run_dir), fontsize=9)
    save(fig, run_dir, "plot_walking.png", dpi, written)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run_dir")
    parser.add_argument("--spec", default="{}", help="JSON object: title, subtitle, events, ...")
    parser.add_argument("--dpi", type=float, default=100.0)
    args = parser.parse_args()
    try:
        spec = json.loads(args.spec)
    except json.JSONDecodeError as error:
        sys.exit(f"plot_run.py: --spec: not valid JSON: {error}")

    wanted = ["t", "zmp_x", "zmp_y", "true_com_x", "true_com_y", "ctrl_com_x", "ctrl_com_y", "true_pelvis_x",
              "true_pelvis_y", "true_basket_x", "true_basket_y", "est_mass", "true_payload_mass"]
    try:
        trace = read_trace(os.path.join(args.run_dir, "trace.csv"), wanted)
        metrics = read_json(os.path.join(args.run_dir, "metrics.json"))
        u = load_direction(metrics, trace)
        load_run = u is not None and all(
            c in trace for c in ("zmp_x", "zmp_y", "true_com_x", "true_com_y", "true_pelvis_x", "true_pelvis_y"))
        if load_run:
            written = plot_load_run(args.run_dir, trace, metrics, spec, u, args.dpi)
        else:
            written = plot_generic_run(args.run_dir, trace, metrics, spec, args.dpi)
        if all(os.path.exists(os.path.join(args.run_dir, f)) for f in ("walking.csv", "footsteps.csv")):
            plot_walking(args.run_dir, metrics, spec, args.dpi, written)
    except PlotError as error:
        # Exit code 2: the folder's files are bad input, which `counterpoise plot` reports as such.
        print(f"plot_run.py: {error}", file=sys.stderr)
        sys.exit(2)
    except OSError as error:
        sys.exit(f"plot_run.py: {error}")
    for path in written:
        print(path)


if __name__ == "__main__":
    main()
