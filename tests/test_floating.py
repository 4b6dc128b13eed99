"""The generated code of a floating-base tree (`--floating`, Pinocchio's free-flyer) against Pinocchio
built from the same URDF with `pin.JointModelFreeFlyer()`: q = [x, y, z, qx, qy, qz, qw, joints] of NQ
= 7 + n entries, v and a of NV = 6 + n. The generated C (compiled with -Werror) and Python at random
states with random unit quaternions, to 1e-9 relative: rnea, crba (upper triangle mirrored),
nonLinearEffects, computeGeneralizedGravity, the templates' forward dynamics and M^-1 against aba
and computeMinverse, the feet's poses and Jacobians (oMf, getFrameJacobian LOCAL and
LOCAL_WORLD_ALIGNED), the centre of mass with its Jacobian and the centroidal momentum matrix
(computeCentroidalMap), the inverse and forward dynamics derivatives (computeRNEADerivatives and
computeABADerivatives, on the configuration's tangent space; for the double pendulum also against
central differences of the generated inverse dynamics along q + delta, integrated by hand), the
base regressor (regressor @ base_parameters = inverse_dynamics, its columns spanning
computeJointTorqueRegressor's space of rank NB; test_trees' check_regressor). The
double pendulum (as a floating tree) in the fast tier, Solo12, ANYmal C, Go1, HyQ and TALOS in the slow
one (HyQ's dummy base link clamped by the reader, and so in Pinocchio's model too); each robot is
derived once per run (tests/derivations.py)."""
import ctypes
import subprocess
from xml.etree import ElementTree

import numpy as np
import pinocchio as pin
import pytest
from generated_code import DOUBLE_P, find_tool, import_module_from, optimization
from test_derivatives import c_outputs
from test_trees import check_regressor, derivative_references, frame_references
from urdf_robots import urdf_path

import derive.__main__ as cli
from derive.model import nearest_physical_inertia
from derive.model.inertia import tensor

DOUBLE_PENDULUM = "double_pendulum_description/urdf/double_pendulum.urdf"  # the fast tier's: derived in seconds
SOLO12 = "solo_description/robots/solo12.urdf"
ANYMAL_C = "anymal_c_simple_description/urdf/anymal.urdf"
GO1 = "go1_description/urdf/go1.urdf"
HYQ = "hyq_description/robots/hyq_no_sensors.urdf"
TALOS = "talos_data/robots/talos_reduced.urdf"  # 32 joints (the grippers' mimic joints are fixed in it)
ROBOTS = {"double_pendulum": DOUBLE_PENDULUM, "solo12": SOLO12, "anymal_c": ANYMAL_C, "go1": GO1, "hyq": HYQ,
          "talos": TALOS}
# the default frames, every leaf link a moving joint carries: the feet (and Go1's rotors)
FRAMES = {"double_pendulum": ("link2",), **{name: tuple(f"{leg}_FOOT" for leg in legs) for name, legs in (
    ("solo12", ("FL", "FR", "HL", "HR")), ("anymal_c", ("LF", "LH", "RF", "RH")))},
    "go1": tuple(f"{leg}_{link}" for leg in ("FL", "FR", "RL", "RR") for link in ("foot", "calf_rotor", "thigh_rotor")),
    "hyq": ("lf_foot", "lh_foot", "rf_foot", "rh_foot"),
    # the URDF's 16 leaf links below a moving joint, in the joints' depth-first order: soles, grippers, head, imu
    "talos": ("left_sole_link", "right_sole_link",
              *(f"gripper_{side}_{link}_link" for side in ("left", "right") for link in (
                  "fingertip_1", "fingertip_2", "fingertip_3", "motor_double", "motor_single")),
              "rgbd_depth_optical_frame", "rgbd_optical_frame", "rgbd_rgb_optical_frame", "imu_link")}
# the root link whose placeholder inertia the reader clamps (derive.readers.urdf's CLAMP_RTOL: HyQ's,
# by 1.9e-7 of the trunk's largest moment), which Pinocchio's model is given too
CLAMPED = {"hyq": "base_link"}
RTOL = 1e-9
SAMPLES = 4


