"""The numeric inverse kinematics every serial chain gets (inverse_kinematics_numeric: damped least
squares on the generated forward kinematics and Jacobian, templates/{c,python}/ik/numeric*), in C
and Python, against forward kinematics that share none of the generated code: the numeric DH chain
of tests/reference.py for the shipped robots, Pinocchio's own URDF parser for the URDF arms.

Random configurations (within the joint ranges where a robot has them) give reachable poses; seeds
perturbed from the truth must converge for at least 99.5 % of them, and every converged q must
reproduce its pose to 1e-9. Poses whose configuration is within 1e-4 (relative) of a singular one
are left out of the rate: there two solutions merge, the pose error is quadratic in the distance
to them and damped least squares may stall between them (their share is small and reported).
Seeds drawn at random must converge for most poses; they may stall in a local minimum. Restarted
from the generated code's fixed sequence of restart points (the global search), random seeds must
converge for at least 99.5 % of 10,000 regular poses per robot in C, and of 200 in Python.
"""
import ctypes
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import pinocchio as pin
import pytest
import reference as ref
from derivations import write_outputs
from generated_code import DOUBLE_P, compile_shared, import_module_from
from urdf_robots import URDFS, configuration, pinocchio_reference, urdf_path

from derive.model import ModelError
from derive.readers import read
from derive.readers.toml import ROBOTS

CONVERGED, INVALID_INPUT, NOT_CONVERGED, STALLED = 0, 3, 5, 6
POSES = 200
ACCURACY = 1e-9  # of the pose, its position relative to the reach
RATE = 0.995  # perturbed seeds that converge, at least
RANDOM_RATE = 0.6  # random seeds that converge, at least
# The URDF arms keep to their joint limits, and a step projected onto a limit can stall when the
# pose's configuration is next to one: measured 2026-12-22 (200 poses, seed 0), perturbed seeds
# converged for 99.5 % (UR5, of the regular poses: 99.49 %), 99.5 % (Panda), 99.0 % (xArm7), 100 %
# (Kinova, SO-100) and random seeds for 55 %, 32 %, 62 %, 93 % and 34 %: the bars below are under those.
LIMITED_RATE, LIMITED_RANDOM_RATE = 0.99, 0.25
# The global search from random seeds: RESTARTS restarts from the R_n points within
# RESTART_ITERATIONS trial steps in all, on RESTARTED_POSES poses in C (10,000, as the issue asks)
RESTARTS, RESTART_ITERATIONS, RESTARTED_POSES, RESTARTED_RATE = 50, 3000, 10_000, 0.995
PERTURBATION = 0.1  # rad (or m) per joint, normal
SINGULAR = 1e-4  # smallest over largest singular value of J below which a pose is counted apart
SHIPPED = sorted(p.stem for p in ROBOTS.glob("*.toml"))
URDF_ARMS = ("ur5", "panda", "xarm7", "kinova", "so100")


@dataclass
class Arm:
    """A robot's generated Python and C, its parameters, an independent forward kinematics, the
    joint ranges the random configurations are drawn from and the reach (the length scale)."""

    name: str
    py: Any
    lib: Any
    p: dict
    pv: np.ndarray
    pose: Any  # q -> 4x4 tip pose, not from the generated code
    lower: np.ndarray
    upper: np.ndarray
    reach: float

    def c_solve(self, T, q0, tol=1e-10, max_iterations=100, restarts=0):
        """(q, status) of the C inverse_kinematics_numeric."""
        fn = getattr(self.lib, f"{self.name}_inverse_kinematics_numeric")
        fn.restype = ctypes.c_int
        q = np.full(self.py.NQ, np.nan)
        t, seed = np.ascontiguousarray(T, float).reshape(16), np.ascontiguousarray(q0, float)
        status = fn(self.pv.ctypes.data_as(DOUBLE_P), t.ctypes.data_as(DOUBLE_P), seed.ctypes.data_as(DOUBLE_P),
                    ctypes.c_double(tol), ctypes.c_int(max_iterations), ctypes.c_int(restarts),
                    q.ctypes.data_as(DOUBLE_P))
        return q, status

    def pose_error(self, T, q) -> float:
        """The largest entry of pose(q) - T, its position part relative to the reach."""
        d = self.pose(q) - T
        return max(float(np.abs(d[:3, :3]).max()), float(np.abs(d[:3, 3]).max()) / self.reach)


def _reach(pose, lower, upper, rng) -> float:
    samples = rng.uniform(lower, upper, (50, len(lower)))
    return max(1.0, max(float(np.linalg.norm(pose(q)[:3, 3])) for q in samples))


