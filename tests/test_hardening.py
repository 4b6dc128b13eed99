"""Issue 12 (and the typo and message items of issue 11): a description file is input from anyone.
No code injection through it, no silently wrong C, no hang, no traceback; the generated Python
refuses what it cannot compute honestly. One regression test per example of the issue."""
import ctypes
import math
import tracemalloc

import numpy as np
import pytest
import reference as ref
from descriptions import c_code, compile_c, derive, import_python, python_code_tokens, write
from generated_code import DOUBLE_P, SCARA_OK, SCARA_UNREACHABLE, vector
from operation_bounds import python_calls

from derive.model import ModelError
from derive.readers import toml as desc
from derive.readers.toml import load, parse

ARM = {
    "name": "arm",
    "parameters": ["l1", "height", "g"],
    "gravity": [0, 0, "-g"],
    "links": [
        {"joint": "R", "theta": "q", "d": "height", "a": "l1", "alpha": 0},
        {"joint": "P", "theta": 0, "d": "q", "a": 0, "alpha": "pi/2", "m": 1.5, "com": [0, 0, 0.1],
         "inertia": [[0.01, 0, 0], [0, 0.01, 0], [0, 0, 0.005]]},
    ],
}


def arm(**top):
    """ARM with top-level keys replaced (None deletes one)."""
    data = {**ARM, "links": [dict(row) for row in ARM["links"]]}
    for key, value in top.items():
        if value is None:
            data.pop(key, None)
        else:
            data[key] = value
    return data


def link(k, **fields):
    """ARM with fields of link k (1-based) replaced."""
    data = arm()
    data["links"][k - 1].update(fields)
    return data


def refused(data, *words, source="arm.toml"):
    """parse(data) raises a ModelError whose message holds every word; the message."""
    with pytest.raises(ModelError) as err:
        parse(data, source)
    message = str(err.value)
    for word in words:
        assert word in message, message
    return message


# ---------------------------------------------------------------------------------------------
# code injection
# ---------------------------------------------------------------------------------------------

INJECTION_KEY = "x(): pass\n__import__('os').system('touch PWNED')\ndef y"


def test_assumption_key_cannot_inject_code(tmp_path):
    path = write(tmp_path, arm(assumptions={INJECTION_KEY: {"arguments": ["l1"]}}))
    with pytest.raises(ModelError) as err:
        load(path)
    message = str(err.value)
    assert "robot.toml: assumptions." in message and "is not a valid name" in message
    assert "\n" not in message  # the key is shown quoted, its newlines escaped


@pytest.mark.parametrize("name", ["abc\n", "l1\n", "x y", "l1;", "é1"])
def test_names_are_matched_in_full(name):
    # re.match with $ let a trailing newline through, giving files named "abc\n.h"
    refused(arm(name=name), "name must be a lower-case identifier")
    refused(arm(parameters=[name, "l1", "height", "g"]), "parameters", "not a valid name")
    refused(arm(assumptions={"ok": {"arguments": [name]}}), "assumptions.ok.arguments[0]", "not a valid name")


DOC = 'Breaks out: """ + __import__("os").system("touch PWNED") + """ and */ int pwned; /* and \\ end\\'


def test_doc_and_title_text_is_escaped_for_each_backend(tmp_path):
    data = arm(title="T */ int pwned; /* \"\"\"", assumptions={"light": {"doc": DOC, "arguments": ["l1"]}})
    files = derive(write(tmp_path, data))
    module = import_python(tmp_path, files, "arm")
    assert not (tmp_path / "PWNED").exists()
    assert "Breaks out" in module.light_params.__doc__ and "os" in module.light_params.__doc__
    assert "PWNED" not in python_code_tokens(files["python/arm.py"])
    for rel in ("c/arm.c", "c/arm.h"):
        assert "pwned" not in c_code(files[rel]), rel
    compile_c(tmp_path, files, "arm")


