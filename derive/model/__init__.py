"""The robot model: frozen data (links, joints, inertial parameters) and its checks (`robot`), the
inertia algebra (`inertia`) and the rotations and DH transforms (`frames`)."""
from derive.model.inertia import INERTIA_FIELDS, NSL, STANDARD_FIELDS, standard_names
from derive.model.robot import (
    LINK_FIELDS,
    PRISMATIC,
    REVOLUTE,
    JointOrigin,
    Link,
    ModelError,
    Robot,
    check_inertial,
    check_parameters,
    expression,
    inertial_defect,
    link_symbols,
    nearest_physical_inertia,
    symbolic_link,
)

__all__ = ["INERTIA_FIELDS", "LINK_FIELDS", "NSL", "PRISMATIC", "REVOLUTE", "STANDARD_FIELDS", "JointOrigin", "Link",
           "ModelError", "Robot", "check_inertial", "check_parameters", "expression", "inertial_defect",
           "link_symbols", "nearest_physical_inertia", "standard_names", "symbolic_link"]
