"""The comparison problem of issue 17, shared by every peer script.

TIAGo's 8 DoF (torso lift + 7 arm joints), fixed base, the bundled URDF; start at home; end
effector `arm_7_link`; goal: home position + (0.10, -0.15, 0.10) m and Rz(30 deg)·R0 about world
z, reached along a minimum-jerk path over 4 s, then held 1 s; a posture task toward home below
the pose; the URDF's joint position and velocity limits; dt 2 ms, 2500 ticks, kinematic robot.
"""

import math
import pathlib
import re
import tempfile

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]
URDF = ROOT / "stdlib" / "robots" / "tiago" / "tiago.urdf"
JOINTS = [
    "torso_lift_joint",
    "arm_1_joint",
    "arm_2_joint",
    "arm_3_joint",
    "arm_4_joint",
    "arm_5_joint",
    "arm_6_joint",
    "arm_7_joint",
]
HOME = np.array([0.15, 0.2, -1.34, -0.2, 1.94, -1.57, 1.37, 0.0])
FRAME = "arm_7_link"
OFFSET = np.array([0.10, -0.15, 0.10])
YAW = math.radians(30.0)
MOVE = 4.0
DT = 0.002
TICKS = 2500


def min_jerk(t):
    """s(t) of the minimum-jerk path, 0 at t = 0 and 1 from t = MOVE on."""
    u = min(max(t / MOVE, 0.0), 1.0)
    return u**3 * (10.0 - 15.0 * u + 6.0 * u**2)


def rz(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def target(p0, r0, t):
    """The pose of the path at time t: (position, rotation matrix)."""
    s = min_jerk(t)
    return p0 + s * OFFSET, rz(s * YAW) @ r0


def urdf_for_pinocchio():
    """The bundled URDF as urdfdom (pinocchio's parser) reads it: `version="1.0"` in place of
    1.2 (urdfdom accepts only 1.0) and the collision elements dropped (urdfdom knows no
    `capsule`). Kinematics and limits are unchanged. Returns the path of a temporary copy."""
    text = URDF.read_text()
    text = re.sub(r'(<robot [^>]*)version="1\.2"', r'\1version="1.0"', text)
    text = re.sub(r"<collision>.*?</collision>", "", text, flags=re.S)
    f = tempfile.NamedTemporaryFile("w", suffix=".urdf", delete=False)
    f.write(text)
    f.close()
    return f.name


def rotation_error(r, r_goal):
    """The angle of r_goal^T r, rad."""
    c = (np.trace(r_goal.T @ r) - 1.0) / 2.0
    return math.acos(min(1.0, max(-1.0, c)))