# ---------------------------------------------------------------------------------------------
# silently wrong C
# ---------------------------------------------------------------------------------------------


def test_names_differing_only_in_case_are_refused():
    # l1 and L1 would both be #define ARM_P_L1: the later wins, C forward kinematics wrong
    refused(arm(parameters=["l1", "L1", "height", "g"]), "'l1' and 'L1' differ only in case")


@pytest.mark.parametrize("name", ["NAN", "INFINITY", "M_PI", "HUGE_VAL", "int", "double", "cos", "sqrtf", "class",
                                  "lambda", "math", "numpy", "operator", "len", "float", "p", "q", "tau", "C2",
                                  "arm_inverse_dynamics", "PARAM_NAMES"])
def test_reserved_names_are_refused(name):
    refused(arm(parameters=[name, "l1", "height", "g"]), "arm.toml: parameters", repr(name), "reserved")


@pytest.mark.parametrize("name", ["m", "numpy", "math", "class", "int"])
def test_reserved_robot_names_are_refused(name):
    # "m" would define M_PI in C, "numpy" would be a module importing itself
    refused(arm(name=name), "arm.toml: name", "reserved")


def test_huge_constant_is_a_double_literal(tmp_path):
    # 1e20 printed as an integer literal overflowed (gcc computed 7.8e18, clang refused)
    files = derive(write(tmp_path, link(1, a=1e20, d=0)))
    source = files["c/arm.c"]
    assert "1e+20" in source and "100000000000000000000" not in source
    for compiler in ("gcc", "clang"):
        if not __import__("shutil").which(compiler):
            continue
        lib = ctypes.CDLL(str(compile_c(tmp_path, files, "arm", compiler)))
        module = import_python(tmp_path, files, "arm", f"arm_{compiler}")
        p = {n: 0.5 for n in module.PARAM_NAMES}
        pv = np.array([p[n] for n in module.PARAM_NAMES])
        q, t = np.array([0.3, 0.2]), np.zeros(16)
        lib.arm_forward_kinematics(pv.ctypes.data_as(DOUBLE_P), q.ctypes.data_as(DOUBLE_P), t.ctypes.data_as(DOUBLE_P))
        np.testing.assert_allclose(t.reshape(4, 4), module.forward_kinematics(q, p), rtol=1e-15)
        assert t[3] == pytest.approx(1e20 * math.cos(0.3), rel=1e-15)


def test_single_precision_constant_beyond_float_range_compiles(tmp_path):
    # the float variant of inverse_dynamics: 1e20 * 1e20 is beyond float, a cast instead of 1e+40F
    files = derive(write(tmp_path, link(2, m=1e20, com=[0, 0, 1e20])))
    compile_c(tmp_path, files, "arm")


ALIASED = [  # function, inputs (by name), output name, output size; the output buffer aliases `alias`
    ("forward_kinematics", ("q",), 16, "q"),
    ("jacobian", ("q",), 24, "q"),
    ("inverse_dynamics", ("q", "qd", "qdd"), 4, "qdd"),
    ("inverse_dynamics", ("q", "qd", "qdd"), 4, "q"),
    ("inverse_dynamics_f", ("q", "qd", "qdd"), 4, "qd"),
    ("mass_matrix", ("q",), 16, "q"),
    ("nonlinear_effects", ("q", "qd"), 4, "qd"),
    ("gravity", ("q",), 4, "q"),
    ("grouped_parameters", (), None, "p"),
    ("inverse_dynamics_grouped", ("q", "qd", "qdd"), 4, "qdd"),
    ("forward_dynamics", ("q", "qd", "tau"), 4, "tau"),
    ("forward_dynamics", ("q", "qd", "tau"), 4, "q"),
    ("inverse_kinematics", ("pose",), 4, "pose"),
]


