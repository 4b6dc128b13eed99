"""Every bad input of issue 6, one test each: the robot model API (derive.model), the generated numpy
module and the generated C (through ctypes). Each test asserts the error type (or the C return
code, with the output left untouched) and that the message names the problem.

Already covered in tests/test_model.py and not repeated here: unknown joint type 'X', zero, negative
and infinite mass of a link, a diagonal inertia that is not positive semi-definite or breaks the
triangle inequality, wrong com / inertia lengths, a non-affine joint slot, stray symbols,
duplicated parameters, missing / unknown / NaN entries of check_parameters.
Not expressible in the model API (so not tested until description files exist): an inertia tensor
that is not symmetric (the model takes the six entries Ixx, Ixy, Ixz, Iyy, Iyz, Izz) and a DH row
with a wrong number of entries (theta, d, a, alpha are separate fields).
"""
import math
import re

import numpy as np
import pytest
import reference as ref
import sympy as sp
from generated_code import SCARA_INVALID_INPUT, SCARA_NON_PHYSICAL, SCARA_OK, SCARA_SINGULAR, SCARA_UNREACHABLE, vector

from derive.model import Link, ModelError, Robot, check_inertial, check_parameters
from derive.padhy1992.scara import PARAM_NAMES, scara

q = sp.Symbol("q1", real=True)
ZERO = np.zeros(4)
INT_MAX, INT_MIN = 2 ** 31 - 1, -2 ** 31


def numeric_link(**overrides):
    fields = dict(joint="R", q=q, theta=q, d=0, a=1, alpha=0, m=1.0, com=(0, 0, 0),
                  inertia=(1.0, 0, 0, 1.0, 0, 1.0))
    fields.update(overrides)
    return Link(**fields)


def robot_of(*links, parameters=(), gravity=(0, 0, -9.81)):
    return Robot(name="test", links=links, gravity=gravity, parameters=parameters)


def model_values(**overrides):
    """A valid numeric parameter set for derive's SCARA, with overrides."""
    values = {name: 0.0 for name in PARAM_NAMES}
    values.update(l1=0.35, l2=0.3, d2=0.1, g=9.81)
    for i in range(1, 5):
        values.update({f"m{i}": 1.0, f"Ixx{i}": 0.01, f"Iyy{i}": 0.01, f"Izz{i}": 0.01})
    values.update(overrides)
    return values


@pytest.fixture(scope="module")
def scara_robot():
    return scara()


@pytest.fixture(scope="module")
def paper(py):
    """The paper's parameters (M singular: link 4 has no inertia and no armature)."""
    return py.paper_params(0.35, 0.3, 0.2, 0.1, 10.0, 5.0, 0.5, 0.5)


@pytest.fixture(scope="module")
def physical():
    """Random physical parameters, no body on the triangle inequality's boundary."""
    return ref.random_parameters(np.random.default_rng(6))


@pytest.fixture(scope="module")
def regular(paper):
    """The paper's parameters with a little armature on joint 4: M regular."""
    return {**paper, "Ia4": 1e-3, "fv1": 0.1, "fc2": 0.2}


def assert_untouched(out):
    assert np.isnan(out).all(), f"output written on failure: {out}"


# ---------------------------------------------------------------------------------------------
# 1. robot descriptions: derive.model
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("field, value", [("m", math.nan), ("m", -math.inf)])
def test_model_non_finite_mass(field, value):
    with pytest.raises(ModelError, match=r"link 1\.m: not a finite real number"):
        robot_of(numeric_link(**{field: value}))


def test_model_zero_mass_in_a_parameter_set(scara_robot):
    with pytest.raises(ModelError, match=r"link 3\.m: mass must be positive, got 0\.0"):
        check_parameters(scara_robot, model_values(m3=0.0))


def test_model_negative_mass_in_check_inertial():
    with pytest.raises(ModelError, match=r"wrist\.m: mass must be positive, got -0\.5"):
        check_inertial("wrist", -0.5, [0.01, 0, 0, 0.01, 0, 0.01])


def test_model_inertia_not_positive_definite_by_its_products():
    # positive diagonal, but the product Ixy makes a negative principal moment
    with pytest.raises(ModelError, match=r"link 1\.inertia: inertia tensor is not positive semi-definite"):
        robot_of(numeric_link(inertia=(1.0, 2.0, 0, 1.0, 0, 1.0)))


