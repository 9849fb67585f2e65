#!/usr/bin/python3
"""The paper's figures 3-10 from tidy metrics files (analysis/METRICS.md) and sequences.

    /usr/bin/python3 analysis/figures.py --out DIR out/exp1/metrics.csv ... out/exp7/metrics.csv
    /usr/bin/python3 analysis/figures.py --out DIR --sequence enter

With --sequence KIND (Figs. 5 and 6, `efference sequence`): DIR/KIND.csv holds the frames'
values and DIR/KIND-arrays/ their images (.npy: image, flow, predicted, attenuated); the
figure DIR/KIND.{pdf,svg,png} shows the paper's five rows per frame.

As the paper draws them: per experiment one panel, the mean over runs of every epoch with a
band of one SD, all conditions of an experiment in that panel; the phases of exps 4 and 5
one after another, their boundaries marked. Each figure is written as PDF and SVG (vector)
and PNG. A figure none of whose experiments is present is not written.

`efference compare` runs this with Debian's /usr/bin/python3 (python3-matplotlib). Exit
status 3 means matplotlib or numpy cannot be imported; compare then notes it and goes on.
The output is byte-identical on re-run: no dates in the files, fixed SVG ids.
"""
import argparse
import csv
import math
import os
import sys

try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    MISSING = None
except ImportError as e:  # reported by main(), after --help has had its chance
    MISSING = e

# The paper's figures: which experiments share a figure, and what it shows.
FIGURES = [
    ("fig3_loss_exps1-3", "loss", ["1", "2", "3"], "Fig. 3: loss and validation loss"),
    ("fig4_markers_exps1-3", "markers", ["1", "2", "3"], "Fig. 4: objects detected"),
    ("fig7_loss_exps4-5", "loss", ["4", "5"], "Fig. 7: loss and validation loss"),
    ("fig8_markers_exps4-5", "markers", ["4", "5"], "Fig. 8: objects detected"),
    ("fig9_loss_exps6-7", "loss", ["6", "7"], "Fig. 9: loss and validation loss"),
    ("fig10_markers_exps6-7", "markers", ["6", "7"], "Fig. 10: objects detected"),
]
# Loss in blue, validation loss in orange (the paper's Fig. 3 caption).
LOSSES = [("train_loss", "loss", "tab:blue"), ("val_loss", "validation loss", "tab:orange")]


def condition_order(c):
    """raw (the baseline, blue as in Fig. 4), MIW, then WS0, WS1, ... by number."""
    if c == "raw":
        return (0, 0)
    if c == "MIW":
        return (1, 0)
    if c.startswith("WS") and c[2:].isdigit():
        return (2, int(c[2:]))
    return (3, c)


def condition_label(c):
    return "raw (baseline)" if c == "raw" else c


def read(paths):
    """(experiment, metric, condition) -> (phase, epoch) -> [value per run]."""
    data = {}
    for path in paths:
        with open(path, newline="") as f:
            for row in csv.DictReader(f):
                key = (row["experiment"], row["metric"], row["condition"])
                pe = (int(row["phase"]), int(row["epoch"]))
                data.setdefault(key, {}).setdefault(pe, []).append(float(row["value"]))
    return data


def layout(data, exp):
    """Phases and epochs per phase of one experiment."""
    phases = epochs = 0
    for (e, _, _), by_pe in data.items():
        if e == exp:
            for p, ep in by_pe:
                phases = max(phases, p + 1)
                epochs = max(epochs, ep + 1)
    return phases, epochs


def curve(by_pe, epochs):
    """x (epochs counted across phases, from 1), mean and SD (n-1) over runs."""
    keys = sorted(by_pe)
    x = np.array([p * epochs + ep + 1 for p, ep in keys], dtype=float)
    mean = np.array([sum(by_pe[k]) / len(by_pe[k]) for k in keys])
    sd = np.array([
        math.sqrt(sum((v - m) ** 2 for v in by_pe[k]) / (len(by_pe[k]) - 1))
        if len(by_pe[k]) > 1 else float("nan")
        for k, m in zip(keys, mean)
    ])
    runs = max(len(v) for v in by_pe.values())
    return x, mean, sd, runs


