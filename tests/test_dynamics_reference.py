"""The derived closed-form dynamics against two independent numeric references: a base-frame
numpy Newton-Euler (tests/reference.py) and Pinocchio (rnea + friction, crba), over 1000 random
states with random physical parameters, under the paper's assumptions, and for the forward
kinematics. The two references are also checked against each other, on the SCARA and on generic
chains whose geometry (twists, offsets, negative gains, tilted gravity) the SCARA does not exercise.
"""
from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
import reference as ref  # tests/ is on sys.path (pytest's rootdir conftest)
import sympy as sp
from numerics import rel_err

from derive.algorithms.dynamics import derive_dynamics
from derive.algorithms.kinematics import arm_matrix, frame_transforms
from derive.model import LINK_FIELDS, Robot, check_parameters, link_symbols, symbolic_link
from derive.padhy1992.scara import PARAM_NAMES, paper_assumptions
from derive.simplification import from_trig_symbols

TOL = 1e-10
N_STATES = 1000
STATES_PER_PARAMETER_SET = 10
SEED = 19920601


def assert_close(errors, what: str, tol: float = TOL):
    errors = np.asarray(errors)
    worst = int(np.argmax(errors))
    assert errors[worst] <= tol, f"{what}: worst relative error {errors[worst]:.3e} at state {worst} (tol {tol})"


# ---------------------------------------------------------------------------------------------
# compiled derivation
# ---------------------------------------------------------------------------------------------


class Compiled:
    """dyn.tau, dyn.mass_matrix and the split terms of a robot, lambdified once."""

    def __init__(self, robot: Robot, subs: dict | None = None, params: tuple | None = None, dyn=None):
        # dyn: the robot's derive_dynamics where the caller has it (the session's SCARA derivation)
        self.robot = robot
        self.dyn = derive_dynamics(robot) if dyn is None else dyn
        subs = subs or {}
        self.params = tuple(robot.parameters) if params is None else params
        args = (robot.q, robot.qd, robot.qdd, self.params)

        def compile_(matrix):
            expr = from_trig_symbols(sp.Matrix(matrix).xreplace(subs), robot)
            return sp.lambdify(args, expr, modules="numpy", cse=True)

        self._tau = compile_(self.dyn.tau)
        self._mass = compile_(self.dyn.mass_matrix)
        self._gravity = compile_(self.dyn.gravity)
        self._coriolis = compile_(self.dyn.coriolis_forces)
        self._friction = compile_(self.dyn.friction)
        self.tau_expr = self.dyn.tau.xreplace(subs)

    def _call(self, fn, p, q, qd=None, qdd=None, shape=None):
        n = self.robot.n
        zero = np.zeros(n)
        out = fn(tuple(q), tuple(zero if qd is None else qd), tuple(zero if qdd is None else qdd), tuple(p))
        return np.asarray(out, float).reshape(shape or (n,))

    def tau(self, p, q, qd, qdd):
        return self._call(self._tau, p, q, qd, qdd)

    def mass(self, p, q):
        n = self.robot.n
        return self._call(self._mass, p, q, shape=(n, n))

    def gravity(self, p, q):
        return self._call(self._gravity, p, q)

    def coriolis_forces(self, p, q, qd):
        return self._call(self._coriolis, p, q, qd)

    def friction(self, p, qd):
        return self._call(self._friction, p, np.zeros(self.robot.n), qd)


@pytest.fixture(scope="module")
def derived(robot, dynamics):
    return Compiled(robot, dyn=dynamics)


def random_state(rng):
    q = np.array([rng.uniform(-np.pi, np.pi), rng.uniform(-np.pi, np.pi), rng.uniform(0.0, 0.3),
                  rng.uniform(-np.pi, np.pi)])
    qd = rng.uniform(-3.0, 3.0, 4)
    qdd = rng.uniform(-6.0, 6.0, 4)
    return q, qd, qdd


class Case:
    """One parameter set with its numeric chain and Pinocchio model."""

    def __init__(self, robot, params):
        self.params = params
        self.p = tuple(params[name] for name in robot.parameter_names)
        self.chain = ref.numeric_chain(robot, params)
        self.model, self.data = ref.pinocchio_model(self.chain, None)


