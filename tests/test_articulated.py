"""derive.articulated against Pinocchio and against identities: every candidate program of
forward_dynamics (aba), mass_matrix_inverse (computeMinverse) and forward_dynamics_derivatives
(computeABADerivatives) for every shipped robot and the UR5 and Panda URDFs, at random states
with random parameters, friction and armature; M^-1 M = 1; tau = ID(q, qd, FD(q, qd, tau)) with
the engine's inverse dynamics; central differences of forward dynamics; the pivots D_i those of
M = L^T D L whichever method computes them, and a singular M caught by them."""
from __future__ import annotations

import sys
from typing import NamedTuple

import numpy as np
import pinocchio as pin
import pytest
import reference as ref
import sympy as sp
from numerics import rel_err
from paths import ROOT
from urdf_robots import URDFS, configuration, pinocchio_reference, urdf_path

from derive.algorithms import articulated, customized, placement
from derive.algorithms.placement import Chain
from derive.model import Robot
from derive.readers.toml import ROBOTS, load
from derive.readers.urdf import load_urdf
from derive.simplification import trig_pairs

sys.path.insert(0, str(ROOT / "benchmarks"))
import articulated_counts  # noqa: E402

RTOL = 1e-9
STATES = 4
H = 1e-6  # central-difference step
PIVOT_TOLERANCE = 1e-12  # the generated code's relative pivot threshold
FAST = ("planar2r", "scara")  # derivatives in seconds; the others' derivations join the slow tier
SHIPPED = sorted(p.stem for p in ROBOTS.glob("*.toml"))
ARMS = ("ur5", "panda")


class Case(NamedTuple):
    """A robot with numbers: its chain, parameter values (by symbol name), Pinocchio's model."""

    robot: Robot
    chain: Chain
    params: dict
    model: pin.Model
    fv: np.ndarray
    fc: np.ndarray


def _chain(robot: Robot) -> Chain:
    chain = customized.customizable_chain(robot)
    assert chain is not None, robot.name
    return chain


def shipped_case(name: str, seed: int) -> Case:
    """A shipped robot with random physical parameters (armature on every joint, the SCARA's link
    4 included), Pinocchio's model from the same description."""
    robot = load(ROBOTS / f"{name}.toml").robot
    params = ref.random_chain_parameters(np.random.default_rng(seed), robot)
    model, _ = ref.pinocchio_model(robot, params)
    links = ref.numeric_chain(robot, params).links
    return Case(robot, _chain(robot), params, model, np.array([lk.fv for lk in links]),
                np.array([lk.fc for lk in links]))


def urdf_case(name: str, seed: int) -> Case:
    """A URDF arm with random friction and armature, Pinocchio's model from the same file."""
    relative, options = URDFS[name]
    lock = list(options.get("lock", ()))  # type: ignore[attr-defined]
    robot = load_urdf(urdf_path(relative), name=name, lock=lock).robot
    model, _ = pinocchio_reference(urdf_path(relative), lock)
    rng = np.random.default_rng(seed)
    params = {p.name: (9.81 if p.name == "g" else float(rng.uniform(0.01, 0.5))) for p in robot.parameters}
    model.armature = np.array([params[f"Ia{i}"] for i in range(1, robot.n + 1)])
    return Case(robot, _chain(robot), params, model,
                np.array([params[f"fv{i}"] for i in range(1, robot.n + 1)]),
                np.array([params[f"fc{i}"] for i in range(1, robot.n + 1)]))


def case(name: str, seed: int = 0) -> Case:
    return urdf_case(name, seed) if name in ARMS else shipped_case(name, seed)


def states(c: Case, seed: int):
    """(q, qd, tau) at random, q within the joint limits Pinocchio read where it has them."""
    rng = np.random.default_rng(seed)
    n = c.robot.n
    for _ in range(STATES):
        q = rng.uniform(-np.pi, np.pi, n)
        if np.isfinite(c.model.upperPositionLimit).all() and c.model.upperPositionLimit.max() < 1e3:
            q = np.clip(q, np.maximum(c.model.lowerPositionLimit, -np.pi), np.minimum(c.model.upperPositionLimit, np.pi))
        yield q, rng.normal(size=n) + 0.2 * rng.choice([-1, 1], n), 10 * rng.normal(size=n)


def program(c: Case, parts: tuple, *inputs):
    """The straight-line program (temporaries in order, then the reduced outputs) as a float
    function of the input arrays (symbols `inputs`, in order), the parameters bound."""
    temporaries, reduced = parts
    trig = [(cos, sp.cos(q)) for q, cos, _ in trig_pairs(c.robot)] + [(sin, sp.sin(q)) for q, _, sin in trig_pairs(c.robot)]
    flat = [s for group in inputs for s in group] + list(c.robot.parameters)
    values = [np.float64(c.params[p.name]) for p in c.robot.parameters]  # numpy scalars: 1/0 is inf, as in C
    fn = sp.lambdify(flat, list(reduced), modules=["math", {"sign": np.sign}],
                     cse=lambda _: (trig + list(temporaries), list(reduced)))

    def evaluate(*arrays):
        return np.array(fn(*[np.float64(x) for a in arrays for x in a], *values), float)
    return evaluate


