#!/usr/bin/env bash
# `taskc run`'s loop on MuJoCo against MuJoCo stepping alone (issue 17), README.md here.
#
#   benches/mujoco/run.sh [RUNS]        wall times, RUNS alternating pairs (default 9)
#   benches/mujoco/run.sh --callgrind   instruction counts (valgrind), and where they go
#   RT=1 benches/mujoco/run.sh [RUNS]   the wall times under SCHED_FIFO (`chrt -f 10`, as root)
#
# SPEC and SCENE in the environment pick another run (default examples/table_3_3.task, grasp).
set -euo pipefail
cd "$(dirname "$0")/../.."
spec=${SPEC:-examples/table_3_3.task}
scene=${SCENE:-grasp}
cargo build --release --quiet --bin taskc
cargo build --release --quiet -p taskc-sims --example step_alone
taskc=target/release/taskc
alone=target/release/examples/step_alone
prefix=()
if [ "${RT:-0}" = 1 ]; then prefix=(chrt -f 10); fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# The run's own commands, for MuJoCo alone to replay (it checks that it steps through the
# run's states).
"$taskc" run "$spec" --scene "$scene" --log "$tmp/run.csv" >/dev/null 2>&1

if [ "${1:-}" = "--callgrind" ]; then
    valgrind --tool=callgrind --callgrind-out-file="$tmp/run.cg" \
        --toggle-collect='*Runner*run*' "$taskc" run "$spec" --scene "$scene" \
        >/dev/null 2>&1
    valgrind --tool=callgrind --callgrind-out-file="$tmp/alone.cg" \
        --toggle-collect='*mujoco_pass*' "$alone" "$spec" --scene "$scene" \
        --replay "$tmp/run.csv" --repeat 1 >/dev/null 2>&1
    for f in run alone; do
        callgrind_annotate --inclusive=yes --threshold=100 "$tmp/$f.cg" >"$tmp/$f.txt"
    done
    python3 - "$tmp" <<'EOF'
import re, sys
tmp = sys.argv[1]
def inclusive(name):
    out = {}
    for line in open(f"{tmp}/{name}.txt"):
        m = re.match(r"\s*([\d,]+) \([ \d.]+%\)\s+\S*?:(.*) \[", line)
        if m:
            out.setdefault(m.group(2), int(m.group(1).replace(",", "")))
    return out
run, alone = inclusive("run"), inclusive("alone")
def find(table, pattern):
    return max((v for k, v in table.items() if re.search(pattern, k)), default=0)
total = find(run, r"Runner<R>::run$")
base = find(alone, r"mujoco_pass$")
parts = [
    ("mj_step", find(run, r"^mj_step$")),
    ("Simulation::step less mj_step", find(run, r"Simulation as .*PhysicalRobot>::step$") - find(run, r"^mj_step$")),
    ("controller tick", find(run, r"Controller>::tick$")),
    ("F/T signal path", find(run, r"FtPipeline::process$")),
    ("summary, plot history, held ticks (Sink::add)", find(run, r"outcome::Sink::add$")),
]
rest = total - sum(p[1] for p in parts)
print(f"instructions: taskc run's loop {total/1e6:.0f} M, MuJoCo alone {base/1e6:.0f} M: ratio {total/base:.3f}")
for name, n in parts + [("the rest of the runner's step and the loop", rest)]:
    print(f"  {name:48} {n/1e6:8.1f} M  {100*n/total:5.1f} %")
EOF
    exit 0
fi

runs=${1:-9}
for i in $(seq "$runs"); do
    "${prefix[@]}" "$taskc" run "$spec" --scene "$scene" --summary json 2>/dev/null |
        python3 -c 'import json,sys; print("run", json.load(sys.stdin)["wall_time_s"])' >>"$tmp/times"
    "${prefix[@]}" "$alone" "$spec" --scene "$scene" --replay "$tmp/run.csv" --repeat 1 |
        awk '/^  replay/ {print "replay", $NF} /^mujoco/ {print "mujoco", $5} /^wrapper/ {print "wrapper", $5}' >>"$tmp/times"
done
python3 - "$tmp/times" <<'EOF'
import sys
from statistics import median
t = {}
for line in open(sys.argv[1]):
    k, v = line.split()
    t.setdefault(k, []).append(float(v))
print(f"{len(t['run'])} alternating runs; replay: largest |q - logged q_physical| {max(t['replay']):.1e}")
for k, name in [("run", "taskc run loop"), ("mujoco", "MuJoCo alone"), ("wrapper", "MuJoCo + Simulation")]:
    v = sorted(t[k])
    print(f"  {name:20} min {v[0]:.4f} s  median {median(v):.4f} s  max {v[-1]:.4f} s")
ratios = sorted(r / m for r, m in zip(t["run"], t["mujoco"]))
print(f"  ratio run/alone: of the minima {min(t['run'])/min(t['mujoco']):.2f}, of the medians "
      f"{median(t['run'])/median(t['mujoco']):.2f}, pairwise {ratios[0]:.2f} .. {ratios[-1]:.2f}")
EOF
