"""URDF in, closed-form code out: each robot of example-robot-data derived like a user's file, its
generated C and Python checked against Pinocchio built from the same URDF (rnea, crba, the tip
frame's pose and Jacobian, aba) at 1e-9 relative over random states, with the Panda's fingers
locked; and the command line of the README."""
import hashlib
import subprocess
import sys

import numpy as np
import pinocchio as pin
import pytest
from generated_code import DOUBLE_P, import_module_from
from numerics import rel_err
from operation_bounds import assert_linear_size
from test_document import assert_clean, pdflatex_log
from test_robots import c_call, compile_shared
from urdf_robots import URDFS, configuration, pinocchio_reference, urdf_path

from derive.description import ROBOTS
from derive.pipeline import read_description

RTOL = 1e-9
STATES = 12


def _derive(name, root, derivations):
    relative, options = URDFS[name]
    path = urdf_path(relative)
    run, stages = derivations.derive(path, {**options, "name": name})
    for rel, content in run.outputs[name].items():
        (root / rel).parent.mkdir(parents=True, exist_ok=True)
        (root / rel).write_text(content)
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


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(URDFS))
def test_generated_code_matches_pinocchio(name, derived, tmp_path):
    path, options, _, out = derived(name)
    model, data = pinocchio_reference(path, options.get("lock", ()))
    py = import_module_from(out / "python" / f"{name}.py", f"{name}_urdf")
    lib = compile_shared(out / "c" / f"{name}.c", tmp_path)
    n = py.NQ
    assert n == model.nv, (n, model.nv)
    tip = model.getFrameId(options.get("tip") or py_tip(out, name))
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
        pose = data.oMf[tip].homogeneous
        jac = pin.computeFrameJacobian(model, data, x, tip, pin.LOCAL_WORLD_ALIGNED)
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
        for key, (got_py, got_c, want) in checks.items():
            worst[key] = max(worst.get(key, 0.0), rel_err(got_py, want), rel_err(got_c, want))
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
    assert_linear_size(read_description(path, {**options, "name": name}).robot, counts)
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