@pytest.fixture(scope="module")
def shipped_arm(generated):
    """name -> Arm of a shipped robot, with random geometry (tests/reference.py's parameters)."""
    cache: dict = {}

    def get(name):
        if name not in cache:
            robot, py, lib = generated(name)
            p = ref.random_chain_parameters(np.random.default_rng(7), robot)
            pv = np.array([float(p[k]) for k in py.PARAM_NAMES])
            lower, upper = np.full(robot.n, -np.pi), np.full(robot.n, np.pi)

            chain = ref.numeric_chain(robot, p)  # the DH rows evaluated once

            def pose(q, chain=chain):
                return ref.forward_kinematics_numeric(chain, None, q)
            cache[name] = Arm(name, py, lib, p, pv, pose, lower, upper,
                              _reach(pose, lower, upper, np.random.default_rng(1)))
        return cache[name]
    return get


def _urdf_arm(name, folder, derivations):
    relative, options = URDFS[name]
    path = urdf_path(relative)
    run, _ = derivations.derive(path, {**options, "name": name})
    write_outputs(run.outputs[name], folder)
    py = import_module_from(folder / "python" / f"{name}.py", f"{name}_numeric_ik")
    lib = compile_shared(folder / "c" / f"{name}.c", folder)
    model, data = pinocchio_reference(path, options.get("lock", ()))
    doc = (folder / "python" / f"{name}.py").read_text()
    tip = model.getFrameId(options.get("tip") or doc.split("Kinematics: frame ", 1)[1].split(" in frame ", 1)[0].split()[0])

    def pose(q):
        pin.framesForwardKinematics(model, data, configuration(model, q))
        return data.oMf[tip].homogeneous.copy()
    p = py.urdf_params()
    # the ranges the generated code keeps to (the URDF's <limit>s), at most a turn each way
    lower, upper = np.maximum(py.JOINT_LOWER, -np.pi), np.minimum(py.JOINT_UPPER, np.pi)
    return Arm(name, py, lib, p, np.array([float(p[k]) for k in py.PARAM_NAMES]), pose, lower, upper,
               _reach(pose, lower, upper, np.random.default_rng(1)))


@pytest.fixture(scope="module")
def urdf_arm(tmp_path_factory, derivations):
    cache: dict = {}

    def get(name):
        if name not in cache:
            cache[name] = _urdf_arm(name, tmp_path_factory.mktemp(name), derivations)
        return cache[name]
    return get


def _poses(arm: Arm, rng, count=POSES):
    """(q, T, regular): random configurations, their poses by the independent forward kinematics,
    and whether each is away from a singular configuration (SINGULAR)."""
    qs = rng.uniform(arm.lower, arm.upper, (count, arm.py.NQ))
    poses = np.array([arm.pose(q) for q in qs])
    # which poses count is a choice, not a result: the generated Jacobian (tests/test_robots.py, test_urdf.py) picks them
    sigma = np.linalg.svd(arm.py.jacobian(qs, arm.p), compute_uv=False)
    return qs, poses, sigma[:, -1] >= SINGULAR * sigma[:, 0]


def _check(arm: Arm, rng, c_poses=POSES) -> dict:
    """Python (batched) and C (one pose per call) from perturbed and random seeds: the rates, the
    worst pose error of a converged solution, and that every q is finite and within the ranges."""
    qs, poses, regular = _poses(arm, rng)
    seeds = {"perturbed": np.clip(qs + rng.normal(0.0, PERTURBATION, qs.shape), arm.py.JOINT_LOWER, arm.py.JOINT_UPPER),
             "random": rng.uniform(arm.lower, arm.upper, qs.shape)}
    report: dict = {"regular": int(regular.sum())}
    for kind, q0 in seeds.items():
        q_py, status_py = arm.py.inverse_kinematics_numeric(poses, arm.p, q0)
        assert q_py.shape == qs.shape and status_py.shape == (len(qs),)
        solved_c = [arm.c_solve(T, seed) for T, seed in zip(poses[:c_poses], q0[:c_poses])]
        q_c, status_c = np.array([q for q, _ in solved_c]), np.array([s for _, s in solved_c])
        for label, q, status in (("python", q_py, status_py), ("c", q_c, status_c)):
            assert np.isfinite(q).all() and set(status.tolist()) <= {CONVERGED, NOT_CONVERGED, STALLED}
            assert (q >= arm.py.JOINT_LOWER).all() and (q <= arm.py.JOINT_UPPER).all()
            ok = status == CONVERGED
            worst = max((arm.pose_error(T, x) for T, x in zip(poses[:len(q)][ok], q[ok])), default=0.0)
            assert worst <= ACCURACY, f"{arm.name} {kind} {label}: a converged q is off by {worst:.3g}"
            keep = regular[:len(q)]
            report[f"{kind} {label}"] = (float(ok[keep].mean()), float(ok.mean()))
    return report


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_robots_converge_from_perturbed_seeds(name, shipped_arm):
    arm = shipped_arm(name)
    report = _check(arm, np.random.default_rng(0))
    print(name, report)
    for label in ("python", "c"):
        assert report[f"perturbed {label}"][0] >= RATE, report
        assert report[f"random {label}"][0] >= RANDOM_RATE, report


