"""derive.base_parameters against independent references: the numerical rank of Pinocchio's standard regressor
(computeJointTorqueRegressor plus friction and armature columns), Y_std = Y_b K on Pinocchio's regressor for
arbitrary phi, Y_b beta against the generated inverse_dynamics, the SCARA's groupings derived by hand, and a
URDF-style 7-joint arm with float rotations (the numerical fallback)."""
import functools

import numpy as np
import pinocchio as pin
import pytest
import reference as ref
import sympy as sp
from generated_code import import_module_from
from paths import GENERATED

from derive.algorithms.base_parameters import base_parameters, standard_regressor_numeric
from derive.identification import pinocchio_standard_regressor, random_states, standard_parameters
from derive.model import REVOLUTE, JointOrigin, Link, Robot, link_symbols
from derive.model.inertia import NSL, standard_names
from derive.readers.toml import ROBOTS, load

SHIPPED = tuple(sorted(p.stem for p in ROBOTS.glob("*.toml")))
RANK_TOL = 1e-9  # singular values (columns scaled to unit norm) below this times the largest are zero


@functools.cache
def shipped_base_parameters(name: str) -> tuple:
    """(robot, its base parameters) of a shipped robot, derived once per session."""
    robot = load(ROBOTS / f"{name}.toml").robot
    return robot, base_parameters(robot)


@pytest.fixture(scope="module", params=SHIPPED)
def shipped(request):
    """(robot, its base parameters, random physical parameters, Pinocchio standard regressor for them)."""
    robot, bp = shipped_base_parameters(request.param)
    params = ref.random_chain_parameters(np.random.default_rng(3), robot)
    model, _ = ref.pinocchio_model(robot, params)
    return robot, bp, params, pinocchio_standard_regressor(model)


def numerical_rank(a: np.ndarray) -> int:
    norms = np.linalg.norm(a, axis=0)
    norms[norms < 1e-10 * norms.max()] = np.inf  # float noise (cos(pi) + 1) is a zero column, not a direction
    s = np.linalg.svd(a / norms, compute_uv=False)
    return int((s > RANK_TOL * s[0]).sum())


def stacked(ys, nq: int, samples: int = 120, seed: int = 1) -> np.ndarray:
    return ys(*random_states(nq, samples, seed)).reshape(-1, nq * NSL)


def numeric_k(bp, params) -> np.ndarray:
    return np.array(bp.matrix({k: v for k, v in params.items()}), dtype=float)


def test_nb_is_the_rank_of_pinocchios_regressor(shipped):
    """NB = rank of the stacked standard regressor, and the kept columns alone have that rank."""
    robot, bp, _, ys = shipped
    y = stacked(ys, robot.n)
    assert bp.nb == numerical_rank(y)
    assert numerical_rank(y[:, list(bp.independent)]) == bp.nb


def test_base_regressor_reproduces_the_standard_one(shipped):
    """Y_std = Y_b K on Pinocchio's regressor (geometry at random values): tau = Y_std phi = Y_b beta for
    every phi, physical or not."""
    robot, bp, params, ys = shipped
    y = stacked(ys, robot.n, samples=40, seed=5)
    k = numeric_k(bp, params)
    assert np.allclose(y[:, list(bp.independent)] @ k, y, rtol=0, atol=1e-9 * np.abs(y).max())
    phi = np.random.default_rng(0).standard_normal(robot.n * NSL)
    assert np.allclose(y[:, list(bp.independent)] @ (k @ phi), y @ phi, atol=1e-9 * np.abs(y @ phi).max())


def test_unidentifiable_columns_are_zero(shipped):
    """A standard parameter in no beta has a zero column in Pinocchio's regressor; every other has not."""
    robot, bp, _, ys = shipped
    y = stacked(ys, robot.n, samples=40)
    zero = np.abs(y).max(axis=0) < 1e-10 * np.abs(y).max()
    assert tuple(n for n, z in zip(standard_names(robot.n), zero) if z) == bp.unidentifiable


