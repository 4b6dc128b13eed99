"""The Newton-Euler engine against an independent Lagrange derivation (tests/lagrange.py), and the
structural identities of tau = M(q) qdd + c(q, qd) + g(q) + friction(qd), for the full 56-parameter
SCARA of the contract (docs/conventions.md)."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import sympy as sp
from lagrange import lagrange_dynamics  # tests/ is on sys.path (pytest's rootdir conftest)
from reference import random_parameters

from derive.algorithms.dynamics import coriolis_matrix, derive_dynamics, rnea
from derive.model import LINK_FIELDS, Robot, check_parameters, link_symbols, symbolic_link
from derive.padhy1992.scara import PARAM_NAMES
from derive.simplification import equal, from_trig_symbols, time_derivative

N_POINTS = 300
RTOL = 1e-10


@pytest.fixture(scope="module")
def dyn(dynamics):
    return dynamics


@pytest.fixture(scope="module")
def lag(robot):
    return lagrange_dynamics(robot)


def _zero(expr, robot):
    return equal(expr, 0, robot)


def _mismatches(a: sp.Matrix, b: sp.Matrix, robot) -> list:
    assert a.shape == b.shape
    return [(i, j) for i in range(a.rows) for j in range(a.cols) if not equal(a[i, j], b[i, j], robot)]


# ---------------------------------------------------------------- engine == Lagrange (symbolic)

def test_mass_matrix_equals_lagrange(robot, dyn, lag):
    assert dyn.mass_matrix.shape == (robot.n, robot.n)
    assert _mismatches(lag.mass_matrix, dyn.mass_matrix, robot) == []


def test_tau_equals_lagrange(robot, dyn, lag):
    """The full joint forces of the recursion, friction and armature included."""
    assert _mismatches(lag.tau(friction=True), dyn.tau, robot) == []


def test_split_equals_lagrange(robot, dyn, lag):
    """Lagrange's velocity-and-gravity forces are the engine's c + g; its dV/dq is the engine's g."""
    assert _mismatches(lag.bias, dyn.coriolis_forces + dyn.gravity, robot) == []
    assert _mismatches(lag.gravity, dyn.gravity, robot) == []
    assert _mismatches(lag.friction, dyn.friction, robot) == []


def test_contract_prismatic_row(robot, dyn):
    """tau3 = (m3 + m4)(d3dd - g) + Ia3 d3dd + friction (contract, 'Generalized forces')."""
    s = {name: sym for name, sym in zip(PARAM_NAMES, robot.parameters)}
    q3d, q3dd = robot.qd[2], robot.qdd[2]
    expected = ((s["m3"] + s["m4"]) * (q3dd - s["g"]) + s["Ia3"] * q3dd
                + s["fv3"] * q3d + s["fc3"] * sp.sign(q3d))
    assert equal(dyn.tau[2], expected, robot)


@pytest.mark.slow  # a second robot's Lagrangian, symbolically (about 4 s)
def test_spatial_robot_equals_lagrange():
    """The SCARA has every axis vertical, so its joint forces ignore alpha, the products of inertia,
    Ixx, Iyy and cz; a small spatial RRP arm (twists, a joint offset, the d = -q prismatic sign)
    checks the engine and the Lagrange model on those fields too."""
    a1, d1, g = sp.symbols("a1 d1 g", real=True)
    q1, q2, q3 = sp.symbols("q1 q2 q3", real=True)
    links = (symbolic_link(1, "R", q1, theta=q1, d=d1, a=a1, alpha=sp.pi / 2),
             symbolic_link(2, "R", q2, theta=q2 + sp.pi / 2, d=0, a=0, alpha=-sp.pi / 2),
             symbolic_link(3, "P", q3, theta=0, d=-q3, a=0, alpha=0))
    params = (a1, d1, g) + tuple(link_symbols(i)[f] for i in range(1, 4) for f in LINK_FIELDS)
    arm = Robot("spatial_rrp", links, (0, 0, -g), params)
    dyn, lag = derive_dynamics(arm), lagrange_dynamics(arm)
    used = {s.name for s in dyn.tau.free_symbols}
    assert {"Ixy2", "Ixz2", "Iyz2", "Ixx3", "cz2"} <= used  # the fields the SCARA cannot test
    assert _mismatches(lag.mass_matrix, dyn.mass_matrix, arm) == []
    assert _mismatches(lag.tau(friction=True), dyn.tau, arm) == []


# ---------------------------------------------------------------- structure of the engine's split

def test_mass_matrix_symmetric(robot, dyn, lag):
    for m in (dyn.mass_matrix, lag.mass_matrix):
        assert _mismatches(m, m.T, robot) == []


