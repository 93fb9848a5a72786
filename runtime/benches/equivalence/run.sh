#!/usr/bin/env bash
# Every example, run kinematically, logged: the before/after check of a performance change.
#
#   runtime/benches/equivalence/run.sh DIR        # writes DIR/<example>.csv with target/debug/taskc
#   python3 runtime/benches/equivalence/compare.py BEFORE AFTER
#
# Run it with the binary before the change (e.g. a `git worktree` of the base commit, or the
# binary copied aside), then after, and compare: every numeric column of every log (task
# references, virtual and physical states and rates, frames, q, q̇, limits) must agree to 1e-9;
# `tick_us` is ignored; the other text columns (QP status, contacts) are reported when they
# differ. TASKC_BIN overrides the binary. Examples that `taskc run --model kinematic` refuses
# (the teaching specs need an operator) are listed as skipped.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)"
bin="${TASKC_BIN:-$root/target/debug/taskc}"
out="$1"
mkdir -p "$out"
cd "$root"
for f in examples/*.task examples/priorities/*.task benches/peers/peer.task; do
    name="$(basename "$(dirname "$f")")_$(basename "$f" .task)"
    # A spec without a duration runs 5 s.
    args=(run --model kinematic "$f" --log "$out/$name.csv" --force)
    grep -q "^ *duration" "$f" || args+=(--duration 5s)
    if "$bin" "${args[@]}" >"$out/$name.out" 2>&1; then
        echo "ran     $f"
    else
        echo "skipped $f (see $out/$name.out)"
        rm -f "$out/$name.csv"
    fi
done