@pytest.mark.parametrize("fn, inputs, size, alias", ALIASED, ids=[f"{a[0]}-{a[3]}" for a in ALIASED])
def test_c_functions_are_alias_safe(c, py, fn, inputs, size, alias):
    # the documented rule: an output may be the same array as an input; the result is the same
    rng = np.random.default_rng(12)
    p = {**ref.random_parameters(rng)}
    single = fn.endswith("_f")
    real, pointer = (np.float32, ctypes.POINTER(ctypes.c_float)) if single else (np.float64, DOUBLE_P)
    ng = py.NG
    vec = py.grouped_parameters(p) if fn == "inverse_dynamics_grouped" else vector(py, p)
    size = size or ng
    values = {"p": vec, "q": rng.uniform(-1, 1, 4), "qd": rng.uniform(-1, 1, 4), "qdd": rng.uniform(-1, 1, 4),
              "tau": rng.uniform(-1, 1, 4), "pose": np.array([0.3, 0.25, -0.2, 0.4])}
    names = ("p",) + inputs

    def run(aliased):
        arrays = {n: np.array(values[n], dtype=real) for n in names}
        big = max(size, len(arrays[alias]))
        out = np.full(big, np.nan, dtype=real)
        if aliased:
            out[:len(arrays[alias])] = arrays[alias]
            arrays[alias] = out
        args = [arrays[n].ctypes.data_as(pointer) for n in names]
        if fn == "inverse_kinematics":
            args.append(ctypes.c_int(1))
        code = getattr(c.lib, f"scara_{fn}")(*args, out.ctypes.data_as(pointer))
        return code, out[:size].copy()

    fn_c = getattr(c.lib, f"scara_{fn}")
    fn_c.restype = ctypes.c_int if fn in ("forward_dynamics", "inverse_kinematics") else None
    code, expected = run(False)
    assert code in (None, SCARA_OK) and np.isfinite(expected).all()
    code_aliased, got = run(True)
    assert code_aliased == code
    np.testing.assert_array_equal(got, expected)


# ---------------------------------------------------------------------------------------------
# hangs and crashes
# ---------------------------------------------------------------------------------------------


def _quick(fn, data):
    """fn(), after checking that it costs no more Python calls than reading `data` with a plain number
    in the field instead: a limit is checked before the work it exists to prevent (a step count, not
    a wall-clock bound)."""
    accepted = link(1, fv="1")
    assert python_calls(fn) <= python_calls(lambda: parse(accepted)), data
    return fn()


@pytest.mark.parametrize("value, limit", [
    ("2^2^2^2^2^2", "power"),
    ("(" * 40 + "1" + ")" * 40, "nest"),
    ("(" * 200 + "1" + ")" * 200, "longer than"),  # gave RecursionError
    ("-" * 200 + "1", "nest"),
    ("l1" + "+l1" * 200, "longer than"),
    ("(l1+height+g)^8", "terms"),
    ("1e999999999", "out of range"),
    ("10^16*10^16", "out of range"),
    ("1e-40", "out of range"),
    ("0^-1", "division by zero"),
    ("2^0.5", "only integer powers"),
])
def test_grammar_limits_are_errors_that_name_the_limit(value, limit):
    message = _quick(lambda: refused(link(1, fv=value), "arm.toml: link 1.fv"), value)
    assert limit in message, message


def test_the_limits_leave_real_robots_room():
    robot = parse(link(1, fv="(l1 + height)^8 / 1e29", m="200e-6 * 62.6111^2", a="1e30 * 1e-30")).robot
    assert robot.links[0].a == 1


