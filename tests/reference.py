"""Independent numeric references for the derived dynamics.

Nothing here uses the symbolic result: the only thing taken from the `derive` model is its data
(the DH rows, joint types and gains, and which parameter sits where), evaluated to numbers.

- `random_parameters`: a physically valid random parameter set (contract order, PARAM_NAMES).
- `rnea_numeric`: recursive Newton-Euler in plain numpy, every vector in the *base* frame
  (Craig's outward/inward iterations, but not rotated into link frames), gravity applied as an
  external force m g at each centre of mass (not as a fictitious base acceleration), moments
  balanced about each centre of mass. Structurally unlike `derive.dynamics` (link frames, FGL,
  vdot_0 = -g).
- `pinocchio_model`: the same chain built in Pinocchio from the DH rows (armature and gravity set;
  friction is not part of Pinocchio's rnea, `pinocchio_inverse_dynamics` adds it).
"""
from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import sympy as sp

from derive.model import INERTIA_FIELDS, LINK_FIELDS, PRISMATIC, REVOLUTE, Robot

# ---------------------------------------------------------------------------------------------
# numeric DH rows and link data
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class DHRow:
    """One standard DH row with numbers: A = Rz(theta) Tz(d) Tx(a) Rx(alpha).

    The joint drives theta (joint 'R') or d (joint 'P') as slot = offset + gain * q, where the
    offset is the `theta` or `d` stored here; the other entries are constants."""

    joint: str
    theta: float
    d: float
    a: float
    alpha: float
    gain: float = 1.0

    def slots(self, q: float) -> tuple:
        """(theta, d) of this row at joint value q."""
        if self.joint == REVOLUTE:
            return self.theta + self.gain * q, self.d
        return self.theta, self.d + self.gain * q


@dataclass(frozen=True)
class LinkData:
    """Numeric inertial, friction and armature data of one link (frame-i quantities)."""

    m: float
    com: np.ndarray  # centre of mass in frame i
    inertia: np.ndarray  # 3x3 about the centre of mass, frame-i axes
    fv: float
    fc: float
    Ia: float


def _given(params: Mapping[str, float] | None) -> Mapping[str, float]:
    # None stands for "already numbers" (a NumericChain); a Robot or bare rows need the values
    if params is None:
        raise TypeError("params are needed unless the robot is a NumericChain")
    return params


def _subs(robot: Robot, params: Mapping[str, float] | None) -> dict:
    return {p: float(_given(params)[p.name]) for p in robot.parameters}


def _num(expr, subs) -> float:
    value = sp.sympify(expr).xreplace(subs)
    return float(value)


def dh_rows(robot: Robot, params: Mapping[str, float]) -> list:
    """The robot's DH rows evaluated with `params` (numbers only)."""
    subs = _subs(robot, params)
    rows = []
    for link in robot.links:
        gain = _num(link.joint_gain, subs)
        at_zero = {**subs, link.q: 0.0}
        rows.append(DHRow(joint=link.joint, theta=_num(link.theta, at_zero), d=_num(link.d, at_zero),
                          a=_num(link.a, at_zero), alpha=_num(link.alpha, at_zero), gain=gain))
    return rows


def link_data(robot_or_rows, params: Mapping[str, float] | None) -> list:
    """Numeric link data: from the robot's own entries, or (for bare DH rows) from the contract's
    parameter names m{i}, cx{i}, ..., Ia{i}."""
    if isinstance(robot_or_rows, NumericChain):
        return list(robot_or_rows.links)
    if isinstance(robot_or_rows, Robot):
        subs = _subs(robot_or_rows, params)
        values = [{f: _num(v, subs) for f, v in link.values().items()} for link in robot_or_rows.links]
    else:
        values = [{f: float(_given(params)[f"{f}{i}"]) for f in LINK_FIELDS} for i in range(1, len(robot_or_rows) + 1)]
    out = []
    for v in values:
        ixx, ixy, ixz, iyy, iyz, izz = (v[f] for f in INERTIA_FIELDS)
        inertia = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
        out.append(LinkData(m=v["m"], com=np.array([v["cx"], v["cy"], v["cz"]]), inertia=inertia,
                            fv=v["fv"], fc=v["fc"], Ia=v["Ia"]))
    return out