def test_matches_generated_inverse_dynamics(shipped):
    """Y_b (Pinocchio's kept columns) times beta (in the robot's parameters, at random physical values) is
    the generated inverse_dynamics, to 1e-9 relative."""
    robot, bp, params, ys = shipped
    module = import_module_from(GENERATED / "python" / f"{robot.name}.py", f"{robot.name}_generated_bp")
    subs = {p: params[p.name] for p in robot.parameters}
    beta = np.array([float(b.xreplace(subs)) for b in bp.in_robot_parameters(robot)])
    q, qd, qdd = random_states(robot.n, 20, seed=9)
    for state in zip(q, qd, qdd):
        expected = np.asarray(module.inverse_dynamics(*state, params), float)
        got = ys(*state)[:, list(bp.independent)] @ beta
        assert np.allclose(got, expected, rtol=0, atol=1e-9 * max(np.abs(expected).max(), 1.0))


def test_in_robot_parameters_is_k_phi(shipped):
    """in_robot_parameters agrees with K times identification.standard_parameters (phi's definition)."""
    robot, bp, params, _ = shipped
    subs = {p: params[p.name] for p in robot.parameters}
    full = {**params, **{f"{f}{i}": float(sp.sympify(v).xreplace(subs))
                         for i, link in enumerate(robot.links, start=1) for f, v in link.values().items()}}
    beta = np.array([float(b.xreplace(subs)) for b in bp.in_robot_parameters(robot)])
    assert np.allclose(beta, numeric_k(bp, params) @ standard_parameters(full, robot.n), rtol=1e-12, atol=1e-12)


def test_own_regressor_is_pinocchios(shipped):
    """standard_regressor_numeric (the module's Newton-Euler, in floats) is Pinocchio's standard regressor."""
    robot, _, params, ys = shipped
    for state in zip(*random_states(robot.n, 5, seed=4)):
        assert np.allclose(standard_regressor_numeric(robot, params, *state), ys(*state), atol=1e-10)


def test_shipped_robots_are_exact():
    """Every shipped robot takes the exact path (make bench times it: a few seconds each)."""
    for name in SHIPPED:
        assert shipped_base_parameters(name)[1].exact, name


def test_deterministic():
    """Two derivations give the same names, columns and beta, to the expression tree."""
    robot = load(ROBOTS / "scara.toml").robot
    a, b = base_parameters(robot), base_parameters(robot)
    assert (a.names, a.independent, a.unidentifiable) == (b.names, b.independent, b.unidentifiable)
    assert [sp.srepr(x) for x in a.beta] == [sp.srepr(x) for x in b.beta]


# ---------------------------------------------------------------------------------------------
# the SCARA by hand
# ---------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def scara():
    robot = load(ROBOTS / "scara.toml").robot
    return robot, base_parameters(robot)


def test_scara_symbolic_geometry(scara):
    """beta holds l1 and l2 symbolically. d2 (the vertical offset between links 1 and 2) is in none: all the
    revolute axes and gravity are vertical, so it moves no torque; checked on Pinocchio's regressor."""
    robot, bp = scara
    free = set().union(*(b.free_symbols for b in bp.beta))
    names = {s.name for s in free}
    assert {"l1", "l2"} <= names and "d2" not in names
    assert names - {"l1", "l2"} <= set(standard_names(robot.n))
    params = ref.random_chain_parameters(np.random.default_rng(1), robot)
    states = random_states(robot.n, 10, seed=2)
    ys = [pinocchio_standard_regressor(ref.pinocchio_model(robot, {**params, "d2": d2})[0])(*states) for d2 in (0.1, 0.7)]
    assert np.allclose(ys[0], ys[1], atol=1e-10)


