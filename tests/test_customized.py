"""The customized Newton-Euler engine against independent references: the base-frame numeric
recursion of tests/reference.py and Pinocchio, on the shipped robots and on random calibrated
chains (random twists and offsets, revolute and prismatic joints, massless links, numeric and
symbolic inertia). Plus the properties the engine promises: no sin or cos of a constant in
generated code, numeric data never costlier than symbolic, and the grouping of parameters
changing no joint force."""
from __future__ import annotations

import sys

import numpy as np
import pytest
import reference
import sympy as sp
from generated_code import unavailable
from paths import ROOT

from derive.algorithms import customized, placement
from derive.lowering import cse_program, function_specs, grouped_inverse_dynamics
from derive.model import PRISMATIC, REVOLUTE, Robot, symbolic_link
from derive.readers.toml import load, parse
from derive.simplification import operation_counts, trig_pairs

sys.path.insert(0, str(ROOT / "benchmarks"))

RTOL = 1e-10


def evaluate(robot, parts, params, q, qd=None, qdd=None):
    """The engine's straight-line program evaluated in floats (temporaries in order)."""
    temporaries, outputs = parts
    env = {p: params[p.name] for p in robot.parameters}
    zeros = np.zeros(robot.n)
    for values, symbols in ((q, robot.q), (zeros if qd is None else qd, robot.qd),
                            (zeros if qdd is None else qdd, robot.qdd)):
        env.update(zip(symbols, map(float, values)))
    for qi, c, s in trig_pairs(robot):
        env[c], env[s] = np.cos(env[qi]), np.sin(env[qi])
    for symbol, value in temporaries:
        env[symbol] = float(value.xreplace(env))
    return np.array([float(sp.sympify(e).xreplace(env)) for e in outputs])


def scaled_max_err(a, b) -> float:
    """max |a - b| / max(1, max |b|): relative, and absolute below unit size (max norm, unlike
    numerics.rel_err)."""
    return float(np.max(np.abs(a - b))) / max(1.0, float(np.max(np.abs(b))))


def calibrated_robot(rng, n, symbolic_inertia, prismatic=()):
    """A chain with random twists (some near pi/2), joint offsets and lengths, as numbers, and
    inertial parameters as the contract's symbols (the values come with the parameter set)."""
    links = []
    for i in range(1, n + 1):
        q = sp.Symbol(f"q{i}", real=True)
        joint = PRISMATIC if i - 1 in prismatic else REVOLUTE
        alpha = sp.pi / 2 + sp.Rational(int(rng.integers(-20, 20)), 10000) if i % 2 else sp.Rational(
            int(rng.integers(-3000, 3000)), 1000)
        offset = sp.Rational(int(rng.integers(-100, 100)), 1000)
        a, d = (sp.Rational(int(rng.integers(0, 400)), 1000) for _ in range(2))
        theta, dd = (q + offset, d) if joint == REVOLUTE else (offset, q + d)
        link = symbolic_link(i, joint, q, theta, dd, a, alpha)
        links.append(link)
    robot = Robot(f"calibrated{n}", tuple(links), (0, 0, -sp.Symbol("g", real=True)),
                  (sp.Symbol("g", real=True),) + tuple(s for l in links for s in _link_symbols(l)))
    return robot


def _link_symbols(link):
    return [x for x in (link.m, *link.com, *link.inertia, link.fv, link.fc, link.Ia) if isinstance(x, sp.Symbol)]


def chain_parameters(rng, robot, massless=()):
    """Random physical values; links in `massless` (0-based) get no mass and no inertia."""
    params = reference.random_chain_parameters(rng, robot)
    for i in massless:
        for field in ("m", "cx", "cy", "cz", "Ixx", "Ixy", "Ixz", "Iyy", "Iyz", "Izz"):
            params[f"{field}{i + 1}"] = 0.0
    return params


def numeric_chain_of(robot, params):
    values = {p: sp.Float(params[p.name]) for p in robot.parameters if p.name != "g"}
    return placement.chain(robot, values)


