"""Every closed-form inverse-kinematics solution of the arms in a family (derive.algorithms.ik:
spherical_wrist, three_parallel), generated in C and Python, against references that share none
of the derivation:

- Pinocchio's forward kinematics, built from the same description (the PUMA 560's DH table via
  tests/reference.py, the URDFs by Pinocchio's own parser), takes random q within the joint
  limits to a pose and checks every solution returned for it;
- EAIK (PyPI `eaik`, a test-only peer: IK-Geo's subproblems at run time) counts the real
  solutions of the same pose, on axes and offsets read off Pinocchio at q = 0 (its least-squares
  "solutions" and repeats are not counted); EAIK takes revolute joints only, so an arm with a
  prismatic joint (the Stanford arm) is counted by a dense numeric sweep instead: Gauss-Newton on
  Pinocchio's kinematics from many random seeds, the distinct converged configurations;
- the C and the Python give the same solutions.
"""
import ctypes
import subprocess
from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin
import pytest
import reference as ref
from derivations import write_outputs
from generated_code import DOUBLE_P, find_tool, import_module_from
from paths import GENERATED
from robot_models import LIMITS, PARAMETERS
from test_robots import compile_shared
from urdf_robots import URDFS, configuration, pinocchio_reference, screw_axes, urdf_path

from derive.__main__ import main, parser, urdf_options
from derive.algorithms.axes import classify
from derive.model import REVOLUTE, ModelError
from derive.readers import read
from derive.readers.toml import ROBOTS

INVALID_INPUT = 3
POSITION = 1e-10  # of the reach
ROTATION = 1e-10
SAME = 1e-6  # rad: solutions closer than this are one
FAST, SLOW = 60, 1000  # random configurations per robot in the fast and the slow tier
# robot -> family, as classification must find it; the URDFs are derived at test time
FAMILIES = {"puma560": "spherical_wrist", "ur5": "three_parallel", "ur10": "three_parallel", "kinova": "spherical_wrist",
            "stanford": "spherical_wrist", "stanford_r": "spherical_wrist", "panda_locked7": "spherical_wrist",
            "panda_free7": "spherical_wrist", "z1_free7": "three_parallel"}
FAST_ROBOTS = ("puma560", "ur5")
# Descriptions edited from a shipped one (name -> (source, text replaced, by)): the Stanford arm
# with a revolute joint 3 whose axis misses the shoulder point, the family's other position part
EDITED = {"stanford_r": ("stanford", 'joint = "P"\ntheta = "-pi/2"\nd = "q"\na = 0.0203',
                         'joint = "R"\ntheta = "q"\nd = 0.2\na = 0.3')}
# URDF arms: tests/urdf_robots.py's, and the Panda with joint 7 held at 0 (a spherical shoulder,
# axes 1, 2, 3, with axes 5, 6 meeting: the family's chain reversed)
PANDA_FINGERS = ["panda_finger_joint1", "panda_finger_joint2"]  # as tests/urdf_robots.py locks them
# and the 7-joint Panda with joint 7 free (its value the caller's `free`: the rest as panda_locked7)
ARMS = {**URDFS, "panda_locked7": (URDFS["panda"][0], {"lock": [*PANDA_FINGERS, "panda_joint7"]}),
        "panda_free7": (URDFS["panda"][0], {"lock": PANDA_FINGERS, "free": "panda_joint7"}),
        "z1_free7": (URDFS["z1"][0], {"free": "7"})}  # the Unitree Z1 by number: joint 7 is its gripper
WRIST_MIDDLE = {"panda_locked7": 1, "panda_free7": 1}  # the wrist's middle joint (0-based), where not joint 5
SLIDE = 0.5  # m: the range of random slides of a prismatic joint (the descriptions give no limits)
SWEEP_SEEDS, SWEPT_POSES = 400, 3  # the numeric sweep's seeds per pose, and the poses it counts per check