@pytest.fixture(scope="module")
def evaluated(robot, derived):
    """All 1000 states evaluated once by the derivation and by both references."""
    rng = np.random.default_rng(SEED)
    out = {k: [] for k in ("tau", "tau_num", "tau_pin", "M", "M_num", "M_pin")}
    case = None
    for k in range(N_STATES):
        if k % STATES_PER_PARAMETER_SET == 0:
            case = Case(robot, ref.random_parameters(rng))
        q, qd, qdd = random_state(rng)
        if k % 7 == 3:  # exercise sign(0) = 0 of the Coulomb term
            qd[rng.integers(4)] = 0.0
        if k % 50 == 0:  # and the all-at-rest case
            qd[:] = 0.0
        out["tau"].append(derived.tau(case.p, q, qd, qdd))
        out["tau_num"].append(ref.rnea_numeric(case.chain, None, q, qd, qdd))
        out["tau_pin"].append(ref.pinocchio_inverse_dynamics(case.model, case.data, case.chain.links, q, qd, qdd))
        out["M"].append(derived.mass(case.p, q))
        out["M_num"].append(ref.mass_matrix_numeric(case.chain, None, q))
        out["M_pin"].append(ref.pinocchio_mass_matrix(case.model, case.data, q))
    return {k: np.array(v) for k, v in out.items()}


# ---------------------------------------------------------------------------------------------
# the parameters themselves
# ---------------------------------------------------------------------------------------------


def test_random_parameters_are_physical(robot):
    rng = np.random.default_rng(SEED + 1)
    for _ in range(50):
        params = ref.random_parameters(rng)
        assert tuple(params) == PARAM_NAMES
        check_parameters(robot, params)  # masses positive, inertia PSD with the triangle inequality
        for i in range(1, 5):
            tensor = ref.link_data(robot, params)[i - 1].inertia
            principal = np.linalg.eigvalsh(tensor)
            assert principal.min() > 0
            assert principal.max() <= principal.sum() - principal.max() + 1e-12
            assert params[f"fv{i}"] > 0 and params[f"fc{i}"] > 0 and params[f"Ia{i}"] > 0


# ---------------------------------------------------------------------------------------------
# the derivation against the references
# ---------------------------------------------------------------------------------------------


def test_tau_matches_numeric_rnea(evaluated):
    errors = [rel_err(a, b) for a, b in zip(evaluated["tau"], evaluated["tau_num"])]
    assert_close(errors, "dyn.tau vs rnea_numeric")


def test_tau_matches_pinocchio_rnea(evaluated):
    errors = [rel_err(a, b) for a, b in zip(evaluated["tau"], evaluated["tau_pin"])]
    assert_close(errors, "dyn.tau vs pinocchio.rnea + friction")


def test_mass_matrix_matches_pinocchio_crba(evaluated):
    errors = [rel_err(a, b) for a, b in zip(evaluated["M"], evaluated["M_pin"])]
    assert_close(errors, "dyn.mass_matrix vs pinocchio.crba")


def test_mass_matrix_matches_numeric_rnea(evaluated):
    errors = [rel_err(a, b) for a, b in zip(evaluated["M"], evaluated["M_num"])]
    assert_close(errors, "dyn.mass_matrix vs rnea_numeric columns")


def test_mass_matrix_symmetric_positive_definite(evaluated):
    for m in evaluated["M"]:
        assert np.allclose(m, m.T, rtol=0, atol=1e-12 * np.abs(m).max())
        assert np.linalg.eigvalsh(m).min() > 0


def test_references_agree(evaluated):
    """The numpy Newton-Euler and Pinocchio, on their own (no derivation involved)."""
    tau_err = [rel_err(a, b) for a, b in zip(evaluated["tau_num"], evaluated["tau_pin"])]
    m_err = [rel_err(a, b) for a, b in zip(evaluated["M_num"], evaluated["M_pin"])]
    assert_close(tau_err, "rnea_numeric vs pinocchio.rnea")
    assert_close(m_err, "mass_matrix_numeric vs pinocchio.crba")


