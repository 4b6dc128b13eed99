"""The benchmark harness (benchmarks/) computes what Pinocchio computes, so `make bench` cannot
silently time different things: scara_bench, built once as make bench builds it (-O2), runs in its
check modes on a few inputs (the SCARA's every function, and every shipped robot's inverse dynamics,
mass matrix, inverse and forward dynamics derivatives and base regressor), and all of its sides (the
CasADi peers and Pinocchio's computeJointTorqueRegressor included) (the generated C, and Pinocchio's C++ on the model file
written from tests/reference.py::pinocchio_model) are compared with Python's pinocchio; the timing
modes check before timing and refuse to time a disagreement; the Python benchmark's callers are
compared with pinocchio.rnea. Nothing here is timed."""
import sys
from types import SimpleNamespace

import numpy as np
import pytest
from generated_code import unavailable
from paths import ROOT

sys.path.insert(0, str(ROOT / "benchmarks"))

import bench_python
import harness
import reference

from derive import app

TOL = 1e-9


SHIPPED = harness.robot_names()
# the URDF arms make bench derives at bench time (example-robot-data, a dev extra), checked as the shipped robots
ARMS = list(harness.URDF_ARMS)
ROBOTS = [*SHIPPED, *ARMS]


# scara_bench and its inputs are module fixtures, and build/bench/ is the harness's folder: one xdist
# worker runs this module
pytestmark = pytest.mark.xdist_group("bench-harness")


@pytest.fixture(scope="module")
def arms(derivations):
    """{name: harness.UrdfArm} of the URDF arms, derived as make bench derives them (into
    build/bench/urdf/), each once per test run (the URDF tests derive them alike); empty where
    example-robot-data is missing."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(app, "derive_all", lambda paths, verbose=True, urdf=None: derivations.derive(paths[0], urdf))
        return harness.urdf_arms([])


def _header(name, arms):
    # the generated header of a shipped robot (generated/) or of a URDF arm (derived now)
    if name in ARMS:
        return _arm(arms, name).files[f"c/{name}.h"]
    return harness.generated_code(name)[f"c/{name}.h"]


def _arm(arms, name):
    if name not in arms:
        unavailable("example-robot-data is not installed", "pip install -e .[dev] installs it")
    return arms[name]


# Every test that runs scara_bench is in the slow tier: building it compiles Pinocchio's templates
# (a minute and a half on a fresh build/; marking one test alone would move that setup to the next)
@pytest.fixture(scope="module")
def built(arms):
    """scara_bench built once for this module (-O2, as make bench builds it, the URDF arms included;
    its objects are reused from an earlier build of the same sources): (binary, features, notes)."""
    try:
        tools = harness.toolchain()
    except harness.ToolchainMissing as missing:
        unavailable(str(missing))
    notes = []
    code = harness.all_generated_code(notes)
    for arm in arms.values():
        code.update(arm.code())
    # each robot's CasADi peer, as make bench builds it
    casadi = harness.casadi_sources(harness.snapshot_robots(code), notes, {n: a.robot for n, a in arms.items()})
    binary, features = harness.build(tools, "O2", harness.FLAG_SETS["O2"], notes, code, casadi)
    return binary, features, notes


@pytest.fixture(scope="module")
def bench(built, tmp_path_factory):
    """scara_bench's check-mode results on 12 rows (two with zero velocities, for sign(0))."""
    binary, features, notes = built
    _robot, p, model, data, chain = harness.robot_and_parameters(seed=3)
    inputs = harness.random_inputs(np.random.default_rng(4), 12)
    inputs["qd"][0] = 0.0
    inputs["qd"][1, 1] = 0.0
    folder = tmp_path_factory.mktemp("bench")
    model_file = harness.write_model(folder / "model.txt", model, p, chain)
    pool_file = harness.write_pool(folder / "pool.txt", inputs)
    return SimpleNamespace(binary=binary, features=features, notes=notes, p=p, model=model, data=data,
                           links=chain.links, model_file=model_file, pool_file=pool_file, **inputs,
                           results=harness.run_check(binary, model_file, pool_file))


