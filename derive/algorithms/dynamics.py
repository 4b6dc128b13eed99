"""Newton-Euler dynamics of a serial DH chain, in the structure of the paper (Luh, Walker and Paul;
Fu, Gonzalez and Lee): a forward pass of angular velocity and acceleration, linear acceleration of
each frame and of each centre of mass, all in link frames; a backward pass of the force f_i and
moment n_i that link i-1 exerts on link i at the origin of frame i-1; and the joint forces.

Beside it, the split tau = M(q) qdd + c(q, qd) + g(q) + friction(qd). The mass matrix is built a
second, independent way, from the link Jacobians, so that dtau/dqdd = M is a real check.
"""
from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from functools import lru_cache

import sympy as sp

from derive.algorithms.kinematics import (
    Z0,
    frame_transforms,
    geometric_jacobian,
    link_offsets,
    link_transforms,
    origin,
    require_dh,
    rotation,
)
from derive.ir import Dynamics, NewtonEuler
from derive.model import PRISMATIC, Robot
from derive.model.inertia import INERTIA_ENTRIES, about_origin
from derive.simplification import diff_joint, normal_matrix, trig_pairs


def rnea(robot: Robot, qd: Sequence | None = None, qdd: Sequence | None = None, gravity: bool = True, friction: bool = True,
         simplify_step: Callable[[sp.Matrix], sp.Matrix] | None = None, barycentric: bool = False,
         parent_frame: frozenset = frozenset()) -> NewtonEuler:
    """Recursive Newton-Euler inverse dynamics, symbolic in q (C_i, S_i), qd and qdd.

    `qd`, `qdd` default to the robot's symbols; pass zeros to specialise. Gravity enters as the base
    acceleration vdot_0 = -gravity, as in the paper. With `friction` the joint forces include
    fv qd + fc sign(qd) + Ia qdd. `simplify_step` is the hook applied to every vector as it is built
    (default: the normal form, for closed forms; code generation passes a cheaper one).
    With `barycentric` each link's `com` holds its first moment m c and `inertia` its inertia about
    the link-frame origin (see `barycentric_robot`): the same recursion, linear in those parameters.
    Links (0-based) in `parent_frame` have their loads computed and carried in the frame of the
    previous link, so f[i], n[i] are in frame i-1 for them: code generation uses it for wrists (links
    with a zero DH offset), whose loads would otherwise be rotated into frame i and straight back.
    """
    require_dh(robot)
    qd = robot.qd if qd is None else tuple(qd)
    qdd = robot.qdd if qdd is None else tuple(qdd)
    simplify_step = simplify_step or (lambda v: normal_matrix(v, robot))
    # the base acceleration that stands for gravity, in DH frame 0
    vdot0 = -rotation(robot.base).T * sp.Matrix(robot.gravity) if gravity else sp.zeros(3, 1)
    forward = _forward_pass(robot, qd, qdd, vdot0, simplify_step)
    f, n = _backward_pass(robot, forward, simplify_step, barycentric, parent_frame, (qd, qdd, vdot0))
    tau = simplify_step(sp.Matrix([_joint_force(robot, i, f[i], n[i], i in parent_frame) for i in range(robot.n)]))
    if friction:
        tau += friction_forces(robot, qd) + sp.Matrix([l.Ia * a for l, a in zip(robot.links, qdd)])
    return NewtonEuler(*forward, f=tuple(f), n=tuple(n), tau=tau)


def raw_tau(robot: Robot, qd: Sequence | None = None, qdd: Sequence | None = None, gravity: bool = True,
            friction: bool = True, barycentric: bool = False, parent_frame: frozenset = frozenset()) -> sp.Matrix:
    """The joint forces of `rnea` without per-step simplification (code generation: CSE does the
    sharing), each distinct recursion built once per process: the lowering's candidates and the
    grouped parameters ask for the same ones."""
    key = (None if qd is None else tuple(qd), None if qdd is None else tuple(qdd))
    return sp.Matrix(_raw_tau(robot, *key, gravity, friction, barycentric, parent_frame))


@lru_cache(maxsize=64)
def _raw_tau(robot, qd, qdd, gravity, friction, barycentric, parent_frame) -> tuple:
    # a tuple, so that no caller can change the cached value
    return tuple(rnea(robot, qd, qdd, gravity, friction, simplify_step=lambda v: v, barycentric=barycentric,
                      parent_frame=parent_frame).tau)