def test_split_terms_match_pinocchio(robot, derived):
    """dyn.gravity = g(q), dyn.coriolis_forces = c(q, qd), dyn.friction, and M qdd + c + g + friction = tau."""
    rng = np.random.default_rng(SEED + 2)
    errs = {"gravity": [], "coriolis": [], "friction": [], "sum": []}
    for k in range(200):
        if k % 10 == 0:
            case = Case(robot, ref.random_parameters(rng))
        q, qd, qdd = random_state(rng)
        grav = np.array(pin.computeGeneralizedGravity(case.model, case.data, q))
        nle = np.array(pin.nonLinearEffects(case.model, case.data, q, qd))
        fric = ref.friction_numeric(case.chain.links, qd, np.zeros(4))
        errs["gravity"].append(rel_err(derived.gravity(case.p, q), grav))
        errs["coriolis"].append(rel_err(derived.coriolis_forces(case.p, q, qd), nle - grav))
        errs["friction"].append(rel_err(derived.friction(case.p, qd), fric))
        split = (derived.mass(case.p, q) @ qdd + derived.coriolis_forces(case.p, q, qd) + derived.gravity(case.p, q)
                 + derived.friction(case.p, qd))
        errs["sum"].append(rel_err(split, derived.tau(case.p, q, qd, qdd)))
    for name, e in errs.items():
        assert_close(e, f"split term {name}")


# ---------------------------------------------------------------------------------------------
# the paper's assumptions
# ---------------------------------------------------------------------------------------------

L3 = sp.Symbol("l3", real=True)
PAPER_FREE = ref.PAPER_FREE


@pytest.fixture(scope="module")
def paper(robot, dynamics):
    """The derivation with paper_assumptions() substituted symbolically, lambdified in the nine
    remaining symbols."""
    symbols = {p.name: p for p in robot.parameters}
    symbols["l3"] = L3
    return Compiled(robot, subs=paper_assumptions(), params=tuple(symbols[n] for n in PAPER_FREE), dyn=dynamics)


def test_paper_assumptions_match_references(robot, paper):
    assert sp.expand(paper.tau_expr[3]) == 0, "Gamma4 must vanish under the paper's assumptions"
    rng = np.random.default_rng(SEED + 3)
    err_num, err_pin, err_m = [], [], []
    for k in range(300):
        if k % 10 == 0:
            free, params = ref.paper_parameters(rng)
            case = Case(robot, params)
            p = tuple(free[n] for n in PAPER_FREE)
        q, qd, qdd = random_state(rng)
        if k % 10 == 9:
            qd[:], qdd[:] = 0.0, 0.0
        tau = paper.tau(p, q, qd, qdd)
        tau_num = ref.rnea_numeric(case.chain, None, q, qd, qdd)
        tau_pin = ref.pinocchio_inverse_dynamics(case.model, case.data, case.chain.links, q, qd, qdd)
        err_num.append(rel_err(tau, tau_num))
        err_pin.append(rel_err(tau, tau_pin))
        err_m.append(rel_err(paper.mass(p, q), ref.pinocchio_mass_matrix(case.model, case.data, q)))
        scale = np.linalg.norm(tau_num)
        assert abs(tau_num[3]) <= 1e-12 * scale and abs(tau_pin[3]) <= 1e-12 * scale
        m34 = free["m3"] + free["m4"]
        assert tau_num[2] == pytest.approx(m34 * (qdd[2] - free["g"]), rel=1e-12)
        if not qd.any() and not qdd.any():  # static: the paper's F3 = -tau3 = (m3 + m4) g
            assert -tau_pin[2] == pytest.approx(m34 * free["g"], rel=1e-12)
    assert_close(err_num, "paper assumptions: dyn.tau vs rnea_numeric")
    assert_close(err_pin, "paper assumptions: dyn.tau vs pinocchio")
    assert_close(err_m, "paper assumptions: dyn.mass_matrix vs pinocchio.crba")