@pytest.fixture(scope="module")
def robots(built, arms, tmp_path_factory):
    """{name: the per-robot check mode's results on 8 rows (two with zero velocities)} of every
    shipped robot, with its own random parameters (other seeds than make bench's), and of every URDF
    arm derived (Pinocchio's model of the same URDF, g 9.81, random friction and armature)."""
    binary, _, _ = built
    folder = tmp_path_factory.mktemp("robots")
    out = {}
    for name in [*SHIPPED, *arms]:
        if name in arms:
            robot, p, model, data, chain = harness.urdf_robot(arms[name], seed=3)
            tool = arms[name].tip
        else:
            robot, p, model, data, chain = harness.shipped_robot(name, seed=3)
            tool = "tool"
        vector = harness.parameter_vector(robot, p, _header(name, arms))
        inputs = harness.random_robot_inputs(robot, np.random.default_rng(4), 8)
        inputs["qd"][0] = 0.0
        inputs["qd"][1, -1] = 0.0
        model_file = harness.write_model(folder / f"{name}.model.txt", model, vector, chain, tool)
        pool_file = harness.write_pool(folder / f"{name}.pool.txt", inputs)
        out[name] = SimpleNamespace(robot=robot, vector=vector, model=model, data=data, links=chain.links,
                                    model_file=model_file, pool_file=pool_file, **inputs,
                                    results=harness.run_check(binary, model_file, pool_file, robot=name))
    return out


def _robot(robots, arms, name):
    # a robot's check-mode results; a URDF arm's skipped (unavailable) without example-robot-data
    if name in ARMS:
        _arm(arms, name)
    return robots[name]


def _rows(b):
    return range(len(b.q))


def _friction(b, i):
    return reference.friction_numeric(b.links, b.qd[i], np.zeros(4))


def _close(actual, expected, tol=TOL):
    expected = np.asarray(expected)
    np.testing.assert_allclose(actual, expected, rtol=0, atol=tol * max(1.0, float(np.max(np.abs(expected)))))


@pytest.mark.slow
def test_every_declared_variant_is_benchmarked(bench):
    # a float or grouped variant the header declares but the harness cannot call would be skipped
    assert bench.features == harness.declared_features(harness.generated_code()["c/scara.h"]), bench.notes


@pytest.mark.slow
@pytest.mark.parametrize("side", ["gen.inverse_dynamics", "pin.rnea"])
def test_inverse_dynamics_is_pinocchio_rnea_plus_friction(bench, side):
    for i in _rows(bench):
        expected = reference.pinocchio_inverse_dynamics(bench.model, bench.data, bench.links, bench.q[i], bench.qd[i],
                                                        bench.qdd[i])
        _close(bench.results[side][i], expected)


@pytest.mark.slow
@pytest.mark.parametrize("variant, tol", [("inverse_dynamics_f", 1e-4), ("inverse_dynamics_grouped", TOL)])
def test_optional_variants_match_pinocchio(bench, variant, tol):
    if not bench.features[{"inverse_dynamics_f": "float", "inverse_dynamics_grouped": "grouped"}[variant]]:
        pytest.skip(f"scara_{variant} is not in generated/c/scara.h")
    for i in _rows(bench):
        expected = reference.pinocchio_inverse_dynamics(bench.model, bench.data, bench.links, bench.q[i], bench.qd[i],
                                                        bench.qdd[i])
        _close(bench.results[f"gen.{variant}"][i], expected, tol)


@pytest.mark.slow
@pytest.mark.parametrize("side", ["gen.mass_matrix", "pin.crba"])
def test_mass_matrix_is_pinocchio_crba(bench, side):
    for i in _rows(bench):
        expected = reference.pinocchio_mass_matrix(bench.model, bench.data, bench.q[i])
        _close(bench.results[side][i].reshape(4, 4), expected)


def _tool_pose(b, q):
    import pinocchio as pin

    pin.forwardKinematics(b.model, b.data, q)
    return pin.updateFramePlacement(b.model, b.data, b.model.getFrameId("tool"))


@pytest.mark.slow
@pytest.mark.parametrize("side", ["gen.forward_kinematics", "pin.forward_kinematics"])
def test_forward_kinematics_is_pinocchio_tool_frame(bench, side):
    for i in _rows(bench):
        _close(bench.results[side][i].reshape(4, 4), _tool_pose(bench, bench.q[i]).homogeneous)


