#!/usr/bin/python3
"""The paper's three conditions (Figs. 4-6) against Counterpoise's runs of them.

Usage: results_table.py [--results DIR] [--docs]

Reads DIR/<condition>/metrics.json (and manifest.json) of each condition, prints the table
condition | quantity | paper | Counterpoise | agrees, writes it with the figure paths to
DIR/summary.md and, with --docs, copies each condition's plot_overview.png to
docs/figures/<condition>.png and rewrites the parts of docs/results.md and README.md between their
two marker comments. A condition whose experiment file does not exist yet, or that has no complete
run, is listed as pending.

The quantities are the metrics (docs/metrics.md): the shifts toward the load at full load (the
last 2 s before the first unload, from the reference: the mean over 1.0-2.5 s), along the load
direction (the horizontal direction from the CoM to the basket at t = 0): com_, zmp_ and
pelvis_shift_toward_load_plateau_m; and the largest deviations of the true CoM and the measured
ZMP from their references, in steady state (com_, zmp_deviation_steady_max_m) and at any time
from 1 s on, the loads included (com_, zmp_deviation_max_m). The "paper" column quotes section IV
of the paper and nothing else.
"""

import argparse
import json
import os
import shutil
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BEGIN_MARKER = "<!-- results:begin"
END_MARKER = "<!-- results:end -->"

# (key, label, metric, signed): shifts are signed (positive toward the load), deviations are
# distances.
QUANTITIES = [
    ("com", "CoM shift at full load", "com_shift_toward_load_plateau_m", True),
    ("zmp", "ZMP shift at full load", "zmp_shift_toward_load_plateau_m", True),
    ("pelvis", "pelvis shift at full load", "pelvis_shift_toward_load_plateau_m", True),
    ("com_steady", "CoM deviation, steady", "com_deviation_steady_max_m", False),
    ("zmp_steady", "ZMP deviation, steady", "zmp_deviation_steady_max_m", False),
    ("com_peak", "CoM deviation, peak", "com_deviation_max_m", False),
    ("zmp_peak", "ZMP deviation, peak", "zmp_deviation_max_m", False),
]

NOT_STATED = "not stated"
# What the paper says (section IV), quoted, and the loose test of agreement applied here, in
# millimetres. A test gets (value_mm, results) and returns True/False, or None when the paper
# states nothing.
FIG4_SHIFT = "\u201cabout 1.5cm deviation\u201d (3.5 kg)"
FIG5_SHIFT = "\u201cthe CoM-ZMP moves toward the loaded objects\u201d"
FIG6_WITHIN = "\u201cwithin about 5mm\u201d"
CONDITIONS = [
    {
        "name": "fig4_no_control",
        "label": "no control (Fig. 4)",
        "figure": "Fig. 4",
        "about": "Every joint holds its posture; nothing reacts to the load.",
        # The 1.5 cm is the deviation at full load, which is also the largest one.
        "paper": {"com": FIG4_SHIFT, "zmp": FIG4_SHIFT,
                  "pelvis": "\u201cthe pelvis position of the humanoid is not changed\u201d",
                  "com_peak": FIG4_SHIFT, "zmp_peak": FIG4_SHIFT},
        "criterion": {"com": "+10 to +20 mm", "zmp": "+10 to +20 mm", "pelvis": "within \u00b13 mm",
                      "com_peak": "10 to 20 mm", "zmp_peak": "10 to 20 mm"},
        "test": {
            "com": lambda v, r: 10.0 <= v <= 20.0,
            "zmp": lambda v, r: 10.0 <= v <= 20.0,
            "pelvis": lambda v, r: abs(v) <= 3.0,
            "com_peak": lambda v, r: 10.0 <= v <= 20.0,
            "zmp_peak": lambda v, r: 10.0 <= v <= 20.0,
        },
    },
    {
        "name": "fig5_control_no_augmentation",
        "label": "control, no augmentation (Fig. 5)",
        "figure": "Fig. 5",
        "about": "CoM-ZMP control, the load not included in the model's CoM.",
        "paper": {"com": FIG5_SHIFT, "zmp": FIG5_SHIFT},
        "criterion": {"com": "toward the load (> 0)", "zmp": "toward the load (> 0)"},
        "test": {
            "com": lambda v, r: v > 0.0,
            "zmp": lambda v, r: v > 0.0,
        },
    },
    {
        "name": "fig6_control_augmentation",
        "label": "control with augmentation (Fig. 6)",
        "figure": "Fig. 6",
        "about": "CoM-ZMP control with the estimated load as a virtual link of the robot: the paper's "
                 "method alone (no feed-forward of estimate changes).",
        "paper": {"com": FIG6_WITHIN, "zmp": FIG6_WITHIN,
                  "pelvis": "\u201cabout 2cm\u201d \u201cin the opposite direction of the loaded objects\u201d",
                  "com_steady": FIG6_WITHIN, "zmp_steady": FIG6_WITHIN, "com_peak": FIG6_WITHIN,
                  "zmp_peak": FIG6_WITHIN},
        "criterion": {"com": "within \u00b15 mm", "zmp": "within \u00b15 mm", "pelvis": "\u221230 to \u221210 mm",
                      "com_steady": "\u2264 5 mm", "zmp_steady": "\u2264 5 mm", "com_peak": "\u2264 5 mm",
                      "zmp_peak": "\u2264 5 mm"},
        "test": {
            "com": lambda v, r: abs(v) <= 5.0,
            "zmp": lambda v, r: abs(v) <= 5.0,
            "pelvis": lambda v, r: -30.0 <= v <= -10.0,
            "com_steady": lambda v, r: v <= 5.0,
            "zmp_steady": lambda v, r: v <= 5.0,
            "com_peak": lambda v, r: v <= 5.0,
            "zmp_peak": lambda v, r: v <= 5.0,
        },
    },
]