@pytest.mark.parametrize("changes, words", [
    (dict(assumptions=5), ["assumptions", "must be a table", "int"]),
    (dict(assumptions={"x": {"arguments": ["l1"], "defaults": [1]}}), ["assumptions.x.defaults", "must be a table"]),
    (dict(assumptions={"x": {"arguments": "l1"}}), ["assumptions.x.arguments", "must be a list"]),
    (dict(assumptions={"x": {"arguments": [1]}}), ["assumptions.x.arguments[0]", "must be a str"]),
    (dict(assumptions={"x": {"values": 3}}), ["assumptions.x.values", "must be a table"]),
    (dict(assumptions={"x": {"doc": 5}}), ["assumptions.x.doc", "must be a string"]),
    (dict(assumptions={"x": {"arguments": ["l1"], "defaults": {"l1": float("nan")}}}), ["defaults.l1", "finite"]),
    (dict(assumptions={"x": 1}), ["assumptions.x", "must be a table"]),
    (dict(assumptions={"x": {"colour": 1}}), ["assumptions.x", "unknown key", "colour"]),
    (dict(parameters="l1"), ["parameters", "must be a list"]),
    (dict(parameters=[1]), ["parameters[0]", "must be a str"]),
    (dict(links=[1]), ["link 1", "must be a table"]),
    (dict(links={"joint": "R"}), ["at least one [[links]]"]),
    (dict(links=[ARM["links"][0]] * 33), ["33 links", "at most 32"]),
    (dict(title=5), ["title", "must be a string"]),
    (dict(title="x" * 3000), ["title", "longer than"]),
    (dict(gravity="g"), ["gravity must be a list"]),
    (dict(gravity=[0, 0, [1]]), ["gravity[2]", "expected a number"]),
    (dict(friction="yes"), ["friction must be true or false"]),
    (dict(name=None), ["name must be"]),
    (dict(links=None), ["at least one [[links]]"]),
    (dict(inverse_kinematics=1), ["inverse_kinematics", "must be the name of"]),
    (dict(inverse_kinematics="scara"), ["arm.toml: inverse_kinematics", "does not fit", "R R P R"]),
    (dict(paper="padhy1992"), ["arm.toml: paper", "joints R R P R"]),
    (dict(paper="craig1986"), ["arm.toml: paper", "unknown paper"]),
])
def test_any_toml_structure_gets_a_model_error(changes, words):
    refused(arm(**changes), *words)


@pytest.mark.parametrize("field, value, words", [
    ("com", "x", ["link 1.com", "list of 3"]),
    ("inertia", {"a": 1}, ["link 1.inertia", "3x3"]),
    ("inertia", [[1, 2], [3]], ["link 1.inertia", "3x3"]),
    ("m", [1.0], ["link 1.m", "expected a number"]),
    ("theta", {"q": 1}, ["link 1.theta", "expected a number"]),
    ("joint", ["R"], ["link 1.joint", "unknown joint type"]),
])
def test_wrong_types_in_a_link(field, value, words):
    refused(link(1, **{field: value}), *words)


def test_paper_on_a_one_link_robot_is_a_model_error():
    one = arm(links=[ARM["links"][0]], paper="padhy1992")
    refused(one, "arm.toml: paper", "'padhy1992' describes the paper's SCARA", "joints R")


def test_inverse_kinematics_on_a_planar_arm_names_the_file(tmp_path):
    text = (desc.ROBOTS / "planar2r.toml").read_text() + '\ninverse_kinematics = "scara"\n'
    text = text.replace('gravity = [0, "-g", 0]', 'gravity = [0, "-g", 0]\ninverse_kinematics = "scara"', 1)
    path = tmp_path / "planar.toml"
    path.write_text(text.rsplit("\ninverse_kinematics", 1)[0] + "\n")
    with pytest.raises(ModelError, match=r"planar\.toml: inverse_kinematics: 'scara' does not fit"):
        load(path)


@pytest.mark.parametrize("text, words", [
    ("a = " + "1" * 5000 + "\n", ["digits"]),
    ("a = " + "[" * 5000 + "]" * 5000 + "\n", ["RecursionError"]),
    ("name = \"\xff\"\n".encode("latin-1"), ["utf-8"]),
    (b"x" * (desc.MAX_FILE_BYTES + 1), ["larger than"]),
])
def test_unreadable_files_get_a_model_error(tmp_path, text, words):
    path = tmp_path / "bad.toml"
    path.write_bytes(text if isinstance(text, bytes) else text.encode())
    with pytest.raises(ModelError) as err:
        load(path)
    assert "bad.toml" in str(err.value)
    assert any(w in str(err.value) for w in words), str(err.value)


