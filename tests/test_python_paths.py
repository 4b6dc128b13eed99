"""The generated numpy modules' two paths, for every shipped robot: one sample (a list, tuple or
array of shape (n,) per argument) is evaluated in Python floats, a batch by numpy in chunks. Both
agree with Pinocchio and with each other; a single sample never reaches numpy's batch code; bad
input through the single-sample path raises what the numpy path raises; the remembered grouped
parameters never outlive a change of the mapping, and every call checks the mapping afresh."""
import math
from types import MappingProxyType, SimpleNamespace

import numpy as np
import pinocchio as pin
import pytest
import reference as ref  # tests/ is on sys.path (pytest's rootdir conftest)
from generated_code import import_module_from
from numerics import rel_err
from paths import GENERATED

from derive.readers.toml import ROBOTS, load

SHIPPED = sorted(p.stem for p in ROBOTS.glob("*.toml"))
RTOL = 1e-10  # against Pinocchio, as tests/test_robots.py
PATHS_RTOL = 1e-12  # the two paths against each other: rounding only (math.cos against numpy.cos)
STATES = 6
FUNCTIONS = {  # generated function -> its array arguments (the parameter vector comes last)
    "inverse_dynamics": ("q", "qd", "qdd"), "inverse_dynamics_grouped": ("q", "qd", "qdd"),
    "mass_matrix": ("q",), "nonlinear_effects": ("q", "qd"), "gravity": ("q",), "jacobian": ("q",),
    "forward_kinematics": ("q",), "forward_dynamics": ("q", "qd", "tau"),
}
FORMS = {"array": np.array, "list": lambda x: [float(v) for v in x], "tuple": lambda x: tuple(float(v) for v in x)}


@pytest.fixture(scope="module", params=SHIPPED)
def case(request):
    """One shipped robot: its generated module, random parameters, Pinocchio model and a few states
    (one at rest, so that sign(0) = 0 is exercised)."""
    name = request.param
    robot = load(ROBOTS / f"{name}.toml").robot
    py = import_module_from(GENERATED / "python" / f"{name}.py", f"{name}_paths")
    rng = np.random.default_rng(len(name) + 100)
    p = ref.random_chain_parameters(rng, robot)
    model, data = ref.pinocchio_model(robot, p)
    n = robot.n
    states = {"q": rng.uniform(-np.pi, np.pi, (STATES, n)), "qd": rng.normal(size=(STATES, n)),
              "qdd": rng.normal(size=(STATES, n)), "tau": rng.normal(size=(STATES, n))}
    states["qd"][0] = 0.0
    states["qd"][1, -1] = 0.0
    return SimpleNamespace(name=name, py=py, p=p, model=model, data=data, links=ref.numeric_chain(robot, p).links,
                           n=n, tool=model.getFrameId("tool"), **states)


def vector(case, fn):
    """The parameter argument of `fn`: p, or beta for the grouped inverse dynamics."""
    return case.py.grouped_parameters(case.p) if fn == "inverse_dynamics_grouped" else case.p


def pinocchio(case, fn, *args):
    """What `fn` computes from its array arguments `args`, by Pinocchio (friction and armature added
    where Pinocchio leaves them out)."""
    model, data, links, q = case.model, case.data, case.links, args[0]
    if fn in ("inverse_dynamics", "inverse_dynamics_grouped"):
        return ref.pinocchio_inverse_dynamics(model, data, links, *args)
    if fn == "mass_matrix":
        return ref.pinocchio_mass_matrix(model, data, q)
    if fn == "gravity":
        return pin.computeGeneralizedGravity(model, data, q)
    if fn == "jacobian":
        return pin.computeFrameJacobian(model, data, q, case.tool, pin.LOCAL_WORLD_ALIGNED)
    if fn == "forward_kinematics":
        pin.framesForwardKinematics(model, data, q)
        return data.oMf[case.tool].homogeneous
    friction = ref.friction_numeric(links, args[1], np.zeros(case.n))
    if fn == "nonlinear_effects":
        return pin.nonLinearEffects(model, data, q, args[1]) + friction
    return pin.aba(model, data, q, args[1], args[2] - friction)  # forward dynamics: args = q, qd, tau


def arguments(case, fn, k, form=np.array):
    """The array arguments of `fn` for state k, each converted by `form`."""
    return [form(getattr(case, a)[k]) for a in FUNCTIONS[fn]]


@pytest.mark.parametrize("form", list(FORMS))
@pytest.mark.parametrize("fn", list(FUNCTIONS))
def test_one_sample_matches_pinocchio(case, fn, form):
    for k in range(STATES):
        got = getattr(case.py, fn)(*arguments(case, fn, k, FORMS[form]), vector(case, fn))
        want = pinocchio(case, fn, *arguments(case, fn, k))
        assert isinstance(got, np.ndarray) and got.dtype == np.float64 and got.shape == np.shape(want)
        assert rel_err(got, want) < RTOL, (case.name, fn, form, k)