def band(ax, x, mean, sd, label, colour):
    ax.plot(x, mean, color=colour, label=label, linewidth=1.4, marker="o", markersize=2.5)
    ok = ~np.isnan(sd)
    if ok.any():
        ax.fill_between(x[ok], (mean - sd)[ok], (mean + sd)[ok], color=colour, alpha=0.18,
                        linewidth=0)


def mark_phases(ax, phases, epochs):
    if phases < 2:
        return
    for p in range(phases):
        if p > 0:
            ax.axvline(p * epochs + 0.5, color="0.5", linestyle="--", linewidth=0.8)
        ax.text(p * epochs + 0.5 + epochs / 2, 1.0, "Ph. %d" % p, transform=ax.get_xaxis_transform(),
                ha="center", va="bottom", fontsize=8, color="0.3")


def panel(ax, data, exp, kind):
    phases, epochs = layout(data, exp)
    runs = 0
    if kind == "loss":
        series = [((exp, m, "-"), label, colour) for m, label, colour in LOSSES]
    else:
        conds = sorted({c for (e, m, c) in data if e == exp and m == "markers"},
                       key=condition_order)
        colours = ["tab:blue", "tab:red", "tab:orange", "tab:green", "tab:purple", "tab:brown",
                   "tab:pink", "tab:olive", "tab:cyan", "tab:gray"]
        series = [((exp, "markers", c), condition_label(c), colours[i % len(colours)])
                  for i, c in enumerate(conds)]
    for key, label, colour in series:
        if key not in data:
            continue
        x, mean, sd, n = curve(data[key], epochs)
        runs = max(runs, n)
        band(ax, x, mean, sd, label, colour)
    ax.set_title("Exp. %s (mean and SD over %d run%s)" % (exp, runs, "" if runs == 1 else "s"),
                 fontsize=10, pad=14 if phases > 1 else 6)
    ax.set_xlabel("epoch" if phases < 2 else "epoch (phases one after another)")
    ax.set_ylabel("loss (MSE per pixel)" if kind == "loss" else "markers detected per image")
    if kind == "loss":
        ax.ticklabel_format(axis="y", style="sci", scilimits=(-3, 3))
        ax.yaxis.get_offset_text().set_horizontalalignment("right")  # clear of "Ph. 0"
    mark_phases(ax, phases, epochs)
    ax.grid(True, linewidth=0.4, alpha=0.5)


SEQUENCE_TITLES = {
    "enter": "Fig. 5: the hand entering the field of view",
    "leave": "Fig. 6: the hand leaving the field of view",
}
MODALITIES = [("miw_visual", "visual", "tab:blue"), ("miw_proprio", "proprio", "tab:orange"),
              ("miw_motor", "motor", "tab:green")]