def _forward_pass(robot, qd, qdd, vdot0, simplify_step) -> tuple[tuple, tuple, tuple, tuple]:
    omega, omegad, vdot = sp.zeros(3, 1), sp.zeros(3, 1), vdot0
    out: tuple[list, list, list, list] = ([], [], [], [])
    for link, a_i, p_star, rate, accel in zip(robot.links, link_transforms(robot), link_offsets(robot), qd, qdd):
        rt = rotation(a_i).T  # R_{i-1}^i
        rate, accel = link.joint_gain * rate, link.joint_gain * accel
        if link.joint == PRISMATIC:
            omega, omegad = simplify_step(rt * omega), simplify_step(rt * omegad)
            vdot = simplify_step(rt * (Z0 * accel + vdot) + omegad.cross(p_star)
                        + 2 * omega.cross(rt * Z0 * rate) + omega.cross(omega.cross(p_star)))
        else:
            omegad = simplify_step(rt * (omegad + Z0 * accel + omega.cross(Z0 * rate)))
            omega = simplify_step(rt * (omega + Z0 * rate))
            vdot = simplify_step(omegad.cross(p_star) + omega.cross(omega.cross(p_star)) + rt * vdot)
        com = sp.Matrix(link.com)
        acom = simplify_step(omegad.cross(com) + omega.cross(omega.cross(com)) + vdot)
        for store, value in zip(out, (omega, omegad, vdot, acom)):
            store.append(value)
    omegas, omegads, vdots, acoms = out
    return tuple(omegas), tuple(omegads), tuple(vdots), tuple(acoms)


def _backward_pass(robot, forward, simplify_step, barycentric, parent_frame, rates):
    omega, omegad, vdot, acom = forward
    transforms = link_transforms(robot)
    f, n = [None] * robot.n, [None] * robot.n
    f_carried, n_carried = sp.zeros(3, 1), sp.zeros(3, 1)  # loads of the links beyond, in this link's frame
    for i in reversed(range(robot.n)):
        link, rotation_i = robot.links[i], rotation(transforms[i])  # R_i^{i-1}
        if i in parent_frame:
            p = normal_matrix(origin(transforms[i]), robot)  # p_i^* in frame i-1
            kinematics = _parent_kinematics(robot, i, forward, rates)
            force, moment = _link_loads(link, kinematics, barycentric, rotation_i)
            f_carried, n_carried = rotation_i * f_carried, rotation_i * n_carried
        else:
            p = link_offsets(robot)[i]
            force, moment = _link_loads(link, (omega[i], omegad[i], vdot[i], acom[i]), barycentric)
        f[i] = simplify_step(f_carried + force)
        n[i] = simplify_step(n_carried + p.cross(f_carried) + p.cross(force) + moment)
        f_carried, n_carried = (f[i], n[i]) if i in parent_frame else (rotation_i * f[i], rotation_i * n[i])
    return f, n


def _parent_kinematics(robot, i, forward, rates):
    # omega_i, omegadot_i, vdot_i (and the centre-of-mass acceleration slot, unused) of link i,
    # expressed in frame i-1: the forward pass's step without its final rotation
    omega, omegad, vdot, _ = forward
    qd, qdd, vdot0 = rates
    link, zero = robot.links[i], sp.zeros(3, 1)
    w, wd, v = (omega[i - 1], omegad[i - 1], vdot[i - 1]) if i else (zero, zero, vdot0)
    p = normal_matrix(origin(link_transforms(robot)[i]), robot)
    rate, accel = link.joint_gain * qd[i], link.joint_gain * qdd[i]
    if link.joint == PRISMATIC:
        v = v + Z0 * accel + wd.cross(p) + 2 * w.cross(Z0 * rate) + w.cross(w.cross(p))
    else:
        w, wd = w + Z0 * rate, wd + Z0 * accel + w.cross(Z0 * rate)
        v = v + wd.cross(p) + w.cross(w.cross(p))
    return w, wd, v, None


def _link_loads(link, kinematics, barycentric, rotation_i=None):
    # the inertial force of link i and its moment about the origin of frame i, in the frame of the
    # kinematics; with rotation_i the link's data are first turned from frame i into frame i-1
    omega, omegad, vdot, acom = kinematics
    inertia, com = link.inertia_matrix, sp.Matrix(link.com)
    if rotation_i is not None:
        com, inertia = rotation_i * com, rotation_i * inertia * rotation_i.T
    if barycentric:  # com is the first moment h = m c, inertia is about the frame origin
        force = link.m * vdot + omegad.cross(com) + omega.cross(omega.cross(com))
        return force, inertia * omegad + omega.cross(inertia * omega) + com.cross(vdot)
    if acom is None:
        acom = vdot + omegad.cross(com) + omega.cross(omega.cross(com))
    force = link.m * acom
    return force, com.cross(force) + inertia * omegad + omega.cross(inertia * omega)