def test_model_inertia_not_positive_definite_in_a_parameter_set(scara_robot):
    with pytest.raises(ModelError, match=r"link 2\.inertia: inertia tensor is not positive semi-definite"):
        check_parameters(scara_robot, model_values(Ixy2=0.02))


def test_model_rotated_inertia_breaking_the_triangle_inequality():
    # principal moments (1, 1, 3) turned by 45 degrees about z: every diagonal entry looks harmless
    c45 = math.sqrt(0.5)
    r = np.array([[c45, -c45, 0], [c45, c45, 0], [0, 0, 1]])
    t = r @ np.diag([1.0, 3.0, 1.0]) @ r.T
    with pytest.raises(ModelError, match=r"link 1\.inertia: principal moments .* violate the triangle inequality"):
        robot_of(numeric_link(inertia=(t[0, 0], t[0, 1], t[0, 2], t[1, 1], t[1, 2], t[2, 2])))


@pytest.mark.parametrize("overrides, where", [
    (dict(inertia=(1.0, 0, math.nan, 1.0, 0, 1.0)), "link 1.Ixz"),
    (dict(com=(0, math.inf, 0)), "link 1.cy"),
    (dict(a=math.nan), "link 1.a"),
    (dict(d=-math.inf), "link 1.d"),
    (dict(alpha=sp.I), "link 1.alpha"),
    (dict(theta=q + math.nan), "link 1.theta"),
    (dict(fv=math.nan), "link 1.fv"),
    (dict(fc=math.inf), "link 1.fc"),
    (dict(Ia=math.nan), "link 1.Ia"),
])
def test_model_non_finite_number_names_the_field(overrides, where):
    # (q + nan is nan to sympy, so the joint slot reports "got nan" from its affinity check)
    with pytest.raises(ModelError, match=re.escape(where) + r": (not a finite real number|.*got nan)"):
        robot_of(numeric_link(**overrides))


def test_model_non_finite_gravity():
    with pytest.raises(ModelError, match=r"gravity\[2\]: not a finite real number"):
        robot_of(numeric_link(), gravity=(0, 0, math.nan))


def test_model_non_finite_inertia_in_check_inertial():
    with pytest.raises(ModelError, match=r"link 2\.inertia: mass and inertia must be finite"):
        check_inertial("link 2", 1.0, [1.0, 0, 0, math.inf, 0, 1.0])


@pytest.mark.parametrize("name, value", [("l1", math.inf), ("d2", -math.inf), ("Ia4", math.nan)])
def test_model_non_finite_parameter_value(scara_robot, name, value):
    with pytest.raises(ModelError, match=rf"non-finite parameter\(s\): {name}$"):
        check_parameters(scara_robot, model_values(**{name: value}))


@pytest.mark.parametrize("joint", ["revolute", "", None, "RP"])
def test_model_unknown_joint_type(joint):
    with pytest.raises(ModelError, match=r"link 1: unknown joint type .* \(use 'R' or 'P'\)"):
        robot_of(numeric_link(joint=joint))


def test_model_unknown_joint_type_names_the_right_link():
    q2 = sp.Symbol("q2", real=True)
    with pytest.raises(ModelError, match=r"link 2: unknown joint type 'H'"):
        robot_of(numeric_link(), numeric_link(joint="H", q=q2, theta=q2))


def test_model_duplicated_parameter_name_with_other_assumptions():
    # two different sympy symbols with one name would be one entry of the flat vector
    with pytest.raises(ModelError, match=r"duplicated parameter\(s\) l1"):
        robot_of(numeric_link(a=sp.Symbol("l1", real=True)),
                 parameters=(sp.Symbol("l1", real=True), sp.Symbol("l1", positive=True)))


def test_model_no_links():
    with pytest.raises(ModelError, match=r"robot 'test': no links"):
        robot_of()


def test_model_dh_row_with_a_missing_entry_cannot_be_built():
    # the model API has no list-shaped DH row: a missing entry is a missing keyword
    with pytest.raises(TypeError, match="alpha"):
        Link(joint="R", q=q, theta=q, d=0, a=1, m=1.0, com=(0, 0, 0), inertia=(1.0, 0, 0, 1.0, 0, 1.0))