@dataclass
class Arm:
    """A robot in a family: its generated Python and C, Pinocchio's model and tip frame, the
    parameter vector, the joint limits, the EAIK peer and the reach (the length scale of errors)."""

    name: str
    py: Any
    lib: Any
    model: Any
    data: Any
    tip: int
    p: dict
    pv: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    peer: Any
    tip0: np.ndarray
    reach: float
    revolute: np.ndarray
    free: int | None = None  # the free joint (0-based), whose value the solver takes
    axes: tuple = ()  # EAIK's (H, P), for a peer with the free joint fixed pose by pose

    def pose(self, q) -> np.ndarray:
        """Pinocchio's tip pose at q."""
        pin.framesForwardKinematics(self.model, self.data, configuration(self.model, q))
        return self.data.oMf[self.tip].homogeneous.copy()

    def c_solve(self, T, q_out=None, free=0.0):
        """(count, q (IK_SOLUTIONS, NQ), ok) of the C inverse_kinematics_all."""
        n, k = self.py.NQ, self.py.IK_SOLUTIONS
        q = np.full(k * n, np.nan) if q_out is None else q_out
        ok = (ctypes.c_int * k)(*([-1] * k))
        t = np.ascontiguousarray(T, float).reshape(16) if q_out is None else q_out
        fn = getattr(self.lib, f"{self.name}_inverse_kinematics_all")
        fn.restype = ctypes.c_int
        count = fn(self.pv.ctypes.data_as(DOUBLE_P), t.ctypes.data_as(DOUBLE_P), ctypes.c_double(free),
                   q.ctypes.data_as(DOUBLE_P), ok)
        return count, q.reshape(k, n), np.array(ok[:], dtype=bool)

    def eaik_count(self, T, free=None) -> int:
        """The number of distinct exact solutions EAIK finds for the pose T (the free joint at `free`)."""
        from eaik.IK_HP import HPRobot

        target = T.copy()
        target[:3, :3] = T[:3, :3] @ self.tip0[:3, :3].T  # EAIK's tip has the base's orientation at q = 0
        peer = self.peer if self.free is None else HPRobot(*self.axes, fixed_axes=[(self.free, float(free))])
        found = peer.IK(target)
        exact = [np.asarray(q) for q, ls in zip(found.Q, found.is_LS) if not ls]
        distinct: list = []
        for q in exact:
            if all(_joint_distance(q, other) > SAME for other in distinct):
                distinct.append(q)
        return len(distinct)

    def swept_count(self, T, seed: int = 0) -> int:
        """The number of distinct configurations that Gauss-Newton on Pinocchio's kinematics reaches
        T from SWEEP_SEEDS random seeds (revolute joints in [-pi, pi], slides within 4 reaches)."""
        rng = np.random.default_rng(seed)
        span = np.where(self.revolute, np.pi, 4 * self.reach)
        target = pin.SE3(T[:3, :3], T[:3, 3])
        distinct: list = []
        for q in rng.uniform(-span, span, (SWEEP_SEEDS, self.py.NQ)):
            q = self._newton(q, target)
            if q is not None and all(_joint_distance(q, other, self.revolute) > SAME for other in distinct):
                distinct.append(q)
        return len(distinct)

    def _newton(self, q, target):
        # Gauss-Newton in the tip frame; None where it does not converge to 1e-12
        for _ in range(60):
            x = configuration(self.model, q)
            pin.framesForwardKinematics(self.model, self.data, x)
            error = pin.log6(self.data.oMf[self.tip].actInv(target)).vector
            if np.abs(error).max() < 1e-12:
                return np.where(self.revolute, np.remainder(q + np.pi, 2 * np.pi) - np.pi, q)
            jacobian = pin.computeFrameJacobian(self.model, self.data, x, self.tip, pin.LOCAL)
            q = q + np.linalg.lstsq(jacobian, error, rcond=1e-10)[0]
        return None

    def peer_count(self, T, free=None) -> int:
        """EAIK's count where it takes the arm (revolute joints only), else the numeric sweep's."""
        return self.eaik_count(T, free) if self.peer is not None else self.swept_count(T)


def _joint_distance(a, b, revolute=True) -> float:
    d = np.asarray(a) - b
    return float(np.abs(np.where(revolute, np.remainder(d + np.pi, 2 * np.pi) - np.pi, d)).max())


def _eaik_peer(model, data, tip):
    """EAIK's robot from Pinocchio's axes (world Jacobian at q = 0) and joint origins there (None
    for an arm with a prismatic joint, which EAIK does not take), the tip's pose at q = 0, the
    reach (the sum of the offsets) and which joints are revolute."""
    from eaik.IK_HP import HPRobot

    h, offsets, tip0 = screw_axes(model, data, tip)
    revolute = np.linalg.norm(h, axis=1) > 0.5  # a prismatic joint turns nothing
    peer = HPRobot(h, offsets) if revolute.all() and len(h) == 6 else None
    if revolute.all() and len(h) == 7:  # a free joint: EAIK's robot is made pose by pose (Arm.eaik_count)
        peer = HPRobot(h, offsets, fixed_axes=[(6, 0.0)])
    return peer, tip0, float(np.linalg.norm(offsets, axis=1).sum()), revolute, (h, offsets)


