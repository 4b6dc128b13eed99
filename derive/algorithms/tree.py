"""The customized Newton-Euler recursion over a kinematic tree, on a fixed or a floating base.

The same recorded straight-line programs as the chain's (`derive.algorithms.customized`): each
link's motion comes from its parent's (`Recursion.link_motion`), each link's load gathers its
children's (`Recursion.with_child`), and the composite-rigid-body mass matrix carries each
composite to its parent, so M_ij is built only where one of i, j is an ancestor of the other
(everything else is an exact zero). The links are numbered as Pinocchio numbers them (parents
first: derive.readers.urdf's `tree`), so one backward sweep sees every child before its parent.

A floating base follows Pinocchio's free-flyer: q = [x, y, z, qx, qy, qz, qw, joints], the
quaternion (qx, qy, qz, qw) of the base's orientation in the world assumed unit (the caller
normalises it; it is not checked), v = [linear, angular velocity of the base in the base frame,
joint rates] and its derivative a; the base's generalized force is the wrench [force, moment]
about the base's origin in the base frame. The base's classical acceleration a_lin + omega x
v_lin, with gravity turned into the base frame, starts the forward pass.
"""
from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import sympy as sp

from derive.algorithms.customized import (
    LinkMotion,
    Recorder,
    Recursion,
    body_form,
    carried_composite,
    joint_frames,
    load_to_parent,
    named_matrix,
    named_symmetric,
    program_parts,
    unit_load,
)
from derive.algorithms.placement import PRISMATIC, Body, Chain
from derive.model import Robot
from derive.model.frames import folded
from derive.model.inertia import moved_inertia, tensor

BASE_POSITION = ("base_x", "base_y", "base_z", "base_qx", "base_qy", "base_qz", "base_qw")
BASE_VELOCITY = ("base_vx", "base_vy", "base_vz", "base_wx", "base_wy", "base_wz")


def base_symbols(robot: Robot) -> tuple:
    """(q, v, a) of a floating base (7, 6 and 6 symbols), () each on a fixed base."""
    if not robot.floating:
        return (), (), ()
    position = tuple(sp.Symbol(n, real=True) for n in BASE_POSITION)
    velocity = tuple(sp.Symbol(n, real=True) for n in BASE_VELOCITY)
    acceleration = tuple(sp.Symbol(f"{n}_d", real=True) for n in BASE_VELOCITY)
    return position, velocity, acceleration