@pytest.mark.parametrize("fn", list(FUNCTIONS))
def test_batch_agrees_with_one_sample_at_a_time(case, fn, monkeypatch):
    # a chunk of 4 samples cuts the 6 states into two chunks, the second one short
    monkeypatch.setattr(case.py, "CHUNK", 4)
    f, beta = getattr(case.py, fn), vector(case, fn)
    batch = f(*(getattr(case, a) for a in FUNCTIONS[fn]), beta)
    assert batch.shape[0] == STATES and batch.flags.c_contiguous
    for k in range(STATES):
        one = f(*arguments(case, fn, k), beta)
        assert batch.shape[1:] == one.shape
        assert rel_err(batch[k], one) < PATHS_RTOL, (case.name, fn, k)
        assert rel_err(batch[k], pinocchio(case, fn, *arguments(case, fn, k))) < RTOL, (case.name, fn, k)


@pytest.mark.parametrize("fn", list(FUNCTIONS))
def test_one_sample_never_takes_the_numpy_path(case, fn, monkeypatch):
    def refuse(*args, **kwargs):
        raise AssertionError("a single sample reached the numpy path")

    monkeypatch.setattr(case.py, "_arrays", refuse)
    monkeypatch.setattr(case.py, "_evaluate", refuse)
    for form in FORMS.values():
        getattr(case.py, fn)(*arguments(case, fn, 0, form), vector(case, fn))
    getattr(case.py, fn)(*(np.zeros(case.n, dtype=int) for _ in FUNCTIONS[fn]), vector(case, fn))


def test_inverse_dynamics_is_the_grouped_kernel_with_remembered_beta(case):
    # inverse_dynamics(q, qd, qdd, p) and inverse_dynamics_grouped(q, qd, qdd, grouped_parameters(p))
    py, beta = case.py, case.py.grouped_parameters(case.p)
    for form in FORMS.values():
        for k in range(STATES):
            args = arguments(case, "inverse_dynamics", k, form)
            assert rel_err(py.inverse_dynamics(*args, case.p), py.inverse_dynamics_grouped(*args, beta)) < PATHS_RTOL
    for beta_form in (list, tuple, np.array):
        args = arguments(case, "inverse_dynamics", 1)
        assert rel_err(py.inverse_dynamics_grouped(*args, beta_form(beta)), py.inverse_dynamics(*args, case.p)) < PATHS_RTOL


def test_integer_and_numpy_scalar_entries_are_numbers(case):
    py, n = case.py, case.n
    ints, floats = [0, 1] * n, [0.0, 1.0] * n
    ints, floats = ints[:n], floats[:n]
    want = py.inverse_dynamics(np.array(floats)[None], np.array(floats)[None], np.array(floats)[None], case.p)[0]
    for q in (ints, tuple(ints), np.array(ints), [np.float64(v) for v in floats], [np.float32(v) for v in floats]):
        assert rel_err(py.inverse_dynamics(q, q, q, case.p), want) < PATHS_RTOL


# ------------------------------------------------------------------------------- bad input, one sample

def _bad_samples(n):
    """(what, one bad argument, error type, message pattern with {name} for the argument's name):
    the numpy path's errors, which the single-sample path must leave unchanged."""
    shape = rf"^{{name}} must have shape \(\.\.\., {n}\), got "
    return [
        ("short list", [0.0] * (n - 1), ValueError, shape + rf"\({n - 1},\)$"),
        ("long tuple", (0.0,) * (n + 1), ValueError, shape + rf"\({n + 1},\)$"),
        ("nested list", [[0.0]] * n, ValueError, shape + rf"\({n}, 1\)$"),
        ("empty list", [], ValueError, shape + r"\(0,\)$"),
        ("a number", 0.5, ValueError, shape + r"\(\)$"),
        ("nan in a list", [0.0] * (n - 1) + [math.nan], ValueError, r"^{name} contains non-finite values$"),
        ("inf in a tuple", (math.inf,) + (0.0,) * (n - 1), ValueError, r"^{name} contains non-finite values$"),
        ("-inf in an array", np.array([0.0] * (n - 1) + [-math.inf]), ValueError, r"^{name} contains non-finite values$"),
        # issue 12: what float conversion would change silently is refused, with one message
        ("None in a list", [None] + [0.0] * (n - 1), ValueError, r"^{name} must hold real numbers"),
        ("text in a list", ["abc"] + [0.0] * (n - 1), ValueError, r"^{name} must hold real numbers"),
        ("a number as text", ["1.5"] + [0.0] * (n - 1), ValueError, r"^{name} must hold real numbers"),
        ("a complex entry", [1 + 2j] + [0.0] * (n - 1), ValueError, r"^{name} must hold real numbers"),
        ("a complex array", np.zeros(n, complex), ValueError, r"^{name} must hold real numbers"),
        ("huge integer", [10 ** 400] + [0] * (n - 1), ValueError, r"^{name} must hold real numbers"),
    ]