def read_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, json.JSONDecodeError):
        return None


def collect(results_dir):
    """Per condition: its state ('ok', 'pending', 'failed'), a note, and its shifts in mm."""
    results = {}
    for c in CONDITIONS:
        name = c["name"]
        experiment = os.path.join("experiments", "paper", name + ".yaml")
        run_dir = os.path.join(results_dir, name)
        entry = {"experiment": experiment, "run_dir": run_dir, "shifts_mm": {}}
        manifest = read_json(os.path.join(run_dir, "manifest.json"))
        metrics = read_json(os.path.join(run_dir, "metrics.json"))
        pending = f"(pending: {name.split('_')[0]} experiment)"
        if not os.path.exists(os.path.join(ROOT, experiment)):
            entry.update(state="pending", note=pending, detail=f"{experiment} does not exist yet")
        elif manifest is None:
            entry.update(state="pending", note=pending, detail="not run yet")
        elif manifest.get("status") != "complete" or metrics is None:
            entry.update(state="failed", note=f"(run not complete: status {manifest.get('status')})",
                         detail=str(manifest.get("error", "")))
        else:
            entry["state"] = "ok"
            outcome = metrics.get("outcome", "?")
            entry["note"] = "" if outcome == "completed" else f"{outcome} at {metrics.get('outcome_time_s', 0):.2f} s"
            for q, _, metric, _ in QUANTITIES:
                value = metrics.get(metric)
                if isinstance(value, (int, float)):
                    entry["shifts_mm"][q] = 1000.0 * value
            entry["commit"] = manifest.get("git_commit", "")[:7]
            entry["version"] = manifest.get("counterpoise_version", "")
            entry["seed"] = manifest.get("seed")
            entry["figure_path"] = os.path.join(run_dir, "plot_overview.png")
        results[name] = entry
    return results


def rows(results):
    """Table rows: condition, quantity, paper, Counterpoise, agrees."""
    out = []
    for c in CONDITIONS:
        entry = results[c["name"]]
        for i, (q, quantity, _, signed) in enumerate(QUANTITIES):
            label = c["label"] if i == 0 else ""
            paper = c["paper"].get(q, NOT_STATED)
            if entry["state"] != "ok":
                out.append((label, quantity, paper, entry["note"] if i == 0 else "", ""))
                continue
            value = entry["shifts_mm"].get(q)
            if value is None:
                out.append((label, quantity, paper, "(no metric)", ""))
                continue
            text = f"{value:+.1f} mm" if signed else f"{value:.1f} mm"
            if entry["note"]:
                text += f" ({entry['note']})"
            test = c["test"].get(q)
            verdict = test(value, results) if test else None
            if entry["note"]:
                verdict = False
            agrees = "\u2014" if verdict is None else ("yes" if verdict else "no")
            out.append((label, quantity, paper, text, agrees))
    return out


