"""The URDFs of example-robot-data (a data-only wheel, a dev extra) that the URDF tests derive, and
Pinocchio models built from the same files: the reference the generated code is checked against."""
from importlib import metadata

import numpy as np
import pinocchio as pin
from generated_code import unavailable

# name: (path under example-robot-data's robots/, options of derive.readers.urdf.load_urdf)
URDFS = {
    "ur5": ("ur_description/urdf/ur5_robot.urdf", {}),
    "ur10": ("ur_description/urdf/ur10_robot.urdf", {"tip": "tool0"}),
    "xarm7": ("xarm_description/urdf/xarm7.urdf", {}),
    "z1": ("z1_description/urdf/z1.urdf", {}),
    "so100": ("so_arm_description/urdf/so100.urdf", {}),
    "kinova": ("kinova_description/robots/kinova.urdf", {}),
    "double_pendulum": ("double_pendulum_description/urdf/double_pendulum.urdf", {}),
    "panda": ("panda_description/urdf/panda.urdf", {"lock": ["panda_finger_joint1", "panda_finger_joint2"]}),
}

# Robots as they are (issue 24): each was refused for a link with no say in its chain's dynamics (a
# fixed base's inertia, a sensor off the chain, a number below 1e-30); HyQ's foot, lumped into the
# lower leg, breaks the triangle inequality and is kept as written, as Pinocchio keeps it.
_GRIPPER = [f"{s}_gripper_{f}_joint" for s in "lr" for f in ("l_finger", "r_finger", "l_parallel_root",
                                                              "r_parallel_root", "l_finger_tip", "r_finger_tip")]
_PR2_LEFT_ARM = [f"l_{j}_joint" for j in ("shoulder_pan", "shoulder_lift", "upper_arm_roll", "elbow_flex",
                                          "forearm_roll", "wrist_flex", "wrist_roll")]
_TIAGO_HAND = ([f"hand_{f}_joint" for f in ("thumb", "index", "mrl")]
               + [f"hand_{f}_{kind}_{k}_joint" for f in ("thumb", "index", "middle", "ring", "little")
                  for k in range(1, 3 if f == "thumb" else 4) for kind in ("virtual", "flex")]
               + [f"hand_{f}_abd_joint" for f in ("thumb", "index", "middle", "ring", "little")])
_ICUB_OFF = ["neck_pitch", "neck_roll", "neck_yaw"] + [f"r_{j}" for j in ("shoulder_pitch", "shoulder_roll",
                                                                          "shoulder_yaw", "elbow", "wrist_prosup",
                                                                          "wrist_pitch", "wrist_yaw")]
_OTHER_LEGS = {"anymal": [f"{leg}_{j}" for leg in ("RF", "LH", "RH") for j in ("HAA", "HFE", "KFE")],
               "hyq": [f"{leg}_{j}_joint" for leg in ("rf", "lh", "rh") for j in ("haa", "hfe", "kfe")]}
AS_THEY_ARE = {
    "pr2_right_arm": ("pr2_description/urdf/pr2.urdf", {
        "base": "torso_lift_link", "tip": "r_wrist_roll_link",
        "lock": ["head_pan_joint", "head_tilt_joint", "laser_tilt_mount_joint", *_PR2_LEFT_ARM, *_GRIPPER]}),
    "tiago_arm": ("tiago_description/robots/tiago.urdf", {
        "base": "torso_lift_link", "tip": "arm_7_link", "lock": ["head_1_joint", "head_2_joint", *_TIAGO_HAND]}),
    "icub_left_arm": ("icub_description/robots/icub.urdf", {"base": "chest", "tip": "l_hand", "lock": _ICUB_OFF}),
    "anymal_c_lf_leg": ("anymal_c_simple_description/urdf/anymal.urdf", {"tip": "LF_FOOT",
                                                                         "lock": _OTHER_LEGS["anymal"]}),
    "hyq_lf_leg": ("hyq_description/robots/hyq_no_sensors.urdf", {"tip": "lf_foot", "lock": _OTHER_LEGS["hyq"]}),
}
ALL_URDFS = {**URDFS, **AS_THEY_ARE}


def urdf_path(relative: str):
    """The file of example-robot-data's robots/ at `relative`; where the wheel is missing, `unavailable`."""
    try:
        root = metadata.distribution("example-robot-data").locate_file("cmeel.prefix/share/example-robot-data/robots")
    except metadata.PackageNotFoundError:
        unavailable("example-robot-data is not installed", "pip install -e .[dev] installs it")
    return root / relative


def pinocchio_reference(path, lock=()) -> tuple:
    """(model, data) of Pinocchio's URDF parser for `path`, with the joints named in `lock` held at
    their neutral configuration (0) by buildReducedModel."""
    model = pin.buildModelFromUrdf(str(path))
    if lock:
        ids = [model.getJointId(name) for name in lock]
        model = pin.buildReducedModel(model, ids, pin.neutral(model))
    return model, model.createData()


def configuration(model, q) -> np.ndarray:
    """Pinocchio's configuration vector for joint angles q: a continuous joint (nq 2) takes (cos, sin)."""
    entries = []
    for joint, angle in zip(model.joints[1:], q):
        entries += [np.cos(angle), np.sin(angle)] if joint.nq == 2 else [angle]
    return np.array(entries)


def pinocchio_chain(path, tip: str, base: str | None = None) -> tuple:
    """(model, data, base_pose): Pinocchio's model of `path` reduced to the joints between the link
    `base` (default: the root) and the link `tip`, every other joint held at its neutral
    configuration (0) by buildReducedModel, and the pose (pin.SE3) of `base` in Pinocchio's world,
    the root link's frame. The derived chain's world is its base link's frame."""
    full = pin.buildModelFromUrdf(str(path))
    # buildReducedModel looks frames up by name, and a link named like a joint (ANYmal's LF_HAA) is
    # ambiguous: such a link's frame gets a name of its own first (no chain's base or tip is one)
    for k, frame in enumerate(full.frames):
        if frame.type == pin.BODY and frame.name in full.names:
            frame.name += " (link)"
            full.frames[k] = frame
    stop = full.frames[full.getFrameId(base, pin.BODY)].parentJoint if base else 0
    keep, joint = set(), full.frames[full.getFrameId(tip, pin.BODY)].parentJoint
    while joint != stop:
        keep.add(joint)
        joint = full.parents[joint]
    locked = [j for j in range(1, full.njoints) if j not in keep]
    model = pin.buildReducedModel(full, locked, pin.neutral(full)) if locked else full
    data = model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    base_pose = data.oMf[model.getFrameId(base, pin.BODY)].copy() if base else pin.SE3.Identity()
    return model, data, base_pose


def screw_axes(model, data, tip: int) -> tuple:
    """(h, offsets, tip0) of a serial chain at q = 0, as EAIK and IK-Geo describe one: each joint's
    axis in the world (the angular rows of the last joint's world Jacobian), the offsets from the base
    to joint 1, from joint to joint and from the last joint to the tip frame, and the tip's pose."""
    q0 = pin.neutral(model)
    pin.computeJointJacobians(model, data, q0)
    pin.framesForwardKinematics(model, data, q0)
    h = pin.getJointJacobian(model, data, model.njoints - 1, pin.WORLD)[3:].T
    o = np.array([data.oMi[j].translation for j in range(1, model.njoints)])
    tip0 = data.oMf[tip].homogeneous.copy()
    return h, np.vstack([o[0], np.diff(o, axis=0), tip0[:3, 3] - o[-1]]), tip0