@pytest.mark.slow
@pytest.mark.parametrize("side", ["gen.jacobian", "pin.jacobian"])
def test_jacobian_is_pinocchio_frame_jacobian(bench, side):
    import pinocchio as pin

    for i in _rows(bench):
        expected = pin.computeFrameJacobian(bench.model, bench.data, bench.q[i], bench.model.getFrameId("tool"),
                                            pin.LOCAL_WORLD_ALIGNED)
        _close(bench.results[side][i].reshape(6, 4), expected)


@pytest.mark.slow
@pytest.mark.parametrize("side", ["gen.nonlinear_effects", "pin.nonlinear_effects"])
def test_nonlinear_effects_are_pinocchio_plus_friction(bench, side):
    import pinocchio as pin

    for i in _rows(bench):
        expected = pin.nonLinearEffects(bench.model, bench.data, bench.q[i], bench.qd[i]) + _friction(bench, i)
        _close(bench.results[side][i], expected)


@pytest.mark.slow
@pytest.mark.parametrize("side", ["gen.forward_dynamics", "pin.aba"])
def test_forward_dynamics_is_pinocchio_aba(bench, side):
    import pinocchio as pin

    for i in _rows(bench):
        expected = pin.aba(bench.model, bench.data, bench.q[i], bench.qd[i], bench.tau[i] - _friction(bench, i))
        assert bench.results[side][i][4] == 0  # SCARA_OK
        _close(bench.results[side][i][:4], expected, 1e-7)


@pytest.mark.slow
def test_inverse_kinematics_recovers_q_from_the_pinocchio_pose(bench):
    for i in _rows(bench):
        tool = _tool_pose(bench, bench.q[i])
        yaw = np.arctan2(tool.rotation[1, 0], tool.rotation[0, 0])
        _close(bench.results["pin.pose"][i], [*tool.translation, yaw])
        solved = bench.results["gen.inverse_kinematics"][i]
        assert solved[4] == 0  # SCARA_OK
        difference = solved[:4] - bench.q[i]
        difference[[0, 1, 3]] = np.remainder(difference[[0, 1, 3]] + np.pi, 2 * np.pi) - np.pi
        _close(difference, np.zeros(4), 1e-7)


@pytest.mark.slow
def test_timing_mode_checks_both_sides_before_timing(bench):
    result = harness.run_timing(bench.binary, bench.model_file, bench.pool_file, reps=1, ms=0.05)
    assert result["checked"] and all(c["error"] <= c["tolerance"] for c in result["checks"].values())
    assert {"gen.inverse_dynamics", "pin.rnea", "gen.sincos_floor", "pin.aba"} <= set(result["timings"])


@pytest.mark.slow
def test_every_shipped_robot_and_urdf_arm_is_built_in(built, arms):
    binary, _, notes = built
    expected = {}
    for name in SHIPPED:
        robot, p, *_ = harness.shipped_robot(name)
        expected[name] = (robot.n, len(harness.parameter_vector(robot, p, harness.generated_code(name)[f"c/{name}.h"])))
    for name, arm in arms.items():
        robot, p, *_ = harness.urdf_robot(arm)
        expected[name] = (robot.n, len(harness.parameter_vector(robot, p, arm.files[f"c/{name}.h"])))
    assert harness.built_robots(binary) == expected, notes
    if arms:  # the UR5's 6 joints, the Panda's 7 (fingers locked); g, then fv, fc, Ia of each joint
        assert {name: expected[name] for name in ARMS} == {"ur5": (6, 19), "panda": (7, 22)}


@pytest.mark.slow
@pytest.mark.parametrize("name", ROBOTS)
@pytest.mark.parametrize("side", ["gen.inverse_dynamics", "pin.rnea", "casadi.rnea"])
def test_every_robot_inverse_dynamics_is_pinocchio_rnea_plus_friction(robots, arms, name, side):
    b = _robot(robots, arms, name)
    if side == "casadi.rnea" and side not in b.results:
        pytest.importorskip("casadi")  # else the peer should have been built
        pytest.fail(f"{name}: the CasADi peer was not built")
    assert len(b.results[side]) == len(b.q)
    for i in range(len(b.q)):
        expected = reference.pinocchio_inverse_dynamics(b.model, b.data, b.links, b.q[i], b.qd[i], b.qdd[i])
        _close(b.results[side][i], expected)


