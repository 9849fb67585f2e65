#!/usr/bin/python3
"""Two variants of a study compared per experiment and phase: Yuen's test on one metric.

    /usr/bin/python3 analysis/studies/pair_test.py A/metrics.csv B/metrics.csv \
        [--metric val_loss] [--condition -] [--efference build/efference]

Each group pools the metric over the phase's runs and epochs, as the paper's tests do
(`efference analyse`), and `efference stats yuen --tr 0.1` compares them (diff = A - B).
Prints a Markdown table: experiment, phase, the means, B / A, Yuen's p.
"""
import argparse
import collections
import csv
import json
import os
import statistics
import subprocess
import sys
import tempfile


def groups(path, metric, condition):
    out = collections.defaultdict(list)
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            if r["metric"] == metric and r["condition"] == condition:
                out[(int(r["experiment"]), int(r["phase"]))].append(float(r["value"]))
    return out


def yuen(binary, a, b):
    with tempfile.NamedTemporaryFile("w", suffix=".csv", delete=False) as f:
        f.write("group,value\n")
        f.writelines(f"A,{v!r}\n" for v in a)
        f.writelines(f"B,{v!r}\n" for v in b)
        name = f.name
    try:
        out = subprocess.run([binary, "stats", "yuen", name, "--tr", "0.1"], check=True,
                             capture_output=True, text=True).stdout
    finally:
        os.unlink(name)
    return json.loads(out)["p_value"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--metric", default="val_loss")
    ap.add_argument("--condition", default="-")
    ap.add_argument("--efference", default="build/efference")
    o = ap.parse_args()
    ga, gb = groups(o.a, o.metric, o.condition), groups(o.b, o.metric, o.condition)
    print(f"\n{o.metric} ({o.condition}), pooled over runs and epochs: A = {o.a}, B = {o.b}\n")
    print("| exp | phase | n | A mean | B mean | B / A | Yuen p (tr 0.1) |")
    print("|---|---|---|---|---|---|---|")
    for k in sorted(set(ga) & set(gb)):
        a, b = ga[k], gb[k]
        p = yuen(o.efference, a, b)
        ma, mb = statistics.mean(a), statistics.mean(b)
        print(f"| {k[0]} | {k[1]} | {len(a)} | {ma:.4g} | {mb:.4g} | {mb / ma:.3f} | {p:.2g} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
