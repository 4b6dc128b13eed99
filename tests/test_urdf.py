"""URDF in, closed-form code out: each robot of example-robot-data derived like a user's file, its
generated C and Python checked against Pinocchio built from the same URDF (rnea, crba, the tip
frame's pose and Jacobian, aba) at 1e-9 relative over random states, with the Panda's fingers
locked, and the chains of robots as they are (PR2, Tiago, iCub arms, ANYmal C and HyQ legs: a base
below the root, everything off the chain locked, placeholder inertias in the file); and the command
line of the README."""
import hashlib
import json
import subprocess
import sys

import numpy as np
import pinocchio as pin
import pytest
from derivations import write_outputs
from generated_code import DOUBLE_P, import_module_from
from numerics import rel_err
from operation_bounds import assert_linear_size
from test_document import assert_clean, pdflatex_log
from test_robots import c_call, compile_shared
from urdf_robots import ALL_URDFS, URDFS, configuration, pinocchio_chain, urdf_path

from derive.readers import read
from derive.readers.toml import ROBOTS

RTOL = 1e-9
STATES = 12


def _derive(name, root, derivations):
    relative, options = ALL_URDFS[name]
    path = urdf_path(relative)
    run, stages = derivations.derive(path, {**options, "name": name})
    write_outputs(run.outputs[name], root)
    return path, options, stages.counts


@pytest.fixture(scope="module")
def derived(tmp_path_factory, derivations):
    """name -> (URDF path, options, stages.counts, output folder), each robot derived once per run."""
    cache = {}

    def get(name):
        if name not in cache:
            root = tmp_path_factory.mktemp(name)
            cache[name] = (*_derive(name, root, derivations), root)
        return cache[name]
    return get


def _states(rng, n, model):
    # angles within the joint limits Pinocchio read (a revolute joint's limits are finite), rates anywhere
    low, high = model.lowerPositionLimit, model.upperPositionLimit
    for _ in range(STATES):
        q = rng.uniform(-np.pi, np.pi, n)
        if model.nq == n:  # no continuous joint: keep inside the limits (an unlimited range reads as +-huge)
            q = np.clip(q, np.maximum(low, -np.pi), np.minimum(high, np.pi))
        yield q, rng.normal(size=n), rng.normal(size=n)


def _parameters(py, rng):
    # gravity, and friction and armature that Pinocchio's rnea leaves out: added to its result below
    p = {k: 0.0 for k in py.PARAM_NAMES}
    p["g"] = 9.81
    for k in py.PARAM_NAMES:
        if k[:2] in ("fv", "fc", "Ia"):
            p[k] = float(rng.uniform(0, 0.5))
    return p


def _joint_terms(py, p, qd, qdd):
    n = py.NQ
    fv, fc, ia = (np.array([p[f"{k}{i}"] for i in range(1, n + 1)]) for k in ("fv", "fc", "Ia"))
    return fv * qd + fc * np.sign(qd) + ia * qdd, ia


