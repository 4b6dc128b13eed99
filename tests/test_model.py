"""Invalid robot descriptions and parameter sets are rejected with an error naming the field."""
import math

import pytest
import sympy as sp

from derive.model import Link, ModelError, Robot, check_inertial, check_parameters, symbolic_link
from derive.padhy1992.scara import PARAM_NAMES, g, l1, q1, q2, scara

q = sp.Symbol("q1", real=True)


def numeric_link(**overrides):
    fields = dict(joint="R", q=q, theta=q, d=0, a=1, alpha=0, m=1.0, com=(0, 0, 0),
                  inertia=(1.0, 0, 0, 1.0, 0, 1.0))
    fields.update(overrides)
    return Link(**fields)


def robot_of(*links, parameters=()):
    return Robot(name="test", links=links, gravity=(0, 0, -9.81), parameters=parameters)


def test_contract_parameter_order():
    expected = ["l1", "l2", "d2", "g"] + [f"{f}{i}" for i in range(1, 5) for f in (
        "m", "cx", "cy", "cz", "Ixx", "Ixy", "Ixz", "Iyy", "Iyz", "Izz", "fv", "fc", "Ia")]
    assert list(PARAM_NAMES) == expected and len(PARAM_NAMES) == 56
    assert scara().parameter_names == PARAM_NAMES


@pytest.mark.parametrize("overrides, words", [
    (dict(joint="X"), ["link 1", "joint type"]),
    (dict(m=0.0), ["link 1.m", "positive"]),
    (dict(m=-2.0), ["link 1.m", "positive"]),
    (dict(m=math.inf), ["link 1", "finite"]),
    (dict(inertia=(1.0, 0, 0, -1.0, 0, 1.0)), ["link 1", "positive semi-definite"]),
    (dict(inertia=(1.0, 0, 0, 1.0, 0, 3.0)), ["link 1", "triangle inequality"]),
    (dict(inertia=(1.0, 0, 0, 1.0, 0)), ["link 1", "inertia must have 6"]),
    (dict(com=(0, 0)), ["link 1", "com must have 3"]),
    (dict(theta=sp.Integer(0)), ["link 1.theta", "joint variable is missing", "revolute"]),
    (dict(theta=q ** 2), ["link 1.theta", "affine"]),
    (dict(a=sp.Symbol("mystery")), ["link 1.a", "mystery"]),
    (dict(alpha=q), ["link 1.alpha", "q1"]),
])
def test_bad_link_is_rejected_naming_the_field(overrides, words):
    with pytest.raises(ModelError) as err:
        robot_of(numeric_link(**overrides))
    for word in words:
        assert word in str(err.value)


def test_duplicated_parameter_and_shared_joint_variable():
    with pytest.raises(ModelError, match="duplicated parameter.*l1"):
        robot_of(numeric_link(a=l1), parameters=(l1, l1))
    with pytest.raises(ModelError, match="share a joint variable"):
        robot_of(numeric_link(), numeric_link())


def test_gravity_must_be_a_3_vector():
    with pytest.raises(ModelError, match="gravity"):
        Robot(name="t", links=(numeric_link(),), gravity=(0, -9.81), parameters=())


def test_symbolic_scara_links_use_contract_slots():
    robot = scara()
    assert [l.joint for l in robot.links] == ["R", "R", "P", "R"]
    assert [l.joint_gain for l in robot.links] == [1, 1, -1, 1]
    assert robot.gravity == (0, 0, -g)
    assert symbolic_link(1, "R", q1, q1, 0, l1, 0).m.name == "m1"
    assert robot.q[:2] == (q1, q2)


def _valid_values():
    values = {name: 0.0 for name in PARAM_NAMES}
    values.update(l1=0.35, l2=0.3, d2=0.1, g=9.81)
    for i in range(1, 5):
        values.update({f"m{i}": 1.0, f"Ixx{i}": 0.01, f"Iyy{i}": 0.01, f"Izz{i}": 0.01})
    return values


def test_numeric_parameter_set_checks():
    robot = scara()
    check_parameters(robot, _valid_values())
    values = _valid_values()
    del values["m3"]
    with pytest.raises(ModelError, match="missing parameter.*m3"):
        check_parameters(robot, values)
    with pytest.raises(ModelError, match="unknown parameter.*m5"):
        check_parameters(robot, {**_valid_values(), "m5": 1.0})
    with pytest.raises(ModelError, match="non-finite parameter.*Izz2"):
        check_parameters(robot, {**_valid_values(), "Izz2": math.nan})
    with pytest.raises(ModelError, match="link 2.m"):
        check_parameters(robot, {**_valid_values(), "m2": -1.0})
    with pytest.raises(ModelError, match="link 4.inertia: .*triangle"):
        check_parameters(robot, {**_valid_values(), "Izz4": 0.05})


def test_thin_rod_and_point_mass_are_physical():
    # the paper's assumptions: a thin rod (Ixx = 0) sits on the triangle inequality's boundary
    check_inertial("rod", 2.0, [0.0, 0, 0, 2.0 / 12, 0, 2.0 / 12])
    check_inertial("point", 0.5, [0.0] * 6)
    assert scara().parameters[0] is l1


def test_a_massless_link_is_physical_but_inertia_without_mass_is_not():
    check_inertial("frame", 0.0, [0.0] * 6)
    with pytest.raises(ModelError, match=r"frame\.m: mass must be positive, got 0\.0 \(a massless link has no inertia"):
        check_inertial("frame", 0.0, [0.01, 0, 0, 0.01, 0, 0.01])


def test_the_nearest_physical_inertia_by_hand():
    from derive.model import inertial_defect, nearest_physical_inertia

    # principal moments (1, 1, 4): only the triangle inequality fails, by 2; a third of it moves
    # each moment (the projection onto a + b = c): (5/3, 5/3, 10/3), 2/sqrt(3) away
    entries, distance = nearest_physical_inertia([1.0, 0, 0, 1.0, 0, 4.0])
    assert entries == pytest.approx((5 / 3, 0, 0, 5 / 3, 0, 10 / 3)) and distance == pytest.approx(2 / 3 ** 0.5)
    # (-1, 2, 3): that projection, (-1/3, 8/3, 7/3), breaks a + c >= b; the nearest lies on both
    # faces: a = 0, b = c = 2.5, sqrt(1.5) away
    entries, distance = nearest_physical_inertia([-1.0, 0, 0, 2.0, 0, 3.0])
    assert entries == pytest.approx((0, 0, 0, 2.5, 0, 2.5)) and distance == pytest.approx(1.5 ** 0.5)
    assert inertial_defect(1.0, entries) is None
    # a physical tensor, turned off its axes, is its own nearest
    entries, distance = nearest_physical_inertia([0.02, 0.003, -0.001, 0.03, 0.002, 0.04])
    assert entries == pytest.approx((0.02, 0.003, -0.001, 0.03, 0.002, 0.04), abs=1e-15) and distance < 1e-15