def _limits(model, n):
    low, high = model.lowerPositionLimit, model.upperPositionLimit
    if model.nq != n:  # continuous joints: a full turn
        return np.full(n, -np.pi), np.full(n, np.pi)
    return np.maximum(low, -np.pi), np.minimum(high, np.pi)


def _shipped(name, tmp_path, path=None, generated=GENERATED):
    robot = read(path or ROBOTS / f"{name}.toml", None).robot
    p = PARAMETERS[name]() if name in PARAMETERS else ref.random_chain_parameters(np.random.default_rng(0), robot)
    model, data = ref.pinocchio_model(robot, p)
    tip = model.getFrameId("tool")
    py = import_module_from(generated / "python" / f"{name}.py", f"{name}_ik")
    lib = compile_shared(generated / "c" / f"{name}.c", tmp_path)
    if name in LIMITS:
        return py, lib, model, data, tip, p, LIMITS[name].lower, LIMITS[name].upper
    span = np.array([np.pi if link.joint == REVOLUTE else SLIDE for link in robot.links])
    return py, lib, model, data, tip, p, -span, span


def _edited(name, tmp_path, derivations):
    """An EDITED description written and derived into tmp_path, then loaded as a shipped one."""
    source, old, new = EDITED[name]
    text = (ROBOTS / f"{source}.toml").read_text()
    assert text.count(old) == 1
    path = tmp_path / f"{name}.toml"
    path.write_text(text.replace(old, new).replace(f'name = "{source}"', f'name = "{name}"'))
    run, _ = derivations.derive(path)
    write_outputs(run.outputs[name], tmp_path)
    return _shipped(name, tmp_path, path, tmp_path)


def _urdf(name, tmp_path, derivations):
    # derived once per run with the URDF tests' options (tests/derivations.py)
    relative, options = ARMS[name]
    path = urdf_path(relative)
    run, _ = derivations.derive(path, {**options, "name": name})
    write_outputs(run.outputs[name], tmp_path)
    model, data = pinocchio_reference(path, options.get("lock", ()))
    py = import_module_from(tmp_path / "python" / f"{name}.py", f"{name}_ik")
    doc = " ".join((tmp_path / "python" / f"{name}.py").read_text().split())  # the docstring wraps anywhere
    tip_name = options.get("tip") or doc.split("Kinematics: frame ", 1)[1].split(" in frame ", 1)[0].split()[0]
    lib = compile_shared(tmp_path / "c" / f"{name}.c", tmp_path)
    p = py.urdf_params()
    return (py, lib, model, data, model.getFrameId(tip_name), p, *_limits(model, py.NQ))


@pytest.fixture(scope="module")
def arms(tmp_path_factory, derivations):
    """name -> Arm, each robot derived (URDFs, edited descriptions: once per run) or loaded (shipped)."""
    cache: dict = {}

    def get(name):
        if name not in cache:
            pytest.importorskip("eaik")
            folder = tmp_path_factory.mktemp(name)
            if name in ARMS or name in EDITED:
                built = (_urdf if name in ARMS else _edited)(name, folder, derivations)
            else:
                built = _shipped(name, folder)
            py, lib, model, data, tip, p, lower, upper = built
            peer, tip0, reach, revolute, axes = _eaik_peer(model, data, tip)
            pv = np.array([float(p[k]) for k in py.PARAM_NAMES])
            free = ARMS.get(name, ("", {}))[1].get("free")
            if free is not None:  # a number from 1, or a joint's name (Pinocchio's joint 0 is the universe)
                free = int(free) - 1 if free.isdigit() else list(model.names).index(free) - 1
            cache[name] = Arm(name, py, lib, model, data, tip, p, pv, lower, upper, peer, tip0, reach, revolute, free,
                              axes)
        return cache[name]
    return get