def check_against_references(robot, chain, params, rng, variants=None, states=3):
    nc = reference.numeric_chain(robot, params)
    model, data = reference.pinocchio_model(nc, params)
    n = robot.n
    for barycentric, bodies in variants or customized.body_variants(chain, robot):
        recursion = customized.Recursion(chain, robot, barycentric=barycentric, bodies=bodies)
        parts = customized.program_parts(*customized.inverse_dynamics(chain, robot, recursion))
        columns = customized.program_parts(*_flat(customized._columns(chain, robot, barycentric, bodies)))
        for _ in range(states):
            q, qd, qdd = rng.uniform(-2, 2, (3, n))
            ours = evaluate(robot, parts, params, q, qd, qdd)
            assert scaled_max_err(ours, reference.rnea_numeric(nc, params, q, qd, qdd)) < RTOL
            pin = reference.pinocchio_inverse_dynamics(model, data, nc.links, q, qd, qdd)
            assert scaled_max_err(ours, pin) < RTOL
            mass = evaluate(robot, columns, params, q).reshape(n, n)
            assert scaled_max_err(mass, reference.pinocchio_mass_matrix(model, data, q)) < RTOL


def _flat(rec_matrix):
    rec, m = rec_matrix
    return rec, list(m)


@pytest.mark.parametrize("name", ["puma560", "stanford", "scara", "cobra600", "planar2r"])
def test_shipped_robots_match_the_references(name):
    robot = load(ROOT / "derive" / "robots" / f"{name}.toml").robot
    rng = np.random.default_rng(5)
    params = reference.random_chain_parameters(rng, robot)
    check_against_references(robot, placement.chain(robot), params, rng)


# 3 and 6 joints (a prismatic joint, massless links) in the fast tier; the others 3-5 s each
@pytest.mark.parametrize("n, prismatic, massless, seed", [
    (3, (), (), 1), pytest.param(4, (1,), (2,), 2, marks=pytest.mark.slow),
    pytest.param(5, (0, 3), (4,), 3, marks=pytest.mark.slow), (6, (2,), (0, 3), 4),
    pytest.param(8, (5,), (6,), 5, marks=pytest.mark.slow)])
def test_random_calibrated_chains_match_the_references(n, prismatic, massless, seed):
    rng = np.random.default_rng(seed)
    robot = calibrated_robot(rng, n, True, prismatic)
    params = chain_parameters(rng, robot, massless)
    # numeric inertia (massless links included, which the Robot model itself refuses)
    check_against_references(robot, numeric_chain_of(robot, params), params, rng)
    if n <= 5:  # symbolic inertia: the same program for every parameter set
        check_against_references(robot, placement.chain(robot), params, rng, states=2)


def test_grouping_changes_no_joint_force_and_drops_what_reaches_the_base():
    rng = np.random.default_rng(9)
    robot = calibrated_robot(rng, 4, True, prismatic=(2,))
    chain = placement.chain(robot)
    bary = tuple(customized.body_form(b, True) for b in chain.bodies)
    grouped = customized.regrouped(chain, bary)
    assert grouped[0][0] == 0 and grouped[0][1][2] == 0  # link 1's mass and MZ went to the base
    params = chain_parameters(rng, robot)
    q, qd, qdd = rng.uniform(-2, 2, (3, robot.n))
    results = [evaluate(robot, customized.program_parts(*customized.inverse_dynamics(
        chain, robot, customized.Recursion(chain, robot, bodies=b))), params, q, qd, qdd) for b in (bary, grouped)]
    assert scaled_max_err(results[1], results[0]) < RTOL


