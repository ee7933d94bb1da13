#!/usr/bin/python3
"""The paper's three conditions (Figs. 4-6) against Counterpoise's runs of them.

Usage: results_table.py [--results DIR] [--docs]

Reads DIR/<condition>/metrics.json (and manifest.json) of each condition, prints the table
condition | quantity | paper | Counterpoise | agrees, writes it with the figure paths to
DIR/summary.md and, with --docs, copies each condition's plot_overview.png to
docs/figures/<condition>.png and rewrites the part of docs/results.md between its two marker
comments. A condition whose experiment file does not exist yet, or that has no complete run, is
listed as pending.

The quantities are the metrics' shifts toward the load at full load (the last 2 s before the
first unload, from the reference: the mean over 1.0-2.5 s), along the load direction (the
horizontal direction from the CoM to the basket at t = 0): com_, zmp_ and
pelvis_shift_toward_load_plateau_m.
"""

import argparse
import json
import os
import shutil
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BEGIN_MARKER = "<!-- results:begin"
END_MARKER = "<!-- results:end -->"

QUANTITIES = [("com", "CoM"), ("zmp", "ZMP"), ("pelvis", "pelvis")]

# What the paper reports (section IV) and the loose test of agreement applied here, in millimetres.
# A test gets (value_mm, results) and returns True/False, or None when the paper states nothing.
CONDITIONS = [
    {
        "name": "fig4_no_control",
        "label": "no control (Fig. 4)",
        "figure": "Fig. 4",
        "about": "Every joint holds its posture; nothing reacts to the load.",
        "paper": {"com": "\u2248 +15 mm", "zmp": "\u2248 +15 mm", "pelvis": "\u2248 0"},
        "criterion": {"com": "+10 to +20 mm", "zmp": "+10 to +20 mm", "pelvis": "within \u00b13 mm"},
        "test": {
            "com": lambda v, r: 10.0 <= v <= 20.0,
            "zmp": lambda v, r: 10.0 <= v <= 20.0,
            "pelvis": lambda v, r: abs(v) <= 3.0,
        },
    },
    {
        "name": "fig5_control_no_augmentation",
        "label": "control, no augmentation (Fig. 5)",
        "figure": "Fig. 5",
        "about": "CoM-ZMP control, the load not included in the model's CoM.",
        "paper": {"com": "toward the load, more than with no control",
                  "zmp": "toward the load, more than with no control", "pelvis": "not stated"},
        "criterion": {"com": "more than the no-control run", "zmp": "more than the no-control run",
                      "pelvis": "\u2014"},
        "test": {
            "com": lambda v, r: more_than_no_control(v, r, "com"),
            "zmp": lambda v, r: more_than_no_control(v, r, "zmp"),
            "pelvis": lambda v, r: None,
        },
    },
    {
        "name": "fig6_control_augmentation",
        "label": "control with augmentation (Fig. 6)",
        "figure": "Fig. 6",
        "about": "CoM-ZMP control with the estimated load as a virtual link of the robot.",
        "paper": {"com": "within \u2248 5 mm", "zmp": "within \u2248 5 mm", "pelvis": "\u2248 \u221220 mm (away from the load)"},
        "criterion": {"com": "within \u00b15 mm", "zmp": "within \u00b15 mm", "pelvis": "\u221230 to \u221210 mm"},
        "test": {
            "com": lambda v, r: abs(v) <= 5.0,
            "zmp": lambda v, r: abs(v) <= 5.0,
            "pelvis": lambda v, r: -30.0 <= v <= -10.0,
        },
    },
]


def more_than_no_control(value_mm, results, quantity):
    reference = results.get("fig4_no_control", {}).get("shifts_mm", {}).get(quantity)
    if reference is None:
        return value_mm > 0.0 if value_mm is not None else None
    return value_mm > reference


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
            for q, _ in QUANTITIES:
                value = metrics.get(f"{q}_shift_toward_load_plateau_m")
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
        for i, (q, quantity) in enumerate(QUANTITIES):
            label = c["label"] if i == 0 else ""
            paper = c["paper"][q]
            if entry["state"] != "ok":
                out.append((label, quantity, paper, entry["note"] if i == 0 else "", ""))
                continue
            value = entry["shifts_mm"].get(q)
            if value is None:
                out.append((label, quantity, paper, "(no metric)", ""))
                continue
            text = f"{value:+.1f} mm"
            if entry["note"]:
                text += f" ({entry['note']})"
            verdict = c["test"][q](value, results)
            if entry["note"]:
                verdict = False
            agrees = "\u2014" if verdict is None else ("yes" if verdict else "no")
            out.append((label, quantity, paper, text, agrees))
    return out


HEADER = ("condition", "shift toward the load", "paper", "Counterpoise", "agrees")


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
        tests = ", ".join(f"{label} {c['criterion'][q]}" for q, label in QUANTITIES
                          if c["criterion"][q] != "\u2014")
        parts.append(f"{c['figure']}: {tests}")
    return ("Shifts are along the load direction, at full load (the last 2 s before the first unload), "
            "from the reference (the mean over 1.0\u20132.5 s); positive is toward the load. "
            "\"agrees\" applies loose tests to the paper's statements \u2014 " + "; ".join(parts) +
            "; any run that did not complete disagrees.")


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
    path = os.path.join(ROOT, "docs", "results.md")
    with open(path) as f:
        text = f.read()
    begin, end = text.find(BEGIN_MARKER), text.find(END_MARKER)
    if begin < 0 or end < begin:
        sys.exit(f"results_table.py: {path}: expected the markers '{BEGIN_MARKER} ... -->' and '{END_MARKER}'")
    begin = text.index("\n", begin) + 1
    text = text[:begin] + "\n" + docs_section(results, table) + "\n" + text[end:]
    with open(path + ".tmp", "w") as f:
        f.write(text)
    os.replace(path + ".tmp", path)
    print(f"results_table: rewrote the generated part of {os.path.relpath(path, ROOT)}", file=sys.stderr)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--results", default="results", help="folder holding one result folder per condition")
    parser.add_argument("--docs", action="store_true",
                        help="also copy the figures to docs/figures/ and rewrite docs/results.md's table section")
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