# ---------------------------------------------------------------------------------------------
# forward kinematics
# ---------------------------------------------------------------------------------------------


def test_forward_kinematics_matches_pinocchio(robot):
    args = (robot.q, tuple(robot.parameters))
    arm = sp.lambdify(args, from_trig_symbols(arm_matrix(robot), robot), modules="numpy")
    frames = [sp.lambdify(args, from_trig_symbols(t, robot), modules="numpy") for t in frame_transforms(robot)[1:]]
    rng = np.random.default_rng(SEED + 4)
    for k in range(200):
        if k % 10 == 0:
            params = ref.random_parameters(rng)
            case = Case(robot, params)
            tool = case.model.getFrameId("tool")
            dh_ids = [case.model.getFrameId(f"dh{i}") for i in range(1, 5)]
        q, _, _ = random_state(rng)
        pin.framesForwardKinematics(case.model, case.data, q)
        t_pin = case.data.oMf[tool].homogeneous
        t_sym = np.asarray(arm(tuple(q), case.p), float)
        assert np.allclose(t_sym, t_pin, rtol=0, atol=1e-12)
        assert np.allclose(ref.forward_kinematics_numeric(case.chain, None, q), t_pin, rtol=0, atol=1e-12)
        for fid, fn in zip(dh_ids, frames):
            assert np.allclose(np.asarray(fn(tuple(q), case.p), float), case.data.oMf[fid].homogeneous,
                               rtol=0, atol=1e-12)
        # the contract's closed form of the tool pose
        l1, l2, d2 = params["l1"], params["l2"], params["d2"]
        c12, s12 = np.cos(q[0] + q[1]), np.sin(q[0] + q[1])
        expected = [l1 * np.cos(q[0]) + l2 * c12, l1 * np.sin(q[0]) + l2 * s12, -d2 - q[2]]
        assert np.allclose(t_pin[:3, 3], expected, rtol=0, atol=1e-12)
        phi = q[0] + q[1] + q[3]
        assert np.allclose(t_pin[:3, :3], ref.rot_z(phi), rtol=0, atol=1e-12)


# ---------------------------------------------------------------------------------------------
# generic chains: geometry the SCARA leaves untested
# ---------------------------------------------------------------------------------------------


A1, A2, G = sp.symbols("a1 a2 g", real=True)
_Q = sp.Symbol("q")  # placeholder for the joint variable in the rows below
_LOCALS = {"A1": A1, "A2": A2, "q": _Q}


def _chain_robot(name, specs, gravity) -> Robot:
    """A robot from rows (joint, (theta, d, a, alpha)) written as strings in q, A1, A2."""
    qs = sp.symbols(f"q1:{len(specs) + 1}", real=True)
    links = tuple(symbolic_link(i, joint, qs[i - 1],
                                *(sp.sympify(e, locals=_LOCALS).xreplace({_Q: qs[i - 1]}) for e in row))
                  for i, (joint, row) in enumerate(specs, start=1))
    params = (A1, A2, G) + tuple(link_symbols(i)[f] for i in range(1, len(specs) + 1) for f in LINK_FIELDS)
    return Robot(name=name, links=links, gravity=gravity, parameters=params)


def generic_rpr() -> Robot:
    """R (gain -1, offset, twist) - P (gain -1, offset, twist) - R (offset, twist), gravity tilted.
    Right-angle twists and offsets only: irrational cosines make the derivation ~10x slower."""
    return _chain_robot("rpr", [("R", ("-q + pi/2", "A2", "A1", "pi/2")),
                                ("P", ("pi/2", "-q + A2", "A1", "-pi/2")),
                                ("R", ("q + pi", "A1", "A2", "-pi/2"))], (G / 3, 0, -G))


def generic_rrpr() -> Robot:
    """Four joints, every kind of gain, offset and twist; too slow to derive in this file (about
    100 s), used to cross-check the two references."""
    return _chain_robot("rrpr", [("R", ("q + pi/6", "A2", "A1", "pi/2")),
                                 ("R", ("-q", "0", "A2", "-pi/2")),
                                 ("P", ("pi/3", "q + A1", "A1", "pi/2")),
                                 ("R", ("q - pi/5", "A2", "0", "pi/4"))], (0.2 * G, -0.3 * G, -G))