_CANDIDATES: dict = {}


def built(name: str, function: str) -> tuple:
    """(case, [(method, float program)]) of the robot's candidates for `function`, each built once."""
    if (name, function) not in _CANDIDATES:
        c = case(name)
        robot = c.robot
        inputs = (robot.q,) if function == "mass_matrix_inverse" else (robot.q, robot.qd, articulated.tau_symbols(robot))
        found = articulated.candidates(function, robot, c.chain)
        _CANDIDATES[name, function] = (c, [(k.method, program(c, (k.temporaries, k.reduced), *inputs), k)
                                            for k in found])
    return _CANDIDATES[name, function]


def pinocchio_minv(c: Case, data, q) -> np.ndarray:
    pin.computeMinverse(c.model, data, configuration(c.model, q))
    return np.triu(data.Minv) + np.triu(data.Minv, 1).T


def friction(c: Case, qd) -> np.ndarray:
    return c.fv * qd + c.fc * np.sign(qd)


def heavy(names) -> list:
    return [n if n in FAST else pytest.param(n, marks=pytest.mark.slow) for n in names]


ROBOT_NAMES = SHIPPED + [pytest.param(a, marks=pytest.mark.slow) for a in ARMS]


@pytest.mark.parametrize("name", ROBOT_NAMES)
def test_forward_dynamics_matches_aba(name):
    c, found = built(name, "forward_dynamics")
    n, data = c.robot.n, c.model.createData()
    assert [m for m, _, _ in found] == list(articulated.METHODS["forward_dynamics"])
    for q, qd, tau in states(c, 1):
        x = configuration(c.model, q)
        want = pin.aba(c.model, data, x, qd, tau - friction(c, qd))
        m = ref.pinocchio_mass_matrix(c.model, data, x)
        pivots = []
        for method, fn, _ in found:
            out = fn(q, qd, tau)
            assert rel_err(out[:n], want) < RTOL, (method, out[:n], want)
            pivots.append(out[n:])
        for d in pivots:  # the pivots of M = L^T D L, whichever method: D_n = M_nn, their product det M
            assert rel_err(d, pivots[0]) < RTOL
            assert abs(d[-1] - m[-1, -1]) < RTOL * m[-1, -1]
            assert abs(np.prod(d) / np.linalg.det(m) - 1) < 1e-8
            assert (d > PIVOT_TOLERANCE * np.abs(d).max()).all()


@pytest.mark.parametrize("name", ROBOT_NAMES)
def test_mass_matrix_inverse_matches_compute_minverse(name):
    c, found = built(name, "mass_matrix_inverse")
    n, data = c.robot.n, c.model.createData()
    for q, _, _ in states(c, 2):
        m = ref.pinocchio_mass_matrix(c.model, data, configuration(c.model, q))
        want = pinocchio_minv(c, data, q)
        for method, fn, _ in found:
            minv = fn(q)[:n * n].reshape(n, n)
            assert rel_err(minv, want) < RTOL, method
            assert rel_err(minv @ m, np.eye(n)) < RTOL and rel_err(minv, minv.T) < 1e-14


@pytest.mark.parametrize("name", heavy(SHIPPED) + [pytest.param(a, marks=pytest.mark.slow) for a in ARMS])
def test_forward_dynamics_derivatives_match_compute_aba_derivatives(name):
    c, found = built(name, "forward_dynamics_derivatives")
    n, data = c.robot.n, c.model.createData()
    for q, qd, tau in states(c, 3):
        pin.computeABADerivatives(c.model, data, configuration(c.model, q), qd, tau - friction(c, qd))
        minv = np.triu(data.Minv) + np.triu(data.Minv, 1).T
        # viscous friction, which Pinocchio leaves out: qdd = aba(q, qd, tau - fv qd - ...)
        want = (data.ddq_dq, data.ddq_dv - minv @ np.diag(c.fv), minv)
        for method, fn, _ in found:
            out = fn(q, qd, tau)
            for k, w in enumerate(want):
                assert rel_err(out[k * n * n:(k + 1) * n * n].reshape(n, n), w) < RTOL, (method, k)