# ---------------------------------------------------------------------------------------------
# issue 11: typos and messages that name file, link and field
# ---------------------------------------------------------------------------------------------


def test_a_typo_in_an_expression_suggests_the_declared_name():
    refused(link(1, d="heigth"), "arm.toml: link 1.d", "unknown parameter 'heigth'; did you mean 'height'?")


def test_per_link_names_need_no_declaration_but_others_do():
    robot = parse(link(1, fv="m1 / 10", fc="Ia2")).robot
    assert {"m1", "Ia2"} <= set(robot.parameter_names)
    refused(link(1, fv="m3"), "unknown parameter 'm3'")  # a 2-link robot has no link 3
    # without a declared list, a new name is a new parameter (as before)
    robot = parse(arm(parameters=None, gravity=[0, 0, -9.81])).robot
    assert robot.parameter_names[:2] == ("height", "l1")


def test_shipped_robots_still_load():
    for path in sorted(desc.ROBOTS.glob("*.toml")):
        load(path)


@pytest.mark.parametrize("changes, words", [
    (link(2, m=-1.0), ["arm.toml: link 2.m", "mass must be positive"]),
    (link(2, inertia=[0.01, 0, 0, 0.01, 0, 0.05]), ["arm.toml: link 2.inertia", "triangle inequality"]),
    (link(2, inertia=[-0.01, 0, 0, 0.01, 0, 0.005]), ["arm.toml: link 2.inertia", "positive semi-definite"]),
    (link(1, theta="q^2"), ["arm.toml: link 1.theta", "affine"]),
    (link(2, d="height"), ["arm.toml: link 2.d", "joint variable is missing", "prismatic joint slides along z"]),
    (link(1, theta=0.5), ["arm.toml: link 1.theta", "joint variable is missing", "revolute joint turns"]),
    (link(2, fv=-1), ["arm.toml: link 2.fv", "cannot be negative"]),
])
def test_model_errors_name_file_link_and_field(changes, words):
    refused(changes, *words)


# ---------------------------------------------------------------------------------------------
# the generated Python's edges (the shipped SCARA's module)
# ---------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def regular(py):
    p = py.paper_params(0.35, 0.3, 0.2, 0.1, 10.0, 5.0, 0.5, 0.5)
    return {**p, "Ia4": 1e-3}


@pytest.mark.parametrize("bad", [np.array([0.1, 0.2, 0.3, 0.4 + 1e-3j]), [0.1, 0.2, 0.3, 1j], ["0.1", 0, 0, 0],
                                 [10 ** 400, 0, 0, 0], np.zeros((3, 4), complex)])
def test_py_refuses_complex_text_and_huge_integers(py, regular, bad):
    with pytest.raises(ValueError, match=r"^q must hold real numbers"):
        py.forward_kinematics(bad, regular)


@pytest.mark.parametrize("value, words", [("1.5", "must be a number"), (b"1.5", "must be a number"),
                                          (1 + 0j, "must be a number"), (10 ** 400, "is beyond float range")])
def test_py_refuses_parameter_values_that_are_not_real_numbers(py, regular, value, words):
    for fn in (lambda p: py.gravity(np.zeros(4), p), lambda p: py.gravity(np.zeros((2, 4)), p), py.check_parameters):
        with pytest.raises(ValueError, match=rf"^parameter l1 {words}"):
            fn({**regular, "l1": value})


@pytest.mark.parametrize("fn", ["inverse_dynamics", "nonlinear_effects"])
def test_py_overflow_from_finite_inputs_is_the_same_error_on_both_paths(py, regular, fn):
    qd = np.full(4, 1e200)  # finite, but qd^2 overflows: the single-sample path returned NaN
    args = (np.zeros(4), qd, np.zeros(4))[:3 if fn == "inverse_dynamics" else 2]
    messages = []
    for batch in (False, True):
        call_args = [np.tile(a, (3, 1)) for a in args] if batch else args
        with pytest.raises(ValueError, match=rf"^{fn}: the result overflows") as err:
            getattr(py, fn)(*call_args, regular)
        messages.append(str(err.value))
    assert messages[0] == messages[1]