def test_a_mutated_recursion_is_caught(monkeypatch):
    # the checks above can fail: drop the Coriolis term of the revolute step and they must
    rng = np.random.default_rng(3)
    robot = calibrated_robot(rng, 3, True)
    params = chain_parameters(rng, robot)
    chain = numeric_chain_of(robot, params)
    original = customized.Recursion._u

    def wrong(self, w, wd):
        return original(self, w, wd) + sp.eye(3) * sp.Rational(1, 1000) * w[0]

    monkeypatch.setattr(customized.Recursion, "_u", wrong)
    with pytest.raises(AssertionError):
        check_against_references(robot, chain, params, rng, states=1)


def _calls(program) -> set:
    exprs = [e for _, e in program.temporaries] + [e for _, es in program.outputs for e in es]
    return {f for e in exprs for f in sp.sympify(e).atoms(sp.Function)}


def calibrated_description(numeric: bool) -> dict:
    links = []
    for i, (alpha, offset) in enumerate([("pi/2 + 0.0012", "0.1"), ("0", "-0.02"), ("-pi/2", "0.3")]):
        row = {"joint": "R", "theta": f"q + {offset}", "d": 0.1 * i, "a": 0.2, "alpha": alpha}
        if numeric:
            row.update(m=1 + i, com=[0.01, 0.02, -0.05], inertia=[0.02, 0, 0, 0.03, 0, 0.04], Ia=0.01)
        links.append(row)
    return {"name": "calibrated", "parameters": ["g"], "gravity": [0, 0, "-g"], "links": links}


def test_no_generated_function_calls_sin_or_cos_of_a_constant():
    robot = parse(calibrated_description(True)).robot
    programs = [cse_program(s, robot) for s in function_specs(robot)]
    for program in programs:
        for call in _calls(program):
            assert call.free_symbols, f"{program.spec.name} calls {call}"
        assert all(q in robot.q for _, _, q in program.trig), program.trig
    assert {fn for p in programs for _, fn, _ in p.trig} == {"cos", "sin"}


def test_numeric_data_never_cost_more_than_symbolic():
    numeric, symbolic = (parse(calibrated_description(flag)).robot for flag in (True, False))
    for fn in customized.ENGINE_FUNCTIONS:
        counts = [min(operation_counts([e for _, e in t] + list(o))["mul"]
                      for t, o in customized.function_candidates(fn, robot, placement.chain(robot)))
                  for robot in (numeric, symbolic)]
        assert counts[0] <= counts[1], (fn, counts)


def test_puma_inverse_dynamics_is_below_the_traced_recursion():
    # CasADi's SX trace of a textbook recursion gives 280 multiplications (issue 14)
    robot = load(ROOT / "derive" / "robots" / "puma560.toml").robot
    spec = next(s for s in function_specs(robot) if s.name == "inverse_dynamics")
    program = cse_program(spec, robot)
    assert operation_counts([e for _, e in program.temporaries] + list(program.outputs[0][1]))["mul"] < 280
    assert grouped_inverse_dynamics(robot)[1].spec.name == "inverse_dynamics_grouped"


def test_the_casadi_peer_is_the_same_recursion_and_costs_more():
    # the benchmark's peer (benchmarks/casadi_peer.py) must compute the same joint forces, else
    # its count is no floor
    try:
        import casadi_peer
    except ImportError:
        unavailable("casadi is not installed", "pip install -e '.[dev]'")
    robot = load(ROOT / "derive" / "robots" / "puma560.toml").robot
    rng = np.random.default_rng(2)
    params = reference.random_chain_parameters(rng, robot)
    function = casadi_peer.textbook_rnea(robot)
    q, qd, qdd = rng.uniform(-2, 2, (3, robot.n))
    peer = np.array(function(q, qd, qdd, [params[n] for n in robot.parameter_names])).ravel()
    assert scaled_max_err(peer, reference.rnea_numeric(robot, params, q, qd, qdd)) < RTOL
    spec = next(s for s in function_specs(robot) if s.name == "inverse_dynamics")
    program = cse_program(spec, robot)
    ours = operation_counts([e for _, e in program.temporaries] + list(program.outputs[0][1]))["mul"]
    assert ours < casadi_peer.multiplications(casadi_peer.generated_c(function))