@pytest.mark.slow
@pytest.mark.parametrize("name", ROBOTS)
@pytest.mark.parametrize("side", ["gen.mass_matrix", "pin.crba"])
def test_every_robot_mass_matrix_is_pinocchio_crba(robots, arms, name, side):
    b = _robot(robots, arms, name)
    n = b.robot.n
    assert len(b.results[side]) == len(b.q)
    for i in range(len(b.q)):
        _close(b.results[side][i].reshape(n, n), reference.pinocchio_mass_matrix(b.model, b.data, b.q[i]))


def _derivative_sides(side):
    if side.startswith("casadi."):
        pytest.importorskip("casadi")  # else the peer should have been built


@pytest.mark.slow
@pytest.mark.parametrize("name", ROBOTS)
@pytest.mark.parametrize("side", ["gen.inverse_dynamics_derivatives", "pin.rnea_derivatives",
                                  "casadi.rnea_derivatives"])
def test_every_robot_inverse_dynamics_derivatives_are_pinocchio_plus_viscous_friction(robots, arms, name, side):
    import pinocchio as pin

    b = _robot(robots, arms, name)
    _derivative_sides(side)
    n = b.robot.n
    assert side in b.results, f"{name}: {side} was not built ({harness.DERIVATIVES} declared?)"
    assert len(b.results[side]) == len(b.q)
    for i in range(len(b.q)):
        dq, dv, _ = pin.computeRNEADerivatives(b.model, b.data, b.q[i], b.qd[i], b.qdd[i])
        dv = dv + np.diag([link.fv for link in b.links])
        _close(b.results[side][i], np.concatenate([np.reshape(dq, n * n), np.reshape(dv, n * n)]))


@pytest.mark.slow
@pytest.mark.parametrize("name", ROBOTS)
@pytest.mark.parametrize("side", ["gen.forward_dynamics_derivatives", "pin.aba_derivatives"])
def test_every_robot_forward_dynamics_derivatives_are_pinocchio_aba_derivatives(robots, arms, name, side):
    import pinocchio as pin

    b = _robot(robots, arms, name)
    n = b.robot.n
    assert side in b.results, f"{name}: {side} was not built"
    assert len(b.results[side]) == len(b.q)
    fv = np.diag([link.fv for link in b.links])
    for i in range(len(b.q)):
        tau = b.tau[i] - reference.friction_numeric(b.links, b.qd[i], np.zeros(n))
        dq, dv, minv = (np.array(m) for m in pin.computeABADerivatives(b.model, b.data, b.q[i], b.qd[i], tau))
        minv = np.triu(minv) + np.triu(minv, 1).T
        expected = np.concatenate([dq.reshape(-1), (dv - minv @ fv).reshape(-1), minv.reshape(-1), [0.0]])  # NAME_OK
        _close(b.results[side][i], expected, 1e-9)


def test_every_shipped_robot_declares_its_regressor():
    # else the per-robot mode would leave the regressor out, with only a note
    for name in SHIPPED:
        header = harness.generated_code(name)[f"c/{name}.h"]
        assert harness.declares_regressor(header, name), name
        assert harness.base_parameter_count(header, name) is not None, name
    assert not harness.declares_regressor("void scara_regressor(const double p[1]);", "scara")
    assert harness.base_parameter_count("#define SCARA_NQ 4", "scara") is None


@pytest.mark.slow
@pytest.mark.parametrize("name", ROBOTS)
def test_every_robot_generated_regressor_times_base_parameters_is_inverse_dynamics(robots, arms, name):
    b = _robot(robots, arms, name)
    n = b.robot.n
    nb = harness.base_parameter_count(_header(name, arms), name)
    for side in ("gen.regressor", "gen.regressor_tau", "gen.base_parameters"):
        assert side in b.results, f"{name}: {side} was not built ({harness.REGRESSOR} declared?)"
    base = b.results["gen.base_parameters"]
    assert base.shape == (1, nb)  # one row: the pool's parameter vector
    assert b.results["gen.regressor"].shape == (len(b.q), n * nb)
    assert len(b.results["gen.regressor_tau"]) == len(b.q)
    for i in range(len(b.q)):
        expected = reference.pinocchio_inverse_dynamics(b.model, b.data, b.links, b.q[i], b.qd[i], b.qdd[i])
        _close(b.results["gen.regressor"][i].reshape(n, nb) @ base[0], expected)
        _close(b.results["gen.regressor_tau"][i], expected)