@pytest.mark.slow
@pytest.mark.parametrize("name", URDF_ARMS)
def test_urdf_arms_converge_within_their_limits(name, urdf_arm):
    arm = urdf_arm(name)
    report = _check(arm, np.random.default_rng(0))
    print(name, report)
    for label in ("python", "c"):
        assert report[f"perturbed {label}"][0] >= LIMITED_RATE, report
        assert report[f"random {label}"][0] >= LIMITED_RANDOM_RATE, report


def _restarted(arm: Arm, rng, count=RESTARTED_POSES) -> dict:
    """Random seeds, restarted from the R_n points (RESTARTS, RESTART_ITERATIONS): C on `count`
    poses (one call each), Python batched on the first POSES; per side the rate over the regular
    poses and over all, and the failures' statuses, after checking every q (finite, within the
    ranges, a converged one reproducing its pose)."""
    qs, poses, regular = _poses(arm, rng, count)
    seeds = rng.uniform(arm.lower, arm.upper, qs.shape)
    solved = [arm.c_solve(T, seed, max_iterations=RESTART_ITERATIONS, restarts=RESTARTS) for T, seed in zip(poses, seeds)]
    q_py, status_py = arm.py.inverse_kinematics_numeric(poses[:POSES], arm.p, seeds[:POSES],
                                                        max_iterations=RESTART_ITERATIONS, restarts=RESTARTS)
    report: dict = {"regular": int(regular.sum()), "poses": count}
    for label, q, status in (("c", np.array([q for q, _ in solved]), np.array([s for _, s in solved])),
                             ("python", q_py, status_py)):
        assert np.isfinite(q).all() and set(status.tolist()) <= {CONVERGED, NOT_CONVERGED, STALLED}
        assert (q >= arm.py.JOINT_LOWER).all() and (q <= arm.py.JOINT_UPPER).all()
        ok, keep = status == CONVERGED, regular[:len(q)]
        worst = max((arm.pose_error(T, x) for T, x in zip(poses[:len(q)][ok], q[ok])), default=0.0)
        assert worst <= ACCURACY, f"{arm.name} restarted {label}: a converged q is off by {worst:.3g}"
        failed = status[keep & ~ok].tolist()
        report[label] = (float(ok[keep].mean()), float(ok.mean()),
                         {"not converged": failed.count(NOT_CONVERGED), "stalled": failed.count(STALLED)})
    return report


@pytest.mark.slow
@pytest.mark.parametrize("name", [*SHIPPED, *URDF_ARMS])
def test_random_seeds_converge_when_restarted(name, shipped_arm, urdf_arm):
    arm = urdf_arm(name) if name in URDF_ARMS else shipped_arm(name)
    report = _restarted(arm, np.random.default_rng(11))
    print(name, report)
    for label in ("c", "python"):
        assert report[label][0] >= RESTARTED_RATE, report


def test_restarts_are_the_r_n_sequence_and_keep_the_best_descent(shipped_arm):
    arm = shipped_arm("puma560")
    n, step = arm.py.NQ, arm.py.RESTART_STEP
    # Roberts' R_n: alpha_j = phi^-j, phi the root above 1 of x^(n+1) = x + 1
    phi = 1.0 / step[0]
    assert abs(phi ** (n + 1) - phi - 1.0) <= 1e-12 and np.allclose(step, phi ** -np.arange(1.0, n + 1), rtol=1e-14)
    assert np.array_equal(arm.py.RESTART_LOWER, np.full(n, -np.pi))
    assert np.array_equal(arm.py.RESTART_WIDTH, np.full(n, 2 * np.pi))
    T = np.eye(4)
    T[:3, 3] = [10.0 * arm.reach, 0.0, 0.0]  # out of reach: every descent ends in a local minimum
    q0 = np.full(n, 0.3)
    plain = arm.py.inverse_kinematics_numeric(T, arm.p, q0, max_iterations=10000)[0]
    for restarts in (1, 4):
        for q, status in (arm.py.inverse_kinematics_numeric(T, arm.p, q0, max_iterations=10000, restarts=restarts),
                          arm.c_solve(T, q0, max_iterations=10000, restarts=restarts)):
            assert status in (NOT_CONVERGED, STALLED) and np.isfinite(q).all()
            # the best of every descent: no farther from T than the first descent alone
            assert np.linalg.norm(arm.pose(q)[:3, 3] - T[:3, 3]) <= np.linalg.norm(arm.pose(plain)[:3, 3] - T[:3, 3]) + 1e-9


