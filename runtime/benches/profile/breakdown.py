"""Where a tick's time goes, from a `perf record --call-graph dwarf` of a tick bench.

    perf script -i perf.data -F ip,sym --no-demangle | python3 breakdown.py

Each sample whose stack passes through `Runner::step` is charged to the innermost frame (inlined
frames included, from the line tables) that matches a category below, else to the loop around
it. Percentages are of the samples inside `Runner::step`.
"""

import collections
import sys

# (category, substrings of a frame's symbol), innermost match wins.
CATEGORIES = [
    ("kinematics (FK + Jacobian)", ["kinematics10Kinematics", "pose_and_jacobian", "kinematics.."]),
    ("kinematics: frame twist, η, η̇", ["update_derived", "quat3log", "eta_rate_from_omega"]),
    ("references (fn(t) and sources)", ["reference4expr", "9reference", "reference..", "expr4eval"]),
    ("projector", ["9projector", "projector.."]),
    ("composition: coupled solve", ["7coupled", "coupled.."]),
    ("QP rows (H, f, C, bounds)", ["fill_qp", "fill_limit_bounds", "solve_coupled", "qp_rows"]),
    ("QP solve (Cholesky, active set, clarabel)", ["taskc_runtime2qp", "qp..Qp", "clarabel"]),
    ("task states, Jacobians (task models)", ["4task", "task..", "compensation", "write_frame_matrix"]),
    ("kinematic robot", ["KinematicRobot", "5robot"]),
]


def main():
    counts = collections.Counter()
    total = 0
    stack = []

    def flush():
        nonlocal total
        if not stack or not any("Runner$LT$R$GT$4step" in f for f in stack):
            return
        total += 1
        in_tick = any("controller4tick" in f for f in stack)
        for f in stack:
            if "Runner$LT$R$GT$4step" in f:
                break
            for name, keys in CATEGORIES:
                if any(k in f for k in keys):
                    counts[name] += 1
                    return
        if in_tick:
            counts["tick: per-task loop (Eq. 2.36, J̃ = FᵀJ, diagnostics)"] += 1
        else:
            counts["recorder (TickRecord: clones, allocation) and loop"] += 1

    for line in sys.stdin:
        line = line.strip()
        if not line:
            flush()
            stack = []
            continue
        parts = line.split(None, 1)
        stack.append(parts[1] if len(parts) > 1 else parts[0])
    flush()
    print(f"{total} samples in Runner::step")
    for name, c in counts.most_common():
        print(f"{100.0 * c / total:5.1f} %  {name}")


if __name__ == "__main__":
    main()