@pytest.mark.slow
@pytest.mark.parametrize("name", ROBOTS)
def test_every_robot_pinocchio_regressor_is_computeJointTorqueRegressor_plus_friction_and_armature(robots, arms,
                                                                                                   name):
    import pinocchio as pin

    b = _robot(robots, arms, name)
    n = b.robot.n
    assert "pin.joint_torque_regressor" in b.results and "pin.regressor_tau" in b.results, name
    assert b.results["pin.joint_torque_regressor"].shape == (len(b.q), 10 * n * n)
    pi = np.concatenate([b.model.inertias[j].toDynamicParameters() for j in range(1, b.model.njoints)])
    for i in range(len(b.q)):
        regressor = pin.computeJointTorqueRegressor(b.model, b.data, b.q[i], b.qd[i], b.qdd[i])
        _close(b.results["pin.joint_torque_regressor"][i].reshape(n, 10 * n), regressor)
        expected = reference.pinocchio_inverse_dynamics(b.model, b.data, b.links, b.q[i], b.qd[i], b.qdd[i])
        _close(regressor @ pi + reference.friction_numeric(b.links, b.qd[i], np.zeros(n)) + b.model.armature * b.qdd[i],
               expected)
        _close(b.results["pin.regressor_tau"][i], expected)


@pytest.mark.slow
def test_robot_timing_mode_checks_every_robot_before_timing(robots, built):
    for name, b in robots.items():
        result = harness.run_timing(built[0], b.model_file, b.pool_file, reps=1, ms=0.05, robot=name)
        # the CasADi peers and the derivatives, checked and timed alike
        peers = {"casadi.rnea", "casadi.rnea_derivatives"} & set(b.results)
        derivatives = {"gen.inverse_dynamics_derivatives", "gen.forward_dynamics_derivatives"} & set(b.results)
        # the regressors: Y base and Pinocchio's regressor times its parameters, both against inverse dynamics
        regressors = {"gen.regressor_tau", "pin.regressor_tau"} if "gen.regressor" in b.results else set()
        # forward dynamics and M^-1, generated and CasADi's textbook ABA and its Jacobian
        forward = {"gen.forward_dynamics", "gen.mass_matrix_inverse", "casadi.aba", "casadi.aba_derivatives"} \
            & set(b.results)
        checked = {"gen.inverse_dynamics", "gen.mass_matrix"} | peers | derivatives | regressors | forward
        assert result["checked"] and set(result["checks"]) == checked
        solves = {"gen.forward_dynamics_derivatives"} | forward  # through a solve of M: 1e-9
        tolerances = {k: 1e-9 if k in solves else 1e-10 for k in checked}
        assert all(c["error"] <= c["tolerance"] == tolerances[k] for k, c in result["checks"].items()), \
            (name, result["checks"])
        assert all(result["checks"][k]["against"] == "gen.inverse_dynamics" for k in regressors)
        pinocchio = {"pin.rnea_derivatives", "pin.aba_derivatives"} if derivatives or peers - {"casadi.rnea"} else set()
        timed_regressors = {"gen.regressor", "pin.joint_torque_regressor"} if regressors else set()
        assert set(result["timings"]) == ({"gen.inverse_dynamics", "gen.mass_matrix", "pin.rnea", "pin.crba"} | peers
                                          | derivatives | pinocchio | timed_regressors | forward
                                          | {"pin.aba", "pin.minverse"})