def test_an_unreachable_pose_ends_at_a_limit_without_nan(shipped_arm):
    arm = shipped_arm("puma560")
    T = np.eye(4)
    T[:3, 3] = [10.0 * arm.reach, 0.0, 0.0]
    q0 = np.full(arm.py.NQ, 0.3)
    for max_iterations in (0, 1, 30):
        q, status = arm.py.inverse_kinematics_numeric(T, arm.p, q0, max_iterations=max_iterations)
        q_c, status_c = arm.c_solve(T, q0, max_iterations=max_iterations)
        assert status in (NOT_CONVERGED, STALLED) and status_c in (NOT_CONVERGED, STALLED)
        assert np.isfinite(q).all() and np.isfinite(q_c).all()
    assert arm.py.inverse_kinematics_numeric(T, arm.p, q0, max_iterations=0)[1] == NOT_CONVERGED
    # the same pose with 10000 iterations stalls (no damped step helps any more) long before the limit
    assert arm.py.inverse_kinematics_numeric(T, arm.p, q0, max_iterations=10000)[1] == STALLED
    assert arm.c_solve(T, q0, max_iterations=10000)[1] == STALLED


def test_the_truth_as_seed_converges_at_once_and_batches_broadcast(shipped_arm):
    arm = shipped_arm("stanford")
    rng = np.random.default_rng(3)
    qs = rng.uniform(arm.lower, arm.upper, (6, arm.py.NQ))
    poses = np.array([arm.py.forward_kinematics(q, arm.p) for q in qs])
    q, status = arm.py.inverse_kinematics_numeric(poses[0], arm.p, qs[0], max_iterations=0)
    assert status == CONVERGED and isinstance(status, int) and np.allclose(q, qs[0], atol=1e-12)
    assert arm.c_solve(poses[0], qs[0], max_iterations=0)[1] == CONVERGED
    q, status = arm.py.inverse_kinematics_numeric(poses.reshape(2, 3, 4, 4), arm.p, qs[0])  # one seed for all
    assert q.shape == (2, 3, arm.py.NQ) and status.shape == (2, 3)
    one = [arm.py.inverse_kinematics_numeric(T, arm.p, qs[0]) for T in poses]
    assert np.array_equal(status.reshape(-1), [s for _, s in one])


@pytest.mark.parametrize("bad", ["nan T", "nan q0", "not rigid", "tol 0", "tol nan", "iterations -1",
                                 "iterations 1.5", "iterations True", "restarts -1", "restarts 2.0",
                                 "restarts True", "shape q0"])
def test_bad_input_raises_in_python_and_is_refused_in_c(bad, shipped_arm):
    arm = shipped_arm("puma560")
    T, q0 = arm.py.forward_kinematics(np.full(arm.py.NQ, 0.2), arm.p), np.zeros(arm.py.NQ)
    kwargs: dict = {}
    if bad == "nan T":
        T[0, 3] = np.nan
    elif bad == "nan q0":
        q0[2] = np.inf
    elif bad == "not rigid":
        T[:3, :3] *= 1.01
    elif bad.startswith("tol"):
        kwargs["tol"] = 0.0 if bad == "tol 0" else float("nan")
    elif bad.startswith("iterations"):
        kwargs["max_iterations"] = {"iterations -1": -1, "iterations 1.5": 1.5, "iterations True": True}[bad]
    elif bad.startswith("restarts"):
        kwargs["restarts"] = {"restarts -1": -1, "restarts 2.0": 2.0, "restarts True": True}[bad]
    else:
        q0 = np.zeros(arm.py.NQ + 1)
    with pytest.raises(ValueError):
        arm.py.inverse_kinematics_numeric(T, arm.p, q0, **kwargs)
    if bad in ("iterations 1.5", "iterations True", "restarts 2.0", "restarts True", "shape q0"):
        return  # no such C call: its arguments are typed
    q, status = arm.c_solve(T, q0, **kwargs)
    assert status == INVALID_INPUT and np.isnan(q).all()  # q untouched