def test_scara_groupings(scara):
    """The SCARA (standard DH: frame 1 on axis 2 at l1 from axis 1, frame 2 on axes 3 and 4 at l2 from axis 2;
    all axes vertical, gravity along them). Link 1 is seen only through its inertia about axis 1,
    Izz1 + m1 ((cx1 + l1)^2 + cy1^2) = ZZ1 + 2 l1 MX1 + l1^2 M1, and the armature IA1 acts alike. A mass M2 at
    the frame-2 origin is a tip mass of a planar 2R arm: l2^2 about axis 2, l2 M2 of first moment along x2,
    l1^2 about axis 1; since link 2's own columns are ZZ2 = d/dJ2 and MX2 = 2 l2 d/dJ2 + d/dS2 (J2, S2: inertia
    and first moment about axis 2), col(M2) = l1^2 col(ZZ1) - l2^2 col(ZZ2) + l2 col(MX2). Links 2 and 3 turn
    together (joint 3 slides): ZZ3, MX3, MY3 group into link 2. Frames 3 and 4 share their origin: M4 into M3."""
    robot, bp = scara
    phi = dict(zip(standard_names(robot.n), bp.standard))
    l1, l2 = (sp.Symbol(n, real=True) for n in ("l1", "l2"))
    beta = dict(zip(bp.names, bp.beta))
    expected = {
        "ZZ1R": phi["ZZ1"] + 2 * l1 * phi["MX1"] + l1 ** 2 * (phi["M1"] + phi["M2"]) + phi["IA1"],
        "ZZ2R": phi["ZZ2"] + phi["ZZ3"] - l2 ** 2 * phi["M2"],
        "MX2R": phi["MX2"] + phi["MX3"] + l2 * phi["M2"],
        "MY2R": phi["MY2"] + phi["MY3"],
        "M3R": phi["M3"] + phi["M4"],
        "ZZ4": phi["ZZ4"], "MX4": phi["MX4"], "MY4": phi["MY4"],
    }
    for name, value in expected.items():
        assert sp.expand(beta[name] - value) == 0, name
    friction = {f"{f}{i}" for i in range(1, 5) for f in ("FV", "FC")} | {"IA2", "IA3", "IA4"}
    assert set(bp.names) == set(expected) | friction and bp.nb == 19
    s = link_symbols(1)
    zz1 = dict(zip(bp.names, bp.in_robot_parameters(robot)))["ZZ1R"]
    m2 = link_symbols(2)["m"]
    by_hand = s["Izz"] + s["Ia"] + s["m"] * ((s["cx"] + l1) ** 2 + s["cy"] ** 2) + m2 * l1 ** 2
    assert sp.expand(zz1 - by_hand) == 0


def test_scara_unidentifiable(scara):
    """Link 1 turns about a vertical axis through nothing else: only its inertia about that axis counts (MY1: the
    frame-1 origin is at l1 along x1, so only MX1 shifts it); no link sees a horizontal angular velocity or a
    horizontal gravity, so XX, XY, XZ, YY, YZ and MZ of every link are in no torque."""
    robot, bp = scara
    expected = ("MY1",) + tuple(f"{f}{i}" for i in range(1, 5) for f in ("MZ", "XX", "XY", "XZ", "YY", "YZ"))
    assert set(bp.unidentifiable) == set(expected)


# ---------------------------------------------------------------------------------------------
# a URDF-style arm with float rotations: the numerical fallback
# ---------------------------------------------------------------------------------------------


def rpy(roll, pitch, yaw) -> np.ndarray:
    """Rz(yaw) Ry(pitch) Rx(roll), URDF's convention, in floats (so pi/2 leaves 6e-17 where 0 is meant)."""
    cr, sr, cp, sp_, cy, sy = np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch), np.cos(yaw), np.sin(yaw)
    return (np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]]) @ np.array([[cp, 0, sp_], [0, 1, 0], [-sp_, 0, cp]])
            @ np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]]))


