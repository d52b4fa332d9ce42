#!/usr/bin/env python3
"""Draws one sandbridge plot from a JSON spec written by RunContext::plot.

The spec names CSV files (header line with units), the columns to plot, labels and vertical
marker lines. Writes the PNG atomically (temporary name, then rename).
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_columns(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, data = rows[0], rows[1:]
    return {name: [float(r[i]) for r in data] for i, name in enumerate(header)}


def main(spec_path):
    with open(spec_path) as f:
        spec = json.load(f)
    fig, ax = plt.subplots(figsize=(7, 4.5), dpi=120)
    tables = {}
    xs, ys = spec.get("x_scale", 1.0), spec.get("y_scale", 1.0)
    for s in spec.get("series", []):
        table = tables.setdefault(s["csv"], read_columns(s["csv"]))
        for column in (s["x"], s["y"]):
            if column not in table:
                sys.exit(f"plot: column '{column}' not in {s['csv']} (has {list(table)})")
        x = [v * xs for v in table[s["x"]]]
        y = [v * ys for v in table[s["y"]]]
        style = s.get("style", "-")
        marker_size = 2 if style.endswith(".") else None
        ax.plot(x, y, style, label=s.get("label", s["y"]), markersize=marker_size)
    for x in spec.get("vertical_lines", []):
        ax.axvline(x * xs, color="grey", linestyle=":", linewidth=1)
    for r in spec.get("circles", []):
        ax.add_patch(plt.Circle((0.0, 0.0), r * xs, fill=False, color="black", linewidth=1))
    if spec.get("equal_aspect", False):
        ax.set_aspect("equal", adjustable="datalim")
    ax.set_title(spec.get("title", ""))
    ax.set_xlabel(spec.get("xlabel", ""))
    ax.set_ylabel(spec.get("ylabel", ""))
    ax.grid(True, alpha=0.3)
    if spec.get("series"):
        ax.legend()
    fig.tight_layout()
    output = spec["output"]
    temporary = output + ".partial.png"
    fig.savefig(temporary)
    os.replace(temporary, output)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: plot.py SPEC.json")
    main(sys.argv[1])