def barycentric_robot(robot: Robot) -> tuple:
    """The same robot in barycentric parameters, in which the dynamics are linear: per link the mass
    m_i, the first moment (MX_i, MY_i, MZ_i) = m_i c_i and the inertia (XX_i, XY_i, ...) about the
    link-frame origin, I_o = I_c + m (|c|^2 1 - c c^T). Returns the robot (for `rnea(...,
    barycentric=True)`) and {new symbol: its expression in the original parameters}."""
    links, definitions, parameters = [], {}, list(robot.parameters)
    for i, link in enumerate(robot.links, start=1):
        c = sp.Matrix(link.com)
        origin_inertia = about_origin(link.inertia_matrix, link.m, c)
        first = [sp.Symbol(f"M{axis}{i}", real=True) for axis in "XYZ"]
        second = [sp.Symbol(f"{a}{b}{i}", real=True) for a, b in ("XX", "XY", "XZ", "YY", "YZ", "ZZ")]
        values = list(m * v for m, v in zip([link.m] * 3, c)) + [origin_inertia[r, k] for r, k in INERTIA_ENTRIES]
        for symbol, value in zip(first + second, values):
            definitions[symbol] = sp.expand(value)
        parameters += first + second
        links.append(dataclasses.replace(link, com=tuple(first), inertia=tuple(second)))
    return dataclasses.replace(robot, links=tuple(links), parameters=tuple(parameters)), definitions




def _joint_force(robot, i, f_i, n_i, in_parent_frame=False):
    # the joint axis z_{i-1}, seen from the frame the loads are in; the gain maps the DH entry's
    # force to q's
    link = robot.links[i]
    axis = Z0 if in_parent_frame else rotation(link_transforms(robot)[i]).T * Z0
    load = f_i if link.joint == PRISMATIC else n_i
    return link.joint_gain * (load.T * axis)[0]


def friction_forces(robot: Robot, qd: Sequence | None = None) -> sp.Matrix:
    """Viscous plus Coulomb friction, fv qd + fc sign(qd), per joint (sign(0) = 0)."""
    qd = robot.qd if qd is None else qd
    return sp.Matrix([l.fv * v + l.fc * sp.sign(v) for l, v in zip(robot.links, qd)])


def mass_matrix_from_jacobians(robot: Robot) -> sp.Matrix:
    """M(q) = sum_i m_i Jv_i^T Jv_i + Jw_i^T R_i I_i R_i^T Jw_i + diag(Ia), from the Jacobians of the
    centres of mass: an energy derivation that shares nothing with the Newton-Euler recursion."""
    frames = frame_transforms(robot)
    m = sp.diag(*[l.Ia for l in robot.links])
    for i, link in enumerate(robot.links, start=1):
        jac = geometric_jacobian(robot, link=i, point=link.com)
        jv, jw = jac[:3, :], jac[3:, :]
        r = rotation(frames[i])
        m += link.m * jv.T * jv + jw.T * (r * link.inertia_matrix * r.T) * jw
    return normal_matrix(m, robot)


def coriolis_matrix(robot: Robot, m: sp.Matrix) -> sp.Matrix:
    """C(q, qd) from the Christoffel symbols of M, so that c = C qd and Mdot - 2C is skew."""
    n, qd = robot.n, robot.qd
    dm = [m.applyfunc(lambda e, j=j: diff_joint(e, robot, j)) for j in range(n)]
    c = sp.zeros(n, n)
    for k in range(n):
        for j in range(n):
            c[k, j] = sum(sp.Rational(1, 2) * (dm[i][k, j] + dm[j][k, i] - dm[k][i, j]) * qd[i] for i in range(n))
    return normal_matrix(c, robot)


def potential_energy(robot: Robot) -> sp.Expr:
    """V(q) = -gravity . sum_i m_i p_ci(q) (p_ci the centre of mass of link i in the base frame),
    minus its value at q = 0, so that V(0) = 0 and dV/dq = g(q)."""
    frames = frame_transforms(robot)[1:]
    gravity = sp.Matrix(robot.gravity)
    v = -sum((link.m * (gravity.T * (origin(t) + rotation(t) * sp.Matrix(link.com)))[0]
              for link, t in zip(robot.links, frames)), sp.S.Zero)
    v = normal_matrix(sp.Matrix([v]), robot)[0]
    at_zero = v.xreplace({**{q: 0 for q in robot.q}, **_trig_at_zero(robot)})
    return normal_matrix(sp.Matrix([v - at_zero]), robot)[0]


def _trig_at_zero(robot: Robot) -> dict:
    return {x: value for _, c, s in trig_pairs(robot) for x, value in ((c, 1), (s, 0))}


def derive_dynamics(robot: Robot) -> Dynamics:
    """Run the recursion once and split its joint forces into M, c, g and friction."""
    recursion = rnea(robot)
    zero_rates = {v: 0 for v in robot.qd + robot.qdd}
    gravity = normal_matrix(recursion.tau.xreplace(zero_rates), robot)
    friction = friction_forces(robot)
    m = mass_matrix_from_jacobians(robot)
    no_accel = {v: 0 for v in robot.qdd}
    coriolis = normal_matrix(recursion.tau.xreplace(no_accel) - gravity - friction, robot)
    return Dynamics(recursion, m, coriolis, gravity, friction)


def closed_form_energies(robot: Robot, dynamics: Dynamics) -> tuple:
    """(C, V): the Coriolis matrix of the closed-form M (`coriolis_matrix`) and the potential
    energy (`potential_energy`), which the document prints beside M, c and g."""
    return coriolis_matrix(robot, dynamics.mass_matrix), potential_energy(robot)