def _check(arm: Arm, samples: int, seed: int = 0) -> dict:
    """Random q within the limits -> Pinocchio's pose -> every solution; the worst errors and the counts."""
    rng = np.random.default_rng(seed)
    qs = rng.uniform(arm.lower, arm.upper, (samples, arm.py.NQ))
    poses = np.array([arm.pose(q) for q in qs])
    frees = qs[:, arm.free] if arm.free is not None else np.zeros(samples)
    q_all, ok = arm.py.inverse_kinematics_all(poses, arm.p, **({"free": frees} if arm.free is not None else {}))
    assert q_all.shape == (samples, arm.py.IK_SOLUTIONS, arm.py.NQ) and ok.shape == (samples, arm.py.IK_SOLUTIONS)
    worst = {"position": 0.0, "rotation": 0.0, "original": 0.0, "closest pair": np.inf, "c vs python": 0.0}
    counts: dict = {}
    for index, (q, T, sols, good, free) in enumerate(zip(qs, poses, q_all, ok, frees)):
        found = sols[good]
        assert np.isfinite(sols).all()
        for s in found:
            got = arm.pose(s)
            worst["position"] = max(worst["position"], np.abs(got[:3, 3] - T[:3, 3]).max() / arm.reach)
            worst["rotation"] = max(worst["rotation"], np.abs(got[:3, :3] - T[:3, :3]).max())
        # the configuration the pose came from is among the solutions, to 1e-8 rad, and to
        # 1e-11 / |sin q5| (q2 for a spherical shoulder) next to the wrist singularity (where only q4 + q6, or q6 +- q2 + q3 + q4,
        # is well conditioned)
        allowed = 1e-8 + 1e-11 / max(abs(np.sin(q[WRIST_MIDDLE.get(arm.name, 4)])), 1e-300)
        worst["original"] = max(worst["original"], min(_joint_distance(s, q, arm.revolute) for s in found) / allowed)
        for i in range(len(found)):
            for j in range(i):
                worst["closest pair"] = min(worst["closest pair"], _joint_distance(found[i], found[j], arm.revolute))
        n, c_q, c_ok = arm.c_solve(T, free=free)
        assert n == good.sum() and (c_ok == good).all()
        worst["c vs python"] = max(worst["c vs python"], np.abs(c_q - sols).max())
        if arm.peer is not None or index < SWEPT_POSES:  # the sweep is slow: a few poses
            key = (int(good.sum()), arm.peer_count(T, free))
            counts[key] = counts.get(key, 0) + 1
    return {"worst": worst, "counts": counts}


def _assert_good(arm: Arm, result: dict):
    worst, counts = result["worst"], result["counts"]
    assert worst["position"] <= POSITION and worst["rotation"] <= ROTATION, worst
    assert worst["original"] <= 1.0, worst  # in units of the allowed distance
    assert worst["closest pair"] > SAME, worst  # no solution twice
    # the same formulas in two libms (C's, numpy's): rounding, amplified near a singular set (a
    # wrist almost stretched splits theta4, theta6 by 1/sin(theta5))
    assert worst["c vs python"] <= 1e-9, worst
    assert all(ours == peer for ours, peer in counts), counts  # as many as EAIK finds, pose by pose


def test_the_families_are_recognised():
    """Classification from the descriptions: the PUMA and the Stanford arm have a spherical wrist, the
    Panda with joint 7 held a spherical shoulder (its reversed chain a spherical wrist), the UR arms
    three parallel axes; the others say why they are in no family."""
    for name, family in FAMILIES.items():
        if name in EDITED:  # its description names the family: deriving it checks that
            continue
        path = ROBOTS / f"{name}.toml" if name not in ARMS else urdf_path(ARMS[name][0])
        description = read(path, ARMS[name][1] if name in ARMS else None)
        assert classify(description.robot, description.free_joint).family == family, name
    panda = classify(read(urdf_path(ARMS["panda_locked7"][0]), ARMS["panda_locked7"][1]).robot)
    assert "axes 1, 2, 3 meet" in panda.summary() and "reversed chain" in panda.summary()
    stanford = classify(read(ROBOTS / "stanford.toml", None).robot)
    assert "axes 1, 2 meet, joint 3 prismatic" in stanford.facts and "4, 5, 6 meet" in stanford.summary()
    so100 = classify(read(urdf_path(URDFS["so100"][0]), {}).robot)
    assert so100.family is None and "axes 5, 6 are 0.0202 apart" in so100.summary()


# A 7-joint description (the Stanford arm with a last revolute joint), to read a free joint from
SEVENTH = '\n[[links]]\njoint = "R"\ntheta = "q"\nd = 0.1\na = 0\nalpha = 0\nm = 0.1\ncom = [0, 0, 0]\n' \
          'inertia = [0.001, 0, 0, 0.001, 0, 0.001]\n'


