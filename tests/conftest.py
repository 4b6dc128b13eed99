"""Shared fixtures: the SCARA and its derivation, computed once per test session, and the run's shared
derivations of description files (tests/derivations.py)."""
import os

import pytest
from derivations import Derivations
from generated_code import c, generated, py  # noqa: F401  (fixtures: the generated C libraries and Python modules)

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


@pytest.fixture(scope="session")
def derivations(tmp_path_factory):
    """The run's derivations of description files, one folder for all xdist workers (each worker's base
    temporary folder is a child of the run's)."""
    base = tmp_path_factory.getbasetemp()
    if os.environ.get("PYTEST_XDIST_WORKER"):
        base = base.parent
    return Derivations(base / "derivations")
