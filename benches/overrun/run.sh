#!/usr/bin/env bash
# Overruns at 500 Hz: the controller tick and the loop's step of every example against the
# 2 ms control period, in a release build (issue 17), README.md here.
#
#   benches/overrun/run.sh [RUNS]         every example RUNS times (default 5), then the table
#   RT=1 benches/overrun/run.sh [RUNS]    the same under SCHED_FIFO (`chrt -f 10`, as root), so
#                                         that other processes on a shared machine do not take
#                                         the core in the middle of a tick
#
# Every example is run as its header says (its scene; `taskc teach` with its operator for the
# two teaching specs; `--duration 10s` for the two without a duration), RUNS times with
# `--log` (per tick `tick_us`, the controller tick) and, for `taskc run`, RUNS times more
# without it, as `taskc run` runs by default, for the loop step (`--summary json`: its median,
# p99 and maximum).
set -euo pipefail
cd "$(dirname "$0")/../.."
runs=${1:-5}
cargo build --release --quiet --bin taskc
taskc=target/release/taskc
prefix=()
if [ "${RT:-0}" = 1 ]; then prefix=(chrt -f 10); fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$taskc" calibrate -o "$tmp/hand.ftcal.json" >/dev/null 2>&1

# name|command arguments (after `taskc`); @LOG is the log, @TMP the scratch folder (`taskc
# run`'s --log and --summary are added below).
cases() {
    for f in examples/*.task examples/priorities/*.task benches/peers/peer.task; do
        case "$f" in
        */teach.task)
            echo "$f|teach $f --operator examples/operators/rectangle.op --scene rectangle -o @TMP/t.dmp.json --force --log @LOG" ;;
        */teach_pose.task)
            echo "$f|teach $f --operator examples/operators/grasp_a.op --calibration @TMP/hand.ftcal.json -o @TMP/t.dmp.json --force --log @LOG" ;;
        */table_3_1.task | */admittance.task)
            echo "$f|run $f --duration 10s" ;;
        */table_b_[123].task | */grasp_object.task)
            echo "$f|run $f --scene rectangle" ;;
        */table_b_[456].task)
            echo "$f|run $f --scene stack" ;;
        */table_3_5.task | */wipe_measured.task)
            echo "$f|run $f --scene table" ;;
        *)
            echo "$f|run $f" ;;
        esac
    done
}

: >"$tmp/index"
n=0
while IFS='|' read -r name cmd; do
    n=$((n + 1))
    for r in $(seq "$runs"); do
        log="$tmp/$n.$r.csv"
        args=${cmd//@LOG/$log}
        args=${args//@TMP/$tmp}
        out="$tmp/$n.$r.json"
        # shellcheck disable=SC2086
        case "$cmd" in
        run\ *)
            # The step without the log (as `taskc run` runs by default), then the ticks with it.
            "${prefix[@]}" "$taskc" $args --summary json >"$out" 2>"$tmp/err" || true
            set -- $args --log "$log" ;;
        *) : >"$out"; set -- $args ;;
        esac
        if "${prefix[@]}" "$taskc" "$@" >/dev/null 2>"$tmp/err" && [ -s "$log" ]; then
            echo "$name|$log|$out|ok" >>"$tmp/index"
        else
            echo "$name|$log|$out|$(tail -1 "$tmp/err")" >>"$tmp/index"
        fi
    done
done < <(cases)
python3 benches/overrun/table.py "$tmp/index"