def _chain_state(rng, robot):
    q = np.array([rng.uniform(-np.pi, np.pi) if l.joint == "R" else rng.uniform(-0.3, 0.3) for l in robot.links])
    return q, rng.uniform(-3, 3, robot.n), rng.uniform(-6, 6, robot.n)


def test_generic_chain_references_agree():
    robot = generic_rrpr()
    assert [float(l.joint_gain) for l in robot.links] == [1, -1, 1, 1]
    rng = np.random.default_rng(SEED + 5)
    err_tau, err_m, err_fk = [], [], []
    for k in range(200):
        if k % 10 == 0:
            case = Case(robot, ref.random_chain_parameters(rng, robot))
            tool = case.model.getFrameId("tool")
        q, qd, qdd = _chain_state(rng, robot)
        err_tau.append(rel_err(ref.rnea_numeric(case.chain, None, q, qd, qdd),
                               ref.pinocchio_inverse_dynamics(case.model, case.data, case.chain.links, q, qd, qdd)))
        err_m.append(rel_err(ref.mass_matrix_numeric(case.chain, None, q),
                             ref.pinocchio_mass_matrix(case.model, case.data, q)))
        pin.framesForwardKinematics(case.model, case.data, q)
        err_fk.append(rel_err(ref.forward_kinematics_numeric(case.chain, None, q), case.data.oMf[tool].homogeneous))
    assert_close(err_tau, "generic chain: rnea_numeric vs pinocchio")
    assert_close(err_m, "generic chain: mass matrix numeric vs pinocchio")
    assert_close(err_fk, "generic chain: forward kinematics numeric vs pinocchio")


def test_generic_chain_derivation_matches_references():
    robot = generic_rpr()
    assert [float(l.joint_gain) for l in robot.links] == [-1, -1, 1]
    derived = Compiled(robot)
    rng = np.random.default_rng(SEED + 6)
    err_num, err_pin, err_m = [], [], []
    for k in range(200):
        if k % 10 == 0:
            case = Case(robot, ref.random_chain_parameters(rng, robot))
        q, qd, qdd = _chain_state(rng, robot)
        tau = derived.tau(case.p, q, qd, qdd)
        err_num.append(rel_err(tau, ref.rnea_numeric(case.chain, None, q, qd, qdd)))
        err_pin.append(rel_err(tau, ref.pinocchio_inverse_dynamics(case.model, case.data, case.chain.links,
                                                                   q, qd, qdd)))
        err_m.append(rel_err(derived.mass(case.p, q), ref.pinocchio_mass_matrix(case.model, case.data, q)))
    assert_close(err_num, "generic chain: dyn.tau vs rnea_numeric")
    assert_close(err_pin, "generic chain: dyn.tau vs pinocchio")
    assert_close(err_m, "generic chain: dyn.mass_matrix vs pinocchio.crba")


def test_reference_entry_points_agree(robot):
    """rnea_numeric / pinocchio_model take a Robot, a NumericChain or bare DH rows alike."""
    rng = np.random.default_rng(SEED + 7)
    params = ref.random_parameters(rng)
    rows = ref.dh_rows(robot, params)
    assert [r.gain for r in rows] == [1.0, 1.0, -1.0, 1.0]
    assert rows[1].d == -params["d2"] and rows[0].a == params["l1"]
    model, data = ref.pinocchio_model(robot, params)
    for _ in range(10):
        q, qd, qdd = random_state(rng)
        expected = ref.rnea_numeric(robot, params, q, qd, qdd)
        assert rel_err(ref.rnea_numeric(rows, params, q, qd, qdd), expected) <= TOL
        assert rel_err(ref.rnea_numeric(ref.numeric_chain(robot, params), None, q, qd, qdd), expected) <= TOL
        assert rel_err(ref.pinocchio_inverse_dynamics(model, data, ref.link_data(rows, params), q, qd, qdd),
                       expected) <= TOL
