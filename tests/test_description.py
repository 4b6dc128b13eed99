"""Robot description files: what they may say, and a clear error naming file, link and field for
everything else. Strings are read by derive.readers.grammar, never evaluated."""
import pytest
import sympy as sp

from derive.model import ModelError
from derive.padhy1992.scara import PARAM_NAMES, scara
from derive.readers.toml import ROBOTS, load, parse

ARM = {
    "name": "arm",
    "parameters": ["l1", "g"],
    "gravity": [0, 0, "-g"],
    "links": [
        {"joint": "R", "theta": "q", "d": 0, "a": "l1", "alpha": 0},
        {"joint": "P", "theta": 0, "d": "-q", "a": 0, "alpha": "pi/2", "m": 1.5, "com": [0, 0, 0.1],
         "inertia": [[0.01, 0, 0], [0, 0.01, 0], [0, 0, 0.005]]},
    ],
}


def variant(**changes):
    data = {**ARM, "links": [dict(link) for link in ARM["links"]]}
    for key, value in changes.items():
        if key.startswith("link2_"):
            field = key[len("link2_"):]
            if value is None:
                del data["links"][1][field]
            else:
                data["links"][1][field] = value
        else:
            data[key] = value
    return data


def test_the_shipped_scara_file_is_the_contract_robot():
    robot = load(ROBOTS / "scara.toml").robot
    assert robot == scara() and robot.parameter_names == PARAM_NAMES


def test_a_valid_file_and_its_parameter_vector():
    robot = parse(ARM, "arm.toml").robot
    names = robot.parameter_names
    assert names[:2] == ("l1", "g") and names[2:15] == tuple(f"{f}1" for f in (
        "m", "cx", "cy", "cz", "Ixx", "Ixy", "Ixz", "Iyy", "Iyz", "Izz", "fv", "fc", "Ia"))
    assert names[15:] == ("fv2", "fc2", "Ia2")  # link 2's inertial data are numbers
    link2 = robot.links[1]
    assert link2.joint_gain == -1 and link2.m == sp.Rational(3, 2) and link2.com[2] == sp.Rational(1, 10)
    assert link2.alpha == sp.pi / 2


def test_options_drop_friction_and_armature():
    robot = parse({**ARM, "friction": False, "armature": False}, "arm.toml").robot
    assert not {"fv1", "fc1", "Ia1", "fv2", "fc2", "Ia2"} & set(robot.parameter_names)


@pytest.mark.parametrize("changes, words", [
    (dict(colour="red"), ["arm.toml", "unknown key", "colour"]),
    (dict(name="Arm 2"), ["arm.toml", "name must be a lower-case identifier"]),
    (dict(convention="euler"), ["convention must be 'standard' or 'modified'"]),
    (dict(gravity=[0, -9.81]), ["gravity must be a list of 3"]),
    (dict(parameters=["l1", "l1", "g"]), ["'l1' is declared twice"]),
    (dict(parameters=["h", "g"]), ["'h' is reserved"]),
    (dict(parameters=["C2", "g"]), ["'C2' is reserved"]),
    (dict(link2_joint="S"), ["link 2.joint", "unknown joint type 'S'"]),
    (dict(link2_alpha=None), ["link 2.alpha", "missing DH entry"]),
    (dict(link2_colour=1), ["link 2", "unknown field", "colour"]),
    (dict(link2_a="q"), ["link 2.a", "joint variable q may only appear"]),
    (dict(link2_d="q^2"), ["link 2.d", "affine in the joint variable"]),
    (dict(link2_d=0), ["link 2.d", "joint variable is missing", "prismatic joint slides"]),
    (dict(link2_a="l1 +"), ["link 2.a", "l1 +"]),
    (dict(link2_a="l1/0"), ["link 2.a", "division by zero"]),
    (dict(link2_a="2^l1"), ["link 2.a", "only integer powers"]),
    (dict(link2_a="__import__('os').system('true')"), ["link 2.a", "cannot read"]),
    (dict(link2_m=-1.5), ["link 2.m", "mass must be positive"]),
    (dict(link2_m=0), ["link 2.m", "mass must be positive"]),
    (dict(link2_m=float("nan")), ["link 2.m", "not a finite number"]),
    (dict(link2_m=float("inf")), ["link 2.m", "not a finite number"]),
    (dict(link2_m=True), ["link 2.m", "expected a number"]),
    (dict(link2_com=[0, 0]), ["link 2.com", "list of 3"]),
    (dict(link2_inertia=[[0.01, 0.001, 0], [0, 0.01, 0], [0, 0, 0.005]]), ["link 2.inertia", "not symmetric"]),
    (dict(link2_inertia=[0.01, 0, 0, 0.01]), ["link 2.inertia", "3x3 matrix"]),
    (dict(link2_inertia=[[0.01, 0, 0], [0, 0.01, 0], [0, 0, 0.05]]), ["link 2", "triangle inequality"]),
    (dict(link2_inertia=[[-0.01, 0, 0], [0, 0.01, 0], [0, 0, 0.005]]), ["link 2", "positive semi-definite"]),
    (dict(links=[]), ["at least one [[links]]"]),
])
def test_bad_description_is_rejected_naming_the_place(changes, words):
    with pytest.raises(ModelError) as err:
        parse(variant(**changes), "arm.toml")
    message = str(err.value)
    for word in words:
        assert word in message, message


def test_assumption_sets():
    data = {**ARM, "assumptions": {"light": {"arguments": ["l1", "mass", "g"], "defaults": {"g": 9.81},
                                             "values": {"m1": "mass", "cx1": "-l1/2"}}}}
    (light,) = parse(data, "arm.toml").assumptions
    assert [a.name for a in light.arguments] == ["l1", "mass", "g"] and light.defaults == {"g": 9.81}
    with pytest.raises(ModelError, match="'l2' is not an argument"):
        parse({**ARM, "assumptions": {"x": {"arguments": ["l1"], "values": {"cx1": "l2"}}}}, "arm.toml")
    with pytest.raises(ModelError, match="'zz' is not a parameter"):
        parse({**ARM, "assumptions": {"x": {"arguments": ["l1"], "values": {"zz": 1}}}}, "arm.toml")


def test_unreadable_file(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("name = \n")
    with pytest.raises(ModelError, match="bad.toml"):
        load(bad)


def test_a_robot_name_too_long_for_a_file_name_is_refused():
    # the limit URDF names have too: refused while reading, not at write time with Errno 36
    import tomllib

    from derive.naming import MAX_ROBOT_NAME

    data = tomllib.loads((ROBOTS / "planar2r.toml").read_text())
    with pytest.raises(ModelError, match=f"252 characters; at most {MAX_ROBOT_NAME}"):
        parse({**data, "name": "a" * 252}, "long.toml")
    assert parse({**data, "name": "a" * MAX_ROBOT_NAME}, "long.toml").robot.name == "a" * MAX_ROBOT_NAME
