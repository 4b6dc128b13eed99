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

TOL = 1e-9


SHIPPED = harness.robot_names()


# Every test that runs scara_bench is in the slow tier: building it compiles Pinocchio's templates
# (a minute and a half on a fresh build/; marking one test alone would move that setup to the next)
@pytest.fixture(scope="module")
def built():
    """scara_bench built once for this module (-O2, as make bench builds it; its objects are reused
    from an earlier build of the same sources): (binary, features, notes)."""
    try:
        tools = harness.toolchain()
    except harness.ToolchainMissing as missing:
        unavailable(str(missing))
    notes = []
    casadi = harness.casadi_sources(harness.robot_names(), notes)  # each robot's CasADi peer, as make bench builds it
    binary, features = harness.build(tools, "O2", harness.FLAG_SETS["O2"], notes, casadi=casadi)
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
def robots(built, tmp_path_factory):
    """{name: the per-robot check mode's results on 8 rows (two with zero velocities)} of every
    shipped robot, with its own random parameters (other seeds than make bench's)."""
    binary, _, _ = built
    folder = tmp_path_factory.mktemp("robots")
    out = {}
    for name in SHIPPED:
        robot, p, model, data, chain = harness.shipped_robot(name, seed=3)
        vector = harness.parameter_vector(robot, p, harness.generated_code(name)["c/" + name + ".h"])
        inputs = harness.random_robot_inputs(robot, np.random.default_rng(4), 8)
        inputs["qd"][0] = 0.0
        inputs["qd"][1, -1] = 0.0
        model_file = harness.write_model(folder / f"{name}.model.txt", model, vector, chain)
        pool_file = harness.write_pool(folder / f"{name}.pool.txt", inputs)
        out[name] = SimpleNamespace(robot=robot, vector=vector, model=model, data=data, links=chain.links,
                                    model_file=model_file, pool_file=pool_file, **inputs,
                                    results=harness.run_check(binary, model_file, pool_file, robot=name))
    return out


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
def test_every_shipped_robot_is_built_in(built):
    binary, _, notes = built
    expected = {}
    for name in SHIPPED:
        robot, p, *_ = harness.shipped_robot(name)
        expected[name] = (robot.n, len(harness.parameter_vector(robot, p, harness.generated_code(name)[f"c/{name}.h"])))
    assert harness.built_robots(binary) == expected, notes


@pytest.mark.slow
@pytest.mark.parametrize("name", SHIPPED)
@pytest.mark.parametrize("side", ["gen.inverse_dynamics", "pin.rnea", "casadi.rnea"])
def test_every_robot_inverse_dynamics_is_pinocchio_rnea_plus_friction(robots, name, side):
    b = robots[name]
    if side == "casadi.rnea" and side not in b.results:
        pytest.importorskip("casadi")  # else the peer should have been built
        pytest.fail(f"{name}: the CasADi peer was not built")
    assert len(b.results[side]) == len(b.q)
    for i in range(len(b.q)):
        expected = reference.pinocchio_inverse_dynamics(b.model, b.data, b.links, b.q[i], b.qd[i], b.qdd[i])
        _close(b.results[side][i], expected)


@pytest.mark.slow
@pytest.mark.parametrize("name", SHIPPED)
@pytest.mark.parametrize("side", ["gen.mass_matrix", "pin.crba"])
def test_every_robot_mass_matrix_is_pinocchio_crba(robots, name, side):
    b = robots[name]
    n = b.robot.n
    assert len(b.results[side]) == len(b.q)
    for i in range(len(b.q)):
        _close(b.results[side][i].reshape(n, n), reference.pinocchio_mass_matrix(b.model, b.data, b.q[i]))


def _derivative_sides(side):
    if side.startswith("casadi."):
        pytest.importorskip("casadi")  # else the peer should have been built


@pytest.mark.slow
@pytest.mark.parametrize("name", SHIPPED)
@pytest.mark.parametrize("side", ["gen.inverse_dynamics_derivatives", "pin.rnea_derivatives",
                                  "casadi.rnea_derivatives"])
def test_every_robot_inverse_dynamics_derivatives_are_pinocchio_plus_viscous_friction(robots, name, side):
    import pinocchio as pin

    b = robots[name]
    _derivative_sides(side)
    n = b.robot.n
    assert side in b.results, f"{name}: {side} was not built ({harness.DERIVATIVES} declared?)"
    assert len(b.results[side]) == len(b.q)
    for i in range(len(b.q)):
        dq, dv, _ = pin.computeRNEADerivatives(b.model, b.data, b.q[i], b.qd[i], b.qdd[i])
        dv = dv + np.diag([link.fv for link in b.links])
        _close(b.results[side][i], np.concatenate([np.reshape(dq, n * n), np.reshape(dv, n * n)]))


@pytest.mark.slow
@pytest.mark.parametrize("name", SHIPPED)
@pytest.mark.parametrize("side", ["gen.forward_dynamics_derivatives", "pin.aba_derivatives"])
def test_every_robot_forward_dynamics_derivatives_are_pinocchio_aba_derivatives(robots, name, side):
    import pinocchio as pin

    b = robots[name]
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
@pytest.mark.parametrize("name", SHIPPED)
def test_every_robot_generated_regressor_times_base_parameters_is_inverse_dynamics(robots, name):
    b = robots[name]
    n = b.robot.n
    nb = harness.base_parameter_count(harness.generated_code(name)[f"c/{name}.h"], name)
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
@pytest.mark.parametrize("name", SHIPPED)
def test_every_robot_pinocchio_regressor_is_computeJointTorqueRegressor_plus_friction_and_armature(robots, name):
    import pinocchio as pin

    b = robots[name]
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
        checked = {"gen.inverse_dynamics", "gen.mass_matrix"} | peers | derivatives | regressors
        assert result["checked"] and set(result["checks"]) == checked
        tolerances = {k: 1e-9 if k == "gen.forward_dynamics_derivatives" else 1e-10 for k in checked}
        assert all(c["error"] <= c["tolerance"] == tolerances[k] for k, c in result["checks"].items()), \
            (name, result["checks"])
        assert all(result["checks"][k]["against"] == "gen.inverse_dynamics" for k in regressors)
        pinocchio = {"pin.rnea_derivatives", "pin.aba_derivatives"} if derivatives or peers - {"casadi.rnea"} else set()
        timed_regressors = {"gen.regressor", "pin.joint_torque_regressor"} if regressors else set()
        assert set(result["timings"]) == ({"gen.inverse_dynamics", "gen.mass_matrix", "pin.rnea", "pin.crba"} | peers
                                          | derivatives | pinocchio | timed_regressors)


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