@pytest.mark.parametrize("fn", list(FUNCTIONS))
def test_bad_one_sample_raises_what_numpy_raises(case, fn):
    py, beta = case.py, vector(case, fn)
    for position, name in enumerate(FUNCTIONS[fn]):
        for _what, bad, error, message in _bad_samples(case.n):
            args = arguments(case, fn, 2)
            args[position] = bad
            with pytest.raises(error, match=message.format(name=name)):
                getattr(py, fn)(*args, beta)


@pytest.mark.parametrize("fn", list(FUNCTIONS))
def test_finite_entries_whose_sum_overflows_are_evaluated(case, fn):
    # the single-sample path's finiteness test is a sum: when it overflows, the numpy path decides
    py, beta = case.py, vector(case, fn)
    args = arguments(case, fn, 2)
    args[0] = [1e308] * case.n
    with np.errstate(all="ignore"):
        try:
            assert isinstance(getattr(py, fn)(*args, beta), np.ndarray)
        except ValueError as err:  # refused, with its own words: an unsolvable M, or a result that overflows
            assert fn == "forward_dynamics" and "mass matrix" in str(err) or "overflow" in str(err), err


@pytest.mark.parametrize("fn", [f for f in FUNCTIONS if f != "inverse_dynamics_grouped"])
def test_bad_parameters_with_one_sample(case, fn):
    py, first = case.py, case.py.PARAM_NAMES[0]
    args = arguments(case, fn, 3, FORMS["list"])
    with pytest.raises(ValueError, match=rf"^missing parameter\(s\): {first}$"):
        getattr(py, fn)(*args, {k: v for k, v in case.p.items() if k != first})
    with pytest.raises(ValueError, match=r"^unknown parameter\(s\): extra$"):
        getattr(py, fn)(*args, {**case.p, "extra": 1.0})
    with pytest.raises(ValueError, match=rf"^non-finite parameter\(s\): {first}$"):
        getattr(py, fn)(*args, {**case.p, first: math.nan})
    with pytest.raises(ValueError, match=rf"^parameter {first} must be a number"):
        getattr(py, fn)(*args, {**case.p, first: np.array([1.0, 2.0])})
    # a bad array is named before a bad parameter, as on the numpy path
    with pytest.raises(ValueError, match=rf"^{FUNCTIONS[fn][0]} contains non-finite values"):
        getattr(py, fn)(*([[math.nan] * case.n] + args[1:]), {**case.p, first: math.nan})


def test_bad_beta_with_one_sample(case):
    py, beta = case.py, case.py.grouped_parameters(case.p)
    args = arguments(case, "inverse_dynamics_grouped", 0)
    with pytest.raises(ValueError, match=rf"beta must have shape \({py.NG},\).*got \({py.NG - 1},\)"):
        py.inverse_dynamics_grouped(*args, beta[:-1])
    if py.NG:
        with pytest.raises(ValueError, match=r"^beta contains non-finite values$"):
            py.inverse_dynamics_grouped(*args, np.where(np.arange(py.NG) == 0, np.nan, beta))


# ------------------------------------------------------------------------------- the remembered beta

def test_a_changed_mapping_is_never_served_from_memory(case):
    py, p = case.py, dict(case.p)
    assert "g" in py.PARAM_NAMES
    args = arguments(case, "inverse_dynamics", 2, FORMS["list"])
    before = py.inverse_dynamics(*args, p)
    p["g"] *= 2.0  # in place: the same dict object
    changed = py.inverse_dynamics(*args, p)
    model, data = ref.pinocchio_model(load(ROBOTS / f"{case.name}.toml").robot, p)
    assert rel_err(changed, ref.pinocchio_inverse_dynamics(model, data, case.links, *args)) < RTOL
    assert rel_err(changed, before) > 1e-6
    p["g"] = math.nan
    with pytest.raises(ValueError, match=r"^non-finite parameter\(s\): g$"):
        py.inverse_dynamics(*args, p)
    p["g"] = case.p["g"]
    assert rel_err(py.inverse_dynamics(*args, p), before) == 0
    del p["g"]
    with pytest.raises(ValueError, match=r"^missing parameter\(s\): g$"):
        py.inverse_dynamics(*args, p)


def test_a_bad_value_equal_to_a_good_one_is_refused_after_a_good_call(case):
    # every call checks the mapping: what passed before does not wave through a complex number
    # standing for the same value
    py, p = case.py, dict(case.p)
    args = arguments(case, "inverse_dynamics", 2, FORMS["list"])
    py.inverse_dynamics(*args, p)
    with pytest.raises(ValueError, match=r"^parameter g must be a number"):
        py.inverse_dynamics(*args, {**p, "g": complex(p["g"], 0.0)})


class DictSubclass(dict):
    """A mapping other than a plain dict."""


def test_equal_mappings_of_other_kinds_give_the_same_result(case):
    py = case.py
    args = arguments(case, "inverse_dynamics", 4)
    want = py.inverse_dynamics(*args, case.p)
    for p in ({k: np.float64(v) for k, v in case.p.items()}, {k: np.array(v) for k, v in case.p.items()},
              dict(reversed(list(case.p.items()))), DictSubclass(case.p), MappingProxyType(case.p)):
        assert rel_err(py.inverse_dynamics(*args, p), want) == 0