def _in_base_frame(model, base):
    # the derived chain's world is its base link's frame: gravity (0, 0, -g) there is R_b (0, 0, -g)
    # in Pinocchio's world; poses are taken relative to the base, Jacobians turned into its axes
    model.gravity = pin.Motion(np.concatenate([base.rotation @ [0, 0, -9.81], np.zeros(3)]))
    turn = np.kron(np.eye(2), base.rotation.T)
    return lambda pose: (base.inverse() * pose).homogeneous, lambda jac: turn @ jac


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(ALL_URDFS))
def test_generated_code_matches_pinocchio(name, derived, tmp_path):
    path, options, _, out = derived(name)
    tip_name = options.get("tip") or py_tip(out, name)
    model, data, base = pinocchio_chain(path, tip_name, options.get("base"))
    in_base_pose, in_base_axes = _in_base_frame(model, base)
    py = import_module_from(out / "python" / f"{name}.py", f"{name}_urdf")
    lib = compile_shared(out / "c" / f"{name}.c", tmp_path)
    n = py.NQ
    assert n == model.nv, (n, model.nv)
    tip = model.getFrameId(tip_name, pin.BODY)
    rng = np.random.default_rng(n)
    p = _parameters(py, rng)
    pv = np.array([p[k] for k in py.PARAM_NAMES])
    worst: dict[str, float] = {}
    for q, qd, qdd in _states(rng, n, model):
        x = configuration(model, q)
        joint, ia = _joint_terms(py, p, qd, qdd)
        tau = pin.rnea(model, data, x, qd, qdd) + joint
        m = pin.crba(model, data, x)
        m = np.triu(m) + np.triu(m, 1).T + np.diag(ia)
        pin.framesForwardKinematics(model, data, x)
        pose = in_base_pose(data.oMf[tip])
        jac = in_base_axes(pin.computeFrameJacobian(model, data, x, tip, pin.LOCAL_WORLD_ALIGNED))
        applied = rng.normal(size=n)
        qdd_aba = np.linalg.solve(m, applied - (pin.rnea(model, data, x, qd, np.zeros(n)) + _joint_terms(py, p, qd,
                                                                                                       0 * qd)[0]))
        checks = {
            "rnea": (py.inverse_dynamics(q, qd, qdd, p),
                     c_call(lib, f"{name}_inverse_dynamics", pv, q, qd, qdd, out_size=n), tau),
            "crba": (py.mass_matrix(q, p), c_call(lib, f"{name}_mass_matrix", pv, q, out_size=n * n).reshape(n, n), m),
            "pose": (py.forward_kinematics(q, p), c_call(lib, f"{name}_forward_kinematics", pv, q,
                                                         out_size=16).reshape(4, 4), pose),
            "jacobian": (py.jacobian(q, p), c_call(lib, f"{name}_jacobian", pv, q, out_size=6 * n).reshape(6, n), jac),
            "aba": (py.forward_dynamics(q, qd, applied, p), _c_forward_dynamics(lib, name, pv, q, qd, applied),
                    qdd_aba),
        }
        # M^-1 and the forward dynamics' derivatives (Python), from Pinocchio's M and RNEA derivatives:
        # d qdd / dx = -M^-1 d tau / dx at qdd = FD (Carpentier and Mansard), viscous friction on the
        # diagonal of d tau / d qd
        minv = np.linalg.inv(m)
        dtau_dq, dtau_dqd, _ = pin.computeRNEADerivatives(model, data, x, qd, qdd_aba)
        fv = np.array([p[f"fv{i}"] for i in range(1, n + 1)])
        want_fd = (-minv @ dtau_dq, -minv @ (dtau_dqd + np.diag(fv)), minv)
        got_fd = py.forward_dynamics_derivatives(q, qd, applied, p)
        checks["minv"] = (py.mass_matrix_inverse(q, p), py.mass_matrix_inverse(q, p), minv)
        checks["fd_derivatives"] = (np.concatenate(got_fd), np.concatenate(got_fd), np.concatenate(want_fd))
        for key, (got_py, got_c, want) in checks.items():
            worst[key] = max(worst.get(key, 0.0), rel_err(got_py, want), rel_err(got_c, want))
    print(name, {k: f"{v:.1e}" for k, v in worst.items()})  # the agreement, for the record (pytest -s)
    assert max(worst.values()) < RTOL, worst
    # and without friction or armature, aba is Pinocchio's own
    zero = {k: (9.81 if k == "g" else 0.0) for k in py.PARAM_NAMES}
    q, qd, _ = next(_states(rng, n, model))
    applied = rng.normal(size=n)
    assert rel_err(py.forward_dynamics(q, qd, applied, zero),
                   pin.aba(model, data, configuration(model, q), qd, applied)) < RTOL


def py_tip(out, name):
    """The tip link the generated module's docstring names (the default tip)."""
    doc = (out / "python" / f"{name}.py").read_text()
    return doc.split("Kinematics: frame ", 1)[1].split(" in frame ", 1)[0].split()[0]