HEADER = ("condition", "quantity", "paper", "Counterpoise", "agrees")


def text_table(table):
    widths = [max(len(r[i]) for r in [HEADER] + table) for i in range(len(HEADER))]
    line = lambda r: " | ".join(cell.ljust(w) for cell, w in zip(r, widths)).rstrip()
    return "\n".join([line(HEADER), "-+-".join("-" * w for w in widths)] + [line(r) for r in table])


def markdown_table(table):
    escape = lambda cell: cell.replace("|", "\\|")
    lines = ["| " + " | ".join(HEADER) + " |", "|" + "---|" * len(HEADER)]
    lines += ["| " + " | ".join(escape(cell) for cell in r) + " |" for r in table]
    return "\n".join(lines)


def criteria_text():
    parts = []
    for c in CONDITIONS:
        tests = ", ".join(f"{label} {c['criterion'][q]}" for q, label, _, _ in QUANTITIES if q in c["criterion"])
        parts.append(f"{c['figure']}: {tests}")
    return ("Shifts are along the load direction, at full load (the last 2 s before the first unload), "
            "from the reference (the mean over 1.0\u20132.5 s); positive is toward the load. Deviations "
            "are the largest distances of the true CoM and the measured ZMP from their references: "
            "\u201csteady\u201d from 1 s after each load or unload on, \u201cpeak\u201d at any time "
            "from 1 s on, the 0.5 s loads included (docs/metrics.md). The paper column quotes the "
            "paper's section IV; \u201cnot stated\u201d where it says nothing. \u201cagrees\u201d "
            "applies loose tests to those statements \u2014 " + "; ".join(parts) +
            "; any run that did not complete disagrees. Fig. 4's \u2248 1.5 cm is calibrated, not "
            "reproduced: the model's basket is placed where 3.5 kg shifts the CoM by about that much "
            "(docs/model.md, \u201cBasket placement and the 3.5 kg shift\u201d).")


def summary_markdown(results, table):
    lines = ["# Counterpoise: the paper's Figs. 4\u20136", "", markdown_table(table), "", criteria_text(), "",
             "Figures:", ""]
    for c in CONDITIONS:
        entry = results[c["name"]]
        if entry["state"] == "ok":
            run = entry["run_dir"]
            names = [n for n in ("plot_overview.png", "plot_com_zmp.png", "plot_pelvis.png", "plot_mass.png")
                     if os.path.exists(os.path.join(run, n))]
            links = ", ".join(f"[{n}]({c['name']}/{n})" for n in names) or "(not plotted)"
            lines.append(f"- {c['label']}: {links}")
        else:
            lines.append(f"- {c['label']}: {entry['note']} {entry.get('detail', '')}".rstrip())
    return "\n".join(lines) + "\n"


def docs_section(results, table):
    lines = [markdown_table(table), "", criteria_text(), ""]
    for c in CONDITIONS:
        entry = results[c["name"]]
        lines += [f"### {c['label'][0].upper() + c['label'][1:]}", "", c["about"] + f" Experiment: `{entry['experiment']}`.", ""]
        if entry["state"] == "ok" and os.path.exists(os.path.join(ROOT, "docs", "figures", c["name"] + ".png")):
            lines += [f"![{c['figure']} reproduced: CoM, ZMP and pelvis along the load direction, payload mass]"
                      f"(figures/{c['name']}.png)", "",
                      f"Counterpoise {entry['version']} (commit {entry['commit']}), seed {entry['seed']}."
                      + (f" Outcome: {entry['note']}." if entry["note"] else ""), ""]
        else:
            note = entry["note"] if entry["state"] != "ok" else "(figure not copied)"
            if entry.get("detail"):
                note += f": {entry['detail']}."
            lines += [note, ""]
    return "\n".join(lines)


