#!/usr/bin/python3
"""Compare the training step of two or more efference binaries on one core.

    bench/ab_train.py [--variant as-coded] [--rounds 10] [--samples 6000] [--cpu 0] BIN BIN...

Runs `BIN bench train --threads 1` of each binary in turn, bound to one core, for a number
of rounds (the order reversed every other round), and prints for each binary the median
samples/s and the median, lowest and highest of its per-round ratio to the first binary.

The VMs this was written on have slow phases (everything 15-25% slower for minutes). Two
binaries run within seconds of each other share the phase, so the per-round ratio is far
steadier than either binary's own speed. See docs/performance.md.
"""
import argparse
import json
import os
import statistics
import subprocess


def samples_per_s(binary, variant, samples, cpu):
    out = subprocess.run(
        ["taskset", "-c", str(cpu), binary, "bench", "train", "--variant", variant, "--threads",
         "1", "--samples", str(samples), "--format", "json"],
        capture_output=True, text=True, check=True).stdout
    return json.loads(out)["samples_per_s"]


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--variant", default="as-coded", choices=["as-coded", "paper"])
    ap.add_argument("--rounds", type=int, default=10)
    ap.add_argument("--samples", type=int, default=6000)
    ap.add_argument("--cpu", type=int, default=0)
    ap.add_argument("binaries", nargs="+")
    a = ap.parse_args()
    runs = {b: [] for b in a.binaries}
    for r in range(a.rounds):
        for b in (a.binaries if r % 2 == 0 else a.binaries[::-1]):
            runs[b].append(samples_per_s(b, a.variant, a.samples, a.cpu))
    first = runs[a.binaries[0]]
    for b in a.binaries:
        ratios = [x / y for x, y in zip(runs[b], first)]
        print(f"{os.path.basename(b)}: median {statistics.median(runs[b]):.0f} samples/s, "
              f"ratio to the first: median {statistics.median(ratios):.4f} "
              f"(lowest {min(ratios):.4f}, highest {max(ratios):.4f})")


if __name__ == "__main__":
    main()
