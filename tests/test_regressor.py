"""The generated base regressor and base parameters of every shipped robot and of a URDF arm: its
columns are those of Pinocchio's standard regressor (computeJointTorqueRegressor, moved into the
description's link frames, with friction and armature columns) that derive.base_parameters keeps,
and regressor(q, qd, qdd, p) @ base_parameters(p) is inverse_dynamics in C and Python, batched."""
import numpy as np
import pytest
import reference as ref
from numerics import rel_err
from paths import ROOT
from test_derivatives import c_outputs
from test_robots import SHIPPED

from derive.algorithms import placement
from derive.algorithms.regressor import regressor_candidates, robot_base_parameters
from derive.identification import pinocchio_standard_regressor
from derive.readers.toml import load
from derive.simplification import operation_counts

RTOL = 1e-9


@pytest.mark.parametrize("name", SHIPPED)
def test_the_generated_regressor_is_pinocchios_with_the_base_columns(name, generated):
    robot, py, lib = generated(name)
    n, base = robot.n, robot_base_parameters(robot)
    rng = np.random.default_rng(len(name))
    assert py.NB == base.nb and py.BASE_PARAM_NAMES == base.names
    for _ in range(3):  # parameter sets: the geometry changes Y, the inertia only beta
        p = ref.random_chain_parameters(rng, robot)
        pv = np.array([p[k] for k in py.PARAM_NAMES])
        model, _ = ref.pinocchio_model(robot, p)
        standard = pinocchio_standard_regressor(model)
        q, qd, qdd = rng.uniform(-np.pi, np.pi, (3, 5, n))
        y = py.regressor(q, qd, qdd, p)
        assert y.shape == (5, n, base.nb)
        assert rel_err(y, standard(q, qd, qdd)[..., list(base.independent)]) < RTOL
        beta = py.base_parameters(p)
        assert rel_err(np.einsum("...ij,j->...i", y, beta), py.inverse_dynamics(q, qd, qdd, p)) < RTOL
        y_c, = c_outputs(lib, f"{name}_regressor", (pv, q[0], qd[0], qdd[0]), (n * base.nb,))
        beta_c, = c_outputs(lib, f"{name}_base_parameters", (pv,), (base.nb,))
        assert rel_err(y_c.reshape(n, base.nb), y[0]) < RTOL and rel_err(beta_c, beta) < RTOL


def test_the_regressor_reads_no_inertial_parameter(generated):
    # identification exists to replace the inertial values: Y_b must not depend on them
    robot, py, _ = generated("scara")
    rng = np.random.default_rng(3)
    p, other = (ref.random_chain_parameters(rng, robot) for _ in range(2))
    geometry = {k: p[k] for k in ("l1", "l2", "d2", "g")}
    q, qd, qdd = rng.normal(size=(3, robot.n))
    assert np.array_equal(py.regressor(q, qd, qdd, p), py.regressor(q, qd, qdd, {**other, **geometry}))


@pytest.mark.slow  # a whole derivation (5 s)
@pytest.mark.xdist_group("craig3")  # shares the derivation with test_robots' (tests/derivations.py)
def test_float_rotations_with_symbolic_lengths_get_no_regressor_but_everything_else(tmp_path, derivations):
    # Craig's 3-joint arm with a pi/3 offset (sin = 0.866..., a float) and symbolic lengths: no exact
    # path and no numeric one for the base parameters, so no regressor; the rest is generated
    from test_robots import MODIFIED

    path = tmp_path / "craig3.toml"
    path.write_text(MODIFIED)
    files = derivations.files(path)
    code = files["python/craig3.py"]
    assert "def regressor(" not in code and "NB =" not in code and "CRAIG3_NB" not in files["c/craig3.h"]
    assert "def inverse_dynamics_derivatives(" in code and "def coriolis_matrix(" in code


def test_khalils_recursion_beats_forward_mode_on_the_puma():
    # the candidates are forward mode over the whole recursion, then Khalil's (each kept column a
    # link load read on the ancestors' axes): 496 and 393 multiplications when it was written
    robot = load(ROOT / "derive" / "robots" / "puma560.toml").robot
    forward, khalil = (operation_counts([e for _, e in t] + list(o))["mul"]
                       for t, o in regressor_candidates(robot, placement.chain(robot)))
    assert khalil < forward and khalil <= 400, (forward, khalil)
