#!/usr/bin/python3
"""A population of runs against the mean-flow predictor (docs/model.md).

    /usr/bin/python3 analysis/populations.py --train DS1.h5 --test TEST.h5 \
        OUT/metrics.csv [OUT2/metrics.csv ...]

For each metrics.csv (one population, e.g. one `efference run` of jobs/exp1.toml), every
run's last epoch: val_main, val_main over the mean-flow predictor's loss (the train part's
per-pixel mean flow predicted for every test sample, scored on the test part, as
tests/train/fake_model.hpp does), main_active, main_masked and flow_iou. A run *learned* when
its final val_main is at most 0.9 times the mean-flow predictor's and it masks some but less
than half of the image (0 < main_masked < 0.5): below the predictor by a margin, alive, and
not masking everything. Prints one markdown table per population and a summary line.
"""
import argparse
import csv
import sys

import h5py
import numpy as np

TEST_FRACTION = 0.05  # data::kTestFraction


def split_index(n, episode_samples):
    """data::split_index for fixed-length episodes."""
    n_test = max(1, int(np.floor(TEST_FRACTION * n + 0.5)))
    target = n - n_test
    if episode_samples <= 0:
        return target
    best, best_dist = target, n_test // 2 + 1
    for b in range(episode_samples, n, episode_samples):
        d = abs(b - target)
        if d < best_dist:
            best, best_dist = b, d
    return best


def part(path, which):
    with h5py.File(path, "r") as f:
        a = f.attrs
        n = int(a["samples"])
        if int(a.get("test_only", 0)):
            if which == "train":
                sys.exit(f"{path}: holds only a test part; it cannot be the training collection")
            lo, hi = 0, n
        else:
            cut = split_index(n, int(a["episode_samples"]))
            lo, hi = (0, cut) if which == "train" else (cut, n)
        return f["/samples/flow"][lo:hi].astype(np.float64)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--train", required=True, help="the training collection (.h5)")
    ap.add_argument("--test", required=True, help="the test collection (.h5)")
    ap.add_argument("metrics", nargs="+", help="metrics.csv of each population")
    args = ap.parse_args()
    mean = part(args.train, "train").mean(axis=0)
    test = part(args.test, "test")
    baseline = float(((test - mean) ** 2).mean())
    print(f"mean-flow predictor: val_main {baseline:.4g} on {len(test)} test samples\n")
    for path in args.metrics:
        last = {}  # run -> (epoch, {metric: value})
        with open(path) as f:
            for r in csv.DictReader(f):
                if r["condition"] != "-":
                    continue
                key = (int(r["phase"]), int(r["run"]))
                e = int(r["epoch"])
                cur = last.get(key)
                if cur is None or (e > cur[0]):
                    last[key] = (e, {})
                if last[key][0] == e:
                    last[key][1][r["metric"]] = float(r["value"])
        # The last phase of each run.
        runs = {}
        for (ph, run), v in last.items():
            if run not in runs or ph > runs[run][0]:
                runs[run] = (ph, v)
        print(f"{path}:\n")
        print("| run | epochs | final val_main | / mean-flow | main_active | main_masked | flow_iou | learned |")
        print("|---|---|---|---|---|---|---|---|")
        learned = 0
        for run in sorted(runs):
            e, m = runs[run][1]
            vm = m.get("val_main", float("nan"))
            ratio = vm / baseline
            masked = m.get("main_masked", float("nan"))
            ok = ratio <= 0.9 and 0 < masked < 0.5
            learned += ok
            print(f"| {run} | {e + 1} | {vm:.4g} | {ratio:.3f} | {m.get('main_active', float('nan')):.3f} "
                  f"| {masked:.3f} | {m.get('flow_iou', float('nan')):.3f} | {'yes' if ok else 'no'} |")
        print(f"\n{learned} of {len(runs)} runs learned\n")


if __name__ == "__main__":
    main()