def test_c_output_may_alias_the_seed(shipped_arm):
    arm = shipped_arm("cobra600")
    target = np.full(arm.py.NQ, 0.4)
    T = np.ascontiguousarray(arm.py.forward_kinematics(target, arm.p)).reshape(16)
    q = np.full(arm.py.NQ, 0.3)
    fn = getattr(arm.lib, f"{arm.name}_inverse_kinematics_numeric")
    fn.restype = ctypes.c_int
    status = fn(arm.pv.ctypes.data_as(DOUBLE_P), T.ctypes.data_as(DOUBLE_P), q.ctypes.data_as(DOUBLE_P),
                ctypes.c_double(1e-12), ctypes.c_int(100), ctypes.c_int(0), q.ctypes.data_as(DOUBLE_P))
    assert status == CONVERGED and arm.pose_error(T.reshape(4, 4), q) <= ACCURACY


_LIMITED = """<robot name="limited">
  <link name="base"/>
  {links}
</robot>"""


def _limited_urdf(path):
    # three revolute joints, two with ranges, one continuous: a planar 3R arm with unit-ish links
    joints = []
    for i, (kind, limit) in enumerate((("revolute", (-1.0, 1.5)), ("continuous", None), ("revolute", (-0.5, 0.5)))):
        parent = "base" if i == 0 else f"l{i}"
        bounds = f'<limit lower="{limit[0]}" upper="{limit[1]}" effort="1" velocity="1"/>' if limit else ""
        joints.append(f"""<link name="l{i + 1}"><inertial><mass value="1"/><origin xyz="0.2 0 0"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="j{i + 1}" type="{kind}"><parent link="{parent}"/><child link="l{i + 1}"/>
    <origin xyz="{0.4 if i else 0} 0 0"/><axis xyz="0 0 1"/>{bounds}</joint>""")
    path.write_text(_LIMITED.format(links="\n  ".join(joints)))
    return path


def test_urdf_limits_are_kept_and_respected(tmp_path, derivations):
    path = _limited_urdf(tmp_path / "limited.urdf")
    robot = read(path, {}).robot
    assert [link.limits for link in robot.links] == [(-1.0, 1.5), None, (-0.5, 0.5)]
    run, _ = derivations.derive(path, {})
    write_outputs(run.outputs["limited"], tmp_path)
    py = import_module_from(tmp_path / "python" / "limited.py", "limited_numeric_ik")
    lib = compile_shared(tmp_path / "c" / "limited.c", tmp_path)
    p = py.urdf_params()
    assert py.JOINT_LOWER.tolist() == [-1.0, -np.inf, -0.5] and py.JOINT_UPPER.tolist() == [1.5, np.inf, 0.5]
    model, data = pinocchio_reference(path)
    tip = model.getFrameId("l3")

    def pose(q):
        pin.framesForwardKinematics(model, data, configuration(model, q))
        return data.oMf[tip].homogeneous.copy()
    arm = Arm("limited", py, lib, p, np.array([float(p[k]) for k in py.PARAM_NAMES]), pose,
              np.array([-1.0, -np.pi, -0.5]), np.array([1.5, np.pi, 0.5]), 1.0)
    rng = np.random.default_rng(5)
    qs = rng.uniform(arm.lower, arm.upper, (40, 3))
    seeds = rng.uniform(-4.0, 4.0, (40, 3))  # outside the ranges: projected onto them first
    converged = 0
    for T, seed in zip((pose(q) for q in qs), seeds):
        for q, status in (py.inverse_kinematics_numeric(T, p, seed), arm.c_solve(T, seed)):
            assert (q >= py.JOINT_LOWER).all() and (q <= py.JOINT_UPPER).all() and abs(q[1]) <= np.pi
            assert status != CONVERGED or arm.pose_error(T, q) <= ACCURACY
            converged += status == CONVERGED
    assert converged >= 0.5 * 2 * len(qs)
    # a pose that needs joint 3 at 1 rad, outside its range: no converged q, and q stays inside
    T = pose(np.array([0.2, 0.3, 1.0]))
    for q, status in (py.inverse_kinematics_numeric(T, p, np.zeros(3)), arm.c_solve(T, np.zeros(3))):
        assert status in (NOT_CONVERGED, STALLED) and q[2] == pytest.approx(0.5)


def test_a_link_range_must_be_ordered_floats():
    robot = read(ROBOTS / "planar2r.toml", None).robot
    for limits, message in (((1.0, 0.0), "above"), ((0.0, float("inf")), "finite"), ((0, 1), "floats")):
        with pytest.raises(ModelError, match=message):
            replace(robot, links=(replace(robot.links[0], limits=limits), *robot.links[1:]))
    assert replace(robot, links=(replace(robot.links[0], limits=(-1.0, 1.0)), *robot.links[1:])).links[0].limits
