"""PlaCo on the comparison problem (problem.py), in two variants:

- `weighted`: the pose a soft task of weight 1, the posture a soft task of weight 1e-4;
- `hard`: the pose a hard (equality) task, the posture soft of weight 1e-4.

Both with PlaCo's joint-position limits and velocity limits on, dt = 2 ms, the floating base
masked. The targets of the whole path are computed before the loop; what is timed per tick is
`frame_task.T_world_frame = target` (one Python → Eigen conversion), `solver.solve(True)` (the QP
and q ← q + Δq) and `robot.update_kinematics()` (FK and Jacobians for the next tick): PlaCo's
whole tick from Python, without the path's evaluation.

Writes one JSON per variant: per-tick times (ns), the joint trajectory, the goal.
"""

import json
import sys
import time

import numpy as np
import placo

import problem as pb


def run(variant, urdf):
    robot = placo.RobotWrapper(urdf, placo.Flags.ignore_collisions)
    for name, q in zip(pb.JOINTS, pb.HOME):
        robot.set_joint(name, float(q))
    robot.update_kinematics()
    t0 = robot.get_T_world_frame(pb.FRAME).copy()
    p0, r0 = t0[:3, 3].copy(), t0[:3, :3].copy()

    solver = placo.KinematicsSolver(robot)
    solver.mask_fbase(True)
    solver.dt = pb.DT
    solver.enable_joint_limits(True)
    solver.enable_velocity_limits(True)
    pose = solver.add_frame_task(pb.FRAME, t0)
    if variant == "hard":
        pose.configure("pose", "hard")
    else:
        pose.configure("pose", "soft", 1.0, 1.0)
    posture = solver.add_joints_task()
    posture.set_joints({n: float(q) for n, q in zip(pb.JOINTS, pb.HOME)})
    posture.configure("posture", "soft", 1e-4)

    targets = []
    for k in range(1, pb.TICKS + 1):
        p, r = pb.target(p0, r0, k * pb.DT)
        t = np.eye(4)
        t[:3, :3], t[:3, 3] = r, p
        targets.append(t)

    times = np.empty(pb.TICKS, dtype=np.int64)
    qs = np.empty((pb.TICKS + 1, len(pb.JOINTS)))
    qs[0] = pb.HOME
    clock = time.perf_counter_ns
    for k in range(pb.TICKS):
        a = clock()
        pose.T_world_frame = targets[k]
        solver.solve(True)
        robot.update_kinematics()
        times[k] = clock() - a
        qs[k + 1] = [robot.get_joint(n) for n in pb.JOINTS]

    end = robot.get_T_world_frame(pb.FRAME)
    goal_p, goal_r = pb.target(p0, r0, pb.TICKS * pb.DT)
    return {
        "solver": f"placo-{variant}",
        "version": getattr(placo, "__version__", "unknown"),
        "tick_ns": times.tolist(),
        "q": qs.tolist(),
        "position_error_m": float(np.linalg.norm(end[:3, 3] - goal_p)),
        "orientation_error_rad": pb.rotation_error(end[:3, :3], goal_r),
    }


def main():
    out = sys.argv[1]
    urdf = pb.urdf_for_pinocchio()
    for variant in ["weighted", "hard"]:
        # one untimed warm-up episode, then the measured one
        run(variant, urdf)
        result = run(variant, urdf)
        with open(f"{out}/placo-{variant}.json", "w") as f:
            json.dump(result, f)


if __name__ == "__main__":
    main()
