"""An independent derivation of the joint forces by Lagrange's equations, with
`sympy.physics.mechanics`, to test the Newton-Euler engine in `derive/` against.

Nothing here uses `derive.kinematics` or `derive.dynamics`: the chain is rebuilt from the robot's
standard DH rows as ReferenceFrames (Rot_z(theta) then Rot_x(alpha)) and Points (Trans_z(d) along
z_{i-1}, then Trans_x(a) along the rotated x), each link a RigidBody with its mass, centre of mass and
inertia dyadic in its own frame; gravity is a potential energy, the armature a rotor kinetic energy
1/2 Ia qd^2. Only the plain data of `derive.model` (links, gravity, symbols) is read.
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy as sp
from sympy.physics.mechanics import (
    LagrangesMethod,
    Lagrangian,
    Point,
    ReferenceFrame,
    RigidBody,
    dynamicsymbols,
    inertia,
)


@dataclass(frozen=True)
class LagrangeDynamics:
    """tau = mass_matrix qdd + bias(q, qd) (no friction), in the robot's plain symbols q, qd, qdd and
    sin/cos of the joint variables. `bias` is -forcing of LagrangesMethod (velocity products and
    gravity); `gravity` is dV/dq computed directly from the potential energy; `friction` is
    fv qd + fc sign(qd), written from the contract (kept apart from M and bias)."""

    mass_matrix: sp.Matrix
    bias: sp.Matrix
    gravity: sp.Matrix
    q: tuple
    qd: tuple
    qdd: tuple
    friction: sp.Matrix

    def tau(self, friction: bool = False) -> sp.Matrix:
        """M qdd + bias, optionally plus the friction fv qd + fc sign(qd)."""
        tau = self.mass_matrix * sp.Matrix(self.qdd) + self.bias
        return tau + self.friction if friction else tau


def friction_forces(robot) -> sp.Matrix:
    """fv qd + fc sign(qd) per joint, written here from the contract (not taken from the engine)."""
    return sp.Matrix([l.fv * v + l.fc * sp.sign(v) for l, v in zip(robot.links, robot.qd)])


def lagrange_dynamics(robot) -> LagrangeDynamics:
    """Lagrange's equations d/dt dL/dqd - dL/dq = tau for `robot`, L = T - V.

    Generic over the links: every DH entry may depend on its joint variable (a revolute joint drives
    theta, a prismatic one d, with any constant gain such as d = -q3); the joint variables become
    dynamicsymbols for the derivation and are mapped back to the robot's plain symbols at the end.
    """
    n = robot.n
    qs = dynamicsymbols(f"lq1:{n + 1}")
    qds = [qi.diff() for qi in qs]
    to_dyn = {link.q: qi for link, qi in zip(robot.links, qs)}

    base = ReferenceFrame("F0")
    origin = Point("O0")
    origin.set_vel(base, 0)
    gvec = sum((gk * ax for gk, ax in zip(robot.gravity, (base.x, base.y, base.z))), sp.S.Zero * base.x)

    frame, point = base, origin
    bodies, potential = [], sp.S.Zero
    for i, link in enumerate(robot.links, start=1):
        theta, d, a, alpha = (sp.sympify(getattr(link, f)).xreplace(to_dyn) for f in ("theta", "d", "a", "alpha"))
        # A_i^{i-1} = Rot_z(theta) Trans_z(d) Trans_x(a) Rot_x(alpha)
        rz = ReferenceFrame(f"Z{i}")
        rz.orient_axis(frame, frame.z, theta)
        fi = ReferenceFrame(f"F{i}")
        fi.orient_axis(rz, rz.x, alpha)
        oi = point.locatenew(f"O{i}", d * frame.z + a * rz.x)
        cx, cy, cz = link.com
        gi = oi.locatenew(f"G{i}", cx * fi.x + cy * fi.y + cz * fi.z)
        gi.set_vel(base, gi.pos_from(origin).dt(base))
        ixx, ixy, ixz, iyy, iyz, izz = link.inertia
        body = RigidBody(f"B{i}", gi, fi, link.m, (inertia(fi, ixx, iyy, izz, ixy, iyz, ixz), gi))
        # V = -m g . r  (g the gravitational acceleration in the base frame)
        v_i = -link.m * gvec.dot(gi.pos_from(origin))
        body.potential_energy = v_i
        potential += v_i
        bodies.append(body)
        frame, point = fi, oi

    lagrangian = Lagrangian(base, *bodies)
    lagrangian += sum(sp.Rational(1, 2) * link.Ia * qdi ** 2 for link, qdi in zip(robot.links, qds))
    method = LagrangesMethod(lagrangian, qs)
    method.form_lagranges_equations()

    # dynamicsymbols -> plain symbols, highest derivative first
    back2 = {qi.diff(dynamicsymbols._t, 2): qdd for qi, qdd in zip(qs, robot.qdd)}
    back1 = {qdi: qd for qdi, qd in zip(qds, robot.qd)}
    back0 = {qi: q for qi, q in zip(qs, robot.q)}

    def to_plain(expr):
        return sp.sympify(expr).subs(back2).subs(back1).subs(back0)

    mass = sp.Matrix(method.mass_matrix).applyfunc(to_plain)
    bias = (-sp.Matrix(method.forcing)).applyfunc(to_plain)
    grav = sp.Matrix([sp.diff(potential, qi) for qi in qs]).applyfunc(to_plain)
    return LagrangeDynamics(mass, bias, grav, robot.q, robot.qd, robot.qdd, friction_forces(robot))