def test_model_inertia_with_five_entries_in_check_inertial():
    with pytest.raises(ModelError, match=r"link 1.*6"):
        check_inertial("link 1", 1.0, [1.0, 0, 0, 1.0, 0])


@pytest.mark.parametrize("value", ["abc", None])
def test_model_non_numeric_parameter_value(scara_robot, value):
    # text that is no number (or nothing at all): the error names the entry
    with pytest.raises(ModelError, match=r"\bm1\b"):
        check_parameters(scara_robot, model_values(m1=value))


@pytest.mark.parametrize("field", ["a", "m", "inertia"])
def test_model_string_is_never_evaluated(field, tmp_path):
    # issue 6: nothing from a user's description reaches eval/exec/sympify on a string
    marker = tmp_path / "evaluated"
    payload = f"__import__('pathlib').Path({str(marker)!r}).touch() or 1"
    value = (payload, 0, 0, 1.0, 0, 1.0) if field == "inertia" else payload
    where = "link 1.Ixx" if field == "inertia" else f"link 1.{field}"
    try:
        with pytest.raises(ModelError, match=re.escape(where)):
            robot_of(numeric_link(**{field: value}))
    finally:
        assert not marker.exists(), f"the string given as {where} was evaluated"


# ---------------------------------------------------------------------------------------------
# 2. inverse kinematics: generated Python and C
# ---------------------------------------------------------------------------------------------


def _by_how_far(message):
    found = re.search(r"by ([-+0-9.e]+) m", message)
    assert found, f"message does not say by how far: {message}"
    return float(found.group(1))


@pytest.mark.parametrize("r, distance", [(0.7, 0.05), (5.0, 4.35), (0.04, 0.01), (0.0, 0.05)])
def test_ik_unreachable_says_by_how_far(py, c, paper, r, distance):
    pose = [r * 0.6, r * 0.8, -0.2, 0.0]  # annulus [0.05, 0.65]
    with pytest.raises(ValueError, match=r"unreachable pose: planar distance r = .* outside \[0\.05, 0\.65\] m") as err:
        py.inverse_kinematics(pose, paper)
    assert _by_how_far(str(err.value)) == pytest.approx(distance, rel=1e-3)
    for elbow in (1, -1):
        code, out = c.call("inverse_kinematics", vector(py, paper), pose, out_size=4, elbow=elbow)
        assert code == SCARA_UNREACHABLE
        assert_untouched(out)


def test_ik_unreachable_in_a_batch_names_the_index(py, paper):
    poses = np.zeros((2, 3, 4))
    poses[..., 0] = 0.5
    poses[1, 2, 0] = 0.66
    with pytest.raises(ValueError, match=r"unreachable pose at index \(1, 2\).*by 0\.01 m"):
        py.inverse_kinematics(poses, paper)


def _exact_arm(paper, l1, l2):
    # lengths exact in binary, so that poses at r = l1 + l2 or |l1 - l2| lie exactly on the boundary
    return {**paper, "l1": l1, "l2": l2}


@pytest.mark.parametrize("l1, l2, r, q2", [(0.25, 0.5, 0.75, 0.0), (0.5, 0.25, 0.75, 0.0),
                                           (0.5, 0.25, 0.25, math.pi), (0.25, 0.5, 0.25, math.pi)])
def test_ik_exactly_on_the_boundary_both_branches_coincide(py, c, paper, l1, l2, r, q2):
    p = _exact_arm(paper, l1, l2)
    pose = np.array([0.0, r, -0.3, 0.5])  # C2 = +1 or -1 exactly, no rounding
    sols = {e: py.inverse_kinematics(pose, p, e) for e in (1, -1)}
    for elbow, sol in sols.items():
        assert abs(sol[1]) == q2, (elbow, sol)
        t = py.forward_kinematics(sol, p)
        np.testing.assert_allclose(t[:3, 3], pose[:3], rtol=0, atol=1e-15)
        code, sol_c = c.call("inverse_kinematics", vector(py, p), pose, out_size=4, elbow=elbow)
        assert code == SCARA_OK
        np.testing.assert_allclose(sol_c, sol, rtol=0, atol=1e-15)
    wrapped = np.remainder(sols[1] - sols[-1] + math.pi, 2 * math.pi) - math.pi
    np.testing.assert_allclose(wrapped[[0, 1, 3]], 0.0, atol=1e-15)
    assert sols[1][2] == sols[-1][2]


