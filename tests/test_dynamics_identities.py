"""Identities between independently derived pieces: the recursion's dtau/dqdd against the
Jacobian-built mass matrix, and the split tau = M qdd + c + g + friction."""
import sympy as sp

from derive.algorithms.dynamics import rnea
from derive.simplification import normal_matrix


def test_dtau_dqdd_is_the_mass_matrix(robot, dynamics):
    # the recursion's joint forces, differentiated, against M built from the link Jacobians
    dtau = dynamics.tau.jacobian(robot.qdd)
    assert normal_matrix(dtau - dynamics.mass_matrix, robot).is_zero_matrix


def test_split_adds_up_and_each_part_has_its_arguments(robot, dynamics):
    qdd = sp.Matrix(robot.qdd)
    total = dynamics.mass_matrix * qdd + dynamics.coriolis_forces + dynamics.gravity + dynamics.friction
    assert normal_matrix(total - dynamics.tau, robot).is_zero_matrix
    rates = set(robot.qd) | set(robot.qdd)
    assert not dynamics.gravity.free_symbols & rates
    assert not dynamics.mass_matrix.free_symbols & rates
    assert not dynamics.coriolis_forces.free_symbols & set(robot.qdd)
    # c is quadratic in the rates: c(q, 2 qd) = 4 c(q, qd)
    doubled = dynamics.coriolis_forces.xreplace({v: 2 * v for v in robot.qd})
    assert normal_matrix(doubled - 4 * dynamics.coriolis_forces, robot).is_zero_matrix


def test_gravity_is_the_recursion_at_rest(robot, dynamics):
    at_rest = rnea(robot, qd=[0] * robot.n, qdd=[0] * robot.n, friction=False).tau
    assert normal_matrix(at_rest - dynamics.gravity, robot).is_zero_matrix
    assert dynamics.gravity[:2, 0].is_zero_matrix and dynamics.gravity[3] == 0  # gravity along the joint axes


def test_armature_enters_the_diagonal_only(robot, dynamics):
    armature = [l.Ia for l in robot.links]
    m = dynamics.mass_matrix
    for i in range(robot.n):
        for j in range(robot.n):
            assert sp.diff(m[i, j], armature[i]) == (1 if i == j else 0)


def test_without_gravity_the_recursion_has_no_g(robot):
    tau = rnea(robot, gravity=False).tau
    assert not tau.has(robot.parameters[3])


def test_barycentric_recursion_is_the_same_dynamics(robot, dynamics):
    from derive.algorithms.dynamics import barycentric_robot

    bary, definitions = barycentric_robot(robot)
    tau = rnea(bary, barycentric=True).tau.xreplace(definitions)
    assert normal_matrix(tau - dynamics.tau, robot).is_zero_matrix


def test_code_rewrites_are_identities(robot, dynamics):
    from derive.simplification import factor_common, hoist_constants

    raw = rnea(robot, simplify_step=lambda v: v).tau
    factored = raw.applyfunc(factor_common)
    assert normal_matrix(factored - dynamics.tau, robot).is_zero_matrix
    hoisted, table = hoist_constants(list(factored), set(robot.parameters))
    back = sp.Matrix(hoisted).xreplace(dict(table))
    assert normal_matrix(back - dynamics.tau, robot).is_zero_matrix
    assert all(e.free_symbols <= set(robot.parameters) for _, e in table)
