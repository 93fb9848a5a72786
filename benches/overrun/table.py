"""The overrun table of benches/overrun/run.sh from its runs' logs and summaries.

A tick's time is a wall time: on a shared machine the scheduler may take the core in the middle
of one (a 4 ms slice here). The ticks of a run are the same in every run (the run is
deterministic), so the per-tick minimum over the runs is the tick's own cost, free of what took
the core in one run but not in all; its maximum is the worst tick of the code. "seen" is the
largest single time of any run. The loop's step is not logged per tick: its "best run" maximum
is the smallest of the runs' maxima (the run least disturbed), "seen" the largest.
"""

import json
import sys
from collections import OrderedDict

PERIOD_US = 2000.0


def nearest_rank(values, p):
    v = sorted(values)
    return v[round((len(v) - 1) * p)] if v else float("nan")


def tick_times(path):
    # The columns before `tick_us` are numbers and names without commas: a split finds it.
    with open(path) as f:
        k = f.readline().rstrip("\n").split(",").index("tick_us")
        return [float(line.split(",", k + 1)[k]) for line in f]


def main(index):
    cases = OrderedDict()
    for line in open(index):
        name, log, summary, status = line.rstrip("\n").split("|", 3)
        cases.setdefault(name, []).append((log, summary, status))
    print(
        "| example | ticks | tick median | tick p99 | tick max | tick max seen "
        "| step median | step p99 | step max (best run) | step max seen | over 2 ms |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|")
    failed = []
    for name, runs in cases.items():
        ok = [r for r in runs if r[2] == "ok"]
        if not ok:
            failed.append((name, runs[0][2]))
            continue
        series = [tick_times(log) for log, _, _ in ok]
        n = min(len(s) for s in series)
        own = [min(s[i] for s in series) for i in range(n)]
        seen = max(max(s) for s in series)
        steps = []
        for _, summary, _ in ok:
            try:
                steps.append(json.load(open(summary)))
            except (json.JSONDecodeError, OSError):
                pass  # `taskc teach` prints no JSON summary
        if steps:
            step = (
                f"{nearest_rank([s['step_median_us'] for s in steps], 0.5):.0f} "
                f"| {nearest_rank([s['step_p99_us'] for s in steps], 0.5):.0f} "
                f"| {min(s['step_max_us'] for s in steps):.0f} "
                f"| {max(s['step_max_us'] for s in steps):.0f}"
            )
            step_over = min(s["step_max_us"] for s in steps) > PERIOD_US
        else:
            step = "– | – | – | –"
            step_over = False
        tick_over = max(own) > PERIOD_US
        verdict = {
            (False, False): "no",
            (True, False): "**tick**",
            (False, True): "**step**",
            (True, True): "**tick and step**",
        }[(tick_over, step_over)]
        print(
            f"| {name} | {n} | {nearest_rank(own, 0.5):.1f} | {nearest_rank(own, 0.99):.1f} "
            f"| {max(own):.0f} | {seen:.0f} | {step} | {verdict} |"
        )
        bad = len(runs) - len(ok)
        if bad:
            failed.append((name, f"{bad} of {len(runs)} runs failed: {runs[0][2]}"))
    print(f"\nµs, release, {max(len(r) for r in cases.values())} runs each.")
    for name, why in failed:
        print(f"not run: {name}: {why}")


if __name__ == "__main__":
    main(sys.argv[1])
