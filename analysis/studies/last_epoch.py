#!/usr/bin/python3
"""Last-epoch means over runs, per experiment, phase and condition, of a study's metrics.

    /usr/bin/python3 analysis/studies/last_epoch.py METRICS.csv [--metrics M,M] [--label L]

Prints one Markdown table a metrics file: one row per (experiment, phase, condition), the
mean and SD over runs of each metric at the phase's last epoch (analysis/METRICS.md). The
studies' READMEs quote these tables; `efference analyse` holds the tests.
"""
import argparse
import collections
import csv
import statistics
import sys

DEFAULT = "markers,main_masked,arm_iou,val_main,val_loss,miw_visual,miw_proprio,miw_motor"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("metrics", nargs="+", help="metrics.csv files (one table each)")
    ap.add_argument("--metrics", dest="names", default=DEFAULT, help="comma-separated metrics")
    ap.add_argument("--experiments", default="", help="comma-separated experiments (default all)")
    a = ap.parse_args()
    names = a.names.split(",")
    keep = set(a.experiments.split(",")) if a.experiments else None
    for path in a.metrics:
        with open(path, newline="") as f:
            rows = [r for r in csv.DictReader(f) if keep is None or r["experiment"] in keep]
        last = collections.defaultdict(int)
        for r in rows:
            k = (r["experiment"], int(r["phase"]))
            last[k] = max(last[k], int(r["epoch"]))
        values = collections.defaultdict(list)
        for r in rows:
            k = (r["experiment"], int(r["phase"]))
            if int(r["epoch"]) == last[k] and r["metric"] in names:
                values[(*k, r["condition"], r["metric"])].append(float(r["value"]))
        print(f"\n{path}: last epoch of each phase, mean (SD) over runs\n")
        print("| exp | phase | condition | " + " | ".join(names) + " |")
        print("|---" * (3 + len(names)) + "|")
        groups = sorted({k[:3] for k in values}, key=lambda g: (int(g[0]), g[1], g[2] != "-", g[2]))
        for g in groups:
            cells = []
            for m in names:
                v = values.get((*g, m))
                if not v:
                    cells.append("")
                else:
                    sd = statistics.stdev(v) if len(v) > 1 else 0.0
                    cells.append(f"{statistics.mean(v):.4g} ({sd:.2g})")
            if any(cells):
                print(f"| {g[0]} | {g[1]} | {g[2]} | " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