def urdf_arm(seed: int = 0) -> tuple:
    """(Robot, Pinocchio model): a 7-joint arm like a Panda (alternating right angles written as float rpy, one
    slanted joint, one prismatic joint along a non-z axis), with random physical inertia in each link frame."""
    rng = np.random.default_rng(seed)
    h = np.pi / 2
    joints = [("R", (0, 0, 0), (0, 0, 0.333), (0, 0, 1)), ("R", (-h, 0, 0), (0, 0, 0), (0, 0, 1)),
              ("R", (h, 0, 0), (0, -0.316, 0), (0, 0, 1)), ("R", (h, 0, 0), (0.0825, 0, 0), (0, 0, 1)),
              ("P", (-h, 0, 0), (-0.0825, 0.384, 0), (1, 0, 0)), ("R", (0.3, 0.2, 0.1), (0, 0, 0.05), (0, 0, 1)),
              ("R", (h, 0, 0), (0.088, 0, 0), (0, 0, 1))]
    links, model, parent = [], pin.Model(), 0
    g = sp.Symbol("g", real=True)
    for i, (kind, angles, xyz, axis) in enumerate(joints, start=1):
        rotation = rpy(*angles)
        data = ref.random_link_parameters(rng, i)
        inertia = np.array([[data[f"Ixx{i}"], data[f"Ixy{i}"], data[f"Ixz{i}"]], [data[f"Ixy{i}"], data[f"Iyy{i}"],
                            data[f"Iyz{i}"]], [data[f"Ixz{i}"], data[f"Iyz{i}"], data[f"Izz{i}"]]])
        com = np.array([data[f"c{a}{i}"] for a in "xyz"])
        origin = JointOrigin(rotation=sp.ImmutableMatrix(rotation.tolist()), xyz=sp.ImmutableMatrix(list(xyz)),
                             axis=sp.ImmutableMatrix(list(axis)), name=f"joint{i}", frame=f"link{i}")
        links.append(Link(joint=kind, q=sp.Symbol(f"q{i}", real=True), theta=None, d=None, a=None, alpha=None,
                          m=sp.Float(data[f"m{i}"]), com=tuple(sp.Float(c) for c in com),
                          inertia=tuple(sp.Float(inertia[r, c]) for r, c in ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2))),
                          fv=sp.Float(data[f"fv{i}"]), fc=sp.Float(data[f"fc{i}"]), Ia=sp.Float(data[f"Ia{i}"]),
                          origin=origin))
        joint = (pin.JointModelRevoluteUnaligned if kind == REVOLUTE else pin.JointModelPrismaticUnaligned)(*axis)
        parent = model.addJoint(parent, joint, pin.SE3(rotation, np.array(xyz, float)), f"joint{i}")
        model.appendBodyToJoint(parent, pin.Inertia(data[f"m{i}"], com, inertia), pin.SE3.Identity())
    model.armature = np.array([float(link.Ia) for link in links])
    model.gravity.linear = np.array([0.0, 0.0, -9.81])
    return Robot(name="arm7", links=tuple(links), gravity=(0, 0, -g), parameters=(g,)), model


def test_float_rotations_fall_back_to_numerics():
    """A 7-joint URDF-style arm with float rotations: the numerical path (make bench times it), NB the rank of Pinocchio's
    regressor (about link frames = joint frames), Y_std = Y_b K and Y_b beta = Pinocchio's rnea plus friction."""
    robot, model = urdf_arm()
    bp = base_parameters(robot)
    assert not bp.exact
    ys = pinocchio_standard_regressor(model, [pin.SE3.Identity()] * robot.n)
    y = stacked(ys, robot.n, samples=150)
    assert bp.nb == numerical_rank(y)
    k = numeric_k(bp, {})
    assert np.allclose(y[:, list(bp.independent)] @ k, y, rtol=0, atol=1e-8 * np.abs(y).max())
    beta = np.array([float(b.subs(sp.Symbol("g", real=True), 9.81)) for b in bp.in_robot_parameters(robot)])
    data = model.createData()
    fv, fc = (np.array([float(getattr(link, f)) for link in robot.links]) for f in ("fv", "fc"))
    for q, qd, qdd in zip(*random_states(robot.n, 5, seed=3)):
        tau = pin.rnea(model, data, q, qd, qdd) + fv * qd + fc * np.sign(qd)
        assert np.allclose(ys(q, qd, qdd)[:, list(bp.independent)] @ beta, tau, atol=1e-9 * np.abs(tau).max())


# ---------------------------------------------------------------------------------------------
# more chains
# ---------------------------------------------------------------------------------------------


