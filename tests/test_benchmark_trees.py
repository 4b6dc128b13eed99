"""The trees' benchmark (benchmarks/trees.py, `make bench-trees`) computes what Pinocchio computes:
the CasADi peer's textbook tree RNEA against pinocchio.rnea on fixed and floating bases (fast), and
(slow tier) bench_trees built as make bench-trees builds it, for the floating double pendulum: its
check passes on a pool, every loop is timed, and a wrong parameter vector is refused, nothing timed.
The C++ driver's object is build/bench/trees/'s, reused while its sources and flags are unchanged."""
import sys

import numpy as np
import pinocchio as pin
import pytest
from paths import ROOT
from urdf_robots import urdf_path

sys.path.insert(0, str(ROOT / "benchmarks"))

import trees

from derive.readers.urdf import load_urdf

DOUBLE_PENDULUM = "double_pendulum_description/urdf/double_pendulum.urdf"
SOLO12 = "solo_description/robots/solo12.urdf"

pytestmark = pytest.mark.xdist_group("bench-trees")  # one worker owns build/bench/trees/


def state(model, rng):
    quaternion = rng.normal(size=4)
    joints = rng.uniform(-np.pi, np.pi, model.nv - (6 if model.nq != model.nv else 0))
    q = np.concatenate([rng.normal(size=3), quaternion / np.linalg.norm(quaternion), joints]) \
        if model.nq != model.nv else joints
    return q, rng.normal(size=model.nv), rng.normal(size=model.nv)


@pytest.mark.parametrize(("relative", "floating"), [(DOUBLE_PENDULUM, True), (SOLO12, True), (SOLO12, False)])
def test_the_casadi_tree_peer_is_pinocchio_rnea(relative, floating):
    casadi_peer = pytest.importorskip("casadi_peer")
    options = {"floating": True} if floating else {"tree": True}
    robot = load_urdf(urdf_path(relative), name="peer", **options).robot
    function = casadi_peer.textbook_tree_rnea(robot)
    path = str(urdf_path(relative))
    model = pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer()) if floating else pin.buildModelFromUrdf(path)
    p = [9.81 if name == "g" else 0.0 for name in robot.parameter_names]
    rng = np.random.default_rng(3)
    for _ in range(3):
        q, v, a = state(model, rng)
        ref = pin.rnea(model, model.createData(), q, v, a)
        np.testing.assert_allclose(np.array(function(q, v, a, p)).ravel(), ref, rtol=0,
                                   atol=1e-9 * max(1.0, float(np.max(np.abs(ref)))))


@pytest.fixture(scope="module")
def pendulum(monkeypatch_module):
    """(binary, model file, pool) of bench_trees for the floating double pendulum."""
    monkeypatch_module.setitem(trees.TREES, "double_pendulum_floating", (DOUBLE_PENDULUM, {"floating": True}, False))
    name = "double_pendulum_floating"
    files, _ = trees.derive(name)
    binary = trees.build(trees.harness.toolchain(), name, files, trees.casadi_source(name))
    model = trees.pinocchio_model(name)
    header = files[f"c/{name}.h"]
    model_file = trees.write_model(trees.FOLDER / f"{name}.model.txt", model, trees.parameters(header, name))
    pool = trees.write_pool(trees.FOLDER / f"{name}.pool.txt", model, np.random.default_rng(1), 16)
    return binary, model_file, pool, model


@pytest.fixture(scope="module")
def monkeypatch_module():
    with pytest.MonkeyPatch.context() as patch:
        yield patch


@pytest.mark.slow
def test_bench_trees_checks_then_times_every_loop(pendulum):
    binary, model_file, pool, model = pendulum
    result = trees.run(binary, model_file, pool, 1)
    assert (result["nq"], result["nv"], result["rows"]) == (model.nq, model.nv, 16) and result["checked"]
    assert max(result["errors"].values()) < 1e-10  # forward dynamics solves with M: 1e-12 here
    expected = {"gen.inverse_dynamics", "pin.rnea", "gen.mass_matrix", "pin.crba", "gen.forward_dynamics", "pin.aba"}
    assert expected <= set(result["median_ns"]) and all(t > 0 for t in result["median_ns"].values())
    rows = [line for line in trees.report("double_pendulum_floating", result, []) if line.startswith("| double_")]
    assert len(rows) == 3 + ("casadi.rnea" in result["median_ns"])


@pytest.mark.slow
def test_bench_trees_refuses_a_disagreement(pendulum, tmp_path):
    binary, model_file, pool, _ = pendulum
    wrong = tmp_path / "wrong.model.txt"  # twice the gravity on the generated side only
    lines = [" ".join(["params", *(repr(2 * float(x)) for x in line.split()[1:])]) if line.startswith("params ")
             else line for line in model_file.read_text().splitlines()]
    wrong.write_text("\n".join(lines) + "\n")
    with pytest.raises(RuntimeError, match="disagree, nothing timed"):
        trees.run(binary, wrong, pool, 1)