def test_py_forward_dynamics_peak_memory_is_about_twice_the_output(py, regular):
    n = 400_000
    rng = np.random.default_rng(1)
    q, qd, tau = (rng.uniform(-1, 1, (n, 4)) for _ in range(3))
    tracemalloc.start()
    try:
        tracemalloc.reset_peak()
        qdd = py.forward_dynamics(q, qd, tau, regular)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert qdd.shape == (n, 4)
    assert peak <= 2.2 * qdd.nbytes, peak / qdd.nbytes
    np.testing.assert_allclose(qdd[:5], [py.forward_dynamics(q[k], qd[k], tau[k], regular) for k in range(5)],
                               rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize("scale", [1.0, 1e-6, 1e-12, 1e-20, 1e6])
@pytest.mark.parametrize("moments, physical", [((1.0, 1.0, 1.9), True), ((1.0, 1.0, 2.1), False),
                                               ((1.0, 0.0, 1.0), True), ((1.0, -0.05, 1.0), False)])
def test_inertia_checks_agree_between_c_and_python_at_any_scale(py, c, regular, scale, moments, physical):
    # the Python check had an absolute slack of 1e-12 (max(1, moments)), the C one a relative one
    p = {**regular, "Ixx2": moments[0] * scale, "Iyy2": moments[1] * scale, "Izz2": moments[2] * scale}
    code, _ = c.check_parameters(vector(py, p))
    try:
        py.check_parameters(p)
        python_ok = True
    except ValueError:
        python_ok = False
    assert python_ok == physical and (code == SCARA_OK) == physical


@pytest.mark.parametrize("l1, l2", [(0.0, 0.3), (0.3, 0.0), (0.0, 0.0)])
def test_ik_with_a_zero_link_length(py, c, regular, l1, l2):
    # the reach is a circle of radius l1 + l2: "outside [0.3, 0.3] m (by 0 m)" was the answer
    p = {**regular, "l1": l1, "l2": l2}
    r = l1 + l2
    pose = np.array([r * 0.6, r * 0.8, -0.2, 0.4])
    for elbow in (1, -1):
        q = py.inverse_kinematics(pose, p, elbow)
        t = py.forward_kinematics(q, p)
        np.testing.assert_allclose(t[:3, 3], pose[:3], atol=1e-15)
        assert math.atan2(t[1, 0], t[0, 0]) == pytest.approx(pose[3])
        code, q_c = c.call("inverse_kinematics", vector(py, p), pose, out_size=4, elbow=elbow)
        assert code == SCARA_OK
        np.testing.assert_allclose(q_c, q, atol=1e-15)
    off = np.array([r + 0.1, 0.0, -0.2, 0.0])
    with pytest.raises(ValueError, match=r"by 0\.1 m"):
        py.inverse_kinematics(off, p)
    code, _ = c.call("inverse_kinematics", vector(py, p), off, out_size=4, elbow=1)
    assert code == SCARA_UNREACHABLE


@pytest.mark.parametrize("field, value, words", [
    ("inverse_kinematics", {"free": 3}, "free: joint 3 is not one of 1 to 2"),  # a table of its own now
    ("inverse_kinematics", 7, "must be the name of"), ("paper", {"name": "padhy1992"}, "must be the name of"),
    ("paper", ["padhy1992"], "must be the name of")])
def test_a_table_where_a_plug_ins_name_belongs_is_an_error_naming_the_field(field, value, words):
    # once a TypeError (unhashable type: 'dict') from the plug-in lookup
    refused(arm(**{field: value}), f"arm.toml: {field}", words)