class Floating:
    """One robot's generated code on a floating base: the Python module, the C library, and
    Pinocchio's free-flyer model of the same file."""

    def __init__(self, name, relative, derivations, folder):
        prefix = f"{name}_floating"
        files = derivations.files(urdf_path(relative), {"floating": True, "name": prefix})
        for rel in (f"c/{prefix}.c", f"c/{prefix}.h", f"python/{prefix}.py"):
            (folder / rel.split("/")[-1]).write_text(files[rel])
        self.prefix, self.header = prefix, files[f"c/{prefix}.h"]
        self.py = import_module_from(folder / f"{prefix}.py", prefix)
        library = folder / f"lib{prefix}.so"
        source = folder / f"{prefix}.c"
        subprocess.run([find_tool("cc"), "-std=c99", optimization(source, "-O1"), "-Wall", "-Wextra", "-Werror", "-shared",
                        "-fPIC", "-o", str(library), str(source), "-lm"], check=True)
        self.lib = ctypes.CDLL(str(library))
        self.model = pin.buildModelFromUrdf(str(urdf_path(relative)), pin.JointModelFreeFlyer())
        if name in CLAMPED:
            clamp_root_inertia(self.model, urdf_path(relative), CLAMPED[name])
        self.p = {name: 0.0 for name in self.py.PARAM_NAMES}  # no friction or armature: Pinocchio has neither
        self.p["g"] = 9.81
        self.frames = FRAMES[name]

    def c(self, name, *inputs, size):
        """prefix_name(p, *inputs, out) of the C, its output (NaN where it wrote nothing) and return value."""
        fn = getattr(self.lib, f"{self.prefix}_{name}")
        p = np.array([self.p[n] for n in self.py.PARAM_NAMES])
        arrays = [np.ascontiguousarray(x, float) for x in (p, *inputs)] + [np.full(size, np.nan)]
        status = fn(*(a.ctypes.data_as(DOUBLE_P) for a in arrays))
        return arrays[-1], status


