"""Shared fixtures: the SCARA and its derivation, computed once per test session."""
import pytest
from generated_code import c, py  # noqa: F401  (fixtures: the generated C library and Python module)

from derive.algorithms.dynamics import derive_dynamics
from derive.algorithms.ik.scara import scara_inverse_kinematics
from derive.padhy1992.errata import derived_quantities
from derive.padhy1992.scara import scara


@pytest.fixture(scope="session")
def robot():
    return scara()


@pytest.fixture(scope="session")
def dynamics(robot):
    return derive_dynamics(robot)


@pytest.fixture(scope="session")
def ik(robot):
    return scara_inverse_kinematics(robot)


@pytest.fixture(scope="session")
def derived(robot, dynamics):
    return derived_quantities(robot, dynamics)