def gravity_vector(robot_or_rows, params: Mapping[str, float] | None) -> np.ndarray:
    """Base-frame gravitational acceleration: the robot's own, or (0, 0, -g) for bare rows."""
    if isinstance(robot_or_rows, NumericChain):
        return np.array(robot_or_rows.gravity, float)
    if isinstance(robot_or_rows, Robot):
        subs = _subs(robot_or_rows, params)
        return np.array([_num(gk, subs) for gk in robot_or_rows.gravity])
    return np.array([0.0, 0.0, -float(_given(params)["g"])])


@dataclass(frozen=True)
class NumericChain:
    """A robot evaluated once with one parameter set: DH rows, link data, gravity (all numbers).
    Every function here accepts it in place of (robot, params), to skip the sympy evaluation."""

    rows: tuple
    links: tuple
    gravity: np.ndarray
    name: str = "chain"


def numeric_chain(robot_or_rows, params: Mapping[str, float] | None = None) -> NumericChain:
    """Evaluate a Robot (or bare DH rows plus the contract's names in `params`) to numbers."""
    if isinstance(robot_or_rows, NumericChain):
        return robot_or_rows
    return NumericChain(rows=tuple(_rows(robot_or_rows, params)), links=tuple(link_data(robot_or_rows, params)),
                        gravity=gravity_vector(robot_or_rows, params),
                        name=getattr(robot_or_rows, "name", "chain"))


def _rows(robot_or_rows, params) -> list:
    if isinstance(robot_or_rows, NumericChain):
        return list(robot_or_rows.rows)
    if isinstance(robot_or_rows, Robot):
        return dh_rows(robot_or_rows, params)
    return list(robot_or_rows)


# ---------------------------------------------------------------------------------------------
# plain numpy kinematics and Newton-Euler
# ---------------------------------------------------------------------------------------------