@pytest.mark.slow
def test_robot_timing_mode_refuses_a_disagreement(robots, built, tmp_path):
    # the generated side gets g off by 1e-6 relative: the torques and their derivatives in q differ
    # by far more than 1e-10 relative, the mass matrices not at all; Pinocchio's regressor times its
    # parameters differs from the generated torques, the generated Y base (the same wrong g on both
    # factors) does not; nothing is timed
    b = robots["puma560"]
    vector = list(b.vector)
    g = b.robot.parameter_names.index("g")
    vector[g] *= 1 + 1e-6
    model_file = harness.write_model(tmp_path / "model.txt", b.model, vector,
                                     SimpleNamespace(links=b.links))
    with pytest.raises(harness.Disagreement) as refused:
        harness.run_timing(built[0], model_file, b.pool_file, reps=1, ms=0.05, robot="puma560")
    checks = refused.value.result["checks"]
    assert checks["gen.inverse_dynamics"]["error"] > 1e-10 >= checks["gen.mass_matrix"]["error"]
    assert checks["gen.inverse_dynamics_derivatives"]["error"] > 1e-10
    assert checks["gen.forward_dynamics_derivatives"]["error"] > 1e-10
    assert checks["pin.regressor_tau"]["error"] > 1e-10 >= checks["gen.regressor_tau"]["error"]
    assert "timings" not in refused.value.result


def test_robot_parameter_order_is_the_generated_headers():
    for name in SHIPPED:
        header = harness.generated_code(name)[f"c/{name}.h"]
        robot = harness.shipped_robot(name)[0]
        assert harness.parameter_order(header, name) == [n.upper() for n in robot.parameter_names]
    robot = harness.shipped_robot("puma560")[0]
    renamed = harness.generated_code("puma560")["c/puma560.h"].replace("PUMA560_P_G 0", "PUMA560_P_GRAVITY 0")
    with pytest.raises(ValueError, match="orders the parameters"):
        harness.parameter_vector(robot, dict.fromkeys(robot.parameter_names, 1.0), renamed)


def test_python_benchmark_callers_match_pinocchio():
    scara = bench_python.generated_module()
    _, p, model, data, chain = harness.robot_and_parameters()
    errors = bench_python.check(scara, p, model, data, chain, n=200)
    assert {"whole", "chunked", "numeric recursion"} <= set(errors)
    assert max(errors.values()) < TOL, errors


def test_regressor_table_marks_the_targets_in_the_first_flag_set_only():
    # the report's rows from made-up medians: the ratios, met/MISSED in the -O3 table, none at -O2
    import run

    rows = [{"name": "scara", "n": 4, "nb": 19, "regressor": {"mul": 39, "add": 48}},
            {"name": "puma560", "n": 6, "nb": 52, "regressor": {"mul": 400, "add": 300}},
            {"name": "planar2r", "n": 2, "nb": 11, "regressor": None}]

    def result(ours, theirs):
        return {"timings": {"gen.regressor": {"median_ns": ours}, "pin.joint_torque_regressor": {"median_ns": theirs}}}

    timings = {"scara": {"O3-native": result(50.0, 1000.0), "O2": result(60.0, 1200.0)},
               "puma560": {"O3-native": result(400.0, 3000.0), "O2": result(500.0, 4000.0)},
               "planar2r": {"O3-native": {"refused": True, "checks": {"gen.regressor_tau": {"error": 1e-3}}}}}
    first = run.regressor_table(rows, timings, "O3-native")
    assert first[2] == "| scara | 4 | 19 | 39 / 48 | 50.0 | 1000.0 | 20x | 10x: met |"
    assert first[3] == "| puma560 | 6 | 52 | 400 / 300 | 400.0 | 3000.0 | 7.5x | 10x: MISSED |"
    assert first[4].startswith("| planar2r | 2 | 11 | — | not timed: differs by 1.0e-03 |")
    second = run.regressor_timing_table(rows, timings, "O2")
    assert second[2] == "| scara | 60.0 | 1200.0 | 20x |" and "met" not in "".join(second)
    headline = run.regressor_headline(timings, rows)
    assert "target 10x, met" in headline[0] and "target 10x, missed" in headline[1]