def symbolic_arm() -> Robot:
    """A 7-joint arm of the KUKA iiwa's kind in standard DH, every length (d1, d3, d5, d7, a3) and every inertial
    parameter symbolic."""
    from derive.model import symbolic_link

    d1, d3, d5, d7, a3, g = sp.symbols("d1 d3 d5 d7 a3 g", real=True)
    rows = [(d1, 0, -sp.pi / 2), (0, 0, sp.pi / 2), (d3, a3, sp.pi / 2), (0, -a3, -sp.pi / 2), (d5, 0, -sp.pi / 2),
            (0, 0, sp.pi / 2), (d7, 0, 0)]
    links, params = [], [d1, d3, d5, d7, a3, g]
    for i, (d, a, alpha) in enumerate(rows, start=1):
        q = sp.Symbol(f"q{i}", real=True)
        links.append(symbolic_link(i, "R", q, q, d, a, alpha))
        params += list(link_symbols(i).values())
    return Robot("arm7dh", tuple(links), (0, 0, -g), tuple(params))


@pytest.mark.slow  # seconds of derivation: the full suite runs it
def test_symbolic_seven_joint_arm():
    """Exact with five symbolic lengths (make bench times it: a few seconds); NB the rank of Pinocchio's regressor
    at random lengths, Y_std = Y_b K there; d1 (along joint 1's axis, gravity's direction) is in no beta."""
    robot = symbolic_arm()
    bp = base_parameters(robot)
    assert bp.exact
    names = {s.name for b in bp.beta for s in b.free_symbols}
    assert {"d3", "d5", "d7", "a3"} <= names and "d1" not in names
    params = ref.random_chain_parameters(np.random.default_rng(8), robot)
    ys = pinocchio_standard_regressor(ref.pinocchio_model(robot, params)[0])
    y = stacked(ys, robot.n, samples=100)
    assert bp.nb == numerical_rank(y)
    assert np.allclose(y[:, list(bp.independent)] @ numeric_k(bp, params), y, rtol=0, atol=1e-9 * np.abs(y).max())


def test_decimal_lengths_are_exact_and_given_as_floats():
    """Float lengths (not rotations) keep the exact path: the same selection as with symbolic lengths, the same
    beta at those lengths, coefficients as floats."""
    from dataclasses import replace

    robot = load(ROBOTS / "planar2r.toml").robot
    lengths = (0.35, 0.3)
    floats = replace(robot, links=tuple(replace(link, a=sp.Float(v)) for link, v in zip(robot.links, lengths)))
    symbolic, numeric = base_parameters(robot), base_parameters(floats)
    assert numeric.exact and numeric.names == symbolic.names and numeric.independent == symbolic.independent
    at = {"l1": lengths[0], "l2": lengths[1]}
    assert np.allclose(numeric_k(numeric, {}), numeric_k(symbolic, at), rtol=1e-14, atol=0)
    assert not any(x.atoms(sp.Rational) - {sp.S.One, sp.S.NegativeOne, sp.Integer(2)} for x in numeric.beta)


def test_float_rotations_with_symbolic_geometry_are_refused():
    """The fallback needs numbers: a float rotation next to a symbolic length is refused, naming the length."""
    from dataclasses import replace

    robot, _ = urdf_arm()
    length = sp.Symbol("l", real=True)
    first = robot.links[0]
    origin = replace(first.origin, xyz=sp.ImmutableMatrix([0, 0, length]))
    robot = replace(robot, links=(replace(first, origin=origin), *robot.links[1:]), parameters=(*robot.parameters, length))
    with pytest.raises(ValueError, match=r"\['l'\]"):
        base_parameters(robot)


@pytest.mark.slow
def test_deterministic_across_hash_seeds(tmp_path):
    """The same srepr of names and beta in fresh interpreters with different hash seeds (no set order leaks)."""
    import os
    import subprocess
    import sys

    script = ("from derive.algorithms.base_parameters import base_parameters; from derive.readers import ROBOTS, load; "
              "import sympy; b = base_parameters(load(ROBOTS / 'puma560.toml').robot); "
              "print(b.names, [sympy.srepr(x) for x in b.beta])")
    outputs = {subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True,
                              env={**os.environ, "PYTHONHASHSEED": seed}).stdout for seed in ("0", "1", "12345")}
    assert len(outputs) == 1
