#!/usr/bin/python3
"""A sweep's robustness figure from `efference compare`'s robustness.csv.

    /usr/bin/python3 analysis/robustness.py --out DIR OUT/robustness.csv

Left: the findings' tally by verdict for each variant. Right: each MIW-vs-WS pair's effect
(MIW's mean markers minus the WS set's, above raw), one line per pair and test, against the
swept value. The x axis is the swept value when the variants vary one numeric key, else the
variants in order. Written as DIR/robustness.{pdf,svg,png}, byte-identical on re-run. Exit
status 3: matplotlib or numpy cannot be imported (compare notes it and goes on).
"""
import argparse
import csv
import os
import sys

try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    MISSING = None
except ImportError as e:
    MISSING = e

VERDICTS = [("holds", "#2e7d32"), ("reversed", "#c62828"), ("does not hold", "#ef6c00"),
            ("ceiling", "#6a1b9a"), ("no data", "#9e9e9e")]


def x_values(variants, settings):
    """The swept value of each variant, or its index when that is not one number."""
    xs = []
    for v in variants:
        parts = settings[v].split(";")
        try:
            if len(parts) != 1:
                raise ValueError
            xs.append(float(parts[0].split("=", 1)[1]))
        except (ValueError, IndexError):
            return list(range(len(variants))), False
    return xs, True


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", required=True, help="output directory (created)")
    ap.add_argument("robustness", help="robustness.csv of efference compare")
    a = ap.parse_args()
    if MISSING:
        print(f"robustness.py: {MISSING}", file=sys.stderr)
        return 3
    matplotlib.rcParams["svg.hashsalt"] = "efference"
    with open(a.robustness, newline="") as f:
        rows = list(csv.DictReader(f))
    variants, settings = [], {}
    for r in rows:
        if r["variant"] not in settings:
            variants.append(r["variant"])
            settings[r["variant"]] = r["settings"]
    xs, numeric = x_values(variants, settings)
    # Findings no variant has data for (experiments the sweep did not run) are left out.
    has_data = {(r["kind"], r["test"], r["item"]) for r in rows if r["verdict"] != "no data"}
    rows = [r for r in rows if (r["kind"], r["test"], r["item"]) in has_data]
    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4))
    bottom = [0] * len(variants)
    for verdict, colour in VERDICTS:
        n = [sum(1 for r in rows if r["variant"] == v and r["verdict"] == verdict) for v in variants]
        left.bar(range(len(variants)), n, bottom=bottom, color=colour, label=verdict)
        bottom = [b + k for b, k in zip(bottom, n)]
    left.set_xticks(range(len(variants)), variants, rotation=30, ha="right", fontsize=7)
    left.set_ylabel("findings")
    left.set_title("The paper's findings by verdict")
    left.legend(fontsize=7)
    pairs = {}
    for r in rows:
        if r["kind"] == "MIW vs WS" and r["effect"] and "markers" in r["test"]:
            pairs.setdefault((r["test"], r["item"]), {})[r["variant"]] = (float(r["effect"]),
                                                                          r["verdict"])
    for (test, item), by in sorted(pairs.items()):
        pts = [(x, *by[v]) for x, v in zip(xs, variants) if v in by]
        line, = right.plot([p[0] for p in pts], [p[1] for p in pts], lw=0.8, alpha=0.7,
                           label=f"{test.replace(' markers', '')}: {item}" if len(pairs) <= 12 else None)
        # Filled where the finding holds, open where it does not.
        for x, y, verdict in pts:
            right.plot([x], [y], "o", ms=4, color=line.get_color(),
                       mfc=line.get_color() if verdict == "holds" else "white")
    right.axhline(0, color="k", lw=0.6)
    if 0 < len(pairs) <= 12:
        right.legend(fontsize=6, ncol=2)
    if numeric:
        right.set_xlabel(settings[variants[0]].split("=", 1)[0])
        if min(xs) > 0 and max(xs) / min(xs) > 5:
            right.set_xscale("log")
        right.set_xticks(xs, [f"{x:g}" for x in xs])
        right.minorticks_off()
    else:
        right.set_xticks(xs, variants, rotation=30, ha="right", fontsize=7)
    right.set_ylabel("MIW minus WS, markers above raw")
    right.set_title(f"Each MIW-vs-WS pair's effect ({len(pairs)} pairs; filled: holds)")
    fig.tight_layout()
    os.makedirs(a.out, exist_ok=True)
    stem = os.path.join(a.out, "robustness")
    fig.savefig(stem + ".pdf", metadata={"CreationDate": None}, bbox_inches="tight")
    fig.savefig(stem + ".svg", metadata={"Date": None}, bbox_inches="tight")
    fig.savefig(stem + ".png", dpi=150, metadata={"Software": None}, bbox_inches="tight")
    return 0


if __name__ == "__main__":
    sys.exit(main())