@pytest.fixture(scope="module")
def christoffel(robot, dyn):
    return coriolis_matrix(robot, dyn.mass_matrix)


def test_coriolis_is_christoffel_times_qd(robot, dyn, christoffel):
    assert _mismatches(dyn.coriolis_forces, christoffel * sp.Matrix(robot.qd), robot) == []


def test_mdot_minus_2c_skew(robot, dyn, christoffel):
    mdot = dyn.mass_matrix.applyfunc(lambda e: time_derivative(e, robot))
    assert all(e.free_symbols.isdisjoint(robot.qdd) for e in mdot)  # M depends on q only
    n = mdot - 2 * christoffel
    qd = sp.Matrix(robot.qd)
    assert _zero((qd.T * n * qd)[0], robot)
    assert _mismatches(n, -n.T, robot) == []  # the stronger property of the Christoffel C


def test_gravity_is_tau_at_rest(robot, dyn, lag):
    zeros = [0] * robot.n
    at_rest = rnea(robot, qd=zeros, qdd=zeros, friction=False).tau
    assert _mismatches(dyn.gravity, at_rest, robot) == []
    rest = {v: 0 for v in robot.qd + robot.qdd}
    assert _mismatches(dyn.gravity, dyn.tau.xreplace(rest), robot) == []  # sign(0) = 0
    assert _mismatches(dyn.gravity, lag.tau().xreplace(rest), robot) == []
    assert all(e.free_symbols.isdisjoint(robot.qd + robot.qdd) for e in dyn.gravity)


# ---------------------------------------------------------------- numeric checks

def _numeric(expr: sp.Matrix, robot):
    args = (*robot.q, *robot.qd, *robot.qdd, *robot.parameters)
    return sp.lambdify(args, from_trig_symbols(expr, robot), modules="numpy")


def _draw(rng, robot, armature=True):
    p = random_parameters(rng)
    if not armature:
        p.update({f"Ia{i}": 0.0 for i in range(1, robot.n + 1)})
    check_parameters(robot, p)
    q = rng.uniform(-np.pi, np.pi, robot.n)
    q[2] = rng.uniform(-0.5, 0.5)
    qd, qdd = rng.normal(size=robot.n), rng.normal(size=robot.n)
    return (*q, *qd, *qdd, *(p[name] for name in robot.parameter_names))


def test_mass_matrix_positive_definite(robot, dyn, lag):
    rng = np.random.default_rng(1992)
    m_engine, m_lag = _numeric(dyn.mass_matrix, robot), _numeric(lag.mass_matrix, robot)
    for k in range(N_POINTS):
        args = _draw(rng, robot, armature=bool(k % 2))
        m = np.asarray(m_engine(*args), dtype=float)
        np.testing.assert_allclose(m, m.T, rtol=0, atol=1e-12)
        assert np.linalg.eigvalsh(m).min() > 0, (k, np.linalg.eigvalsh(m))
        np.testing.assert_allclose(np.asarray(m_lag(*args), dtype=float), m, rtol=RTOL, atol=RTOL * np.abs(m).max())


def test_tau_numerically_equals_lagrange(robot, dyn, lag):
    """An evaluation that does not rely on the symbolic zero test."""
    rng = np.random.default_rng(56)
    t_engine, t_lag = _numeric(dyn.tau, robot), _numeric(lag.tau(friction=True), robot)
    for _ in range(N_POINTS):
        args = _draw(rng, robot)
        a = np.asarray(t_engine(*args), dtype=float).ravel()
        b = np.asarray(t_lag(*args), dtype=float).ravel()
        np.testing.assert_allclose(b, a, rtol=RTOL, atol=RTOL * np.abs(a).max())


# ---------------------------------------------------------------- the comparison can fail

def _mutant(robot, k, **changes):
    links = list(robot.links)
    links[k] = dataclasses.replace(links[k], **changes)
    return dataclasses.replace(robot, links=tuple(links))


@pytest.mark.slow  # a whole wrong-sign Lagrangian (about 3 s)
def test_comparison_detects_a_wrong_prismatic_sign(robot, dyn):
    """Lagrange on d3 = +q3 (the opposite of the contract) must disagree with the engine's tau3."""
    q3 = robot.q[2]
    wrong = lagrange_dynamics(_mutant(robot, 2, d=q3))
    assert not equal(wrong.tau(friction=True)[2], dyn.tau[2], robot)


def test_comparison_detects_flipped_gravity(robot, dyn, lag):
    g = robot.parameters[PARAM_NAMES.index("g")]
    flipped = lag.tau(friction=True).xreplace({g: -g})
    assert _mismatches(flipped, dyn.tau, robot) == [(2, 0)]  # only the vertical joint feels g