@pytest.mark.parametrize("factor", [1 + 2 ** -52, 1 + 2 ** -50, 1 + 1e-13])
def test_ik_rounding_just_outside_the_outer_boundary_is_clamped(py, c, paper, factor):
    # within REACH_TOLERANCE on C2: the pose counts as stretched, theta2 = 0 on both branches
    p = _exact_arm(paper, 0.25, 0.5)
    pose = [0.75 * factor, 0.0, -0.3, 0.0]
    for elbow in (1, -1):
        sol = py.inverse_kinematics(pose, p, elbow)
        assert sol[1] == 0.0 and sol[0] == 0.0
        code, sol_c = c.call("inverse_kinematics", vector(py, p), pose, out_size=4, elbow=elbow)
        assert code == SCARA_OK and sol_c[1] == 0.0


@pytest.mark.parametrize("px, py_", [(0.0, 0.0), (-0.0, 0.0), (0.0, -0.0), (-0.0, -0.0)])
def test_ik_base_singularity_when_l1_equals_l2_returns_theta1_zero(py, c, paper, px, py_):
    # r = 0 with l1 = l2 (folded arm over the base): theta1 = atan2(0, 0) = 0 by design
    p = {**paper, "l1": 0.3, "l2": 0.3}
    pose = [px, py_, -0.3, 1.0]
    for elbow in (1, -1):
        sol = py.inverse_kinematics(pose, p, elbow)
        assert sol[0] == 0.0 and abs(sol[1]) == math.pi and elbow * math.sin(sol[1]) >= 0
        assert abs(sol[3]) <= math.pi
        t = py.forward_kinematics(sol, p)
        np.testing.assert_allclose(t[:3, 3], [0.0, 0.0, -0.3], atol=1e-16)
        code, sol_c = c.call("inverse_kinematics", vector(py, p), pose, out_size=4, elbow=elbow)
        assert code == SCARA_OK
        np.testing.assert_array_equal(sol_c, sol)


@pytest.mark.parametrize("k", range(4))
@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_ik_non_finite_pose(py, c, regular, k, bad):
    pose = np.array([0.4, 0.2, -0.3, 0.5])
    pose[k] = bad
    with pytest.raises(ValueError, match=r"pose contains non-finite values"):
        py.inverse_kinematics(pose, regular)
    code, out = c.call("inverse_kinematics", vector(py, regular), pose, out_size=4, elbow=1)
    assert code == SCARA_INVALID_INPUT
    assert_untouched(out)


@pytest.mark.parametrize("elbow", [0, 2, -2, 0.5, "1", None, math.nan, np.array([1, -1])])
def test_ik_bad_elbow_python(py, regular, elbow):
    with pytest.raises(ValueError, match=r"elbow must be \+1 or -1"):
        py.inverse_kinematics([0.4, 0.2, -0.3, 0.5], regular, elbow)


@pytest.mark.parametrize("elbow", [0, 2, -2, INT_MAX, INT_MIN])
def test_ik_bad_elbow_c(py, c, regular, elbow):
    code, out = c.call("inverse_kinematics", vector(py, regular), [0.4, 0.2, -0.3, 0.5], out_size=4, elbow=elbow)
    assert code == SCARA_INVALID_INPUT
    assert_untouched(out)


@pytest.mark.parametrize("name", ["l1", "l2", "d2", "m4"])
def test_ik_non_finite_parameter(py, c, regular, name):
    p = {**regular, name: math.nan}
    with pytest.raises(ValueError, match=rf"non-finite parameter\(s\): {name}$"):
        py.inverse_kinematics([0.4, 0.2, -0.3, 0.5], p)
    code, out = c.call("inverse_kinematics", vector(py, p), [0.4, 0.2, -0.3, 0.5], out_size=4, elbow=1)
    assert code == SCARA_INVALID_INPUT
    assert_untouched(out)


