"""Compares the logs of two runs of run.sh: the largest difference per example."""

import csv
import math
import pathlib
import sys

TOL = 1e-9


def read(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def main():
    before, after = map(pathlib.Path, sys.argv[1:3])
    worst_all = 0.0
    ok = True
    for b in sorted(before.glob("*.csv")):
        a = after / b.name
        if not a.exists():
            print(f"{b.stem}: missing after")
            ok = False
            continue
        hb, rb = read(b)
        ha, ra = read(a)
        if hb != ha or len(rb) != len(ra):
            print(f"{b.stem}: header or length differs ({len(rb)} vs {len(ra)} rows)")
            ok = False
            continue
        worst, where, text = 0.0, "", 0
        for i, (x, y) in enumerate(zip(rb, ra)):
            for h, u, v in zip(hb, x, y):
                if h == "tick_us" or u == v:
                    continue
                try:
                    d = abs(float(u) - float(v))
                except ValueError:
                    text += 1
                    continue
                if math.isnan(d) or d > worst:
                    worst, where = d, f"{h} at row {i + 1}"
        worst_all = max(worst_all, worst)
        verdict = "ok" if worst <= TOL else "DIFFERS"
        ok &= worst <= TOL
        print(f"{b.stem:<28} {len(rb):>6} rows  max |Δ| {worst:.1e} {where}  {verdict}"
              + (f"  ({text} text cells differ)" if text else ""))
    print(f"largest difference over all examples: {worst_all:.1e} (tolerance {TOL:.0e})")
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