def _c_forward_dynamics(lib, name, pv, q, qd, tau):
    out = np.full(len(q), np.nan)
    arrays = [np.ascontiguousarray(a, float) for a in (pv, q, qd, tau)]
    code = getattr(lib, f"{name}_forward_dynamics")(*(a.ctypes.data_as(DOUBLE_P) for a in arrays),
                                                     out.ctypes.data_as(DOUBLE_P))
    assert code == 0
    return out


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(URDFS))
def test_each_urdf_derives_by_the_customized_recursion(name, derived):
    # issue 15's target is 15 s per robot on an idle machine (make bench measures it); a return of the
    # expanded derivation shows here as programs beyond the textbook recursion's operation count
    path, options, counts, out = derived(name)
    assert_linear_size(read(path, {**options, "name": name}).robot, counts)
    assert all((out / rel).is_file() for rel in (f"c/{name}.c", f"c/{name}.h", f"python/{name}.py",
                                                 f"latex/{name}.tex"))


def test_the_readme_command_works_from_any_folder(tmp_path):
    # python -m derive FILE.urdf --out DIR --name NAME, from a folder that is not the checkout
    path = urdf_path(URDFS["double_pendulum"][0])
    run = subprocess.run([sys.executable, "-m", "derive", str(path), "--out", "out", "--name", "pendulum"],
                         cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    for rel in ("c/pendulum.c", "c/pendulum.h", "python/pendulum.py", "latex/pendulum.tex", "MANIFEST.json"):
        assert (tmp_path / "out" / rel).is_file(), rel
    manifest = (tmp_path / "out" / "MANIFEST.json").read_text()
    assert hashlib.sha256(path.read_bytes()).hexdigest() in manifest
    assert "double_pendulum.urdf" in manifest


def test_urdf_options_are_refused_for_a_toml_file(tmp_path):
    run = subprocess.run([sys.executable, "-m", "derive", str(ROBOTS / "planar2r.toml"), "--out", "out", "--tip", "x"],
                         cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert run.returncode == 2 and "--tip apply to URDF files only" in run.stderr, run.stderr


@pytest.mark.slow
def test_the_ur5_document_builds_clean_and_names_the_urdf(derived, tmp_path):
    _, _, _, out = derived("ur5")
    tex = (out / "latex" / "ur5.tex").read_text()
    assert r"\section{Joints}" in tex and r"shoulder\_pan\_joint" in tex and "1.57079632679" in tex
    assert r"\texttt{ur5\_robot.urdf}" in tex
    assert_clean(pdflatex_log(out / "latex" / "ur5.tex", tmp_path), "ur5")


CAMERA_ARM = """<?xml version="1.0"?>
<robot name="camera_arm">
<link name="base"/>
<link name="l1"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
<link name="cam"><inertial><mass value="0.1"/>
  <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.01"/></inertial></link>
<joint name="j1" type="continuous"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/></joint>
<joint name="jc" type="fixed"><parent link="l1"/><child link="cam"/><origin xyz="0.1 0 0"/></joint>
</robot>
"""


def test_the_command_line_says_what_it_lumped_and_let_through(tmp_path):
    # a placeholder camera lumped into l1: a warning on stderr, the summary, the manifest and the
    # document name it; --strict refuses it
    (tmp_path / "arm.urdf").write_text(CAMERA_ARM)
    command = [sys.executable, "-m", "derive", "arm.urdf", "--out", "out"]
    run = subprocess.run(command, cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    assert "warning: arm.urdf: link 'cam' (lumped into 'l1'): principal moments" in run.stderr
    assert "camera_arm: link 'l1' carries (lumped): cam" in run.stdout
    assert "camera_arm: link 'cam' (into 'l1'): principal moments" in run.stdout and "kept as written" in run.stdout
    record = json.loads((tmp_path / "out" / "MANIFEST.json").read_text())["robots"]["camera_arm"]
    assert record["lumped"] == {"l1": ["cam"]}
    (repair,) = record["repairs"]
    assert (repair["link"], repair["body"], repair["action"]) == ("cam", "l1", "kept as written")
    assert "triangle inequality" in repair["defect"]
    tex = (tmp_path / "out" / "latex" / "camera_arm.tex").read_text()
    assert r"\item \texttt{cam} (lumped into \texttt{l1}): principal moments" in tex and "kept as written" in tex
    strict = subprocess.run([*command, "--strict"], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert strict.returncode == 2 and "link 'cam' inertial.inertia" in strict.stderr, strict.stderr
    both = subprocess.run([*command, "--strict", "--repair"], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert both.returncode == 2 and "not allowed with argument" in both.stderr, both.stderr