# ---------------------------------------------------------------------------------------------
# 3. forward dynamics with a singular, ill-conditioned or indefinite mass matrix
# ---------------------------------------------------------------------------------------------


def test_fd_singular_under_the_paper_parameters(py, c, paper):
    with pytest.raises(ValueError, match=r"mass matrix is singular"):
        py.forward_dynamics([0.1, 0.2, 0.1, 0.3], [1, 2, 0, 1], [1, 1, 1, 1], paper)
    code, out = c.call("forward_dynamics", vector(py, paper), [0.1, 0.2, 0.1, 0.3], [1, 2, 0, 1], [1, 1, 1, 1],
                       out_size=4)
    assert code == SCARA_SINGULAR
    assert_untouched(out)


@pytest.mark.parametrize("ia4", [1e-14, 1e-17, 5e-324])
def test_fd_ill_conditioned_mass_matrix_is_refused(py, c, paper, ia4):
    # link 4 has only a tiny armature: pivot far below PIVOT_TOLERANCE of the largest diagonal entry
    p = {**paper, "Ia4": ia4}
    with pytest.raises(ValueError, match=r"mass matrix is singular"):
        py.forward_dynamics(ZERO, ZERO, [0, 0, 0, 1], p)
    code, out = c.call("forward_dynamics", vector(py, p), ZERO, ZERO, [0, 0, 0, 1], out_size=4)
    assert code == SCARA_SINGULAR
    assert_untouched(out)


def test_fd_indefinite_mass_matrix_is_refused(py, c, paper):
    p = {**paper, "Ia4": -1e-3}  # a negative armature: M is not positive definite
    with pytest.raises(ValueError, match=r"not positive definite"):
        py.forward_dynamics(ZERO, ZERO, ZERO, p)
    code, out = c.call("forward_dynamics", vector(py, p), ZERO, ZERO, ZERO, out_size=4)
    assert code == SCARA_SINGULAR
    assert_untouched(out)


def test_mass_matrix_inverse_and_fd_derivatives_singular_under_the_paper_parameters(py, c, paper):
    q, qd, tau = [0.1, 0.2, 0.1, 0.3], [1, 2, 0, 1], [1, 1, 1, 1]
    named = r"mass matrix is singular: nothing joint 4 moves has inertia about its axis; give Izz4 or Ia4 > 0"
    with pytest.raises(ValueError, match=named):
        py.mass_matrix_inverse(q, paper)
    with pytest.raises(ValueError, match=named):
        py.mass_matrix_inverse(np.zeros((3, 4)), paper)
    with pytest.raises(ValueError, match=named):
        py.forward_dynamics_derivatives(q, qd, tau, paper)
    with pytest.raises(ValueError, match=named):
        py.forward_dynamics_derivatives(np.zeros((3, 4)), np.zeros((3, 4)), np.zeros((3, 4)), paper)
    code, out = c.call("mass_matrix_inverse", vector(py, paper), q, out_size=16)
    assert code == SCARA_SINGULAR
    assert_untouched(out)


def test_fd_names_the_joint_on_both_paths(py, paper):
    named = r"mass matrix is singular: nothing joint 4 moves has inertia about its axis; give Izz4 or Ia4 > 0"
    with pytest.raises(ValueError, match=named):
        py.forward_dynamics([0.1, 0.2, 0.1, 0.3], [1, 2, 0, 1], [1, 1, 1, 1], paper)
    with pytest.raises(ValueError, match=named):
        py.forward_dynamics(np.zeros((3, 4)), np.zeros((3, 4)), np.zeros((3, 4)), paper)


def test_mass_matrix_inverse_non_finite_input(py, c, regular):
    with pytest.raises(ValueError, match=r"^q contains non-finite values"):
        py.mass_matrix_inverse([0, math.nan, 0, 0], regular)
    code, out = c.call("mass_matrix_inverse", vector(py, regular), [0, math.nan, 0, 0], out_size=16)
    assert code == SCARA_INVALID_INPUT
    assert_untouched(out)


def test_fd_singular_in_a_batch(py, regular):
    qs = np.zeros((3, 4))
    p = {**regular, "Ia4": 0.0}
    with pytest.raises(ValueError, match=r"mass matrix is singular"):
        py.forward_dynamics(qs, qs, qs, p)