def clamp_root_inertia(model, path, link) -> None:
    """Give Pinocchio's free-flyer body the reader's clamp of the root `link`'s inertia (written at
    the link's origin, unrotated): the nearest physical tensor in place of the file's."""
    root = ElementTree.parse(path).getroot()
    assert root.find(f"link[@name='{link}']/inertial/origin") is None  # in the base frame, about its origin
    inertia = root.find(f"link[@name='{link}']/inertial/inertia")
    assert inertia is not None
    written = [float(inertia.attrib[k]) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")]
    nearest, _ = nearest_physical_inertia(written)
    change = np.array(tensor(nearest), dtype=float) - np.array(tensor(written), dtype=float)
    model.inertias[1] = model.inertias[1] + pin.Inertia(0.0, np.zeros(3), change)


@pytest.fixture(scope="module", params=["double_pendulum", *(pytest.param(name, marks=pytest.mark.slow)
                                                             for name in ("solo12", "anymal_c", "go1", "hyq", "talos"))])
def robot(request, derivations, tmp_path_factory):
    name = request.param
    return Floating(name, ROBOTS[name], derivations, tmp_path_factory.mktemp(name))


def states(model, rng, samples=SAMPLES):
    """Random (q, v, a) of the free-flyer model: a random unit quaternion, joints within [-pi, pi]."""
    out = []
    for _ in range(samples):
        quaternion = rng.normal(size=4)
        quaternion /= np.linalg.norm(quaternion)
        q = np.concatenate([rng.normal(size=3), quaternion, rng.uniform(-np.pi, np.pi, model.nq - 7)])
        out.append((q, rng.normal(size=model.nv), rng.normal(size=model.nv)))
    return out


def references(model, q, v, a) -> dict:
    """Pinocchio's results at one state; M's lower triangle mirrored from crba's upper one."""
    data = model.createData()
    mass = mirrored(pin.crba(model, data, q))
    tau = pin.rnea(model, data, q, v, a).copy()
    return {"inverse_dynamics": tau, "mass_matrix": mass,
            "nonlinear_effects": pin.nonLinearEffects(model, data, q, v).copy(),
            "gravity": pin.computeGeneralizedGravity(model, data, q).copy(),
            "forward_dynamics": pin.aba(model, data, q, v, tau).copy(),  # a again, by the articulated bodies
            "mass_matrix_inverse": mirrored(pin.computeMinverse(model, data, q))}


def mirrored(upper):
    """A symmetric matrix from its upper triangle (as Pinocchio's crba and computeMinverse fill it)."""
    return np.triu(upper) + np.triu(upper, 1).T


def floating_frame_references(model, q, names) -> dict:
    """test_trees' frame references (oMf, LOCAL and LOCAL_WORLD_ALIGNED Jacobians, CoM and its
    Jacobian) and, on a floating base, Pinocchio's computeCentroidalMap."""
    return {**frame_references(model, q, names),
            "centroidal_map": pin.computeCentroidalMap(model, model.createData(), q).copy()}


def assert_close(got: dict, ref: dict) -> None:
    for name, value in got.items():
        scale = max(1.0, float(np.max(np.abs(ref[name]))))
        np.testing.assert_allclose(np.asarray(value, dtype=float), ref[name], rtol=0, atol=RTOL * scale, err_msg=name)


def python_results(py, p, q, v, a, tau) -> dict:
    return {"inverse_dynamics": py.inverse_dynamics(q, v, a, p), "mass_matrix": py.mass_matrix(q, p),
            "nonlinear_effects": py.nonlinear_effects(q, v, p), "gravity": py.gravity(q, p),
            "forward_dynamics": py.forward_dynamics(q, v, tau, p), "mass_matrix_inverse": py.mass_matrix_inverse(q, p)}


def test_sizes_are_the_free_flyers(robot):
    n = robot.model.nq - 7
    assert (robot.py.NQ, robot.py.NV) == (robot.model.nq, robot.model.nv) == (7 + n, 6 + n)
    macro = robot.prefix.upper()
    assert f"#define {macro}_NQ {7 + n}\n" in robot.header and f"#define {macro}_NV {6 + n} " in robot.header
    assert f"const double q[{macro}_NQ], const double qd[{macro}_NV], const double qdd[{macro}_NV], " \
           f"double tau[{macro}_NV]" in robot.header
    assert "(qx, qy, qz, qw)" in robot.py.__doc__ and "must be unit" in robot.py.__doc__


def test_generated_python_matches_pinocchios_free_flyer(robot):
    for q, v, a in states(robot.model, np.random.default_rng(27)):
        ref = references(robot.model, q, v, a)
        assert_close(python_results(robot.py, robot.p, q, v, a, ref["inverse_dynamics"]), ref)


def test_generated_frames_center_of_mass_and_centroidal_map_match_pinocchios(robot):
    # the feet by default: every leaf link a moving joint carries
    assert robot.py.FRAME_NAMES == robot.frames
    nf, nv = robot.py.NF, robot.model.nv
    for name in ("frame_placements", "frame_jacobians"):
        getattr(robot.lib, f"{robot.prefix}_{name}").restype = None
    for q, _, _ in states(robot.model, np.random.default_rng(11)):
        ref = floating_frame_references(robot.model, q, robot.py.FRAME_NAMES)
        local, world = robot.py.frame_jacobians(q, robot.p)
        assert_close({"frame_placements": robot.py.frame_placements(q, robot.p), "J_local": local, "J_world": world,
                      "center_of_mass": robot.py.center_of_mass(q, robot.p),
                      "center_of_mass_jacobian": robot.py.center_of_mass_jacobian(q, robot.p),
                      "centroidal_map": robot.py.centroidal_map(q, robot.p)}, ref)
        fn = getattr(robot.lib, f"{robot.prefix}_frame_jacobians")
        p = np.array([robot.p[n] for n in robot.py.PARAM_NAMES])
        local, world = np.full((nf, 6, nv), np.nan), np.full((nf, 6, nv), np.nan)
        fn(*(np.ascontiguousarray(x).ctypes.data_as(DOUBLE_P) for x in (p, q, local, world)))
        for name in ("center_of_mass", "center_of_mass_jacobian", "centroidal_map"):
            getattr(robot.lib, f"{robot.prefix}_{name}").restype = None
        assert_close({"frame_placements": robot.c("frame_placements", q, size=nf * 16)[0].reshape(nf, 4, 4),
                      "J_local": local, "J_world": world, "center_of_mass": robot.c("center_of_mass", q, size=3)[0],
                      "center_of_mass_jacobian": robot.c("center_of_mass_jacobian", q, size=3 * nv)[0].reshape(3, nv),
                      "centroidal_map": robot.c("centroidal_map", q, size=6 * nv)[0].reshape(6, nv)}, ref)


def test_generated_python_batches_match_one_sample_at_a_time(robot):
    # the numpy path (arrays of shape (..., NQ) and (..., NV)) against the plain-float one
    q, v, a = (np.array(x) for x in zip(*states(robot.model, np.random.default_rng(5), 3)))
    tau = robot.py.inverse_dynamics(q, v, a, robot.p)
    assert tau.shape == (3, robot.model.nv)
    batch = python_results(robot.py, robot.p, q, v, a, tau)
    for k in range(3):
        single = python_results(robot.py, robot.p, list(q[k]), tuple(v[k]), a[k], tau[k])
        assert_close({name: value[k] for name, value in batch.items()}, single)
    frames = robot.py.frame_placements(q, robot.p)
    assert frames.shape == (3, robot.py.NF, 4, 4)
    assert_close({"T": frames[1]}, {"T": robot.py.frame_placements(q[1], robot.p)})
    with pytest.raises(ValueError, match=rf"qd must have shape \(\.\.\., {robot.model.nv}\)"):
        robot.py.nonlinear_effects(q, q, robot.p)  # q's NQ entries where the velocity's NV belong


def test_generated_c_matches_pinocchios_free_flyer(robot):
    nv = robot.model.nv
    for name in ("forward_dynamics", "mass_matrix_inverse"):
        getattr(robot.lib, f"{robot.prefix}_{name}").restype = ctypes.c_int
    for name in ("inverse_dynamics", "mass_matrix", "nonlinear_effects", "gravity"):
        getattr(robot.lib, f"{robot.prefix}_{name}").restype = None
    for q, v, a in states(robot.model, np.random.default_rng(3)):
        ref = references(robot.model, q, v, a)
        qdd, status = robot.c("forward_dynamics", q, v, ref["inverse_dynamics"], size=nv)
        minv, inverse_status = robot.c("mass_matrix_inverse", q, size=nv * nv)
        assert status == inverse_status == 0
        got = {"inverse_dynamics": robot.c("inverse_dynamics", q, v, a, size=nv)[0],
               "mass_matrix": robot.c("mass_matrix", q, size=nv * nv)[0].reshape(nv, nv),
               "nonlinear_effects": robot.c("nonlinear_effects", q, v, size=nv)[0],
               "gravity": robot.c("gravity", q, size=nv)[0],
               "forward_dynamics": qdd, "mass_matrix_inverse": minv.reshape(nv, nv)}
        assert_close(got, ref)


def test_the_command_line_writes_a_floating_base_and_says_nq_and_nv(tmp_path, derivations, monkeypatch, capsys):
    # `python -m derive double_pendulum.urdf --floating`, its derivation the run's shared one
    monkeypatch.setattr(cli, "derive_all", lambda paths, verbose=True, urdf=None: derivations.derive(paths[0], urdf))
    argv = [str(urdf_path(DOUBLE_PENDULUM)), "--floating", "--name", "double_pendulum_floating", "--out", str(tmp_path)]
    assert cli.main(argv) == 0
    out = capsys.readouterr().out
    assert "double_pendulum_floating: kinematic tree of 2 joints on a floating base" in out and "nq = 9, nv = 8" in out
    assert {p.name for p in (tmp_path / "c").iterdir()} == {"double_pendulum_floating.c", "double_pendulum_floating.h"}


def test_generated_derivatives_match_pinocchios_on_the_tangent_space(robot):
    # d tau / d q along q + delta (delta in the base frame, as computeRNEADerivatives), in Python and C
    nv, pv = robot.model.nv, np.array([robot.p[n] for n in robot.py.PARAM_NAMES])
    for q, v, a in states(robot.model, np.random.default_rng(13)):
        ref = derivative_references(robot.model, q, v, a)
        dq, dqd = robot.py.inverse_dynamics_derivatives(q, v, a, robot.p)
        tau, dq_one, dqd_one = robot.py.inverse_dynamics_and_derivatives(q, v, a, robot.p)
        fq, fv, minv = robot.py.forward_dynamics_derivatives(q, v, ref["tau"], robot.p)
        assert_close({"dtau_dq": dq, "dtau_dqd": dqd, "tau": tau, "dqdd_dq": fq, "dqdd_dqd": fv, "minv": minv}, ref)
        assert_close({"dtau_dq": dq_one, "dtau_dqd": dqd_one}, ref)
        c_dq, c_dqd = c_outputs(robot.lib, f"{robot.prefix}_inverse_dynamics_derivatives", (pv, q, v, a), (nv * nv,) * 2)
        c_tau, c_dq_one, c_dqd_one = c_outputs(robot.lib, f"{robot.prefix}_inverse_dynamics_and_derivatives",
                                               (pv, q, v, a), (nv, nv * nv, nv * nv))
        rc, c_forward = c_outputs(robot.lib, f"{robot.prefix}_forward_dynamics_derivatives", (pv, q, v, ref["tau"]),
                                  (nv * nv,) * 3, code=True)
        assert rc == 0
        square = {"dtau_dq": c_dq, "dtau_dqd": c_dqd, "dqdd_dq": c_forward[0], "dqdd_dqd": c_forward[1],
                  "minv": c_forward[2]}
        assert_close({**{k: x.reshape(nv, nv) for k, x in square.items()}, "tau": c_tau}, ref)
        assert_close({"dtau_dq": c_dq_one.reshape(nv, nv), "dtau_dqd": c_dqd_one.reshape(nv, nv)}, ref)
        assert np.all(dq[:, :3] == 0)  # inverse dynamics is the same at every base position, exactly


@pytest.mark.parametrize("robot", ["double_pendulum", *(pytest.param(name, marks=pytest.mark.slow)
                                                      for name in ("solo12", "talos"))], indirect=True)
def test_generated_regressor_spans_pinocchios_joint_torque_regressor(robot):
    # the base wrench's six rows first; random unit quaternions; the C's Y against the Python's
    nv, nb = robot.model.nv, robot.py.NB

    def c_regressor(q, v, a, p):
        pv = np.array([p[n] for n in robot.py.PARAM_NAMES])
        return c_outputs(robot.lib, f"{robot.prefix}_regressor", (pv, q, v, a), (nv * nb,))[0].reshape(nv, nb)

    sampled = states(robot.model, np.random.default_rng(21), 3 * (10 * robot.model.njoints + 3 * nv) // nv + 5)
    check_regressor(robot.py, robot.model, robot.p, sampled, c_regressor)
    pv = np.array([robot.p[n] for n in robot.py.PARAM_NAMES])
    beta, = c_outputs(robot.lib, f"{robot.prefix}_base_parameters", (pv,), (nb,))
    assert_close({"base": beta}, {"base": robot.py.base_parameters(robot.p)})


def quaternion_product(a, b):
    """a * b of quaternions (x, y, z, w), Hamilton's product."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    u, w, v, s = a[:3], a[3], b[:3], b[3]
    return np.concatenate([w * v + s * u + np.cross(u, v), [w * s - u @ v]])


def integrated(q, delta):
    """q + delta on the free-flyer, by hand: the base moves by R dp (R its rotation), turns by the
    rotation vector dw in its own frame (quat * (sin(|dw|/2) dw/|dw|, cos(|dw|/2))), the joints by delta[6:]."""
    quaternion, dw = q[3:7], delta[3:6]
    rotation = np.array([quaternion_product(quaternion_product(quaternion, [*e, 0.0]),
                                            [*-quaternion[:3], quaternion[3]])[:3] for e in np.eye(3)]).T
    angle = np.linalg.norm(dw)
    turn = np.concatenate([np.sin(angle / 2) * dw / angle, [np.cos(angle / 2)]]) if angle else np.array([0, 0, 0, 1.0])
    return np.concatenate([q[:3] + rotation @ delta[:3], quaternion_product(quaternion, turn), q[7:] + delta[6:]])


@pytest.mark.parametrize("robot", ["double_pendulum"], indirect=True)
def test_derivatives_match_central_differences_on_the_tangent_space(robot):
    # independent of Pinocchio: the generated inverse dynamics at q + h e_j and q - h e_j (integrated by
    # hand), with friction and armature (which Pinocchio's rnea has not), away from qd = 0
    h, nv, py, rng = 1e-6, robot.model.nv, robot.py, np.random.default_rng(17)
    p = {name: (value if name == "g" else rng.uniform(0.1, 1.0)) for name, value in robot.p.items()}
    for q, v, a in states(robot.model, rng):
        by_q = np.array([py.inverse_dynamics(integrated(q, h * e), v, a, p) - py.inverse_dynamics(integrated(q, -h * e), v, a, p)
                         for e in np.eye(nv)]).T / (2 * h)
        by_v = np.array([py.inverse_dynamics(q, v + h * e, a, p) - py.inverse_dynamics(q, v - h * e, a, p)
                         for e in np.eye(nv)]).T / (2 * h)
        dq, dqd = py.inverse_dynamics_derivatives(q, v, a, p)
        for got, want in ((dq, by_q), (dqd, by_v)):
            np.testing.assert_allclose(got, want, rtol=0, atol=1e-6 * max(1.0, np.max(np.abs(want))))