@pytest.mark.parametrize("table, message", [
    ("free = 7", None), ('free = "q1"', None),
    ("free = 8", r"inverse_kinematics\.free: joint 8 is not one of 1 to 7"),
    ('free = "elbow"', r"inverse_kinematics\.free: unknown joint 'elbow' \(known: q1, "),
    ("free = true", r"inverse_kinematics\.free: must be a joint's name or its number \(1 to 7\), got bool"),
    ("free = 2.0", r"inverse_kinematics\.free: must be a joint's name or its number"),
    ("joint = 7", r"inverse_kinematics: unknown field\(s\) joint \(known: free\)"),
    ("", r"inverse_kinematics: the table needs `free`"),
])
def test_the_free_joint_table_is_validated(table, message, tmp_path):
    """[inverse_kinematics] free = name or number: read into Description.free_joint, or refused
    with the file's name and the field."""
    text = (ROBOTS / "stanford.toml").read_text().replace('inverse_kinematics = "spherical_wrist"\n', "")
    head, links = text.split("[[links]]", 1)
    path = tmp_path / "seven.toml"
    path.write_text(f"{head}[inverse_kinematics]\n{table}\n\n[[links]]{links}{SEVENTH}")
    if message is None:
        assert read(path, None).free_joint == (7 if "7" in table else 1)
        return
    with pytest.raises(ModelError, match=message) as err:
        read(path, None)
    assert str(path) in str(err.value)


def test_a_free_joint_needs_seven_joints_and_the_urdf_option(tmp_path):
    """On a 6-joint arm a free joint is refused; --free reaches the URDF reader, which checks the name."""
    text = (ROBOTS / "stanford.toml").read_text().replace('inverse_kinematics = "spherical_wrist"', "")
    head, links = text.split("[[links]]", 1)
    path = tmp_path / "six.toml"
    path.write_text(f"{head}[inverse_kinematics]\nfree = 6\n\n[[links]]{links}")
    with pytest.raises(ModelError, match=r"six\.toml: inverse_kinematics\.free: a free joint is for 7-joint arms"):
        read(path, None)
    assert urdf_options(parser().parse_args(["x.urdf", "--free", "panda_joint7"]))["free"] == "panda_joint7"
    relative, options = ARMS["panda_free7"]
    assert read(urdf_path(relative), options).free_joint == 7
    with pytest.raises(ModelError, match=r"--free: unknown joint 'panda_joint9' \(known: panda_joint1, "):
        read(urdf_path(relative), {**options, "free": "panda_joint9"})
    assert main([str(urdf_path(relative)), "--free", "8", "--check", "--out", str(tmp_path)]) != 0


@pytest.mark.slow
def test_the_free_joint_is_required_and_kept(arms):
    """The Panda's free joint: its value is the solutions' joint 7; None or NaN is refused."""
    arm = arms("panda_free7")
    q = np.array([0.3, -0.7, 0.9, -1.4, 0.5, 1.2, -0.8])
    T = arm.pose(q)
    sols, ok = arm.py.inverse_kinematics_all(T, arm.p, free=q[6])
    assert ok.any() and (sols[ok][:, 6] == q[6]).all()
    for bad in (None, np.nan):
        with pytest.raises(ValueError, match="free"):
            arm.py.inverse_kinematics_all(T, arm.p, free=bad)
    assert arm.c_solve(T, free=np.nan)[0] == -INVALID_INPUT and arm.c_solve(T, free=q[6])[0] == ok.sum()


@pytest.mark.parametrize("name", (*FAST_ROBOTS, "stanford"))
def test_every_solution_reproduces_the_pose(name, arms):
    arm = arms(name)
    _assert_good(arm, _check(arm, FAST))


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(FAMILIES))
def test_every_solution_reproduces_the_pose_many_samples(name, arms):
    arm = arms(name)
    _assert_good(arm, _check(arm, SLOW, seed=1))