@pytest.mark.parametrize("arg", ["q", "qd", "tau"])
@pytest.mark.parametrize("bad", [math.nan, math.inf])
def test_fd_non_finite_input(py, c, regular, arg, bad):
    args = {"q": np.zeros(4), "qd": np.zeros(4), "tau": np.zeros(4)}
    args[arg][2] = bad
    with pytest.raises(ValueError, match=rf"^{arg} contains non-finite values"):
        py.forward_dynamics(args["q"], args["qd"], args["tau"], regular)
    code, out = c.call("forward_dynamics", vector(py, regular), args["q"], args["qd"], args["tau"], out_size=4)
    assert code == SCARA_INVALID_INPUT
    assert_untouched(out)


def test_fd_non_finite_parameter_c(py, c, regular):
    code, out = c.call("forward_dynamics", vector(py, {**regular, "Izz2": math.inf}), ZERO, ZERO, ZERO, out_size=4)
    assert code == SCARA_INVALID_INPUT
    assert_untouched(out)


@pytest.mark.parametrize("qd, tau", [(0.0, 1e308), (1e160, 0.0)])
def test_fd_overflowing_result_is_never_returned(py, c, regular, qd, tau):
    # finite inputs whose accelerations overflow: an error, never inf or NaN
    qd, tau = np.full(4, qd), np.full(4, tau)
    code, out = c.call("forward_dynamics", vector(py, regular), ZERO, qd, tau, out_size=4)
    assert code != SCARA_OK
    assert_untouched(out)
    with np.errstate(all="ignore"):
        try:
            qdd = py.forward_dynamics(ZERO, qd, tau, regular)
        except ValueError as err:
            assert re.search(r"non-finite|overflow", str(err)), err
            return
    pytest.fail(f"forward_dynamics returned {qdd} for finite inputs")


# ---------------------------------------------------------------------------------------------
# 4. the generated Python API: shapes, batches, parameter mappings
# ---------------------------------------------------------------------------------------------

CALLS = {  # function -> its array arguments, in order (p comes last)
    "forward_kinematics": ("q",), "jacobian": ("q",), "mass_matrix": ("q",), "gravity": ("q",),
    "inverse_dynamics": ("q", "qd", "qdd"), "nonlinear_effects": ("q", "qd"),
    "forward_dynamics": ("q", "qd", "tau"), "inverse_kinematics": ("pose",),
}
WRONG_ARGUMENTS = [(fn, arg) for fn, args in CALLS.items() for arg in args]


def _call(py, fn, p, **arrays):
    args = [arrays.get(name, np.zeros(4)) for name in CALLS[fn]]
    if fn == "inverse_kinematics":
        args = [arrays.get("pose", np.array([0.4, 0.2, -0.3, 0.5]))]
    return getattr(py, fn)(*args, p)


@pytest.mark.parametrize("fn, arg", WRONG_ARGUMENTS)
@pytest.mark.parametrize("shape", [(3,), (), (4, 3), (2, 5)])
def test_py_wrong_shape(py, regular, fn, arg, shape):
    with pytest.raises(ValueError, match=rf"^{arg} must have shape \(\.\.\., 4\), got {re.escape(str(shape))}"):
        _call(py, fn, regular, **{arg: np.zeros(shape)})


@pytest.mark.parametrize("fn", [f for f, args in CALLS.items() if len(args) > 1])
def test_py_mismatched_batch_shapes(py, regular, fn):
    first, second = CALLS[fn][:2]
    arrays = {first: np.zeros((5, 4)), second: np.zeros((3, 4))}
    with pytest.raises(ValueError, match=rf"batch shapes do not broadcast: {first} \(5, 4\), {second} \(3, 4\)"):
        _call(py, fn, regular, **arrays)


def test_py_batch_shapes_that_broadcast_are_accepted(py, regular):
    tau = py.inverse_dynamics(np.zeros((2, 1, 4)), np.zeros((3, 4)), np.zeros(4), regular)
    assert tau.shape == (2, 3, 4)


