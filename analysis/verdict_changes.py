"""Which findings changed verdict between two reproductions' compare/findings.csv.

  /usr/bin/python3 analysis/verdict_changes.py OLD/compare/findings.csv NEW/compare/findings.csv

Rows are matched on (kind, test, item); prints the tally of each, the changed rows (old verdict
-> new verdict, with ours before and after), and the rows only one side has.
"""
import csv
import sys
from collections import Counter


def load(path):
    with open(path, newline="") as f:
        return {(r["kind"], r["test"], r["item"]): r for r in csv.DictReader(f)}


def main(old_path, new_path):
    old, new = load(old_path), load(new_path)
    for name, rows in (("old", old), ("new", new)):
        tally = Counter(r["verdict"] for r in rows.values())
        print(f"{name}: {len(rows)} findings: " + ", ".join(f"{v} {n}" for v, n in sorted(tally.items())))
    changed = [(k, old[k], new[k]) for k in old if k in new and old[k]["verdict"] != new[k]["verdict"]]
    moves = Counter((o["verdict"], n["verdict"]) for _, o, n in changed)
    print(f"\n{len(changed)} changed verdict: " + ", ".join(f"{a} -> {b} {c}" for (a, b), c in sorted(moves.items())))
    print("\n| kind | test | item | old | new | ours before | ours now |\n|---|---|---|---|---|---|---|")
    for (kind, test, item), o, n in changed:
        print(f"| {kind} | {test} | {item} | {o['verdict']} | {n['verdict']} | {o['ours']} | {n['ours']} |")
    for name, a, b in (("old", old, new), ("new", new, old)):
        only = [k for k in a if k not in b]
        if only:
            print(f"\nonly in {name}: " + "; ".join(" / ".join(k) for k in only))


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