@pytest.mark.parametrize("name", heavy(SHIPPED))
def test_forward_dynamics_derivatives_match_central_differences(name):
    c, found = built(name, "forward_dynamics_derivatives")
    _, forward = built(name, "forward_dynamics")
    n, eye = c.robot.n, np.eye(c.robot.n)
    fd = forward[0][1]  # the articulated-body algorithm: independent of the LTDL the derivatives use
    for q, qd, tau in states(c, 4):
        by_q = np.array([fd(q + H * e, qd, tau)[:n] - fd(q - H * e, qd, tau)[:n] for e in eye]).T / (2 * H)
        by_qd = np.array([fd(q, qd + H * e, tau)[:n] - fd(q, qd - H * e, tau)[:n] for e in eye]).T / (2 * H)
        by_tau = np.array([fd(q, qd, tau + H * e)[:n] - fd(q, qd, tau - H * e)[:n] for e in eye]).T / (2 * H)
        for _, fn, _ in found:
            out = fn(q, qd, tau)
            for k, w in enumerate((by_q, by_qd, by_tau)):
                assert rel_err(out[k * n * n:(k + 1) * n * n].reshape(n, n), w) < 1e-6


@pytest.mark.parametrize("name", ROBOT_NAMES)
def test_inverse_dynamics_of_forward_dynamics_is_tau(name):
    c, found = built(name, "forward_dynamics")
    robot = c.robot
    inverse = program(c, customized.function_candidates("inverse_dynamics", robot, c.chain)[0], robot.q, robot.qd,
                      robot.qdd)
    for q, qd, tau in states(c, 5):
        for method, fn, _ in found:
            assert rel_err(inverse(q, qd, fn(q, qd, tau)[:robot.n]), tau) < RTOL, method


def test_a_singular_mass_matrix_shows_in_the_pivots():
    # the paper's SCARA gives link 4 no inertia about its axis: M is singular unless a rotor's Ia4 is given
    c = shipped_case("scara", 6)
    _, paper = ref.paper_parameters(np.random.default_rng(6))
    q, qd, tau = next(states(c, 6))
    n = c.robot.n
    for ia4, singular in ((0.0, True), (1e-4, False)):
        params = {**paper, "Ia4": ia4}
        probe = c._replace(params=params)
        m = program(probe, customized.function_candidates("mass_matrix", c.robot, c.chain)[0], c.robot.q)(q).reshape(n, n)
        h = program(probe, customized.function_candidates("nonlinear_effects", c.robot, c.chain)[0], c.robot.q,
                    c.robot.qd)(q, qd)
        for k in articulated.candidates("forward_dynamics", c.robot, c.chain):
            with np.errstate(all="ignore"):
                out = program(probe, (k.temporaries, k.reduced), c.robot.q, c.robot.qd,
                              articulated.tau_symbols(c.robot))(q, qd, tau)
            d = out[n:]
            flagged = not (d > PIVOT_TOLERANCE * np.nanmax(np.abs(d))).all()
            assert flagged == singular, (k.method, d)
            if not singular:
                assert rel_err(out[:n], np.linalg.solve(m, tau - h)) < 1e-8


@pytest.mark.slow
def test_forward_dynamics_costs_under_two_and_a_half_inverse_dynamics(capsys):
    # operation counts, not time: the cheapest candidate within 2.5x the robot's own inverse dynamics
    for name in ("puma560", "ur5", "panda"):
        found = articulated_counts.rows(name)
        with capsys.disabled():
            print("".join(f"\n{name} {f} {m}: {c}" for f, m, c in found))
        ident = found[0][2]["mul"] + found[0][2]["div"]
        cheapest = min(c["mul"] + c["div"] for f, m, c in found if f == "forward_dynamics" and m in
                       articulated.METHODS["forward_dynamics"])
        assert cheapest <= 2.5 * ident, (name, cheapest, ident)


@pytest.mark.parametrize("name", ["scara", "stanford"])
def test_numeric_links_without_armature(name):
    # link data as numbers and no armature: the articulated inertias passed on lose the joint's
    # row and column exactly (revolute and prismatic), which the recursion then skips
    c = shipped_case(name, 7)
    params = {k: (0.0 if k.startswith("Ia") else v) for k, v in c.params.items()}
    values = {p: sp.Float(params[p.name]) for p in c.robot.parameters if p.name != "g"}
    model, _ = ref.pinocchio_model(c.robot, params)
    c = c._replace(chain=placement.chain(c.robot, values), params=params, model=model)
    n, data, robot = c.robot.n, c.model.createData(), c.robot
    forward = [program(c, (k.temporaries, k.reduced), robot.q, robot.qd, articulated.tau_symbols(robot))
               for k in articulated.candidates("forward_dynamics", robot, c.chain)]
    inverse = [program(c, (k.temporaries, k.reduced), robot.q)
               for k in articulated.candidates("mass_matrix_inverse", robot, c.chain)]
    for q, qd, tau in states(c, 7):
        want = pin.aba(c.model, data, q, qd, tau - friction(c, qd))
        assert all(rel_err(fn(q, qd, tau)[:n], want) < RTOL for fn in forward)
        assert all(rel_err(fn(q)[:n * n].reshape(n, n), pinocchio_minv(c, data, q)) < RTOL for fn in inverse)