def sequence(out, kind):
    """The five rows of Figs. 5/6 per frame: v(t+1), observed flow, MIW, predicted flow,
    attenuated image."""
    with open(os.path.join(out, kind + ".csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    arrays = os.path.join(out, kind + "-arrays")
    image, flow, predicted, attenuated = (np.load(os.path.join(arrays, n + ".npy"))
                                          for n in ("image", "flow", "predicted", "attenuated"))
    n = len(rows)
    # Each flow row on its own scale (its maximum over the window, in the row's label): a
    # prediction is often weaker than the flow it predicts, and would vanish on the other's.
    top_flow, top_pred = (max(float(a.max()), 1e-9) for a in (flow, predicted))
    fig, axes = plt.subplots(5, n, figsize=(1.55 * n + 0.9, 6.6), squeeze=False)
    labels = ["v(t+1)", "observed flow\n(0-%.3g)" % top_flow, "MIW",
              "predicted flow\n(0-%.3g)" % top_pred, "attenuated"]
    for k, r in enumerate(rows):
        axes[0][k].imshow(image[k], cmap="gray", vmin=0, vmax=255)
        axes[0][k].set_title("t = %.1f s\narm in input %.2f" % (float(r["time_s"]),
                                                              float(r["arm_share"])), fontsize=7)
        axes[1][k].imshow(flow[k], cmap="magma", vmin=0, vmax=top_flow)
        w = [float(r[m]) for m, _, _ in MODALITIES]
        axes[2][k].bar(range(3), w, color=[c for _, _, c in MODALITIES])
        axes[2][k].set_ylim(0, 1)
        axes[2][k].set_xticks(range(3))
        axes[2][k].set_xticklabels(["v", "p", "m"], fontsize=7)
        axes[2][k].tick_params(axis="y", labelsize=6)
        for i, v in enumerate(w):
            axes[2][k].text(i, v + 0.02, "%.2f" % v, ha="center", fontsize=5.5)
        axes[3][k].imshow(predicted[k], cmap="magma", vmin=0, vmax=top_pred)
        axes[4][k].imshow(attenuated[k], cmap="gray", vmin=0, vmax=255)
        axes[4][k].set_xlabel("mask %.2f" % float(r["mask_share"]), fontsize=7)
        for row in (0, 1, 3, 4):
            axes[row][k].set_xticks([])
            axes[row][k].set_yticks([])
        if k > 0:
            axes[2][k].set_yticklabels([])
    for row, label in enumerate(labels):
        axes[row][0].set_ylabel(label, fontsize=8)
    first = rows[0]
    fig.suptitle("%s (samples %s-%s, episode %s)" % (SEQUENCE_TITLES.get(kind, kind),
                                                     first["sample"], rows[-1]["sample"],
                                                     first["episode"]), fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    save(fig, os.path.join(out, kind))


def save(fig, stem):
    # "tight": the figure grows to hold a legend wider than its panels (one panel, nine
    # conditions) instead of cutting it off.
    fig.savefig(stem + ".pdf", metadata={"CreationDate": None}, bbox_inches="tight")
    fig.savefig(stem + ".svg", metadata={"Date": None}, bbox_inches="tight")
    fig.savefig(stem + ".png", dpi=150, metadata={"Software": None}, bbox_inches="tight")
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", required=True, help="output directory (created)")
    ap.add_argument("--sequence", metavar="KIND",
                    help="draw DIR/KIND.csv and DIR/KIND-arrays/ (Figs. 5/6) instead")
    ap.add_argument("metrics", nargs="*", help="tidy metrics files (analysis/METRICS.md)")
    args = ap.parse_args()
    if not args.metrics and not args.sequence:
        ap.error("give metrics files or --sequence KIND")
    if MISSING is not None:
        print("figures.py: %s (Debian: apt-get install python3-matplotlib; run with "
              "/usr/bin/python3)" % MISSING, file=sys.stderr)
        return 3
    matplotlib.rcParams["svg.hashsalt"] = "efference"  # fixed ids: the same bytes on re-run
    if args.sequence:
        sequence(args.out, args.sequence)
        return 0
    data = read(args.metrics)
    present = {e for (e, _, _) in data}
    os.makedirs(args.out, exist_ok=True)
    for name, kind, exps, title in FIGURES:
        shown = [e for e in exps if e in present and
                 any(k[0] == e and (k[1] == "markers") == (kind == "markers") and
                     (kind == "markers" or k[1] in ("train_loss", "val_loss")) for k in data)]
        if not shown:
            continue
        fig, axes = plt.subplots(1, len(shown), figsize=(4.6 * len(shown), 4.1), squeeze=False)
        for ax, e in zip(axes[0], shown):
            panel(ax, data, e, kind)
        # One legend for the figure, below the panels, so that no curve is hidden under it.
        handles, labels = [], []
        for ax in axes[0]:
            for h, l in zip(*ax.get_legend_handles_labels()):
                if l not in labels:
                    handles.append(h)
                    labels.append(l)
        fig.legend(handles, labels, loc="lower center", ncol=min(len(labels), 8), fontsize=8,
                   frameon=False)
        fig.suptitle(title + ", exps " + ", ".join(shown), fontsize=11)
        fig.tight_layout(rect=(0, 0.07, 1, 1))
        save(fig, os.path.join(args.out, name))
    return 0


if __name__ == "__main__":
    sys.exit(main())
