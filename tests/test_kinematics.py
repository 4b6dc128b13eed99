"""Forward kinematics and the geometric Jacobian against the contract's closed forms and against
differentiation of the arm matrix (a second method)."""
import sympy as sp

from derive.algorithms.kinematics import arm_matrix, frame_transforms, geometric_jacobian, link_transforms, origin, rotation
from derive.padhy1992.scara import d2, l1, l2, q1, q2, q3, q4
from derive.simplification import diff_joint, equal, normal_matrix


def test_arm_matrix_is_the_contract_tool_pose(robot):
    t = arm_matrix(robot)
    yaw = q1 + q2 + q4
    expected = sp.Matrix([
        [sp.cos(yaw), -sp.sin(yaw), 0, l1 * sp.cos(q1) + l2 * sp.cos(q1 + q2)],
        [sp.sin(yaw), sp.cos(yaw), 0, l1 * sp.sin(q1) + l2 * sp.sin(q1 + q2)],
        [0, 0, 1, -d2 - q3],
        [0, 0, 0, 1],
    ])
    for i in range(4):
        for j in range(4):
            assert equal(t[i, j], expected[i, j], robot), (i, j)


def test_prismatic_joint_lowers_the_tool(robot):
    # d3 > 0 lowers the tool: pz decreases with q3 (contract)
    assert sp.diff(arm_matrix(robot)[2, 3], q3) == -1
    assert origin(link_transforms(robot)[2]) == sp.Matrix([0, 0, -q3])


def test_frames_chain_to_the_arm_matrix(robot):
    frames = frame_transforms(robot)
    assert frames[0] == sp.eye(4)
    product = normal_matrix(sp.Matrix(frames[2]) * link_transforms(robot)[2] * link_transforms(robot)[3], robot)
    assert normal_matrix(product - arm_matrix(robot), robot).is_zero_matrix


def test_jacobian_equals_derivative_of_the_arm_matrix(robot):
    # J_v = d p / d q and [J_w]x = (dR/dq) R^T, column by column: differentiation, not cross products
    t = arm_matrix(robot)
    p, r = origin(t), rotation(t)
    jac = geometric_jacobian(robot)
    for j in range(robot.n):
        dp = p.applyfunc(lambda e, j=j: diff_joint(e, robot, j))
        skew = normal_matrix(r.applyfunc(lambda e, j=j: diff_joint(e, robot, j)) * r.T, robot)
        w = sp.Matrix([skew[2, 1], skew[0, 2], skew[1, 0]])
        assert normal_matrix(jac[:3, j] - dp, robot).is_zero_matrix, j
        assert normal_matrix(jac[3:, j] - w, robot).is_zero_matrix, j


def test_jacobian_of_a_point_on_link_2(robot):
    point = sp.Matrix(sp.symbols("u v w", real=True))
    frames = frame_transforms(robot)
    p = origin(frames[2]) + rotation(frames[2]) * point
    jac = geometric_jacobian(robot, link=2, point=point)
    for j in range(robot.n):
        dp = p.applyfunc(lambda e, j=j: diff_joint(e, robot, j))
        assert normal_matrix(jac[:3, j] - dp, robot).is_zero_matrix, j
    assert jac[:, 2:].is_zero_matrix