@pytest.mark.parametrize("name", FAST_ROBOTS)
def test_unreachable_singular_and_bad_poses(name, arms):
    arm = arms(name)
    py, k = arm.py, arm.py.IK_SOLUTIONS
    far = arm.pose(np.zeros(py.NQ))
    far[:3, 3] += 10 * arm.reach
    q, ok = py.inverse_kinematics_all(far, arm.p)
    assert not ok.any() and (q == 0).all() and arm.c_solve(far)[0] == 0
    # the wrist singularity (q5 = 0) and next to it: representatives, each reproducing the pose,
    # never NaN (the radicand of theta5 is |u x v|^2, which keeps theta5 to rounding near 0)
    for q5 in (0.0, 1e-9, -3e-7):
        T = arm.pose(np.array([0.3, -0.7, 0.9, 0.4, q5, -0.2]))
        q, ok = py.inverse_kinematics_all(T, arm.p)
        assert np.isfinite(q).all() and 0 < ok.sum() <= k
        for s in q[ok]:
            assert np.abs(arm.pose(s) - T).max() <= 1e-12 * max(1.0, arm.reach)
    # batches broadcast, one pose's answer as alone
    batch = np.stack([T, far, arm.pose(np.full(py.NQ, 0.5))]).reshape(3, 1, 4, 4)
    qb, okb = py.inverse_kinematics_all(batch, arm.p)
    assert qb.shape == (3, 1, k, py.NQ) and (okb[0, 0] == ok).all() and not okb[1].any()
    # bad input
    for bad in (np.full((4, 4), np.nan), 1.01 * T, np.eye(3), np.diag([1.0, 1.0, -1.0, 1.0])):
        with pytest.raises(ValueError):
            py.inverse_kinematics_all(bad, arm.p)
        if bad.shape == (4, 4):
            assert arm.c_solve(bad)[0] == -INVALID_INPUT


@pytest.mark.parametrize("name", FAST_ROBOTS)
def test_the_c_is_alias_safe(name, arms):
    """q may be the same array as T (its first 16 entries)."""
    arm = arms(name)
    T = arm.pose(np.array([0.1, -0.4, 0.8, 1.2, -0.6, 2.0]))
    count, want, ok = arm.c_solve(T)
    shared = np.zeros(arm.py.IK_SOLUTIONS * arm.py.NQ)
    shared[:16] = T.reshape(16)
    got = arm.c_solve(T, q_out=shared)
    assert got[0] == count and (got[2] == ok).all() and np.array_equal(got[1], want)


SANITIZED_DRIVER = r"""#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "puma560.h"
/* every argument in a heap block of exactly its size: valid, singular, unreachable, NaN, non-rigid and aliased */
int main(void) {
    double *p = calloc(PUMA560_NP, sizeof *p), *T = malloc(16 * sizeof *T);
    double *q = malloc(PUMA560_IK_SOLUTIONS * PUMA560_NQ * sizeof *q), *joints = malloc(PUMA560_NQ * sizeof *joints);
    int *ok = malloc(PUMA560_IK_SOLUTIONS * sizeof *ok), k, bad = 0;
    const double cases[3][6] = {{0.3, -0.7, 0.9, 0.4, 0.5, -0.2}, {0.3, -0.7, 0.9, 0.4, 0.0, -0.2},
                                {0.0, 0.0, 0.0, 0.0, 0.0, 0.0}};
    p[PUMA560_P_G] = 9.81;
    for (k = 0; k < 3; ++k) {
        memcpy(joints, cases[k], PUMA560_NQ * sizeof *joints);
        puma560_forward_kinematics(p, joints, T);
        bad |= puma560_inverse_kinematics_all(p, T, 0.0, q, ok) < 1;
        memcpy(q, T, 16 * sizeof *T);
        bad |= puma560_inverse_kinematics_all(p, q, 0.0, q, ok) < 1; /* q aliases T */
    }
    T[3] += 100.0;
    bad |= puma560_inverse_kinematics_all(p, T, 0.0, q, ok) != 0;
    T[0] = NAN;
    bad |= puma560_inverse_kinematics_all(p, T, 0.0, q, ok) != -PUMA560_INVALID_INPUT;
    T[0] = 2.0;
    bad |= puma560_inverse_kinematics_all(p, T, 0.0, q, ok) != -PUMA560_INVALID_INPUT;
    free(p); free(T); free(q); free(joints); free(ok);
    return bad;
}
"""


@pytest.mark.slow
def test_the_c_is_clean_under_the_sanitizers(tmp_path):
    """The PUMA's inverse_kinematics_all under AddressSanitizer and UndefinedBehaviorSanitizer (gcc)."""
    driver = tmp_path / "driver.c"
    driver.write_text(SANITIZED_DRIVER)
    exe = tmp_path / "driver"
    subprocess.run([find_tool("gcc"), "-std=c99", "-O1", "-Wall", "-Wextra", "-pedantic", "-Werror",
                    "-fsanitize=address,undefined", "-fno-sanitize-recover=all", "-g", f"-I{GENERATED / 'c'}",
                    str(driver), str(GENERATED / "c" / "puma560.c"), "-lm", "-o", str(exe)], check=True)
    run = subprocess.run([str(exe)], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
