"""Kinematic trees and floating bases (derive.algorithms.tree, derive.readers.urdf's `tree`) against
Pinocchio built from the same URDF: the joints' numbering and parents, and the generated Python's
inverse dynamics, mass matrix, nonlinear effects, gravity and their derivatives
(computeRNEADerivatives, computeABADerivatives) at random states (1e-9 relative), the base regressor
against computeJointTorqueRegressor (`check_regressor`); on a floating
base (Pinocchio's free-flyer) the recorded programs themselves, at random unit quaternions."""
import ctypes
import importlib.util
import subprocess

import numpy as np
import pinocchio as pin
import pytest
import sympy as sp
from generated_code import find_tool, optimization
from test_base_parameters import numerical_rank
from test_derivatives import c_outputs
from urdf_robots import configuration, urdf_path

from derive import backends
from derive.algorithms import tree
from derive.algorithms.customized import customizable_chain
from derive.algorithms.regressor import robot_base_parameters
from derive.app import Stages, derive_robot
from derive.lowering.catalogue import tree_arguments
from derive.model import ModelError
from derive.readers.urdf import load_urdf
from derive.simplification import trig_pairs

SOLO12 = "solo_description/robots/solo12.urdf"
BAXTER = "baxter_description/urdf/baxter.urdf"
BAXTER_GRIPPERS = [f"{s}_gripper_{f}_finger_joint" for s in "lr" for f in "lr"]
TREES = {"solo12": (SOLO12, []), "anymal_c": ("anymal_c_simple_description/urdf/anymal.urdf", []),
         "hyq": ("hyq_description/robots/hyq_no_sensors.urdf", []), "baxter": (BAXTER, BAXTER_GRIPPERS)}
RTOL = 1e-9


def pinocchio_model(relative, lock=(), floating=False):
    """Pinocchio's model of the file (free-flyer root if `floating`), `lock` held at neutral."""
    path = str(urdf_path(relative))
    model = pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer()) if floating else pin.buildModelFromUrdf(path)
    if lock:
        model = pin.buildReducedModel(model, [model.getJointId(name) for name in lock], pin.neutral(model))
    return model


@pytest.mark.parametrize("robot", sorted(TREES))
def test_joints_are_numbered_and_parented_as_pinocchio_numbers_them(robot):
    relative, lock = TREES[robot]
    model = pinocchio_model(relative, lock)
    read = load_urdf(urdf_path(relative), tree=True, lock=lock).robot
    assert [link.origin.name for link in read.links] == list(model.names)[1:]
    assert [p + 1 for p in read.parents] == list(model.parents)[1:]


def test_a_mimic_joint_is_refused_by_name_unless_locked():
    with pytest.raises(ModelError, match="l_gripper_r_finger_joint"):
        load_urdf(urdf_path(BAXTER), tree=True)


def test_a_trees_frames_are_the_leaves_a_joint_carries_or_the_named_links():
    assert [(name, link) for name, link, _ in load_urdf(urdf_path(SOLO12), tree=True).robot.frames] == [
        ("FL_FOOT", 2), ("FR_FOOT", 5), ("HL_FOOT", 8), ("HR_FOOT", 11)]
    named = load_urdf(urdf_path(SOLO12), tree=True, frames=["base_link", "HR_FOOT", "FL_UPPER_LEG"]).robot
    assert [(name, link) for name, link, _ in named.frames] == [("base_link", -1), ("HR_FOOT", 11), ("FL_UPPER_LEG", 1)]
    with pytest.raises(ModelError, match="--frame FL_TOE: no link of that name"):
        load_urdf(urdf_path(SOLO12), tree=True, frames=["FL_TOE"])
    with pytest.raises(ModelError, match="--frame names a tree's frames"):
        load_urdf(urdf_path(SOLO12), frames=["FL_FOOT"], tip="FL_FOOT")


def test_a_tree_takes_no_tip():
    with pytest.raises(ModelError, match="--tip"):
        load_urdf(urdf_path(SOLO12), tree=True, tip="FL_FOOT")


