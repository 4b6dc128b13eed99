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