def rot_x(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_z(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def homogeneous(rotation: np.ndarray, translation) -> np.ndarray:
    t = np.eye(4)
    t[:3, :3] = rotation
    t[:3, 3] = translation
    return t


def dh_matrix(theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    """Rz(theta) Tz(d) Tx(a) Rx(alpha) as a product of the four elementary transforms."""
    return (homogeneous(rot_z(theta), np.zeros(3)) @ homogeneous(np.eye(3), [0.0, 0.0, d])
            @ homogeneous(np.eye(3), [a, 0.0, 0.0]) @ homogeneous(rot_x(alpha), np.zeros(3)))


def frames_numeric(rows: Sequence[DHRow], q) -> list:
    """T_i^0 for i = 0..n (T_0^0 = identity)."""
    frames = [np.eye(4)]
    for row, qi in zip(rows, q):
        theta, d = row.slots(float(qi))
        frames.append(frames[-1] @ dh_matrix(theta, d, row.a, row.alpha))
    return frames


def forward_kinematics_numeric(robot_or_rows, params, q) -> np.ndarray:
    """The arm matrix T_n^0."""
    return frames_numeric(_rows(robot_or_rows, params), q)[-1]


def cross(u, v) -> np.ndarray:
    """u x v for 3-vectors (np.cross is slow on tiny arrays)."""
    return np.array([u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]])


def friction_numeric(links: Sequence[LinkData], qd, qdd) -> np.ndarray:
    """fv qd + fc sign(qd) + Ia qdd per joint (numpy's sign(0) = 0)."""
    qd, qdd = np.asarray(qd, float), np.asarray(qdd, float)
    return np.array([l.fv * v + l.fc * np.sign(v) + l.Ia * a for l, v, a in zip(links, qd, qdd)])


def rnea_numeric(robot_or_dh_rows, params: Mapping[str, float] | None, q, qd, qdd, gravity=None,
                 friction: bool = True) -> np.ndarray:
    """Inverse dynamics by Newton-Euler with all vectors in the base frame.

    `robot_or_dh_rows`: a `derive.model.Robot` (evaluated with `params`), a `NumericChain` (params
    unused) or a sequence of `DHRow` (then the link data come from the contract's names in
    `params` and gravity is (0, 0, -g)).
    `gravity` overrides the base-frame gravity vector (e.g. zeros); `friction=False` drops
    friction and armature.

    Outward: for joint i with base-frame axis z = k z_{i-1} (k the joint gain) through o_{i-1},
      revolute:  w_i = w_{i-1} + z qd,  wd_i = wd_{i-1} + z qdd + w_{i-1} x z qd,
                 a_i = a_{i-1} + wd_i x r + w_i x (w_i x r)                   (r = o_i - o_{i-1})
      prismatic: w_i = w_{i-1}, wd_i = wd_{i-1},
                 a_i = a_{i-1} + wd_i x r + w_i x (w_i x r) + 2 w_i x z qd + z qdd
    with a_i the acceleration of the origin o_i (fixed in link i) and a_0 = 0 (the base does not
    accelerate; gravity is an applied force).
    Inward, f_i and n_i the force and the moment about o_{i-1} that link i-1 exerts on link i:
      f_i = f_{i+1} + m_i (ac_i - g)
      n_i = n_{i+1} + I_i wd_i + w_i x I_i w_i + (o_i - c_i) x f_{i+1} - (o_{i-1} - c_i) x f_i
    (Euler's equation about the centre of mass c_i); tau_i = k z_{i-1} . n_i or k z_{i-1} . f_i.
    """
    chain = numeric_chain(robot_or_dh_rows, params)
    rows, links = chain.rows, chain.links
    gvec = chain.gravity if gravity is None else np.asarray(gravity, float)
    q, qd, qdd = (np.asarray(x, float).reshape(-1) for x in (q, qd, qdd))
    n = len(rows)
    frames = frames_numeric(rows, q)
    origins = [t[:3, 3] for t in frames]
    rotations = [t[:3, :3] for t in frames]
    axes = [rotations[i][:, 2] * rows[i].gain for i in range(n)]  # k_i z_{i-1}, base frame

    w, wd, acc = np.zeros(3), np.zeros(3), np.zeros(3)
    omegas, omegads, com_pos, com_acc = [], [], [], []
    for i, row in enumerate(rows):
        z, r = axes[i], origins[i + 1] - origins[i]
        if row.joint == REVOLUTE:
            wd = wd + z * qdd[i] + cross(w, z * qd[i])
            w = w + z * qd[i]
            acc = acc + cross(wd, r) + cross(w, cross(w, r))
        elif row.joint == PRISMATIC:
            acc = (acc + cross(wd, r) + cross(w, cross(w, r)) + 2.0 * cross(w, z * qd[i])
                   + z * qdd[i])
        else:
            raise ValueError(f"joint {i + 1}: unknown joint type {row.joint!r}")
        c_rel = rotations[i + 1] @ links[i].com  # from o_i to the centre of mass, base frame
        omegas.append(w)
        omegads.append(wd)
        com_pos.append(origins[i + 1] + c_rel)
        com_acc.append(acc + cross(wd, c_rel) + cross(w, cross(w, c_rel)))

    tau = np.zeros(n)
    f_next, n_next = np.zeros(3), np.zeros(3)
    for i in reversed(range(n)):
        link = links[i]
        inertia = rotations[i + 1] @ link.inertia @ rotations[i + 1].T  # about c_i, base axes
        f_i = f_next + link.m * (com_acc[i] - gvec)
        euler = inertia @ omegads[i] + cross(omegas[i], inertia @ omegas[i])
        n_i = (n_next + euler + cross(origins[i + 1] - com_pos[i], f_next)
               - cross(origins[i] - com_pos[i], f_i))
        tau[i] = axes[i] @ (n_i if rows[i].joint == REVOLUTE else f_i)
        f_next, n_next = f_i, n_i
    if friction:
        tau = tau + friction_numeric(links, qd, qdd)
    return tau


def mass_matrix_numeric(robot_or_dh_rows, params, q) -> np.ndarray:
    """M(q) column by column: M e_j = rnea(q, 0, e_j) without gravity and velocity terms (the
    armature is included, friction vanishes at qd = 0)."""
    chain = numeric_chain(robot_or_dh_rows, params)
    n = len(chain.rows)
    zero = np.zeros(n)
    return np.column_stack([rnea_numeric(chain, None, q, zero, np.eye(n)[j], gravity=np.zeros(3))
                            for j in range(n)])


# ---------------------------------------------------------------------------------------------
# Pinocchio
# ---------------------------------------------------------------------------------------------


def pinocchio_model(robot_or_rows, params: Mapping[str, float] | None):
    """(model, data): the same chain in Pinocchio.

    Pinocchio's joint i frame J_i is DH frame i-1 turned by the constant part of row i that sits
    before the joint motion, and moving with link i:
      revolute i:  J_i = T_{i-1} Rz(theta0_i) [Rz(k q)],      rest of row B_i = Tz(d_i) Tx(a_i) Rx(alpha_i)
      prismatic i: J_i = T_{i-1} Rz(theta_i) Tz(d0_i) [Tz(k q)], rest of row B_i = Tx(a_i) Rx(alpha_i)
    so DH frame i = J_i B_i and the placement of joint i in joint i-1 is B_{i-1} Rz(..)(Tz(d0)).
    The joint is RZ / PZ for gain +1 and the unaligned joint about (0, 0, -1) for gain -1.
    Link i's inertia (DH frame i) is moved into J_i by B_i. Operational frames "dh{i}" sit at DH
    frame i (B_i on joint i); "tool" is the last one.
    """
    import pinocchio as pin

    chain = numeric_chain(robot_or_rows, params)
    rows, links = chain.rows, chain.links
    model = pin.Model()
    model.name = chain.name
    parent = 0
    b_prev = pin.SE3.Identity()
    for i, (row, link) in enumerate(zip(rows, links), start=1):
        if abs(abs(row.gain) - 1.0) > 1e-12:
            raise ValueError(f"joint {i}: Pinocchio has no joint with gain {row.gain}")
        sign = 1.0 if row.gain > 0 else -1.0
        if row.joint == REVOLUTE:
            before = pin.SE3(rot_z(row.theta), np.zeros(3))
            after = pin.SE3(rot_x(row.alpha), np.array([row.a, 0.0, row.d]))
            joint = pin.JointModelRZ() if sign > 0 else pin.JointModelRevoluteUnaligned(0.0, 0.0, -1.0)
        else:
            before = pin.SE3(rot_z(row.theta), np.array([0.0, 0.0, row.d]))
            after = pin.SE3(rot_x(row.alpha), np.array([row.a, 0.0, 0.0]))
            joint = pin.JointModelPZ() if sign > 0 else pin.JointModelPrismaticUnaligned(0.0, 0.0, -1.0)
        jid = model.addJoint(parent, joint, b_prev * before, f"joint{i}")
        lever = after.rotation @ link.com + after.translation
        inertia = after.rotation @ link.inertia @ after.rotation.T
        model.appendBodyToJoint(jid, pin.Inertia(link.m, lever, inertia), pin.SE3.Identity())
        model.addFrame(pin.Frame(f"dh{i}", jid, after, pin.FrameType.OP_FRAME))
        parent, b_prev = jid, after
    model.addFrame(pin.Frame("tool", parent, b_prev, pin.FrameType.OP_FRAME))
    model.armature = np.array([l.Ia for l in links])
    model.gravity.linear = np.array(chain.gravity, float)
    return model, model.createData()


def pinocchio_inverse_dynamics(model, data, links: Sequence[LinkData], q, qd, qdd) -> np.ndarray:
    """pinocchio.rnea (armature included) plus fv qd + fc sign(qd)."""
    import pinocchio as pin

    q, qd, qdd = (np.asarray(x, float) for x in (q, qd, qdd))
    tau = np.array(pin.rnea(model, data, q, qd, qdd))
    return tau + friction_numeric(links, qd, np.zeros_like(qdd))


def pinocchio_mass_matrix(model, data, q) -> np.ndarray:
    """pinocchio.crba (armature included) with its upper triangle mirrored."""
    import pinocchio as pin

    m = np.array(pin.crba(model, data, np.asarray(q, float)))
    return np.triu(m) + np.triu(m, 1).T


# ---------------------------------------------------------------------------------------------
# random parameters
# ---------------------------------------------------------------------------------------------


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    """A uniformly random proper rotation (QR of a Gaussian matrix, signs fixed)."""
    qm, rm = np.linalg.qr(rng.standard_normal((3, 3)))
    qm = qm * np.sign(np.diag(rm))
    if np.linalg.det(qm) < 0:
        qm[:, 0] = -qm[:, 0]
    return qm


def random_inertia(rng: np.random.Generator, mass: float, size: float = 0.3) -> np.ndarray:
    """R diag(principal) R^T with principal moments of a real body: from second moments
    Jx, Jy, Jz >= 0 of the mass distribution, principal = (Jy + Jz, Jx + Jz, Jx + Jy), which obey
    the triangle inequality by construction."""
    second = mass * (size * rng.uniform(0.05, 1.0, 3)) ** 2
    principal = np.array([second[1] + second[2], second[0] + second[2], second[0] + second[1]])
    r = random_rotation(rng)
    tensor = r @ np.diag(principal) @ r.T
    return 0.5 * (tensor + tensor.T)


def random_link_parameters(rng: np.random.Generator, i: int) -> dict:
    """Random physical m, com, inertia, fv, fc, Ia of link i, under the names m{i}, cx{i}, ...."""
    m = rng.uniform(0.5, 10.0)
    com = rng.uniform(-0.3, 0.3, 3)
    tensor = random_inertia(rng, m)
    return {f"m{i}": m, f"cx{i}": com[0], f"cy{i}": com[1], f"cz{i}": com[2],
            f"Ixx{i}": tensor[0, 0], f"Ixy{i}": tensor[0, 1], f"Ixz{i}": tensor[0, 2],
            f"Iyy{i}": tensor[1, 1], f"Iyz{i}": tensor[1, 2], f"Izz{i}": tensor[2, 2],
            f"fv{i}": rng.uniform(0.01, 2.0), f"fc{i}": rng.uniform(0.01, 2.0),
            f"Ia{i}": rng.uniform(0.001, 0.5)}


def random_parameters(rng: np.random.Generator) -> dict:
    """All 56 PARAM_NAMES of the SCARA with physically valid random values (contract order)."""
    from derive.padhy1992.scara import PARAM_NAMES

    params = {
        "l1": rng.uniform(0.2, 0.5),
        "l2": rng.uniform(0.2, 0.5),
        "d2": rng.uniform(0.05, 0.4),
        "g": rng.uniform(9.7, 9.9),
    }
    for i in range(1, 5):
        params.update(random_link_parameters(rng, i))
    return {name: float(params[name]) for name in PARAM_NAMES}


def random_chain_parameters(rng: np.random.Generator, robot: Robot) -> dict:
    """Random values for any robot built with `derive.model.symbolic_link`: per-link fields as in
    `random_parameters`, `g` about 9.81, every other (geometric) parameter in [0.2, 0.5]."""
    params = {}
    for i in range(1, robot.n + 1):
        params.update(random_link_parameters(rng, i))
    for name in robot.parameter_names:
        if name not in params:
            params[name] = rng.uniform(9.7, 9.9) if name == "g" else rng.uniform(0.2, 0.5)
    return {name: float(params[name]) for name in robot.parameter_names}


PAPER_FREE = ("l1", "l2", "l3", "d2", "g", "m1", "m2", "m3", "m4")


def paper_parameters(rng: np.random.Generator) -> tuple:
    """(free, params): random values of the symbols the paper's assumptions leave free (PAPER_FREE,
    l3 included) and the full 56-entry parameter set they imply, `paper_assumptions()` substituted
    numerically."""
    from derive.padhy1992.scara import PARAM_NAMES, paper_assumptions

    free = {"l1": rng.uniform(0.2, 0.5), "l2": rng.uniform(0.2, 0.5), "l3": rng.uniform(0.2, 0.5),
            "d2": rng.uniform(0.05, 0.4), "g": rng.uniform(9.7, 9.9),
            **{f"m{i}": rng.uniform(0.5, 10.0) for i in range(1, 5)}}
    values = {sp.Symbol(name, real=True): v for name, v in free.items()}
    params = {name: free.get(name, math.nan) for name in PARAM_NAMES}
    for symbol, expr in paper_assumptions().items():
        params[symbol.name] = float(sp.sympify(expr).xreplace(values))
    missing = [name for name, v in params.items() if math.isnan(v)]
    if missing:
        raise ValueError(f"paper_assumptions() leaves {missing} unset")
    return free, params