README_PAPER = {
    "fig4_no_control": "CoM and ZMP \u201cabout 1.5cm\u201d toward the load, pelvis \u201cnot changed\u201d",
    "fig5_control_no_augmentation": "\u201cthe CoM-ZMP moves toward the loaded objects\u201d",
    "fig6_control_augmentation": "CoM and ZMP \u201cwithin about 5mm\u201d, pelvis \u201cabout 2cm\u201d away",
}


def readme_section(results):
    """The README's short table: one row per condition, the CoM / ZMP pairs and the pelvis."""
    def pair(entry, a, b, signed):
        values = [entry["shifts_mm"].get(a), entry["shifts_mm"].get(b)]
        if any(v is None for v in values):
            return "\u2014"
        fmt = "{:+.1f}" if signed else "{:.1f}"
        return " / ".join(fmt.format(v) for v in values) + " mm"

    lines = ["| condition | paper | CoM / ZMP at full load | steady CoM / ZMP | peak CoM / ZMP | pelvis |",
             "|---|---|---|---|---|---|"]
    for c in CONDITIONS:
        entry = results[c["name"]]
        if entry["state"] != "ok":
            lines.append(f"| {c['label']} | {README_PAPER[c['name']]} | {entry['note']} | | | |")
            continue
        pelvis = entry["shifts_mm"].get("pelvis")
        lines.append(f"| {c['label']} | {README_PAPER[c['name']]} | {pair(entry, 'com', 'zmp', True)} | "
                     f"{pair(entry, 'com_steady', 'zmp_steady', False)} | {pair(entry, 'com_peak', 'zmp_peak', False)} | "
                     + (f"{pelvis:+.1f} mm" if pelvis is not None else "\u2014") + " |")
    return "\n".join(lines) + "\n"


def replace_between_markers(path, section):
    with open(path) as f:
        text = f.read()
    begin, end = text.find(BEGIN_MARKER), text.find(END_MARKER)
    if begin < 0 or end < begin:
        sys.exit(f"results_table.py: {path}: expected the markers '{BEGIN_MARKER} ... -->' and '{END_MARKER}'")
    begin = text.index("\n", begin) + 1
    text = text[:begin] + "\n" + section + "\n" + text[end:]
    with open(path + ".tmp", "w") as f:
        f.write(text)
    os.replace(path + ".tmp", path)
    print(f"results_table: rewrote the generated part of {os.path.relpath(path, ROOT)}", file=sys.stderr)


def update_docs(results, table):
    figures = os.path.join(ROOT, "docs", "figures")
    os.makedirs(figures, exist_ok=True)
    for c in CONDITIONS:
        entry = results[c["name"]]
        source = entry.get("figure_path")
        if entry["state"] == "ok" and source and os.path.exists(source):
            target = os.path.join(figures, c["name"] + ".png")
            shutil.copyfile(source, target + ".tmp")
            os.replace(target + ".tmp", target)
            print(f"results_table: copied {source} to {os.path.relpath(target, ROOT)}", file=sys.stderr)
    replace_between_markers(os.path.join(ROOT, "docs", "results.md"), docs_section(results, table))
    replace_between_markers(os.path.join(ROOT, "README.md"), readme_section(results))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--results", default="results", help="folder holding one result folder per condition")
    parser.add_argument("--docs", action="store_true",
                        help="also copy the figures to docs/figures/ and rewrite the generated parts of "
                             "docs/results.md and README.md")
    args = parser.parse_args()

    results = collect(args.results)
    table = rows(results)
    print(text_table(table))
    print()
    for c in CONDITIONS:
        entry = results[c["name"]]
        if entry["state"] == "ok" and os.path.exists(entry["figure_path"]):
            print(f"{c['label']}: {entry['figure_path']}")
    os.makedirs(args.results, exist_ok=True)
    summary = os.path.join(args.results, "summary.md")
    with open(summary + ".tmp", "w") as f:
        f.write(summary_markdown(results, table))
    os.replace(summary + ".tmp", summary)
    print(f"summary: {summary}")
    if args.docs:
        update_docs(results, table)


if __name__ == "__main__":
    main()
