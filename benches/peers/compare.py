"""Reads the JSON of every solver of one run (placo_peer.py, taskc's `peer` bench), checks each
against the same forward kinematics (PlaCo's pinocchio model of the bundled URDF) and prints the
per-tick medians, p99s, the accuracy and the limits, and taskc's ratio to each PlaCo variant.

Checks, per solver: the end position and orientation error against the goal; every joint
position within its URDF limits at every tick (excess ≤ 1e-12); every joint speed within its
URDF limit (|Δq|/dt ≤ v_max·(1 + 1e-9)); and when arm_6 and arm_4 first reach their upper limit
(the issue states ~1.2 s and ~2.9 s).
"""

import json
import sys

import numpy as np
import placo

import problem as pb

EXCESS = 1e-12


def fk_model(urdf):
    robot = placo.RobotWrapper(urdf, placo.Flags.ignore_collisions)

    def pose(q):
        for name, v in zip(pb.JOINTS, q):
            robot.set_joint(name, float(v))
        robot.update_kinematics()
        t = robot.get_T_world_frame(pb.FRAME).copy()
        return t[:3, 3], t[:3, :3]

    limits = np.array([robot.get_joint_limits(n) for n in pb.JOINTS])
    vmax = np.array(
        [robot.model.velocityLimit[robot.get_joint_v_offset(n)] for n in pb.JOINTS]
    )
    return pose, limits, vmax


def check(result, pose, limits, vmax):
    q = np.array(result["q"])
    p0, r0 = pose(pb.HOME)
    goal_p, goal_r = pb.target(p0, r0, pb.TICKS * pb.DT)
    p, r = pose(q[-1])
    e_p = float(np.linalg.norm(p - goal_p))
    e_r = pb.rotation_error(r, goal_r)
    excess = float(max((limits[:, 0] - q).max(), (q - limits[:, 1]).max()))
    speed = np.abs(np.diff(q, axis=0)) / pb.DT
    speed_ratio = float((speed / vmax).max())
    binds = {}
    for j in ["arm_6_joint", "arm_4_joint"]:
        i = pb.JOINTS.index(j)
        at = np.nonzero(q[:, i] >= limits[i, 1] - 1e-6)[0]
        binds[j] = f"{at[0] * pb.DT:.2f} s" if len(at) else "never"
    t = np.array(result["tick_ns"]) / 1e3
    return {
        "median": float(np.median(t)),
        "p99": float(np.percentile(t, 99)),
        "e_p": e_p,
        "e_r": e_r,
        "excess": excess,
        "speed": speed_ratio,
        "binds": binds,
        "ok_limits": excess <= EXCESS and speed_ratio <= 1.0 + 1e-9,
    }


def main():
    out = sys.argv[1]
    pose, limits, vmax = fk_model(pb.urdf_for_pinocchio())
    rows = {}
    for name in ["taskc", "placo-weighted", "placo-hard"]:
        with open(f"{out}/{name}.json") as f:
            rows[name] = check(json.load(f), pose, limits, vmax)
    print()
    print(
        f"{'solver':<16} {'median µs':>10} {'p99 µs':>9} {'end error m':>12} {'end error rad':>14}"
        f" {'limit excess':>13} {'max |q̇|/v':>10}  position limits reached"
    )
    for name, r in rows.items():
        binds = ", ".join(f"{j.split('_joint')[0]} {at}" for j, at in r["binds"].items())
        print(
            f"{name:<16} {r['median']:>10.2f} {r['p99']:>9.2f} {r['e_p']:>12.1e} {r['e_r']:>14.1e}"
            f" {r['excess']:>13.1e} {r['speed']:>10.3f}  {binds}"
        )
    t = rows["taskc"]
    for name in ["placo-weighted", "placo-hard"]:
        r = rows[name]
        print(
            f"ratio taskc / {name}: median {t['median'] / r['median']:.3f}, "
            f"p99 {t['p99'] / r['p99']:.2f}"
        )
    ok = t["e_p"] <= 1e-6 and t["ok_limits"]
    print(
        "taskc reaches the goal (≤ 1e-6 m) within the limits: " + ("yes" if ok else "NO")
    )
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