@pytest.mark.parametrize("fn", list(CALLS))
@pytest.mark.parametrize("bad", [math.nan, -math.inf])
def test_py_non_finite_array(py, regular, fn, bad):
    arg = CALLS[fn][-1]
    value = np.array([0.4, 0.2, -0.3, 0.5])
    value[1] = bad
    with pytest.raises(ValueError, match=rf"^{arg} contains non-finite values"):
        _call(py, fn, regular, **{arg: value})


@pytest.mark.parametrize("fn", list(CALLS) + ["check_parameters", "grouped_parameters"])
def test_py_missing_parameter(py, regular, fn):
    p = {k: v for k, v in regular.items() if k not in ("m2", "Izz4")}
    with pytest.raises(ValueError, match=r"^missing parameter\(s\): m2, Izz4$"):
        getattr(py, fn)(p) if fn in ("check_parameters", "grouped_parameters") else _call(py, fn, p)


@pytest.mark.parametrize("fn", list(CALLS) + ["check_parameters", "grouped_parameters"])
def test_py_unknown_parameter(py, regular, fn):
    p = {**regular, "m5": 1.0, "Izz": 0.1}
    with pytest.raises(ValueError, match=r"^unknown parameter\(s\): Izz, m5$"):
        getattr(py, fn)(p) if fn in ("check_parameters", "grouped_parameters") else _call(py, fn, p)


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
@pytest.mark.parametrize("name", ["l1", "g", "Ixy3", "Ia4"])
def test_py_non_finite_parameter(py, regular, name, bad):
    with pytest.raises(ValueError, match=rf"^non-finite parameter\(s\): {name}$"):
        py.inverse_dynamics(ZERO, ZERO, ZERO, {**regular, name: bad})


@pytest.mark.parametrize("p", [None, 3.0, [0.1] * 56])
def test_py_parameters_not_a_mapping(py, p):
    # a list of 56 values is iterable, so it is read as a set of names: all of them missing
    with pytest.raises(ValueError, match=r"p must be a mapping|missing parameter\(s\): l1, l2"):
        py.gravity(ZERO, p)


@pytest.mark.parametrize("value", ["abc", None, np.array([1.0, 2.0])])
def test_py_non_numeric_parameter_value(py, regular, value):
    with pytest.raises(ValueError, match=r"\bm2\b"):
        py.gravity(ZERO, {**regular, "m2": value})


def test_py_grouped_parameters_wrong_shape_and_non_finite(py, regular):
    beta = py.grouped_parameters(regular)
    ng = py.NG
    with pytest.raises(ValueError, match=rf"beta must have shape \({ng},\).*got \({ng - 1},\)"):
        py.inverse_dynamics_grouped(ZERO, ZERO, ZERO, beta[:-1])
    with pytest.raises(ValueError, match=r"beta contains non-finite values"):
        py.inverse_dynamics_grouped(ZERO, ZERO, ZERO, np.where(np.arange(ng) == 3, np.nan, beta))


@pytest.mark.parametrize("overrides, link, words", [
    ({"m3": 0.0}, 3, "mass m3 must be positive"),
    ({"m1": -1.0}, 1, "mass m1 must be positive"),
    ({"Ixy2": 100.0}, 2, "not positive semi-definite"),
    ({"Izz4": 1.0, "Ixx4": 0.1, "Iyy4": 0.1, "Ixy4": 0.0, "Ixz4": 0.0, "Iyz4": 0.0}, 4, "triangle inequality"),
])
def test_check_parameters_non_physical(py, c, physical, overrides, link, words):
    p = {**physical, **overrides}
    with pytest.raises(ValueError, match=rf"^link {link}: .*{words}"):
        py.check_parameters(p)
    assert c.check_parameters(vector(py, p)) == (SCARA_NON_PHYSICAL, link)


def test_check_parameters_non_finite_c(py, c, physical):
    assert c.check_parameters(vector(py, {**physical, "cx2": math.nan})) == (SCARA_INVALID_INPUT, 0)


def test_check_parameters_accepts_thin_rods_and_point_masses(py, c, paper):
    # the paper's own assumptions are physical (a thin rod sits on the triangle inequality's
    # boundary): both the Python and the C check must accept them, like derive.model does
    py.check_parameters(paper)
    assert c.check_parameters(vector(py, paper)) == (SCARA_OK, 0)
