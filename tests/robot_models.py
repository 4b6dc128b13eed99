"""Numeric models of shipped robots for the identification tests and notebook: a physically valid
parameter set, the Pinocchio model built from the description file (tests/reference.py, as
tests/test_robots.py does), joint limits, and the `derive.identification` stand-in on top."""
from __future__ import annotations

import numpy as np
import reference as ref
from generated_code import import_module_from
from paths import GENERATED

from derive.identification import model_from_generated, numeric_model
from derive.identification.excitation import Limits
from derive.readers.toml import ROBOTS, load


def scara_parameters() -> dict:
    """The README's example arm (l1 = 0.35 m, l2 = 0.3 m, d2 = 0.1 m; 10, 5, 0.5, 0.5 kg) made a real
    one: links 1 and 2 as boxes 0.08 x 0.05 m across with their centre of mass near the middle (the
    frame sits at the far end, cx = -l/2), link 3 a 0.2 m quill, link 4 a small tool flange, friction
    and armature of geared motors (Ia = J_rotor G^2)."""
    p = {"l1": 0.35, "l2": 0.3, "d2": 0.1, "g": 9.81}

    def box(m, x, y, z):
        return (m * (y * y + z * z) / 12, m * (x * x + z * z) / 12, m * (x * x + y * y) / 12)

    links = [  # m, com, box size, fv, fc, Ia
        (10.0, (-0.175, 0.004, 0.02), (0.35, 0.08, 0.05), 2.0, 1.5, 0.3),
        (5.0, (-0.15, -0.003, 0.1), (0.3, 0.08, 0.05), 1.2, 0.8, 0.1),
        (0.5, (0.0, 0.0, 0.1), (0.02, 0.02, 0.2), 15.0, 4.0, 0.05),
        (0.5, (0.002, 0.001, 0.01), (0.06, 0.06, 0.02), 0.05, 0.03, 0.002),
    ]
    for i, (m, com, size, fv, fc, ia) in enumerate(links, start=1):
        ixx, iyy, izz = box(m, *size)
        p.update({f"m{i}": m, f"cx{i}": com[0], f"cy{i}": com[1], f"cz{i}": com[2], f"Ixx{i}": ixx, f"Ixy{i}": 0.0,
                  f"Ixz{i}": 0.0, f"Iyy{i}": iyy, f"Iyz{i}": 0.0, f"Izz{i}": izz, f"fv{i}": fv, f"fc{i}": fc,
                  f"Ia{i}": ia})
    return p


# Corke and Armstrong-Helouvry (1994) via the Robotics Toolbox: viscous B and Coulomb Tc (positive) at the
# motor, reflected through the gear ratios G (fv = B G^2, fc = Tc G)
PUMA_GEAR = (62.6111, 107.815, 53.7063, 76.0364, 71.923, 76.686)
PUMA_B = (1.48e-3, 0.817e-3, 1.38e-3, 71.2e-6, 82.6e-6, 36.7e-6)
PUMA_TC = (0.395, 0.126, 0.132, 11.2e-3, 9.26e-3, 3.96e-3)


def puma_parameters() -> dict:
    p = {"g": 9.81}
    for i, (g, b, tc) in enumerate(zip(PUMA_GEAR, PUMA_B, PUMA_TC), start=1):
        p.update({f"fv{i}": b * g * g, f"fc{i}": tc * g})
    return p


PARAMETERS = {"scara": scara_parameters, "puma560": puma_parameters}

LIMITS = {  # positions (rad or m), |velocity|, |acceleration|
    "scara": Limits(lower=np.array([-2.0, -2.4, 0.02, -3.0]), upper=np.array([2.0, 2.4, 0.18, 3.0]),
                    velocity=np.array([2.0, 3.0, 0.4, 5.0]), acceleration=np.array([8.0, 12.0, 2.0, 20.0])),
    "puma560": Limits(lower=np.radians([-160, -225, -45, -110, -100, -266]),
                      upper=np.radians([160, 45, 225, 170, 100, 266]), velocity=np.array([1.5, 1.5, 1.5, 3.0, 3.0, 3.0]),
                      acceleration=np.array([4.0, 4.0, 4.0, 10.0, 10.0, 10.0])),
}


def shipped(name: str, seed: int = 0):
    """(IdentificationModel, Limits, params) of a shipped robot with the parameters above, from the
    numeric stand-in (Pinocchio's regressor reduced by QR): the reference for the generated one."""
    robot = load(ROBOTS / f"{name}.toml").robot
    params = PARAMETERS[name]()
    chain = ref.numeric_chain(robot, params)
    model, _ = ref.pinocchio_model(chain, None)
    fv, fc = [lk.fv for lk in chain.links], [lk.fc for lk in chain.links]
    return numeric_model(model, fv, fc, seed=seed), LIMITS[name], params


def shipped_generated(name: str):
    """(IdentificationModel, Limits, params) of a shipped robot from its generated module's regressor and
    base parameters (generated/python/<name>.py), as a user identifies it."""
    module = import_module_from(GENERATED / "python" / f"{name}.py", f"{name}_identification")
    params = PARAMETERS[name]()
    return model_from_generated(module, params), LIMITS[name], params
