"""Fuzzing description files (issue 12): every generated file either derives, giving C that compiles
with -Werror and Python that imports, or is refused with a ModelError; each derivation's programs stay
within the textbook recursion's operation count (tests/operation_bounds.py); no injected marker ever
reaches executable position in the generated source."""
import shutil

import pytest
from descriptions import c_code, compile_c, derive_counted, import_python, python_code_tokens, write
from hypothesis import HealthCheck, Phase, given, note, settings
from hypothesis import strategies as st
from operation_bounds import assert_linear_size

from derive.model import ModelError
from derive.readers.toml import load

pytestmark = pytest.mark.slow

MARKER = "PWNED"

NAMES = ["l1", "L1", "height", "g", "m1", "Ia1", "heigth", "NAN", "M_PI", "class", "math", "p", "q1", "cos",
         "x(): pass", "l1\n", "a b"]
PAYLOADS = [
    f'"""\nimport os; os.system("touch {MARKER}")\n"""',
    f"*/ int {MARKER}; /*",
    f"\\\" + {MARKER}() + \\\"",
    f"'''; {MARKER}(); '''",
    f"line\n{MARKER} = 1\n#",
    f"\\ */ {MARKER} \\",
    "plain words",
]
NUMBERS = st.sampled_from([0, 1, -1, 0.5, 2.5, 1e20, -1e-3, 1e31, 1e-31, 10 ** 40, 3, float("nan")])


def mostly(good, bad):
    """`good` nine times in ten, else `bad`: most files should derive, so that their code is checked."""
    return st.sampled_from(range(10)).flatmap(lambda k: good if k < 9 else bad)


def expressions():
    atoms = mostly(st.sampled_from(["l1", "g", "m1", "pi", "0.5", "2", "1e20", "3"]),
                   st.sampled_from(NAMES + ["q"]) | NUMBERS.map(repr))
    return st.recursive(atoms, lambda inner: st.one_of(
        st.tuples(inner, st.sampled_from(["+", "-", "*", "/", "^"]), inner).map(lambda t: f"{t[0]} {t[1]} {t[2]}"),
        inner.map(lambda e: f"({e})"), inner.map(lambda e: f"-{e}"),
        st.tuples(inner, st.integers(-3, 3) | st.integers(-20, 20)).map(lambda t: f"({t[0]})^{t[1]}")),
        max_leaves=5)


GOOD_NUMBERS = st.sampled_from([0, 1, 0.5, 2.5, 1e20, -1e-3, 3])
VALUES = mostly(GOOD_NUMBERS | expressions(), NUMBERS | st.sampled_from([True, [1], {"a": 1}, "", "1 +"]))


@st.composite
def links(draw):
    joint = draw(mostly(st.sampled_from(["R", "P"]), st.just("X")))
    slot = "theta" if joint != "P" else "d"
    row = {"joint": joint}
    for field in ("theta", "d", "a", "alpha"):
        slot_value = st.sampled_from(["q", "-q", "q + pi/2", "2*q", "q - l1"])
        row[field] = draw(mostly(slot_value, VALUES)) if field == slot else draw(VALUES)
    if draw(st.booleans()):
        row["m"] = draw(mostly(st.sampled_from([1.5, "2*g", 1e20]), st.sampled_from([0, -1, "m1"]) | VALUES))
    if draw(st.booleans()):
        row["inertia"] = draw(st.sampled_from([[0.01, 0, 0, 0.01, 0, 0.005], [[1, 0, 0], [0, 1, 0], [0, 0, 3]],
                                               [1e-15, 0, 0, 1e-15, 0, 1e-15], "x"]))
    if draw(st.booleans()):
        row["fv"] = draw(VALUES)
    return row


@st.composite
def descriptions(draw):
    data = {"name": draw(mostly(st.just("arm"), st.sampled_from(["m", "numpy", "abc\n", "int"])))}
    if draw(st.booleans()):
        data["parameters"] = draw(mostly(st.just(["l1", "g"]), st.lists(st.sampled_from(NAMES), max_size=4, unique=True)))
    data["gravity"] = draw(mostly(st.sampled_from([[0, 0, "-g"], [0, "-g", 0]]), st.sampled_from([[0, 0, -9.81], "g"])))
    data["links"] = draw(st.lists(links(), min_size=1, max_size=2))
    data["title"] = draw(st.sampled_from(PAYLOADS))
    if draw(st.booleans()):
        key = draw(mostly(st.sampled_from(["light", "paper"]), st.sampled_from([f"x(): pass\n{MARKER}()\ndef y", "class"])))
        arguments = mostly(st.just(["l1", "g"]), st.lists(st.sampled_from(NAMES), max_size=3))
        table = {"doc": draw(st.sampled_from(PAYLOADS)), "arguments": draw(arguments)}
        if draw(st.booleans()):
            table["defaults"] = draw(mostly(st.just({"g": 9.81}), st.sampled_from([[1], {"l1": 1e300}, {"l1": "x"}])))
        if draw(st.booleans()):
            table["values"] = draw(mostly(st.sampled_from([{"m1": "l1"}, {"cx1": "-l1/2"}]), st.sampled_from([3, {"zz": 1}])))
        data["assumptions"] = draw(st.sampled_from([{key: table}, 5]))
    if draw(st.sampled_from(range(10))) == 5:
        data[draw(st.sampled_from(["inverse_kinematics", "paper"]))] = draw(st.sampled_from(["scara", "padhy1992"]))
    return data


# no shrinking: a failing example is reported as drawn (shrinking derivations would take minutes)
@settings(max_examples=40, derandomize=True, deadline=None, database=None, phases=(Phase.generate,),
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.function_scoped_fixture])
@given(data=descriptions())
def test_a_description_derives_to_working_code_or_gets_a_model_error(tmp_path_factory, data):
    tmp = tmp_path_factory.mktemp("fuzz")
    note(repr(data))
    try:
        path = write(tmp, data)
    except (TypeError, ValueError):  # a value TOML cannot hold (NaN text), nothing to read
        return
    try:
        model = load(path).robot
        robot = model.name
        files, counts = derive_counted(path)
    except ModelError as err:
        assert str(path) in str(err) or "robot" in str(err), err
        return
    assert_linear_size(model, counts, expanded=True)
    for rel in (f"c/{robot}.c", f"c/{robot}.h"):
        assert MARKER not in c_code(files[rel]), rel
    assert MARKER not in python_code_tokens(files[f"python/{robot}.py"])
    if shutil.which("gcc"):
        compile_c(tmp, files, robot)
    import_python(tmp, files, robot, f"fuzz_{robot}")
    assert not list(tmp.rglob(MARKER)) and not list(tmp.parent.rglob(MARKER))