def test_urdf_arm_model_file_has_the_joint_kinds_scara_bench_reads(tmp_path):
    # Pinocchio's URDF parser makes RX/RY/RZ of axes along x, y, z: bench_pinocchio.cpp's joint
    # collection has them, the model file names them; the tool line is the tip link's frame
    import pinocchio as pin

    relative, lock, tip = harness.URDF_ARMS["ur5"]
    path = harness.urdf_file(relative)
    if path is None:
        unavailable("example-robot-data is not installed", "pip install -e .[dev] installs it")
    model = pin.buildModelFromUrdf(str(path))
    assert not lock
    links = [SimpleNamespace(fv=0.1, fc=0.2, Ia=0.3)] * model.nv
    text = harness.write_model(tmp_path / "ur5.model.txt", model, [9.81] * 19, SimpleNamespace(links=links),
                               tool=tip).read_text().splitlines()
    kinds = [line.split()[1] for line in text if line.startswith("joint ")]
    assert kinds == ["RZ", "RY", "RY", "RY", "RZ", "RY"]
    assert set(kinds) <= {"RX", "RY", "RZ", "PZ", "RevoluteUnaligned", "PrismaticUnaligned"}
    assert next(line for line in text if line.startswith("tool ")).split()[1] == str(
        model.frames[model.getFrameId(tip)].parentJoint)
    with pytest.raises(ValueError, match="no frame"):
        harness.write_model(tmp_path / "bad.txt", model, [9.81] * 19, SimpleNamespace(links=links))


def test_urdf_arms_are_marked_in_the_tables_and_the_headline():
    # the report's rows from made-up medians: the URDF arms marked in every per-robot table, the
    # headline's UR5 / Panda lines with the CasADi and Pinocchio ratios
    import run

    def row(name, n, urdf):
        ops = {"mul": 100, "add": 90}
        return {"name": name, "n": n, "derive_seconds": 5.0, "cli_seconds": 6.0, "inverse_dynamics": ops,
                "mass_matrix": ops, "inverse_dynamics_derivatives": ops, "regressor": ops, "nb": 52, "casadi": 300,
                **({"urdf": True} if urdf else {})}

    def result(scale):
        ns = {"gen.inverse_dynamics": 100.0, "casadi.rnea": 150.0, "pin.rnea": 800.0, "gen.mass_matrix": 50.0,
              "pin.crba": 300.0, "gen.inverse_dynamics_derivatives": 400.0, "casadi.rnea_derivatives": 600.0,
              "pin.rnea_derivatives": 3200.0, "gen.forward_dynamics_derivatives": 2000.0,
              "pin.aba_derivatives": 4000.0, "gen.regressor": 300.0, "pin.joint_torque_regressor": 1800.0}
        return {"checks": {}, "pool": 8,
                "timings": {k: {"median_ns": v * scale, "q1_ns": v, "q3_ns": v} for k, v in ns.items()}}

    rows = [row("puma560", 6, False), row("ur5", 6, True), row("panda", 7, True)]
    timings = {"puma560": {"O3-native": result(1.0)}, "ur5": {"O3-native": result(1.0)}, "panda": {"O3-native": result(2.0)}}
    tables = [run.robots_table(rows, timings, "O3-native"), run.robots_timing_table(rows, timings, "O3-native"),
              run.derivatives_table(rows, timings, {}, "O3-native"),
              run.derivatives_timing_table(rows, timings, "O3-native"), run.regressor_table(rows, timings, "O3-native"),
              run.regressor_timing_table(rows, timings, "O3-native")]
    for lines in tables:
        assert [line.split(" | ")[0] for line in lines[2:]] == ["| puma560", "| ur5 (URDF)", "| panda (URDF)"]
    assert "| 100.0 | 150.0 | 1.5x | 800.0 | 8x |" in tables[0][3]  # the CasADi ratio is in the table
    headline = run.urdf_headline(timings, rows)
    assert len(headline) == 2
    assert headline[0].startswith("- UR5 / Panda inverse dynamics: 1.5x / 1.5x CasADi-generated C, 8x / 8x Pinocchio (rnea)")
    assert "100 ns / 200 ns generated" in headline[0] and "beats CasADi / beats CasADi" in headline[0]
    assert headline[1].startswith("- UR5 / Panda inverse dynamics derivatives: 1.5x / 1.5x CasADi-generated C, "
                                  "8x / 8x Pinocchio (computeRNEADerivatives)")
    # an arm that disagreed is not timed: its ratios are missing; without any arm, one line says so
    timings["panda"]["O3-native"] = {"refused": True, "checks": {"gen.inverse_dynamics": {"error": 1e-3}}}
    assert "1.5x / — CasADi-generated C" in run.urdf_headline(timings, rows)[0]
    assert "not timed" in run.urdf_headline(timings, rows)[0]
    assert run.urdf_headline(timings, rows[:1]) == ["- UR5 / Panda (URDF): not benchmarked (see the notes)"]