def generated_python(description, tmp_path):
    """The generated Python module of `description`, imported."""
    files = derive_robot(description, Stages(False), (backends.PYTHON,))
    (rel, text), = ((k, v) for k, v in files.items() if k.endswith(".py"))
    path = tmp_path / "tree_robot.py"
    path.write_text(text)
    spec = importlib.util.spec_from_file_location("tree_robot", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def references(model, q, v, a) -> dict:
    """Pinocchio's rnea, crba (both triangles), nonLinearEffects and computeGeneralizedGravity."""
    data = model.createData()
    mass = pin.crba(model, data, q).copy()
    return {"inverse_dynamics": pin.rnea(model, data, q, v, a).copy(), "mass_matrix": np.triu(mass) + np.triu(mass, 1).T,
            "nonlinear_effects": pin.nonLinearEffects(model, data, q, v).copy(),
            "gravity": pin.computeGeneralizedGravity(model, data, q).copy()}


def derivative_references(model, q, v, a) -> dict:
    """Pinocchio's computeRNEADerivatives (dtau_dq, dtau_dqd; on a free-flyer along the tangent
    space), rnea, and computeABADerivatives at that tau (dqdd_dq, dqdd_dqd, minv mirrored)."""
    data = model.createData()  # kept: the results are views into it
    pin.computeRNEADerivatives(model, data, q, v, a)
    dq, dv, tau = data.dtau_dq.copy(), data.dtau_dv.copy(), pin.rnea(model, model.createData(), q, v, a).copy()
    pin.computeABADerivatives(model, data, q, v, tau)
    return {"dtau_dq": dq, "dtau_dqd": dv, "tau": tau, "dqdd_dq": data.ddq_dq.copy(),
            "dqdd_dqd": data.ddq_dv.copy(), "minv": np.triu(data.Minv) + np.triu(data.Minv, 1).T}


def frame_references(model, q, names) -> dict:
    """Pinocchio's oMf and getFrameJacobian (LOCAL, LOCAL_WORLD_ALIGNED) of the frames `names`."""
    data = model.createData()
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    ids = [model.getFrameId(name) for name in names]
    return {"frame_placements": np.array([data.oMf[i].homogeneous for i in ids]),
            "J_local": np.array([pin.getFrameJacobian(model, data, i, pin.LOCAL) for i in ids]),
            "J_world": np.array([pin.getFrameJacobian(model, data, i, pin.LOCAL_WORLD_ALIGNED) for i in ids]),
            "center_of_mass": pin.centerOfMass(model, model.createData(), q).copy(),
            "center_of_mass_jacobian": pin.jacobianCenterOfMass(model, model.createData(), q).copy()}


def assert_close(got: dict, ref: dict) -> None:
    for name, value in ref.items():
        scale = max(1.0, float(np.max(np.abs(value))))
        np.testing.assert_allclose(np.asarray(got[name], dtype=float), value, rtol=0, atol=RTOL * scale, err_msg=name)


def parameters(robot) -> dict:
    """The URDF's parameter set without friction or armature (Pinocchio's rnea has neither)."""
    values = {s.name: 0.0 for s in robot.parameters}
    values["g"] = 9.81
    return values


def check_fixed_base(relative, lock, tmp_path, samples=4):
    description = load_urdf(urdf_path(relative), tree=True, lock=lock, name="tree_robot")
    gen, model = generated_python(description, tmp_path), pinocchio_model(relative, lock)
    p, rng = parameters(description.robot), np.random.default_rng(27)
    for _ in range(samples):
        q, v, a = rng.uniform(-np.pi, np.pi, model.nv), rng.normal(size=model.nv), rng.normal(size=model.nv)
        got = {"inverse_dynamics": gen.inverse_dynamics(q, v, a, p), "mass_matrix": gen.mass_matrix(q, p),
               "nonlinear_effects": gen.nonlinear_effects(q, v, p), "gravity": gen.gravity(q, p)}
        assert_close(got, references(model, configuration(model, q), v, a))
        assert_close(generated_derivatives(gen, q, v, a, p), derivative_references(model, configuration(model, q), v, a))
        local, world = gen.frame_jacobians(q, p)
        assert_close({"frame_placements": gen.frame_placements(q, p), "J_local": local, "J_world": world,
                      "center_of_mass": gen.center_of_mass(q, p),
                      "center_of_mass_jacobian": gen.center_of_mass_jacobian(q, p)},
                     frame_references(model, configuration(model, q), gen.FRAME_NAMES))


def pinocchio_regressor(model, q, v, a) -> np.ndarray:
    """Pinocchio's computeJointTorqueRegressor (nv x 10 per body: its dynamic parameters m, m c and I
    about the joint frame, pin.Inertia.toDynamicParameters) with each joint's friction and armature
    columns (v_j, sign(v_j), a_j on its own row, as inverse_dynamics adds them); times the model's
    dynamic parameters its rigid-body part is rnea (checked)."""
    y = pin.computeJointTorqueRegressor(model, model.createData(), q, v, a).copy()
    phi = np.concatenate([model.inertias[i].toDynamicParameters() for i in range(1, model.njoints)])
    tau = pin.rnea(model, model.createData(), q, v, a)
    np.testing.assert_allclose(y @ phi, tau, rtol=0, atol=RTOL * max(1.0, float(np.max(np.abs(tau)))))
    k = 6 if model.joints[1].nv == 6 else 0  # a free-flyer's six rows have no friction
    joints = [np.zeros((model.nv, 3)) for _ in range(k, model.nv)]
    for j, column in zip(range(k, model.nv), joints):
        column[j] = v[j], np.sign(v[j]), a[j]
    return np.hstack([y, *joints])


def random_friction(p, rng) -> dict:
    """p with random viscous and Coulomb friction and armature (which Pinocchio's references leave out)."""
    return {name: (rng.uniform(0.1, 1.0) if name[:2] in ("fv", "fc", "Ia") else value) for name, value in p.items()}


def check_regressor(gen, model, p, sampled, c_regressor=None) -> None:
    """The generated base regressor and base parameters: regressor @ base_parameters is
    inverse_dynamics (random friction, in Python and, with `c_regressor` (q, v, a, p) -> Y, in C),
    and the columns span Pinocchio's regressor's space (pinocchio_regressor), of rank NB: the rank
    of [Y, Y_pin] stacked over the states `sampled` [(q, v, a)] is Y_pin's, which is NB and Y's."""
    rng = np.random.default_rng(17)
    p = random_friction(p, rng)
    nv, nb = model.nv, gen.NB
    ours, theirs = [], []
    for q, v, a in sampled:
        y = gen.regressor(q, v, a, p)
        assert y.shape == (nv, nb)
        assert_close({"tau": y @ gen.base_parameters(p)}, {"tau": gen.inverse_dynamics(q, v, a, p)})
        if c_regressor is not None:
            assert_close({"Y": c_regressor(q, v, a, p)}, {"Y": y})
        ours.append(y)
        theirs.append(pinocchio_regressor(model, q if len(q) == model.nq else configuration(model, q), v, a))
    y_ours, y_pin = np.vstack(ours), np.vstack(theirs)
    assert numerical_rank(y_pin) == nb == numerical_rank(y_ours) == numerical_rank(np.hstack([y_ours, y_pin]))


def regressor_states(model, rng, nb) -> list:
    """Random (q, v, a) on the fixed base, enough for a rank of nb (three times the rows needed)."""
    return [(rng.uniform(-np.pi, np.pi, model.nv), rng.normal(size=model.nv), rng.normal(size=model.nv))
            for _ in range(3 * nb // model.nv + 5)]


def generated_derivatives(gen, q, v, a, p) -> dict:
    """The generated Python's inverse and forward dynamics derivatives, keyed as derivative_references."""
    dq, dqd = gen.inverse_dynamics_derivatives(q, v, a, p)
    tau = gen.inverse_dynamics(q, v, a, p)
    fq, fv, minv = gen.forward_dynamics_derivatives(q, v, tau, p)
    return {"dtau_dq": dq, "dtau_dqd": dqd, "tau": tau, "dqdd_dq": fq, "dqdd_dqd": fv, "minv": minv}


def test_solo12_fixed_base_generated_python_matches_pinocchio(tmp_path):
    check_fixed_base(SOLO12, [], tmp_path)


@pytest.mark.slow
def test_solo12_fixed_base_regressor_spans_pinocchios(tmp_path):
    description = load_urdf(urdf_path(SOLO12), tree=True, name="tree_robot")
    gen, model = generated_python(description, tmp_path), pinocchio_model(SOLO12)
    check_regressor(gen, model, parameters(description.robot), regressor_states(model, np.random.default_rng(9), gen.NB))


@pytest.mark.slow
def test_baxter_both_arms_generated_python_matches_pinocchio(tmp_path):
    check_fixed_base(BAXTER, BAXTER_GRIPPERS, tmp_path)


@pytest.mark.slow
def test_anymal_c_fixed_base_generated_python_matches_pinocchio(tmp_path):
    check_fixed_base(TREES["anymal_c"][0], [], tmp_path)


def test_the_mass_matrix_has_the_trees_sparsity():
    robot = load_urdf(urdf_path(SOLO12), tree=True).robot
    _, m = tree.mass_matrix(customizable_chain(robot), robot)
    legs = [i // 3 for i in range(robot.n)]
    assert all((m[i, j] == 0) == (legs[i] != legs[j]) for i in range(robot.n) for j in range(robot.n))


def evaluator(robot, name):
    """A numeric function (q, v, a, p) of the recorded program `name` over the tree."""
    temporaries, outputs = tree.function_candidates(name, robot, customizable_chain(robot))[0]
    args = tree_arguments(robot)
    inputs = [s for key in ("q", "qd", "qdd") for s in args[key].symbols]
    trig = [(c, sp.cos(q)) for q, c, _ in trig_pairs(robot)] + [(s, sp.sin(q)) for q, _, s in trig_pairs(robot)]
    lines = [f"{s} = {sp.pycode(e)}" for s, e in trig + list(temporaries)]
    lines.append(f"out = [{', '.join(sp.pycode(e) for e in outputs)}]")
    code = compile("\n".join(lines), name, "exec")

    def evaluate(q, v, a, p):
        scope = {"math": __import__("math"), **{s.name: x for s, x in zip(inputs, [*q, *v, *a])}, **p}
        exec(code, scope)
        return scope["out"]
    return evaluate


def floating_state(rng, model, n):
    quaternion = rng.normal(size=4)
    quaternion /= np.linalg.norm(quaternion)
    q = np.concatenate([rng.normal(size=3), quaternion, rng.uniform(-np.pi, np.pi, n)])
    return q, rng.normal(size=model.nv), rng.normal(size=model.nv)


@pytest.mark.parametrize("relative", [SOLO12, pytest.param(TREES["anymal_c"][0], marks=pytest.mark.slow)])
def test_floating_base_programs_match_pinocchios_free_flyer(relative):
    robot = load_urdf(urdf_path(relative), floating=True).robot
    model = pinocchio_model(relative, floating=True)
    functions = {name: evaluator(robot, name) for name in ("inverse_dynamics", "mass_matrix", "nonlinear_effects",
                                                           "gravity")}
    p, rng = parameters(robot), np.random.default_rng(7)
    for _ in range(3):
        q, v, a = floating_state(rng, model, robot.n)
        got = {name: f(q, v, a, p) for name, f in functions.items()}
        got["mass_matrix"] = np.reshape(got["mass_matrix"], (model.nv, model.nv))
        assert_close(got, references(model, q, v, a))


def test_solo12_fixed_base_generated_c_matches_the_generated_python(tmp_path):
    description = load_urdf(urdf_path(SOLO12), tree=True, name="tree_robot")
    files = derive_robot(description, Stages(False), (backends.C,))
    for rel, text in files.items():
        (tmp_path / rel.split("/")[-1]).write_text(text)
    lib_path = tmp_path / "libtree.so"
    source = tmp_path / "tree_robot.c"
    subprocess.run([find_tool("cc"), "-std=c99", optimization(source, "-O1"), "-Wall", "-Wextra", "-Werror", "-shared",
                    "-fPIC", "-o", str(lib_path), str(source), "-lm"], check=True)
    lib, model = ctypes.CDLL(str(lib_path)), pinocchio_model(SOLO12)
    p = np.array([parameters(description.robot)[s.name] for s in description.robot.parameters])
    rng = np.random.default_rng(3)
    q, v, a = rng.uniform(-np.pi, np.pi, model.nv), rng.normal(size=model.nv), rng.normal(size=model.nv)
    got = {}
    for name, inputs, size in (("inverse_dynamics", (q, v, a), model.nv), ("mass_matrix", (q,), model.nv ** 2),
                               ("nonlinear_effects", (q, v), model.nv), ("gravity", (q,), model.nv)):
        arrays = [np.ascontiguousarray(x, float) for x in (p, *inputs)] + [np.full(size, np.nan)]
        getattr(lib, f"tree_robot_{name}").restype = None
        getattr(lib, f"tree_robot_{name}")(*(x.ctypes.data_as(ctypes.POINTER(ctypes.c_double)) for x in arrays))
        got[name] = arrays[-1].reshape((model.nv, model.nv)) if name == "mass_matrix" else arrays[-1]
    ref = references(model, configuration(model, q), v, a)
    assert_close(got, ref)
    # the templates' sparse (leaves-up) Cholesky over the tree's M: forward dynamics gives a back, and M^-1
    solved = {"forward_dynamics": np.full(model.nv, np.nan), "mass_matrix_inverse": np.full(model.nv ** 2, np.nan)}
    for name, inputs in (("forward_dynamics", (q, v, got["inverse_dynamics"])), ("mass_matrix_inverse", (q,))):
        getattr(lib, f"tree_robot_{name}").restype = ctypes.c_int
        assert getattr(lib, f"tree_robot_{name}")(*(np.ascontiguousarray(x, float).ctypes.data_as(
            ctypes.POINTER(ctypes.c_double)) for x in (p, *inputs)), solved[name].ctypes.data_as(
            ctypes.POINTER(ctypes.c_double))) == 0
    assert_close({"forward_dynamics": solved["forward_dynamics"],
                  "mass_matrix_inverse": solved["mass_matrix_inverse"].reshape(model.nv, model.nv)},
                 {"forward_dynamics": a, "mass_matrix_inverse": np.linalg.inv(ref["mass_matrix"])})
    dq, dqd = c_outputs(lib, "tree_robot_inverse_dynamics_derivatives", (p, q, v, a), (model.nv ** 2,) * 2)
    want = derivative_references(model, configuration(model, q), v, a)
    assert_close({"dtau_dq": dq.reshape(model.nv, model.nv), "dtau_dqd": dqd.reshape(model.nv, model.nv)},
                 {k: want[k] for k in ("dtau_dq", "dtau_dqd")})
    nf, nv = len(description.robot.frames), model.nv
    shapes = ((nf, 4, 4), (nf, 6, nv), (nf, 6, nv), (3,), (3, nv))
    frames = [np.full(shape, np.nan) for shape in shapes]
    for name, outputs in (("frame_placements", frames[:1]), ("frame_jacobians", frames[1:3]),
                          ("center_of_mass", frames[3:4]), ("center_of_mass_jacobian", frames[4:])):
        getattr(lib, f"tree_robot_{name}").restype = None
        getattr(lib, f"tree_robot_{name}")(*(np.ascontiguousarray(x, float).ctypes.data_as(ctypes.POINTER(
            ctypes.c_double)) for x in (p, q)), *(x.ctypes.data_as(ctypes.POINTER(ctypes.c_double)) for x in outputs))
    names = ("frame_placements", "J_local", "J_world", "center_of_mass", "center_of_mass_jacobian")
    assert_close(dict(zip(names, frames)),
                 frame_references(model, configuration(model, q), [name for name, _, _ in description.robot.frames]))
    # the base regressor, with random friction and armature: Y base_parameters(p) = inverse_dynamics
    p = np.array([random_friction(parameters(description.robot), rng)[s.name] for s in description.robot.parameters])
    nb = robot_base_parameters(description.robot).nb
    y, beta, tau = c_outputs(lib, "tree_robot_regressor", (p, q, v, a), (nv * nb,))[0], \
        c_outputs(lib, "tree_robot_base_parameters", (p,), (nb,))[0], \
        c_outputs(lib, "tree_robot_inverse_dynamics", (p, q, v, a), (nv,))[0]
    assert_close({"tau": y.reshape(nv, nb) @ beta}, {"tau": tau})