def base_rotation(quaternion: Sequence) -> sp.Matrix:
    """The rotation (base to world) of a unit quaternion (x, y, z, w)."""
    x, y, z, w = quaternion
    return sp.Matrix([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                      [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                      [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def base_body(robot: Robot) -> Body:
    """A floating base's lumped body in the base frame."""
    m, com, inertia = robot.base_inertial
    return Body(m, sp.ImmutableMatrix(com), sp.ImmutableMatrix(tensor(inertia)))


def base_tangent(robot: Robot) -> tuple:
    """(directions, seeds) of a floating base's tangent space, as Pinocchio differentiates on it:
    six symbols for delta = (dp, dw) in the LOCAL base frame, q + delta = (p + R dp, quat *
    (dw / 2, 1)) to first order (pin.integrate), and the derivatives of q's seven base entries
    along them, {entry: {direction: derivative}} (forward_mode's seeds); ((), {}) on a fixed base.
    With quat = (u, w), d (quat * (dw / 2, 1)) / d dw_k = ((w e_k + u x e_k) / 2, -u_k / 2): tangent
    to the unit sphere, so the unit-quaternion form of base_rotation differentiates correctly."""
    if not robot.floating:
        return (), {}
    position = base_symbols(robot)[0]
    directions = tuple(sp.Symbol(f"delta_{n}", real=True) for n in BASE_VELOCITY)
    rotation, (x, y, z, w) = base_rotation(position[3:7]), position[3:7]
    seeds: dict = {position[r]: {directions[c]: rotation[r, c] for c in range(3)} for r in range(3)}
    u = sp.Matrix([x, y, z])
    for k in range(3):
        turn = (w * sp.eye(3)[:, k] + u.cross(sp.eye(3)[:, k])) / 2
        for r in range(3):
            seeds.setdefault(position[3 + r], {})[directions[3 + k]] = turn[r]
        seeds.setdefault(w, {})[directions[3 + k]] = -u[k] / 2
    return directions, seeds


class TreeRecursion(Recursion):
    """Newton-Euler over a tree (`chain.parents`), recorded as the chain's; on a floating base the
    base body is `bodies[n]` and `base_load` holds its wrench after `backward`. `bodies` (barycentric
    forms, the base's last) replaces the model's: the regressor's standard parameters as symbols."""

    def __init__(self, chain: Chain, robot: Robot, recorder: Recorder | None = None, bodies: tuple = ()):
        if not bodies:
            bodies = tuple(body_form(b, True) for b in chain.bodies)
            if robot.floating:
                bodies += (body_form(base_body(robot), True),)
        super().__init__(chain, robot, recorder, barycentric=True, bodies=bodies)
        self.base_load: tuple | None = None
        self.base_motion: LinkMotion | None = None

    def base(self, base_state: tuple, gravity: bool) -> LinkMotion:
        """The base's omega, omegadot, vdot (gravity as the base acceleration -g) and U: at rest on a
        fixed base; from (quaternion, v, a) on a floating one."""
        zero, g = sp.zeros(3, 1), sp.Matrix(self.chain.gravity)
        if not self.robot.floating:
            return LinkMotion(zero, zero, self.rec.vector(-g) if gravity else zero, sp.zeros(3, 3))
        quaternion, v, a = base_state
        omega, omegad = self.rec.vector(v[3:6]), self.rec.vector(a[3:6])
        vdot = sp.Matrix(a[0:3]) + omega.cross(sp.Matrix(v[0:3]))
        if gravity:
            rotation = base_rotation([self.rec.name(e) for e in quaternion])
            vdot -= rotation.T * g
        return LinkMotion(omega, omegad, self.rec.vector(vdot), self._u(omega, omegad))

    def forward(self, q: Sequence, qd: Sequence, qdd: Sequence, gravity: bool = True, base_state: tuple = ()) -> list:
        """Every link's motion from its parent's (the base's for -1)."""
        self.base_motion = root = self.base(base_state, gravity)
        links: list[LinkMotion] = []
        for i, parent in enumerate(self.chain.parents):
            links.append(self.link_motion(i, root if parent < 0 else links[parent], q, qd, qdd))
        return links

    def backward(self, q: Sequence, links: Sequence) -> list:
        """f_i, n_i of every link, children gathered before their parent; the base's wrench too."""
        n = self.chain.n
        out: list = [None] * n
        for i in reversed(range(n)):
            load = self.loads(i, links[i])
            for c in self.children(i):
                load = self.with_child(q, c, load, out[c])
            out[i] = load
        if self.robot.floating and self.base_motion is not None:
            load = self.loads(n, self.base_motion)
            for c in self.children(-1):
                load = self.with_child(q, c, load, out[c])
            self.base_load = load
        return out

    def children(self, i: int) -> list:
        """The links whose parent is link i (-1: the base), in order."""
        return [c for c, parent in enumerate(self.chain.parents) if parent == i]


def inverse_dynamics(chain: Chain, robot: Robot, gravity: bool = True, velocity: bool = True,
                     acceleration: bool = True, friction: bool = True,
                     recursion: TreeRecursion | None = None) -> tuple:
    """(recorder, tau): the generalized forces (the base's wrench first on a floating base) for
    the robot's state, velocities and accelerations left out (zero) where asked; `recursion` may
    be one set up by the caller (the derivatives' without Gauss's rotations)."""
    recursion = recursion or TreeRecursion(chain, robot)
    position, base_v, base_a = base_symbols(robot)
    n = chain.n
    qd = robot.qd if velocity else (0,) * n
    qdd = robot.qdd if acceleration else (0,) * n
    state = (position[3:7], base_v if velocity else (0,) * 6, base_a if acceleration else (0,) * 6)
    tau = recursion.joint_forces(robot.q, qd, qdd, gravity, friction) if not robot.floating else \
        _floating_forces(recursion, robot, qd, qdd, state, gravity, friction)
    return recursion.rec, tau


def _floating_forces(recursion, robot, qd, qdd, state, gravity, friction) -> list:
    # joint_forces with the base's state handed to the forward pass, the base's wrench first
    loads = recursion.backward(robot.q, recursion.forward(robot.q, qd, qdd, gravity, state))
    tau = []
    for i, (p, (f, n)) in enumerate(zip(recursion.chain.placements, loads)):
        value = p.gain * (f[2] if p.joint == PRISMATIC else n[2])
        if friction:
            body = recursion.chain.bodies[i]
            value = value + body.fv * qd[i] + body.fc * sp.sign(qd[i]) + body.Ia * qdd[i]
        tau.append(value)
    force, moment = recursion.base_load
    return [*force, *moment, *tau]


def mass_matrix(chain: Chain, robot: Robot) -> tuple:
    """(recorder, M) by composite rigid bodies over the tree: each link's composite carried to its
    parent, M_ij = joint j's unit motion against composite j carried down to each ancestor i (and
    to the base's six directions on a floating base). Zero unless i, j are on one branch."""
    recursion = TreeRecursion(chain, robot)
    rec, n, parents = recursion.rec, chain.n, chain.parents
    composite = list(recursion.bodies)
    for i in reversed(range(n)):
        target = parents[i] if parents[i] >= 0 else (n if robot.floating else None)
        if target is not None:
            own_mass, own_first, own_inertia = composite[i]
            mass, first, inertia = carried_composite(recursion, i, own_mass, own_first, own_inertia, robot.q)
            m, h, j = composite[target]
            composite[target] = (rec.name(m + mass), rec.vector(h + first), named_symmetric(rec, j + inertia))
    k = 6 if robot.floating else 0
    out = sp.zeros(n + k, n + k)
    for j in range(n):
        _column(recursion, composite[j], j, out, k)
    if robot.floating:
        out[:6, :6] = _base_block(rec, composite[n])
    return rec, out


def _column(recursion, body, j, out, k) -> None:
    # M_ij for joint j and its ancestors i, then (floating) the base's rows
    chain, q = recursion.chain, recursion.robot.q
    force, moment = unit_load(chain.placements[j], body)
    i = j
    while i >= 0:
        p = chain.placements[i]
        out[k + j, k + i] = out[k + i, k + j] = p.gain * (force[2] if p.joint == PRISMATIC else moment[2]) + (
            chain.bodies[i].Ia if i == j else 0)
        if chain.parents[i] >= 0 or k:
            force, moment = load_to_parent(recursion, i, force, moment, q)
        i = chain.parents[i]
    if k:
        wrench = [*recursion.rec.vector(force), *recursion.rec.vector(moment)]
        for r in range(6):
            out[r, k + j] = out[k + j, r] = wrench[r]


def _base_block(rec, body) -> sp.Matrix:
    # the whole robot's spatial inertia about the base origin: unit linear then angular accelerations
    m, h, inertia = body
    block = sp.zeros(6, 6)
    for c in range(3):
        e = sp.Matrix([int(r == c) for r in range(3)])
        block[:3, c], block[3:, c] = m * e, h.cross(e)
        block[:3, 3 + c], block[3:, 3 + c] = e.cross(h), inertia * e
    return block.applyfunc(rec.name)


# -- frames: poses and Jacobians of named links -------------------------------------------------

def base_frame(robot: Robot, rec: Recorder) -> tuple | None:
    """The base frame's (R, o) in the world on a floating base (from q's quaternion and position,
    named), None on a fixed base (whose frame is the world)."""
    if not robot.floating:
        return None
    position = base_symbols(robot)[0]
    return named_matrix(rec, base_rotation(position[3:7])), sp.Matrix(position[:3])


def frame_poses(chain: Chain, robot: Robot, rec: Recorder) -> tuple:
    """(base, joint frames, [(R, o)] of each of robot.frames in the world): a frame on link i is
    joint frame i's pose times the link frame in it (chain.frames[i]) times the frame's own pose."""
    base = base_frame(robot, rec)
    joints = joint_frames(chain, robot, rec, base)
    start = base or (sp.eye(3), sp.zeros(3, 1))
    poses = []
    for _, link, pose in robot.frames:
        rotation, origin = joints[link] if link >= 0 else start
        fixed = (sp.Matrix(chain.frames[link]) * sp.Matrix(pose) if link >= 0 else sp.Matrix(pose)).applyfunc(
            lambda e: folded(sp.expand(e)))
        poses.append((named_matrix(rec, rotation * fixed[:3, :3]), rec.vector(origin + rotation * fixed[:3, 3])))
    return start, joints, poses


def frame_placements(chain: Chain, robot: Robot) -> tuple:
    """(recorder, [T_k]): each frame's 4x4 pose in the world (Pinocchio's oMf), row-major."""
    rec = Recorder()
    _, _, poses = frame_poses(chain, robot, rec)
    out = []
    for rotation, origin in poses:
        pose = sp.eye(4)
        pose[:3, :3], pose[:3, 3] = rotation, origin
        out.append(pose)
    return rec, out


def frame_jacobians(chain: Chain, robot: Robot) -> tuple:
    """(recorder, [J_local], [J_world]): each frame's 6 x nv Jacobian [linear; angular] in
    Pinocchio's LOCAL (the frame origin's velocity and the angular velocity in the frame's axes)
    and LOCAL_WORLD_ALIGNED (the same in the world's axes) conventions. Joint j moves a frame on
    link i only if j is i or an ancestor; the base's six entries move every frame."""
    rec = Recorder()
    (base_r, base_o), joints, poses = frame_poses(chain, robot, rec)
    k = robot.nv - robot.n
    local, world = [], []
    for (_, link, _), (rotation, origin) in zip(robot.frames, poses):
        jac = sp.zeros(6, robot.nv)
        if k:  # the base's twist [v; w] in its own frame: v_f = R_b v + (R_b w) x (o_f - o_b)
            arm = rec.vector(origin - base_o)
            for c in range(3):
                jac[:3, c] = jac[3:, 3 + c] = base_r[:, c]
                jac[:3, 3 + c] = rec.vector(base_r[:, c].cross(arm))
        j = link
        while j >= 0:
            p, (r, o) = chain.placements[j], joints[j]
            z = r[:, 2] * p.gain
            if p.joint == PRISMATIC:
                jac[:3, k + j] = z
            else:
                jac[:3, k + j] = rec.vector(z.cross(rec.vector(origin - o)))
                jac[3:, k + j] = z
            j = chain.parents[j]
        world.append(jac)
        local.append(sp.Matrix.vstack(*(named_matrix(rec, rotation.T * jac[rows, :]) for rows in (slice(0, 3),
                                                                                               slice(3, 6)))))
    return rec, local, world


def center_of_mass(chain: Chain, robot: Robot) -> tuple:
    """(recorder, com, J_com): the centre of mass of every moving body (and a floating base's; never
    a fixed base's, as Pinocchio's centerOfMass leaves out the universe's body) in the world, and the
    3 x nv Jacobian of its velocity there (jacobianCenterOfMass). Joint j's column takes the first
    moment of the links it carries: z_j x (h_j - m_j o_j) / m, or z_j m_j / m if it slides."""
    rec = Recorder()
    base = base_frame(robot, rec)
    joints = joint_frames(chain, robot, rec, base)
    n, parents = chain.n, chain.parents
    # each link's mass and first moment in the world, gathered into its parent's (children come after parents)
    mass = [sp.sympify(body.m) for body in chain.bodies]
    first = [rec.vector(m * o + r * (m * sp.Matrix(body.com))) for m, body, (r, o) in zip(mass, chain.bodies, joints)]
    for i in reversed(range(n)):
        if parents[i] >= 0:
            mass[parents[i]] += mass[i]
            first[parents[i]] = rec.vector(first[parents[i]] + first[i])
    roots = [i for i in range(n) if parents[i] < 0]
    total, moment = sum((mass[i] for i in roots), sp.S.Zero), sum((first[i] for i in roots), sp.zeros(3, 1))
    if base is not None:
        body = base_body(robot)
        total += body.m
        moment += body.m * base[1] + base[0] * (body.m * sp.Matrix(body.com))
    com = rec.vector(moment / total)
    jac = sp.zeros(3, robot.nv)
    k = robot.nv - n
    if base is not None:  # the base's twist in its own frame: v_com = R_b v + (R_b w) x (com - o_b)
        arm = rec.vector(com - base[1])
        for c in range(3):
            jac[:, c], jac[:, 3 + c] = base[0][:, c], rec.vector(base[0][:, c].cross(arm))
    for j, (p, (r, o)) in enumerate(zip(chain.placements, joints)):
        z = r[:, 2] * p.gain
        jac[:, k + j] = rec.vector(z * (mass[j] / total) if p.joint == PRISMATIC else
                                   z.cross(first[j] - mass[j] * o) / total)
    return rec, com, jac


def centroidal_map(chain: Chain, robot: Robot) -> tuple:
    """(recorder, A_g): the 6 x nv centroidal momentum matrix (Pinocchio's computeCentroidalMap),
    h_g = A_g v with h_g = [linear momentum; angular momentum about the centre of mass], both in
    the world's axes. Orin and Goswami's composite form: each joint's column is the momentum of the
    composite it carries (mass, first moment and inertia about the world's origin, gathered up the
    tree) moving at its unit rate, carried to the centre of mass; the base's six move everything."""
    rec = Recorder()
    base = base_frame(robot, rec)
    joints = joint_frames(chain, robot, rec, base)
    n, parents = chain.n, chain.parents
    composite = [_world_body(rec, body_form(body, True), pose) for body, pose in zip(chain.bodies, joints)]
    for i in reversed(range(n)):
        if parents[i] >= 0:
            composite[parents[i]] = _gathered(rec, composite[parents[i]], composite[i])
    whole = (sp.S.Zero, sp.zeros(3, 1), sp.zeros(3, 3))
    for i in (i for i in range(n) if parents[i] < 0):
        whole = _gathered(rec, whole, composite[i])
    if base is not None:
        whole = _gathered(rec, whole, _world_body(rec, body_form(base_body(robot), True), base))
    com = rec.vector(whole[1] / whole[0])
    out = sp.zeros(6, robot.nv)
    k = robot.nv - n
    if base is not None:  # the base's twist [v; w] in its own frame: world axes through R_b
        for c in range(3):
            axis = base[0][:, c]  # a translation moves the centre of mass and carries no moment about it
            out[:3, c] = rec.vector(whole[0] * axis)
            out[:, 3 + c] = _momentum(rec, whole, base[1].cross(axis), axis, com)
    for j, (p, (r, o)) in enumerate(zip(chain.placements, joints)):
        z = r[:, 2] * p.gain
        # the velocity at the world's origin and the angular velocity of what joint j carries
        out[:, k + j] = (_momentum(rec, composite[j], z, sp.zeros(3, 1), com) if p.joint == PRISMATIC else
                         _momentum(rec, composite[j], o.cross(z), z, com))
    return rec, out


def _world_body(rec, body, pose) -> tuple:
    # (m, first moment, inertia about the world's origin) of a body given in the frame `pose` = (R, o)
    m, h, inertia = body
    rotation, origin = pose
    first, about = moved_inertia(m, sp.Matrix(h), sp.Matrix(inertia), rotation, origin)
    return m, rec.vector(first), named_symmetric(rec, about)


def _gathered(rec, a, b) -> tuple:
    return rec.name(a[0] + b[0]), rec.vector(a[1] + b[1]), named_symmetric(rec, a[2] + b[2])


def _momentum(rec, body, velocity, omega, com) -> sp.Matrix:
    # [p; L about com] of a body (about the world's origin) moving with the twist (velocity of the
    # point at the origin, omega): p = m v + omega x h, L_o = h x v + I omega, L_com = L_o - com x p
    m, h, inertia = body
    linear = rec.vector(m * velocity + omega.cross(h))
    angular = rec.vector(h.cross(velocity) + inertia * omega - com.cross(linear))
    return sp.Matrix.vstack(linear, angular)


# -- the generated functions ------------------------------------------------------------------

_CALLS: dict[str, dict[str, Any]] = {"inverse_dynamics": {}, "nonlinear_effects": {"acceleration": False},
                                     "gravity": {"velocity": False, "acceleration": False, "friction": False}}


def function_candidates(name: str, robot: Robot, chain: Chain) -> list:
    """[(temporaries, reduced)] of the generated function `name` over the tree."""
    if name == "mass_matrix":
        rec, m = mass_matrix(chain, robot)
        return [program_parts(rec, list(m))]
    if name == "frame_placements":
        rec, poses = frame_placements(chain, robot)
        return [program_parts(rec, [e for pose in poses for e in pose])]
    if name in ("center_of_mass", "center_of_mass_jacobian"):
        rec, com, jac = center_of_mass(chain, robot)
        return [program_parts(rec, list(com) if name == "center_of_mass" else list(jac))]
    if name == "centroidal_map":
        rec, out = centroidal_map(chain, robot)
        return [program_parts(rec, list(out))]
    if name == "frame_jacobians":
        rec, local, world = frame_jacobians(chain, robot)
        return [program_parts(rec, [e for jac in (*local, *world) for e in jac])]
    rec, tau = inverse_dynamics(chain, robot, **_CALLS[name])
    return [program_parts(rec, tau)]


def _builder(name: str):
    return lambda robot, chain: function_candidates(name, robot, chain)


# The generated functions of a tree robot, as customized.FUNCTIONS lists a chain's
FUNCTIONS = {name: _builder(name) for name in ("inverse_dynamics", "mass_matrix", "nonlinear_effects", "gravity",
                                               "frame_placements", "frame_jacobians", "center_of_mass",
                                               "center_of_mass_jacobian", "centroidal_map")}
